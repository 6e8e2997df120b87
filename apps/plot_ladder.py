#!/usr/bin/python3
"""Plot a creep ladder: the creep tests of one specimen at several stresses (the paper's Figs. 12-13).

Usage:
    /usr/bin/python3 apps/plot_ladder.py STUDY_DIR [--out FILE]

STUDY_DIR is a `gbm study` folder of creep runs (for example `gbm study apps/scenes/creep-80.toml
--knob protocol.stress_fraction --values 0.7,0.8,0.85,0.9,0.95`): runs/NN/results.h5 and
runs/NN/summary.json. Writes FILE (default STUDY_DIR/ladder.png): the axial and lateral strain and
the damage D of every level against real time (log time), and the minimum axial and lateral
strain rates (solid), their mean rates over 10-90 % of the time to failure (dashed) and the time
to failure against the stress. Prints the path written. Exits with
code 2 and a message when no run can be read.

Needs numpy, h5py and matplotlib (Debian: python3-numpy, python3-h5py, python3-matplotlib).
"""

import argparse
import json
import math
import os
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_run(folder):
    with open(os.path.join(folder, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    with h5py.File(os.path.join(folder, "results.h5"), "r") as h:
        s = h["series"]
        cols = {k: np.asarray(s[k][...], dtype=float) for k in s.keys()}
    return summary, cols


def number(d, key):
    v = d.get(key)
    return float(v) if isinstance(v, (int, float)) and math.isfinite(float(v)) else math.nan


def main(argv=None):
    p = argparse.ArgumentParser(description="Plot a creep ladder (a gbm study of creep runs).")
    p.add_argument("study_dir")
    p.add_argument("--out", default=None)
    args = p.parse_args(argv)
    runs_dir = os.path.join(args.study_dir, "runs")
    runs = []
    for name in sorted(os.listdir(runs_dir)) if os.path.isdir(runs_dir) else []:
        try:
            summary, cols = read_run(os.path.join(runs_dir, name))
        except (OSError, ValueError, KeyError):
            continue
        if summary.get("protocol") != "creep":
            continue
        runs.append((number(summary, "target_stress_MPa"), summary, cols))
    if not runs:
        print(f"plot_ladder: error: no creep run under {runs_dir}", file=sys.stderr)
        return 2
    runs.sort(key=lambda r: r[0])
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5), layout="constrained")
    (a, b), (c, d) = axes
    cmap = plt.get_cmap("viridis")
    for k, (stress, summary, cols) in enumerate(runs):
        colour = cmap(k / max(1, len(runs) - 1))
        hold = cols["phase"] >= 1
        if not hold.any():
            continue
        t = cols["real_time"][hold]
        frac = number(summary, "target_fraction_of_ucs")
        tf = number(summary, "time_to_failure_s")
        label = f"{stress:.1f} MPa" + (f" ({100 * frac:.0f} %)" if math.isfinite(frac) else "")
        label += f": {tf:.3g} s" if summary.get("failed") else ": no failure"
        keep = t > 0
        a.semilogx(t[keep], cols["axial_strain"][hold][keep] * 1e3, color=colour, lw=1.5,
                   label=label)
        a.semilogx(t[keep], cols["lateral_strain"][hold][keep] * 1e3, color=colour, lw=1.0,
                   ls="--")
        cracks = cols["cracks_tensile"][hold] + cols["cracks_shear"][hold]
        total = cracks[-1] if cracks[-1] > 0 else 1.0
        b.semilogx(t[keep], (cracks / total)[keep], color=colour, lw=1.5, label=label)
    a.set_xlabel("real time (s)")
    a.set_ylabel("strain (x1e-3): axial solid, lateral dashed")
    a.set_title("creep curves")
    a.legend(loc="best", fontsize=8)
    b.set_xlabel("real time (s)")
    b.set_ylabel("damage D (cracks / cracks at the end)")
    b.set_title("damage")
    stress = np.array([r[0] for r in runs])
    for key, colour, name in (("min_axial_strain_rate_per_s", "tab:red", "axial"),
                              ("min_lateral_strain_rate_per_s", "tab:blue", "lateral")):
        v = np.array([number(r[1], key) for r in runs])
        ok = np.isfinite(v) & (v > 0)
        c.semilogy(stress[ok], v[ok], "o-", color=colour, label=f"minimum {name} strain rate")
        v = np.array([number(r[1], key.replace("min_", "mean_")) for r in runs])
        ok = np.isfinite(v) & (v > 0)
        c.semilogy(stress[ok], v[ok], "o--", color=colour, mfc="none",
                   label=f"mean {name} rate, 10-90 % of t_f")
    c.set_xlabel("creep stress (MPa)")
    c.set_ylabel("strain rate (1/s)")
    c.set_title("strain rates against stress")
    c.legend(loc="best")
    tf = np.array([number(r[1], "time_to_failure_s") for r in runs])
    failed = np.array([bool(r[1].get("failed")) for r in runs])
    if failed.any():
        d.semilogy(stress[failed], tf[failed], "o-", color="k", label="model")
    for s_, r in zip(stress, runs):
        if not r[1].get("failed"):
            d.annotate("no failure", (s_, number(r[1], "real_time_s")), fontsize=8)
            d.semilogy([s_], [number(r[1], "real_time_s")], "^", color="0.5")
    # The lab's times (the paper's section 4.3), at the same fractions of this specimen's UCS.
    ucs = [r[0] / number(r[1], "target_fraction_of_ucs") for r in runs
           if math.isfinite(number(r[1], "target_fraction_of_ucs"))]
    if ucs:
        lab = ((0.80, 3.14e5), (0.85, 9.72e4), (0.90, 4.45e4), (0.95, 1.60e4))
        d.semilogy([f * ucs[0] for f, _ in lab], [t for _, t in lab], "s--", color="tab:orange",
                   mfc="none", label="laboratory")
        d.axhline(3.6e5, color="tab:orange", lw=0.8, ls=":")
        d.annotate("lab: no failure in 100 h at 70 %", (0.80 * ucs[0], 3.6e5), fontsize=8,
                   color="tab:orange", va="bottom")
    d.legend(loc="best")
    d.set_xlabel("creep stress (MPa)")
    d.set_ylabel("time to failure (s)")
    d.set_title("time to failure against stress")
    fig.suptitle(f"creep ladder: {len(runs)} levels")
    out = args.out or os.path.join(args.study_dir, "ladder.png")
    fig.savefig(out, dpi=150)
    print(out)
    return 0


if __name__ == "__main__":
    with np.errstate(invalid="ignore", divide="ignore"):
        sys.exit(main())
