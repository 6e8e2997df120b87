#!/usr/bin/python3
"""Plot a gbm study: cost against error for each result of the sweep.

Usage:
    /usr/bin/python3 apps/plot_study.py STUDY_DIR

Reads STUDY_DIR/study.csv and STUDY_DIR/study.json (written by `gbm study`) and writes
STUDY_DIR/study.png: one panel per result (UCS, E, Poisson's ratio, ... or BTS, ...) with the
absolute error (%) of every run against its wall time, each point labelled with its value and the
reference drawn hollow; and one panel with the cost of every run (cycles, wall time, memory,
each relative to the reference's). Prints the path written. Exits with code 2 and a message when
the folder has no study.

A sweep of protocol.confining_pressure also gets STUDY_DIR/envelope.png: the peaks (sigma1 against
sigma3) with the Mohr-Coulomb and Hoek-Brown fits of envelope.json, and every run's deviatoric
stress and volumetric strain against its axial strain since the hydrostatic state (from
runs/NN/series.csv), which show the post-peak branch turning from brittle to ductile.

Needs numpy and matplotlib (Debian: python3-numpy, python3-matplotlib).
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HEADINGS = {
    "ucs_MPa": "UCS", "E_GPa": "E", "poisson": "Poisson's ratio",
    "strain_at_peak": "strain at peak", "cracks_tensile_pre_peak": "tensile cracks to peak",
    "cracks_shear_pre_peak": "shear cracks to peak", "localisation_index": "localisation index",
    "bts_MPa": "BTS", "closure_at_peak_mm": "closure at peak", "cracks_tensile": "tensile cracks",
    "cracks_shear": "shear cracks", "time_to_failure_s": "time to failure",
    "min_axial_strain_rate_per_s": "minimum axial strain rate",
    "min_lateral_strain_rate_per_s": "minimum lateral strain rate",
    "strain_at_load_up": "strain at load-up", "creep_steps": "creep steps",
}
COSTS = (("cycles", "cycles"), ("wall_s", "wall time"), ("peak_rss_MiB", "memory"))


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v if math.isfinite(v) else math.nan


def read_series(path):
    """The columns of a run's series.csv as lists of floats ({} when unreadable)."""
    try:
        with open(path, encoding="utf-8", newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError:
        return {}
    if not rows:
        return {}
    return {k: [number(r[k]) for r in rows] for k in rows[0].keys()}


def plot_envelope(folder, study, rows):
    """envelope.png of a sweep of the confining pressure; returns its path or None."""
    try:
        with open(os.path.join(folder, "envelope.json"), encoding="utf-8") as f:
            env = json.load(f)
    except (OSError, ValueError):
        return None
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    ax = axes[0]
    s3, s1 = env.get("sigma3_MPa", []), env.get("sigma1_MPa", [])
    ax.scatter(s3, s1, color="k", zorder=3, label="peaks")
    top = max(s3) * 1.1 if s3 else 1.0
    xs = [top * k / 100 for k in range(101)]
    mc, hb = env.get("mohr_coulomb", {}), env.get("hoek_brown", {})
    if mc.get("valid"):
        ax.plot(xs, [mc["ucs_MPa"] + mc["slope"] * x for x in xs], color="tab:blue",
                label=f"Mohr-Coulomb: phi {mc['friction_angle_deg']:.1f} deg, "
                      f"c {mc['cohesion_MPa']:.1f} MPa")
    if hb.get("valid"):
        ax.plot(xs, [x + hb["ucs_MPa"] * math.sqrt(max(0.0, hb["m_i"] * x / hb["ucs_MPa"] + 1))
                     for x in xs], color="tab:red", ls="--",
                label=f"Hoek-Brown: m_i {hb['m_i']:.1f}, sigma_ci {hb['ucs_MPa']:.1f} MPa")
    ax.set_xlabel("confining pressure sigma3 (MPa)")
    ax.set_ylabel("axial stress at peak sigma1 (MPa)")
    ax.set_title("strength envelope")
    ax.grid(alpha=0.35)
    ax.legend(fontsize=8)
    for r in rows:
        if r.get("status") != "ok":
            continue
        index = rows.index(r)
        series = read_series(os.path.join(folder, "runs", f"{index:02d}", "series.csv"))
        if not series:
            continue
        axial, vol = series["axial_strain"], series["volumetric_strain"]
        q = series.get("deviatoric_stress", series["axial_stress"])
        a0, v0 = axial[0], vol[0]
        # The strains since the hydrostatic state (the first record, one record after it).
        ea = [(a - a0) * 100 for a in axial]
        axes[1].plot(ea, [v / 1e6 for v in q], label=r["value"])
        axes[2].plot(ea, [(v - v0) * 100 for v in vol], label=r["value"])
    axes[1].set_xlabel("axial strain since the hydrostatic state (%)")
    axes[1].set_ylabel("deviatoric stress sigma1 - sigma3 (MPa)")
    axes[1].set_title("stress-strain")
    axes[2].set_xlabel("axial strain since the hydrostatic state (%)")
    axes[2].set_ylabel("volumetric strain since then (%, compaction +)")
    axes[2].set_title("volumetric strain")
    for ax in axes[1:]:
        ax.grid(alpha=0.35)
        ax.legend(fontsize=8, title=study.get("knob", ""), title_fontsize=7)
    fig.suptitle("gbm triaxial envelope: " + str(study.get("scene", "")))
    fig.tight_layout()
    out = os.path.join(folder, "envelope.png")
    fig.savefig(out, dpi=130)
    return out


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    folder = argv[1]
    try:
        with open(os.path.join(folder, "study.json"), encoding="utf-8") as f:
            study = json.load(f)
        with open(os.path.join(folder, "study.csv"), encoding="utf-8", newline="") as f:
            rows = list(csv.DictReader(f))
    except (OSError, ValueError) as e:
        print(f"plot_study: error: no study in {folder}: {e}", file=sys.stderr)
        return 2
    knob = study.get("knob", "knob")
    results = [k[: -len("_error_percent")] for k in (rows[0].keys() if rows else [])
               if k.endswith("_error_percent")]
    ok = [r for r in rows if r.get("status") == "ok"]
    ref = next((r for r in ok if r.get("reference") == "1"), None)
    panels = len(results) + 1
    cols = 4 if panels > 6 else 3
    lines = (panels + cols - 1) // cols
    fig, axes = plt.subplots(lines, cols, figsize=(4.2 * cols, 3.6 * lines), squeeze=False)
    flat = [a for line in axes for a in line]

    # Cost of every run, relative to the reference.
    ax = flat[0]
    labels = [r["value"] for r in ok]
    x = range(len(ok))
    for k, (key, name) in enumerate(COSTS):
        base = number(ref[key]) if ref else math.nan
        ys = [number(r[key]) / base if base and math.isfinite(base) else math.nan for r in ok]
        ax.plot(list(x), ys, marker="o", label=name)
    ax.set_xticks(list(x))
    ax.set_xticklabels(labels, rotation=30, ha="right", fontsize=8)
    ax.set_xlabel(knob)
    ax.set_ylabel("cost / reference's")
    ax.set_title("cost")
    ax.grid(alpha=0.35)
    ax.legend(fontsize=8)

    # Error against wall time, per result.
    for ax, key in zip(flat[1:], results):
        for r in ok:
            t = number(r["wall_s"])
            e = number(r[f"{key}_error_percent"])
            is_ref = r.get("reference") == "1"
            if is_ref:
                e = 0.0
            if not (math.isfinite(t) and math.isfinite(e)):
                continue
            ax.scatter([t], [abs(e)], s=36, facecolors="none" if is_ref else "tab:blue",
                       edgecolors="tab:blue", zorder=3)
            ax.annotate(r["value"], (t, abs(e)), textcoords="offset points", xytext=(4, 4),
                        fontsize=8)
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("|error| (%)")
        ax.set_title(HEADINGS.get(key, key))
        ax.grid(alpha=0.35)
    for ax in flat[panels:]:
        ax.axis("off")
    failed = len(rows) - len(ok)
    title = f"gbm study of {knob}: error relative to {study.get('reference', '?')} (hollow)"
    if failed:
        title += f"; {failed} run(s) without results"
    fig.suptitle(title)
    fig.tight_layout()
    out = os.path.join(folder, "study.png")
    fig.savefig(out, dpi=130)
    print(out)
    if knob == "protocol.confining_pressure":
        envelope = plot_envelope(folder, study, rows)
        if envelope:
            print(envelope)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
