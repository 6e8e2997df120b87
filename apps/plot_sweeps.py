#!/usr/bin/env python3
"""Time to failure against a swept corrosion constant, one line per study (the paper's Fig. 8).

Usage: /usr/bin/python3 apps/plot_sweeps.py OUT.png LABEL=STUDY_DIR [LABEL=STUDY_DIR ...]

Each STUDY_DIR is a `gbm study` folder whose knob is a corrosion constant (b1*, b2*): its
study.csv gives the value of every run (a quantity string such as "3.5e-8 1/Pa") and its time to
failure. Runs that did not fail, and values of 0 (no point on a log axis), are left out.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(value):
    """The number of a quantity string as study.csv writes it ('"3.5e-8 1/Pa"' -> 3.5e-8)."""
    return float(value.strip('"').split()[0])


def read(study):
    with open(os.path.join(study, "study.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(study, "study.json")) as f:
        knob = __import__("json").load(f).get("knob", "value")
    unit = rows[0]["value"].strip('"').split()[1:] if rows else []
    points = []
    for r in rows:
        if r["status"] != "ok" or not r["time_to_failure_s"]:
            continue
        x, t = number(r["value"]), float(r["time_to_failure_s"])
        if x > 0 and t > 0:
            points.append((x, t))
    return knob, " ".join(unit), sorted(points)


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out = argv[1]
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    knob = unit = ""
    for item in argv[2:]:
        label, study = item.split("=", 1)
        knob, unit, points = read(study)
        if points:
            ax.loglog([p[0] for p in points], [p[1] for p in points], "o-", label=label)
    ax.set_xlabel(f"{knob} ({unit})" if unit else knob)
    ax.set_ylabel("time to failure (s)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main(sys.argv)
