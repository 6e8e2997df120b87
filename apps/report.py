#!/usr/bin/python3
"""The report of a gbm suite: one self-contained HTML file, figures embedded.

Usage:
    /usr/bin/python3 apps/report.py SUITE_DIR [--out FILE]

SUITE_DIR is a `gbm suite` folder (suite.json, one folder per test). Writes FILE (default
SUITE_DIR/report.html) and the figures it embeds under SUITE_DIR/report/ (PNG), and prints the
path of the report. A test that did not run, or a run that did not finish, is reported as such;
the rest of the report is still written.

The report has, in the paper's order:
- the tests, with their state, wall time, cycles and threads;
- Table 1 (lab, the paper's model, ours, with ratios) and Table 3 (times to failure and minimum
  strain rates), each of our cells coloured by whether it is inside its tolerance;
- the figures of the paper's Figs. 5 (stress-strain with the lab's key points), 6 (the failed
  specimen, cracks by mode), 8 (time to failure against B1 and B2), 9 (the two-block face and its
  crack front), 10-11 (the 80 % creep curve), 12 and 13 (the ladder), and the Brazilian disc;
- the settings: every run's scene, the speed-accuracy settings in force (docs/tradeoffs.md), the
  build and thread counts, and the 3D snapshots (XDMF, for ParaView).

A small script in the page checks, once it has loaded, that every figure decoded; it writes the
count into the page (`data-figures`, `data-figures-loaded`, `data-script-errors` on <body>), which
the tests read from a headless browser.

Needs numpy, h5py and matplotlib (Debian: python3-numpy, python3-h5py, python3-matplotlib).
"""

import argparse
import base64
import csv
import html
import io
import json
import math
import os
import sys
import tomllib

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_ladder  # noqa: E402
import plot_results  # noqa: E402
import plot_study  # noqa: E402

# The paper's numbers (../shared/seed/paper.txt): Table 1 (the lab; the model's figures are
# stated in section 4.1) and Table 3. The lab specimen whose curve the paper fits is SZ-08;
# the tensile strength is the mean of the three discs (SZ-16 gave 3.6 MPa).
TABLE1 = [
    # key, label, unit, lab, paper's model, tolerance (relative), why that tolerance
    ("E_GPa", "Young's modulus E", "GPa", 12.0, 12.0, 0.05, "the calibration's target"),
    ("poisson", "Poisson's ratio", "", 0.27, None, 0.10, "the lab's scatter (8 %)"),
    ("ucs_MPa", "uniaxial compressive strength", "MPa", 52.1, 52.0, 0.03,
     "the calibration's target"),
    ("bts_MPa", "Brazilian tensile strength", "MPa", 3.5, None, 0.15,
     "the calibration's target (the lab's discs spread by 34 %)"),
]
# level: (stress in MPa of the paper's 52.1, min axial rate, min lateral rate, t_f model, t_f lab)
TABLE3 = {
    0.70: (36.4, 1.78e-11, 3.37e-11, 1.36e6, None),
    0.80: (41.6, 2.11e-10, 4.51e-10, 3.14e5, 3.14e5),
    0.85: (44.2, 1.13e-9, 3.75e-9, 1.15e5, 9.72e4),
    0.90: (46.8, 9.29e-9, 2.42e-8, 2.92e4, 4.45e4),
    0.95: (49.4, 5.95e-8, 1.42e-7, 1.70e4, 1.60e4),
}
HUNDRED_HOURS = 3.6e5
TF_FACTOR = 1.5  # issue target: every level within a factor of 1.5 of the lab
RATE_FACTOR = 3.0  # minimum rates: within a factor of 3 of the paper's model
# The paper's creep before the runaway at 80 %: the axial strain from 3.57e-3 at the start of the
# hold to 3.64e-3 at the onset of tertiary creep, and a damage of 0.17 at the end of the load-up.
PAPER_CREEP_80 = 7e-5
CREEP_FACTOR = 2.0  # issue target: the 80 % creep strain within a factor of 2 of the paper's
# The paper's two-block creep (its Fig. 9): the tension blocks at 2.2 MPa fail at 1.36e4 s with a
# front that "gradually propagated over time"; the shear blocks' time is not stated.
PAPER_TWO_BLOCK_TF = {"tension": 1.36e4, "shear": None}
FRONT_SPREAD = 0.2  # issue target: 10 % and 90 % of the face broken at least 0.2 t_f apart

# The speed-accuracy knobs of docs/tradeoffs.md, with the default each takes when a scene leaves
# it out and what the measurements there say about it.
KNOBS = [
    ("grains.count", None, "5,300 is the paper's specimen; 2,500 and 10,000 are within 2.7 % in "
     "UCS, E moves 2 % per doubling; 1,000 grains within 3 % (UCS) and 5 % (E)"),
    ("zoning.mode", None, "fan is the paper's zoning, within 1.2 % of refined zoning"),
    ("solver.damping", None, "results move by 1-2 % over 0.5-0.9"),
    ("solver.safety", None, "the stability limit of quasi-static mass scaling"),
    ("protocol.rate_control", None, "adaptive: within 1 % of a fixed 5e-8 per cycle in 40 % of "
     "its cycles"),
    ("protocol.max_strain_rate", None, "4e-7: the cheapest ceiling within 1 % of the slow "
     "reference"),
    ("protocol.crack_target", None, "6e-6: within 1 % of 3e-6 and of the fixed-rate reference"),
    ("corrosion.integrator", "event", "event is exact as its window goes to 0; the paper's "
     "adaptive rule is 9.5 % late on 1,000 grains at 80 %"),
    ("corrosion.window", 0, "1 is the cheapest within 5 % (3.7 % late, 129 steps for 324)"),
    ("corrosion.relaxation", "local", "local with 20 sweep cycles is -8 to +3 % from a tight "
     "whole-model relaxation in time to failure on three seeds, with 0.58-0.85 of its axial "
     "creep strain, for 0.32-0.41 of its work"),
    ("corrosion.sweep_cycles", 20, "50 follows a tight whole-model relaxation within 8 % in "
     "creep strain and 3.6 % in time to failure on three seeds; 0 moved one seed's time by 24 %"),
    ("corrosion.relax_damping", 0, "0 keeps the solver's 0.7, at which B1 is fitted; 0.6 fails "
     "5-18 % early, 0.8-0.9 up to 30 % late"),
]


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def read_text(path):
    try:
        with open(path) as f:
            return f.read()
    except OSError:
        return ""


def num(d, key):
    if not d:
        return math.nan
    v = d.get(key)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def fmt(v, digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "&ndash;"
    if isinstance(v, str):
        return html.escape(v)
    a = abs(v)
    if a != 0 and (a >= 1e4 or a < 1e-2):
        m, e = f"{v:.{digits - 1}e}".split("e")
        return f"{m}&times;10<sup>{int(e)}</sup>"
    r = float(f"{v:.{digits}g}")  # rounded to `digits` figures
    if abs(r) >= 10**digits:  # where %g would switch to e-notation
        return f"{r:,.0f}"
    return f"{v:.{digits}g}"


def fmt_int(v):
    """A count with thousands separators."""
    return f"{int(round(v)):,}" if isinstance(v, (int, float)) and math.isfinite(v) else "&ndash;"


def fmt_wall(v):
    """Seconds: to 3 digits below 100 s, whole seconds with separators above."""
    return fmt_int(v) if isinstance(v, float) and math.isfinite(v) and v >= 100 else fmt(v)


def png_aspect(path):
    """Width over height of a PNG, from its header."""
    with open(path, "rb") as f:
        head = f.read(24)
    w, h = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    return w / h if h else 1.0


def verdict(ratio_error, tolerance):
    """'ok', 'near' or 'off' for a relative error against its tolerance."""
    if not math.isfinite(ratio_error):
        return "none"
    if ratio_error <= tolerance:
        return "ok"
    return "near" if ratio_error <= 2 * tolerance else "off"


def factor_verdict(ratio, factor):
    if not math.isfinite(ratio) or ratio <= 0:
        return "none"
    f = max(ratio, 1 / ratio)
    if f <= factor:
        return "ok"
    return "near" if f <= factor * factor else "off"


class Report:
    def __init__(self, suite_dir):
        self.dir = suite_dir
        self.fig_dir = os.path.join(suite_dir, "report")
        os.makedirs(self.fig_dir, exist_ok=True)
        self.suite = read_json(os.path.join(suite_dir, "suite.json")) or {}
        self.figures = []  # (anchor, title, caption, [png paths])
        self.problems = []  # what could not be drawn, shown in the report

    def folder(self, *parts):
        return os.path.join(self.dir, *parts)

    def summary(self, *parts):
        return read_json(self.folder(*parts, "summary.json"))

    def plot_run(self, test, *parts):
        """plot_results.py on a run folder; returns {name: png path}."""
        run_dir = self.folder(*parts)
        if not os.path.exists(os.path.join(run_dir, "results.h5")):
            self.problems.append(f"{test}: no results.h5 in {'/'.join(parts)}")
            return {}
        out = os.path.join(self.fig_dir, "-".join(parts))
        buf = io.StringIO()
        old = sys.stdout
        sys.stdout = buf
        try:
            with np.errstate(invalid="ignore", divide="ignore"):
                rc = plot_results.main([run_dir, "--out", out])
        except Exception as e:  # a figure that cannot be drawn must not lose the report
            rc = 1
            self.problems.append(f"{test}: plot_results.py failed: {e}")
        finally:
            sys.stdout = old
            plt.close("all")
        if rc != 0:
            self.problems.append(f"{test}: plot_results.py exited with {rc}")
        return {os.path.basename(p): p for p in buf.getvalue().split() if p.endswith(".png")}

    def add(self, anchor, title, caption, paths):
        paths = [p for p in paths if p and os.path.exists(p)]
        if paths:
            self.figures.append((anchor, title, caption, paths))
        else:
            self.problems.append(f"{title}: no figure")

    # -- figures ---------------------------------------------------------------------------

    def fig5(self):
        """Our stress-strain curve with the lab's key points (Table 1 and section 4.1)."""
        run_dir = self.folder("ucs")
        try:
            run = plot_results.load_run(run_dir)
        except plot_results.ResultsError as e:
            self.problems.append(f"Fig. 5: {e}")
            return None
        s = run.col("axial_stress") / 1e6
        ea, el = run.col("axial_strain") * 100, run.col("lateral_strain") * 100
        fig, ax = plt.subplots(figsize=(7.5, 5.2), layout="constrained")
        ax.plot(ea, s, color="tab:red", lw=1.8, label="ours: axial strain")
        ax.plot(el, s, color="tab:blue", lw=1.8, label="ours: lateral strain")
        lab_e, lab_nu, lab_ucs = 12.0e3, 0.27, 52.1  # MPa, -, MPa
        peak_strain = lab_ucs / lab_e * 100
        ax.plot([0, peak_strain], [0, lab_ucs], color="tab:pink", ls="--", lw=1.4,
                label="lab (SZ-08): E = 12.0 GPa, concave start removed")
        ax.plot([0, -lab_nu * peak_strain], [0, lab_ucs], color="tab:cyan", ls="--", lw=1.4,
                label=r"lab: lateral, $\nu$ = 0.27")
        ax.axhline(lab_ucs, color="0.4", ls=":", lw=1)
        ax.plot([peak_strain], [lab_ucs], "*", ms=14, color="tab:pink", mec="k",
                label="lab UCS 52.1 MPa")
        i = int(np.nanargmax(s)) if np.isfinite(s).any() else None
        if i is not None:
            ax.plot([ea[i]], [s[i]], "*", ms=14, color="gold", mec="k",
                    label=f"ours: UCS {s[i]:.1f} MPa")
        ax.axvline(0, color="0.3", lw=0.8)
        ax.set_xlabel("strain (%)  (lateral: extension < 0)")
        ax.set_ylabel("axial stress (MPa)")
        ax.set_title("Stress-strain against the lab's key points (paper Fig. 5)")
        ax.legend(loc="lower right", fontsize=8)
        ax.grid(alpha=0.3)
        path = os.path.join(self.fig_dir, "fig5.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return path

    def fig8(self):
        """Time to failure against B1 and B2, one line per load (the sweeps' study.csv)."""
        sweeps = self.folder("sweeps")
        if not os.path.isdir(sweeps):
            return None
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
        drawn = 0
        for ax, knob, label in ((axes[0], "b1", r"$B_1$ (MPa/s), $B_2$ = 3.5e-9 1/Pa"),
                                (axes[1], "b2", r"$B_2$ (1/Pa), $B_1$ = 4.3e-4 MPa/s")):
            for name in sorted(os.listdir(sweeps)):
                if not name.startswith(knob + "-"):
                    continue
                rows = []
                try:
                    with open(os.path.join(sweeps, name, "study.csv")) as f:
                        rows = list(csv.DictReader(f))
                except OSError:
                    continue
                pts = []
                for r in rows:
                    if r.get("status") != "ok" or not r.get("time_to_failure_s"):
                        continue
                    x, t = float(r["value"].strip('"').split()[0]), float(r["time_to_failure_s"])
                    if x > 0 and t > 0:
                        pts.append((x, t))
                if pts:
                    pts.sort()
                    load = name.split("-", 1)[1].replace("MPa", " MPa")
                    ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=load)
                    drawn += 1
            ax.set_xlabel(label)
            ax.set_ylabel("time to failure (s)")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(title="tension")
        axes[0].set_title("against B1 (slope -1: the event integrator's exact 1/B1)")
        axes[1].set_title("against B2")
        path = os.path.join(self.fig_dir, "fig8.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return path if drawn else None

    def ladder_figure(self):
        if not os.path.isdir(self.folder("ladder", "runs")):
            return None
        path = os.path.join(self.fig_dir, "ladder.png")
        old = sys.stdout
        sys.stdout = io.StringIO()
        try:
            with np.errstate(invalid="ignore", divide="ignore"):
                rc = plot_ladder.main([self.folder("ladder"), "--out", path])
        except Exception as e:
            rc = 1
            self.problems.append(f"ladder: plot_ladder.py failed: {e}")
        finally:
            sys.stdout = old
            plt.close("all")
        return path if rc == 0 else None

    def draw(self):
        tests = self.suite.get("tests", {})
        if "ucs" in tests:
            self.add("fig5", "Uniaxial compression (Fig. 5)",
                     "Our stress-strain curve (gauges 10 mm from the ends on the full specimen) "
                     "with the lab's key points: its modulus, Poisson's ratio and strength, the "
                     "lab curve's initial concave part removed as the paper does.",
                     [self.fig5()])
            p = self.plot_run("ucs", "ucs")
            self.add("fig6", "The failed specimen (Fig. 6)",
                     "The cracks by mode (tensile red, shear blue) on the specimen at the end, "
                     "the crack counts against strain, and the fracture: the cracks after the "
                     "peak in a section across their densest band.",
                     [p.get("specimen.png"), p.get("cracks.png"), p.get("fracture.png")])
        if "brazilian" in tests:
            p = self.plot_run("brazilian", "brazilian")
            self.add("brazilian", "Brazilian test",
                     "Load against closure of the platens, and the split disc with its cracks.",
                     [p.get("load_displacement.png"), p.get("specimen.png")])
        if "tension" in tests:
            p = self.plot_run("tension", "tension")
            self.add("fig9", "Two blocks in tension: the crack front (Figs. 7 and 9)",
                     "The shared face's normal stress before and during the creep, the order in "
                     "which its sub-contacts broke from the 0.2 mm pre-crack, and the front's "
                     "advance against cycles and against real time (the paper's scheme, whose "
                     "clock spreads the face's one cascade); below, the creep record.",
                     [p.get("face.png"), p.get("creep.png")])
        if "shear" in tests:
            p = self.plot_run("shear", "shear")
            self.add("shear", "Two blocks in shear",
                     "The face's shear stress and the breakage order under a constant shear "
                     "stress (no pre-crack).", [p.get("face.png"), p.get("creep.png")])
        if "sweeps" in tests:
            self.add("fig8", "Time to failure against B1 and B2 (Fig. 8)",
                     "The tension blocks (zoned at 0.6 mm) at three loads.", [self.fig8()])
        if "triaxial" in tests:
            self.add("triaxial", "Triaxial compression: the envelope",
                     "The peaks against the confining pressure with the Mohr-Coulomb and "
                     "Hoek-Brown fits, and every pressure's deviatoric stress and volumetric "
                     "strain against the axial strain since the hydrostatic state: the strength "
                     "rises, the post-peak branch turns from brittle to ductile.",
                     [self.envelope_figure()])
        if "temperature" in tests:
            self.add("temperature", "Creep against temperature and humidity",
                     "The 80 % creep test's times to failure and minimum axial strain rates "
                     "against 1000 / T, at each humidity: straight lines whose slope is the "
                     "apparent activation energy over R.", [self.temperature_figure()])
        if "minerals" in tests:
            self.add("minerals", "Mineral grains: cracks by interface",
                     "The share of each interface type's sub-contacts that cracked (tensile and "
                     "shear) in the mineral specimen's UCS tests, summed over three seeds: which "
                     "boundaries the stiffness contrast and the weaker cement load most.",
                     [self.minerals_figure()])
        if "intragranular" in tests:
            self.add("intragranular", "Breakable grains: cracks by kind",
                     "The cracks of each seed of the specimen of sub-grains by kind "
                     "(intergranular, intragranular, transgranular), and the fracture angle to "
                     "the axis with and without sub-grains.", [self.intragranular_figure()])
        if "ladder" in tests:
            p = self.plot_run("ladder", "ladder", "runs", "01")
            self.add("fig10", "Creep at 80 % (Figs. 10-11)",
                     "Axial, lateral and volumetric strain, the damage, the axial strain rate and "
                     "the cracks by mode against real time, from the end of the load-up.",
                     [p.get("creep.png")])
            self.add("fig12", "The creep ladder (Figs. 12-13)",
                     "Every level's strains and damage against time, and the minimum (solid) and "
                     "mean (dashed) strain rates and the times to failure against the stress.",
                     [self.ladder_figure()])

    def envelope_figure(self):
        """envelope.png of the triaxial test's envelope study (plot_study.plot_envelope)."""
        folder = self.folder("triaxial", "envelope")
        study = read_json(os.path.join(folder, "study.json"))
        try:
            with open(os.path.join(folder, "study.csv"), encoding="utf-8", newline="") as f:
                rows = list(csv.DictReader(f))
        except OSError:
            self.problems.append("triaxial: no envelope study.csv")
            return None
        try:
            path = plot_study.plot_envelope(folder, study or {}, rows)
        except Exception as e:  # a figure that cannot be drawn must not lose the report
            self.problems.append(f"triaxial: plot_envelope failed: {e}")
            return None
        finally:
            plt.close("all")
        if not path:
            self.problems.append("triaxial: no envelope.json")
        return path

    def table_triaxial(self):
        """The envelope's peaks with its fits, and the triaxial creep ladder against the
        uniaxial one (the ladder test's, where it ran)."""
        env = read_json(self.folder("triaxial", "envelope", "envelope.json"))
        if not env:
            return ""
        runs = self.folder("triaxial", "envelope", "runs")
        rows = []
        for name in sorted(os.listdir(runs)) if os.path.isdir(runs) else []:
            s = self.summary("triaxial", "envelope", "runs", name)
            if not s:
                continue
            p3 = num(s, "confining_pressure_MPa")
            p3 = 0.0 if not math.isfinite(p3) else p3
            residual = num(s, "residual_fraction")
            # A specimen still hardening at its stop has no peak: marked, and out of the fits.
            cls = "near" if residual >= 0.999 else ""
            rows.append(
                f"<tr><td>{fmt(p3)}</td><td class='{cls}'>{fmt(num(s, 'peak_axial_stress_MPa'))}"
                f"</td><td>{fmt(num(s, 'E_GPa'))}</td><td>{fmt(num(s, 'poisson'))}</td>"
                f"<td>{fmt(num(s, 'strain_at_peak'))}</td><td>{fmt(residual)}</td>"
                f"<td>{fmt(num(s, 'dilatancy_onset_fraction_of_peak'))}</td>"
                f"<td>{fmt(num(s, 'dilatancy_onset_volumetric_strain'))}</td>"
                f"<td>{fmt(num(s, 'localisation_band_angle_to_axis_deg'))}</td>"
                f"<td>{fmt(num(s, 'hydrostatic_lateral_stress_MPa'))}</td>"
                f"<td>{fmt(num(s, 'hydrostatic_bulk_modulus_GPa'))}</td>"
                f"<td>{html.escape(str(s.get('stop_reason', '')))}</td></tr>")
        mc, hb = env.get("mohr_coulomb", {}), env.get("hoek_brown", {})
        fits = []
        if mc.get("valid"):
            fits.append(f"Mohr-Coulomb: sigma1 = {mc['ucs_MPa']:.2f} MPa + {mc['slope']:.3f} "
                        f"sigma3 (r&sup2; {mc['r2']:.3f}), friction angle "
                        f"{mc['friction_angle_deg']:.1f}&deg;, cohesion {mc['cohesion_MPa']:.2f} MPa")
        if hb.get("valid"):
            fits.append(f"Hoek-Brown (intact): sigma_ci {hb['ucs_MPa']:.2f} MPa, m_i "
                        f"{hb['m_i']:.2f} (r&sup2; {hb['r2']:.3f})")
        for v in env.get("no_peak", []):
            fits.append(f"{html.escape(str(v))}: no peak before the stop (amber), out of the fits")
        out = ("<h2>Triaxial compression: the strength envelope</h2><table><tr><th>sigma3 (MPa)"
               "</th><th>sigma1 at peak (MPa)</th><th>E (GPa)</th><th>Poisson</th><th>strain at "
               "peak</th><th>residual / peak</th><th>dilatancy onset / peak</th><th>volumetric "
               "strain at onset</th><th>band to axis (&deg;)</th><th>lateral stress at p (MPa)"
               "</th><th>K (GPa)</th><th>stop</th></tr>" + "".join(rows) + "</table><p>" +
               "<br>".join(fits) + "</p><p class='note'>The moduli and strains are the deviatoric "
               "loading's (from the hydrostatic state); the lateral stress at p and K = p / "
               "volumetric strain are the hydrostatic state's closed-form check (docs/protocols.md,"
               " \"Triaxial compression\"). Sandstones' friction angles are usually 25-45&deg;.</p>")
        creep = self.folder("triaxial", "creep", "runs")
        uniaxial = {}
        ladder = self.folder("ladder", "runs")
        for name in sorted(os.listdir(ladder)) if os.path.isdir(ladder) else []:
            s = self.summary("ladder", "runs", name)
            if s:
                uniaxial[round(num(s, "target_fraction_of_ucs"), 3)] = s
        crows = []
        for name in sorted(os.listdir(creep)) if os.path.isdir(creep) else []:
            s = self.summary("triaxial", "creep", "runs", name)
            if not s:
                continue
            level = round(num(s, "target_fraction_of_ucs"), 3)
            u = uniaxial.get(level)

            def tf(x):
                if not x:
                    return "&ndash;"
                return (fmt(num(x, "time_to_failure_s")) if x.get("failed")
                        else "no failure in " + fmt(num(x, "real_time_s")))
            both = s.get("failed") and u and u.get("failed")
            ratio = fmt(num(s, "time_to_failure_s") / num(u, "time_to_failure_s")) if both else "&ndash;"
            shear = num(s, "cracks_shear") / max(1.0, num(s, "cracks_tensile") + num(s, "cracks_shear"))
            crows.append(f"<tr><td>{level * 100:.0f} %</td><td>{fmt(num(s, 'target_stress_MPa'))}"
                         f"</td><td>{tf(s)}</td><td>{tf(u)}</td><td>{ratio}</td>"
                         f"<td>{fmt(num(s, 'min_axial_strain_rate_per_s'))}</td>"
                         f"<td>{shear * 100:.0f} %</td></tr>")
        if crows:
            out += ("<h2>Triaxial creep at 10 MPa</h2><table><tr><th>fraction of the deviatoric "
                    "strength</th><th>sigma1 held (MPa)</th><th>t_f (s)</th><th>uniaxial t_f at the "
                    "same fraction (s)</th><th>triaxial / uniaxial</th><th>min. axial rate (1/s)"
                    "</th><th>shear share of the cracks</th></tr>" + "".join(crows) + "</table>")
        return out

    def temperature_figure(self):
        """The times to failure and minimum axial rates against 1000 / T (an Arrhenius plot)."""
        base = self.folder("temperature")
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
        drawn = False
        for sub in sorted(os.listdir(base)) if os.path.isdir(base) else []:
            runs = os.path.join(base, sub, "runs")
            xs, tf, rate = [], [], []
            for name in sorted(os.listdir(runs)) if os.path.isdir(runs) else []:
                s = self.summary("temperature", sub, "runs", name)
                if not s:
                    continue
                xs.append(1000.0 / num(s, "temperature_K"))
                tf.append(num(s, "time_to_failure_s") if s.get("failed") else math.nan)
                rate.append(num(s, "min_axial_strain_rate_per_s"))
            if xs:
                drawn = True
                axes[0].semilogy(xs, tf, "o-", label=sub)
                axes[1].semilogy(xs, rate, "s-", label=sub)
        if not drawn:
            plt.close(fig)
            return None
        axes[0].set_ylabel("time to failure (s)")
        axes[1].set_ylabel("minimum axial strain rate (1/s)")
        for ax in axes:
            ax.set_xlabel("1000 / T (1/K)")
            ax.grid(alpha=0.35, which="both")
            ax.legend(fontsize=8)
        fig.suptitle("Creep at 80 %: Arrhenius plot")
        path = os.path.join(self.fig_dir, "temperature.png")
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path

    def table_temperature(self):
        """The 80 % creep test at each temperature and humidity, with the apparent activation
        energy the times give against the one the scene gave."""
        base = self.folder("temperature")
        if not os.path.isdir(base):
            return ""
        rows, notes = [], []
        for sub in sorted(os.listdir(base)):
            runs = os.path.join(base, sub, "runs")
            points = []
            for name in sorted(os.listdir(runs)) if os.path.isdir(runs) else []:
                s = self.summary("temperature", sub, "runs", name)
                if not s:
                    continue
                t_k, failed = num(s, "temperature_K"), bool(s.get("failed"))
                tf = num(s, "time_to_failure_s")
                rows.append(f"<tr><td>{t_k - 273.15:.0f} &deg;C</td><td>{fmt(num(s, 'humidity'))}"
                            f"</td><td>{fmt(tf) if failed else 'no failure in ' + fmt(num(s, 'real_time_s'))}"
                            f"</td><td>{fmt(num(s, 'min_axial_strain_rate_per_s'))}</td>"
                            f"<td>{fmt(num(s, 'b1_tension_Pa_per_s') * 1e-6)}</td>"
                            f"<td>{fmt(num(s, 'b2_tension_per_Pa'))}</td></tr>")
                if failed:
                    points.append((t_k, tf, num(s, "activation_energy_J_per_mol")))
            if len(points) >= 2:
                (t1, f1, ea), (t2, f2, _) = points[0], points[-1]
                apparent = 8.314462618 * math.log(f1 / f2) / (1 / t1 - 1 / t2)
                notes.append(f"{html.escape(sub)}: apparent activation energy {apparent / 1e3:.1f} "
                             f"kJ/mol from the times at {t1 - 273.15:.0f} and {t2 - 273.15:.0f} "
                             f"&deg;C, for {ea / 1e3:.1f} kJ/mol given (the stress lowers it by "
                             "v+ s)")
        if not rows:
            return ""
        return ("<h2>Creep at 80 % against temperature and humidity</h2><table><tr><th>"
                "temperature</th><th>humidity</th><th>t_f (s)</th><th>min. axial rate (1/s)</th>"
                "<th>B1 (MPa/s)</th><th>B2 (1/Pa)</th></tr>" + "".join(rows) + "</table><p>" +
                "<br>".join(notes) + "</p>")

    def mineral_runs(self, sub):
        """The summaries of the minerals test's study `sub`, in run order."""
        runs = self.folder("minerals", sub, "runs")
        out = []
        for name in sorted(os.listdir(runs)) if os.path.isdir(runs) else []:
            s = self.summary("minerals", sub, "runs", name)
            if s:
                out.append(s)
        return out

    @staticmethod
    def interface_cracks(s):
        """{"quartz-cement": (sub-contacts, tensile, shear)} from a mineral run's summary."""
        out = {}
        for key, value in s.items():
            if key.startswith("sub_contacts_"):
                pair = key[len("sub_contacts_"):]
                out[pair.replace("_", "-", 1)] = (value, s.get(f"cracks_{pair}_tensile", 0),
                                                  s.get(f"cracks_{pair}_shear", 0))
        return out

    def minerals_figure(self):
        """Cracked share of every interface type, tensile and shear, summed over the seeds."""
        runs = self.mineral_runs("ucs-minerals")
        total = {}
        for s in runs:
            for pair, (n, t, sh) in self.interface_cracks(s).items():
                a = total.setdefault(pair, [0, 0, 0])
                a[0] += n
                a[1] += t
                a[2] += sh
        if not total:
            return None
        pairs = list(total)
        fig, ax = plt.subplots(figsize=(10, 4.2), layout="constrained")
        x = range(len(pairs))
        tens = [total[p][1] / max(total[p][0], 1) for p in pairs]
        shear = [total[p][2] / max(total[p][0], 1) for p in pairs]
        ax.bar(x, tens, label="tensile", color="#3b6fb6")
        ax.bar(x, shear, bottom=tens, label="shear", color="#d9822b")
        ax.set_xticks(list(x), pairs, rotation=35, ha="right", fontsize=8)
        ax.set_ylabel("cracked share of the interface's sub-contacts")
        ax.grid(alpha=0.35, axis="y")
        ax.legend(fontsize=8)
        fig.suptitle(f"Cracks by interface type, UCS of the mineral specimen ({len(runs)} seeds)")
        path = os.path.join(self.fig_dir, "minerals.png")
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path

    def table_minerals(self):
        """The mineral specimen against the one-mineral default: UCS and its scatter over the
        seeds, the failure pattern, the cracks by interface type and the 80 % creep time."""
        mineral, plain = self.mineral_runs("ucs-minerals"), self.mineral_runs("ucs")
        if not mineral and not plain:
            return ""
        def row(label, s):
            return (f"<tr><td>{label}</td><td>{fmt(num(s, 'ucs_MPa'))}</td><td>{fmt(num(s, 'E_GPa'))}"
                    f"</td><td>{fmt(num(s, 'poisson'))}</td><td>{fmt_int(num(s, 'cracks_tensile'))} / "
                    f"{fmt_int(num(s, 'cracks_shear'))}</td><td>"
                    f"{fmt(num(s, 'localisation_band_angle_to_axis_deg'))}</td><td>"
                    f"{fmt(num(s, 'localisation_index'))}</td></tr>")
        def stats(runs):
            v = [num(s, "ucs_MPa") for s in runs if not math.isnan(num(s, "ucs_MPa"))]
            if len(v) < 2:
                return "&ndash;"
            mean = sum(v) / len(v)
            sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1))
            return f"{mean:.2f} &plusmn; {sd:.2f} MPa (coefficient of variation {100 * sd / mean:.1f} %)"
        rows = [row(f"minerals, seed {i + 1}", s) for i, s in enumerate(mineral)]
        rows += [row(f"one mineral, seed {i + 1}", s) for i, s in enumerate(plain)]
        cracks = []
        total = {}
        for s in mineral:
            for pair, (n, t, sh) in self.interface_cracks(s).items():
                a = total.setdefault(pair, [0, 0, 0])
                for k, v in enumerate((n, t, sh)):
                    a[k] += v
        for pair, (n, t, sh) in total.items():
            cracks.append(f"<tr><td>{html.escape(pair)}</td><td>{fmt_int(n)}</td><td>{fmt_int(t)}"
                          f"</td><td>{fmt_int(sh)}</td><td>{fmt(100 * (t + sh) / max(n, 1))} %</td></tr>")
        creep = []
        for label, sub in (("minerals", "creep-minerals"), ("one mineral", "creep")):
            for s in self.mineral_runs(sub):
                failed = bool(s.get("failed"))
                creep.append(f"<tr><td>{label}</td><td>{fmt(num(s, 'target_stress_MPa'))}</td><td>"
                             f"{fmt(num(s, 'time_to_failure_s')) if failed else 'no failure in ' + fmt(num(s, 'real_time_s'))}"
                             f"</td><td>{fmt(num(s, 'min_axial_strain_rate_per_s'))}</td></tr>")
        out = ("<h2>Mineral grains against one mineral</h2><table><tr><th>specimen</th><th>UCS (MPa)"
               "</th><th>E (GPa)</th><th>Poisson</th><th>cracks T / S</th><th>fracture angle to "
               "the axis (deg)</th><th>localisation index</th></tr>" + "".join(rows) +
               f"</table><p>UCS over the seeds: minerals {stats(mineral)}; one mineral "
               f"{stats(plain)}.</p>")
        if cracks:
            out += ("<table><tr><th>interface</th><th>sub-contacts</th><th>tensile cracks</th>"
                    "<th>shear cracks</th><th>cracked</th></tr>" + "".join(cracks) +
                    "</table><p>Summed over the mineral specimen's seeds.</p>")
        if creep:
            out += ("<table><tr><th>creep at 80 %</th><th>stress (MPa)</th><th>t_f (s)</th>"
                    "<th>min. axial rate (1/s)</th></tr>" + "".join(creep) + "</table>")
        return out

    def intragranular_runs(self, sub):
        runs = self.folder("intragranular", sub, "runs")
        out = []
        for name in sorted(os.listdir(runs)) if os.path.isdir(runs) else []:
            s = self.summary("intragranular", sub, "runs", name)
            if s:
                out.append(s)
        return out

    def intragranular_figure(self):
        """Cracks by kind per seed of the specimen of sub-grains, and the band angles of both."""
        sub, whole = self.intragranular_runs("subgrains"), self.intragranular_runs("whole")
        if not sub:
            return None
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
        x = list(range(len(sub)))
        inter = [num(s, "cracks_intergranular_tensile") + num(s, "cracks_intergranular_shear")
                 for s in sub]
        trans = [num(s, "cracks_transgranular") for s in sub]
        intra = [num(s, "cracks_intragranular_tensile") + num(s, "cracks_intragranular_shear") - t
                 for s, t in zip(sub, trans)]
        axes[0].bar(x, inter, label="intergranular", color="#3b6fb6")
        axes[0].bar(x, intra, bottom=inter, label="intragranular", color="#6aa84f")
        axes[0].bar(x, trans, bottom=[a + b for a, b in zip(inter, intra)], label="transgranular",
                    color="#cc4125")
        axes[0].set_xticks(x, [f"seed {i + 1}" for i in x])
        axes[0].set_ylabel("cracks")
        axes[0].legend(fontsize=8, loc="lower right", framealpha=0.9)
        for label, runs, marker in (("sub-grains", sub, "o"), ("whole grains", whole, "s")):
            axes[1].plot(range(1, len(runs) + 1),
                         [num(s, "localisation_band_angle_to_axis_deg") for s in runs], marker,
                         label=label, markersize=8)
        axes[1].set_xlabel("seed")
        axes[1].set_xticks(range(1, max(len(sub), len(whole)) + 1))
        axes[1].set_ylabel("fracture angle to the axis (deg)")
        axes[1].legend(fontsize=8)
        for ax in axes:
            ax.grid(alpha=0.35)
        fig.suptitle("Breakable grains: cracks by kind and the fracture's angle")
        path = os.path.join(self.fig_dir, "intragranular.png")
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path

    def table_intragranular(self):
        """Whole grains against sub-grains: UCS, E, fracture angle, localisation, cracks by kind."""
        sub, whole = self.intragranular_runs("subgrains"), self.intragranular_runs("whole")
        if not sub and not whole:
            return ""
        rows = []
        for label, runs in (("whole grains", whole), ("sub-grains", sub)):
            for i, s in enumerate(runs):
                kinds = ("&ndash;" if "grains_cut" not in s else
                         f"{fmt_int(num(s, 'cracks_intergranular_tensile') + num(s, 'cracks_intergranular_shear'))} / "
                         f"{fmt_int(num(s, 'cracks_intragranular_tensile') + num(s, 'cracks_intragranular_shear'))} / "
                         f"{fmt_int(num(s, 'cracks_transgranular'))}")
                rows.append(f"<tr><td>{label}, seed {i + 1}</td><td>{fmt_int(num(s, 'grains'))}</td>"
                            f"<td>{fmt(num(s, 'ucs_MPa'))}</td><td>{fmt(num(s, 'E_GPa'))}</td>"
                            f"<td>{fmt(num(s, 'localisation_band_angle_to_axis_deg'))}</td>"
                            f"<td>{fmt(num(s, 'localisation_index'))}</td><td>{kinds}</td>"
                            f"<td>{fmt_int(num(s, 'grains_cut')) if 'grains_cut' in s else '&ndash;'}</td>"
                            f"<td>{fmt(num(s, 'wall_s'))}</td></tr>")
        return ("<h2>Breakable grains against whole grains</h2><table><tr><th>specimen</th>"
                "<th>cells</th><th>UCS (MPa)</th><th>E (GPa)</th><th>fracture angle to the axis "
                "(deg)</th><th>localisation index</th><th>cracks inter / intra / trans</th>"
                "<th>grains cut</th><th>wall (s)</th></tr>" + "".join(rows) + "</table><p>The "
                "intragranular counts include the transgranular cracks.</p>")

    def runs_wall(self):
        """The sum of every run's wall time (also the runs kept from an earlier suite)."""
        return sum(num(self.summary(r["folder"]), "wall_s") for r in self.suite.get("runs", [])
                   if self.summary(r["folder"]))

    # -- tables ----------------------------------------------------------------------------

    def table_runs(self):
        """One row per run; the sweeps' many short runs as one row per test."""
        rows = []
        groups = {}
        for r in self.suite.get("runs", []):
            s = self.summary(r["folder"]) or {}
            state = r.get("status", "?")
            key = r["test"] if r["test"] == "sweeps" else r["folder"]
            g = groups.setdefault(key, {"test": r["test"], "folder": r["folder"], "n": 0,
                                        "states": set(), "scene": s.get("scene", ""),
                                        "grains": num(s, "grains"), "zones": num(s, "zones"),
                                        "cycles": 0.0, "wall": 0.0, "threads": num(s, "threads"),
                                        "memory": 0.0})
            g["n"] += 1
            g["states"].add(state)
            g["cycles"] += num(s, "cycles") if s else math.nan
            g["wall"] += num(s, "wall_s") if s else math.nan
            g["memory"] = max(g["memory"], num(s, "peak_rss_MiB")) if s else math.nan
        for key, g in groups.items():
            bad = any(x not in ("ok", "kept", "resumed") for x in g["states"])
            folder = "sweeps/*/runs/* ({} runs)".format(g["n"]) if g["test"] == "sweeps" else key
            rows.append(
                f"<tr class='{'off' if bad else 'ok'}'><td>{html.escape(g['test'])}</td>"
                f"<td><code>{html.escape(folder)}</code></td>"
                f"<td>{html.escape(', '.join(sorted(g['states'])))}</td>"
                f"<td>{html.escape(str(g['scene']))}</td><td>{fmt_int(g['grains'])}</td>"
                f"<td>{fmt_int(g['zones'])}</td><td>{fmt_int(g['cycles'])}</td>"
                f"<td>{fmt_wall(g['wall'])}</td><td>{fmt_int(g['threads'])}</td>"
                f"<td>{fmt(g['memory'])}</td></tr>")
        return ("<table class='runs'><tr><th>test</th><th>folder</th><th>state</th><th>scene</th>"
                "<th>grains</th><th>zones</th><th>cycles</th><th>wall (s)</th><th>threads</th>"
                "<th>peak memory (MiB)</th></tr>" + "".join(rows) + "</table>"
                "<p class='note'>kept: finished by an earlier <code>gbm suite</code> in this "
                "folder with the same scene, not run again.</p>")

    def table1(self):
        s = {}
        for test in ("ucs", "brazilian"):
            s.update(self.summary(test) or {})
        rows = []
        for key, label, unit, lab, model, tol, why in TABLE1:
            ours = num(s, key)
            err = abs(ours - lab) / lab if math.isfinite(ours) else math.nan
            v = verdict(err, tol)
            rows.append(
                f"<tr><td>{label}{' (' + unit + ')' if unit else ''}</td><td>{fmt(lab)}</td>"
                f"<td>{fmt(model)}</td><td class='{v}'>{fmt(ours)}</td>"
                f"<td class='{v}'>{fmt(ours / lab if math.isfinite(ours) else math.nan)}</td>"
                f"<td class='tol'>&plusmn;{tol * 100:.0f} % ({why})</td></tr>")
        return ("<table><tr><th>property</th><th>lab</th><th>paper's model</th><th>ours</th>"
                "<th>ours / lab</th><th>tolerance</th></tr>" + "".join(rows) + "</table>")

    def table_two_block(self):
        """The two-block creep tests: time to failure and the crack front's spread in real time."""
        tests = self.suite.get("tests", {})
        rows = []
        for test, load in (("tension", "2.2 MPa, notched"), ("shear", "3.6 MPa")):
            if test not in tests:
                continue
            sm = self.summary(test) or {}
            tf, paper = num(sm, "time_to_failure_s"), PAPER_TWO_BLOCK_TF[test]
            v_tf = factor_verdict(tf / paper, TF_FACTOR) if paper else "none"
            spread = num(sm, "front_spread")
            # A failed run whose face never reached 90 % before the failure has no front: a miss.
            v_sp = ("off" if math.isfinite(tf) else "none") if not math.isfinite(spread) else (
                "ok" if spread >= FRONT_SPREAD else "near" if spread >= FRONT_SPREAD / 2 else "off")
            t10, t90 = num(sm, "front_10_percent_s"), num(sm, "front_90_percent_s")
            scheme = str(sm.get("integrator", "?"))
            if scheme == "coupled":
                scheme += f", max_step {fmt(num(sm, 'max_step_s'))} s"
            reached = (f"{fmt(t10)} to {fmt(t90)} s" if math.isfinite(t90) else
                       f"{fmt(t10)} s to (90 % not broken before the failure)")
            rows.append(
                f"<tr><td>{test} at {load}</td><td>{html.escape(scheme)}</td>"
                f"<td>{fmt(paper) if paper else '&ndash;'}</td><td class='{v_tf}'>{fmt(tf)}</td>"
                f"<td>{reached}</td><td class='{v_sp}'>{fmt(spread)}</td></tr>")
        if not rows:
            return ""
        return ("<h2>Two-block creep (Fig. 9)</h2><table><tr><th>test</th><th>integrator</th>"
                "<th>paper's t_f (s)</th><th>ours (s)</th><th>10 % to 90 % of the face broken"
                "</th><th>spread / t_f</th></tr>" + "".join(rows) + "</table>"
                f"<p class='note'>The time to failure within a factor of {TF_FACTOR} of the "
                f"paper's; the front's spread at least {FRONT_SPREAD:g} t_f (the paper's front "
                "\"gradually propagated over time\"). Under the coupled integrator the spread is "
                "the scheme's, about 10 max_step; the exact event integrator breaks the face at "
                "once (docs/corrosion.md, \"The paper's constants, both threshold readings and "
                "the coupled integrator\").</p>")

    def table3(self):
        runs = self.folder("ladder", "runs")
        levels = {}
        for name in sorted(os.listdir(runs)) if os.path.isdir(runs) else []:
            s = self.summary("ladder", "runs", name)
            if s:
                levels[round(num(s, "target_fraction_of_ucs"), 3)] = s
        rows = []
        for level, (stress, rate_a, rate_l, tf_model, tf_lab) in TABLE3.items():
            s = levels.get(round(level, 3))
            ours_stress = num(s, "target_stress_MPa")
            failed = bool(s and s.get("failed"))
            tf = num(s, "time_to_failure_s") if failed else math.nan
            if tf_lab is None:
                # The lab stopped at 100 h without a failure: ours must not fail within 100 h.
                held = num(s, "real_time_s")
                ok = s is not None and (not failed or tf > HUNDRED_HOURS)
                cls = "none" if s is None else ("ok" if ok else "off")
                ours_tf = ("no failure in " + fmt(held)) if s and not failed else fmt(tf)
                ratio = "&ndash;"
            else:
                cls = factor_verdict(tf / tf_lab, TF_FACTOR) if s else "none"
                ours_tf = fmt(tf) if failed else ("no failure in " + fmt(num(s, "real_time_s"))
                                                  if s else "&ndash;")
                cls = cls if failed or not s else "off"
                ratio = fmt(tf / tf_lab) if failed else "&ndash;"
            ra, rl = num(s, "min_axial_strain_rate_per_s"), num(s, "min_lateral_strain_rate_per_s")
            ca = factor_verdict(ra / rate_a, RATE_FACTOR) if s else "none"
            cl = factor_verdict(abs(rl) / rate_l, RATE_FACTOR) if s else "none"
            # Each minimum with its standard error (monitor::creep_curve).
            ea = num(s, "min_axial_strain_rate_error_per_s")
            el = num(s, "min_lateral_strain_rate_error_per_s")

            def pm(e):
                return f" &plusmn; {fmt(e)}" if math.isfinite(e) and e > 0 else ""
            # The failure pattern (the cracks after the load-up): a localisation index of 1 is an
            # even spread; the paper saw "a macroscopic shear fracture" (a steep band).
            li = num(s, "localisation_index")
            la = num(s, "localisation_band_angle_to_axis_deg")
            lp = num(s, "localisation_planarity")
            pattern = (f"index {li:.2f}, band {la:.0f}&deg; to the axis, planarity {lp:.2f}"
                       if math.isfinite(li) else "&ndash;")
            # The creep before the runaway (0.98 t_f): how much the hold strained the specimen,
            # and the broken share of its sub-contacts from the load-up to then.
            # The paper's D is the load-up's cracks over the cracks at the end; ours the same.
            cs = num(s, "axial_creep_strain_before_runaway")
            b0, b1 = num(s, "broken_fraction_at_load_up"), num(s, "broken_fraction_before_runaway")
            total = num(s, "cracks_tensile") + num(s, "cracks_shear")
            d0 = num(s, "cracks_at_load_up") / total if total > 0 else math.nan
            cc = (factor_verdict(cs / PAPER_CREEP_80, CREEP_FACTOR)
                  if s and level == 0.80 else "")
            creep = (f"{fmt(cs)}; D {d0:.2f} at the load-up; broken {b0 * 100:.1f} % &rarr; "
                     f"{b1 * 100:.1f} %"
                     if all(math.isfinite(v) for v in (cs, b0, b1, d0)) else "&ndash;")
            paper_creep = (f"{fmt(PAPER_CREEP_80)}; D 0.17 at the load-up" if level == 0.80
                           else "&ndash;")
            rows.append(
                f"<tr><td>{level * 100:.0f} %</td><td>{stress}</td><td>{fmt(ours_stress)}</td>"
                f"<td>{fmt(tf_lab) if tf_lab else 'no failure in 100 h'}</td><td>{fmt(tf_model)}</td>"
                f"<td class='{cls}'>{ours_tf}</td><td class='{cls}'>{ratio}</td>"
                f"<td>{fmt(rate_a)}</td><td class='{ca}'>{fmt(ra)}{pm(ea)}</td>"
                f"<td>{fmt(rate_l)}</td><td class='{cl}'>{fmt(abs(rl))}{pm(el)}</td>"
                f"<td>{paper_creep}</td><td class='{cc}'>{creep}</td>"
                f"<td>{pattern}</td></tr>")
        return ("<table><tr><th rowspan=2>level</th><th colspan=2>creep stress (MPa)</th>"
                "<th colspan=4>time to failure (s)</th><th colspan=2>min axial rate (1/s)</th>"
                "<th colspan=2>min lateral rate (1/s)</th>"
                "<th colspan=2>axial creep strain before the runaway (0.98 t_f); damage D "
                "(cracks over those at the end) at the load-up; broken sub-contacts from the "
                "load-up to then</th>"
                "<th rowspan=2>failure pattern (cracks of the hold; the paper: a macroscopic "
                "shear fracture)</th></tr><tr><th>paper</th><th>ours</th>"
                "<th>lab</th><th>paper's model</th><th>ours</th><th>ours / lab</th>"
                "<th>paper's model</th><th>ours</th><th>paper's model</th><th>ours</th>"
                "<th>paper's model</th><th>ours</th></tr>"
                + "".join(rows) + "</table>")

    def settings(self):
        defaults = {}
        try:
            defaults = tomllib.loads(read_text(self.folder("default-scene.toml")))
        except tomllib.TOMLDecodeError:
            pass
        seen = []
        for r in self.suite.get("runs", []):
            if r["test"] in [t for t, _ in seen]:
                continue
            seen.append((r["test"], r["folder"]))
        head = "".join(f"<th>{html.escape(t)}</th>" for t, _ in seen)
        rows = []
        scenes = {}
        for t, folder in seen:
            try:
                scenes[t] = tomllib.loads(read_text(self.folder(folder, "scene.toml")))
            except tomllib.TOMLDecodeError:
                scenes[t] = {}
        for key, fallback, why in KNOBS:
            section, name = key.split(".")
            cells = []
            for t, _ in seen:
                sc = scenes[t]
                kind = sc.get("protocol", {}).get("kind", "ucs")
                v = sc.get(section, {}).get(name)
                src = ""
                if key == "grains.count" and sc.get("specimen", {}).get("shape") == "polyhedra":
                    v = len(sc["specimen"].get("polyhedron", []))  # one grain per polyhedron
                elif key.startswith("protocol.") and kind == "creep":
                    v, src = "&ndash;", "na"  # the loading rate of the short-term tests only
                if v == "&ndash;":
                    cells.append("<td>&ndash;</td>")
                    continue
                if v is None:
                    if section == "corrosion":
                        proto = scenes[t].get("protocol", {}).get("kind")
                        v = fallback if proto == "creep" else None
                    else:
                        v = defaults.get(section, {}).get(name, fallback)
                    src = " class='dflt'"
                cells.append(f"<td{src}>{html.escape(str(v)) if v is not None else '&ndash;'}</td>")
            rows.append(f"<tr><td><code>{key}</code></td>{''.join(cells)}<td class='why'>"
                        f"{html.escape(why)}</td></tr>")
        return (f"<table class='settings'><tr><th>knob</th>{head}<th>what docs/tradeoffs.md "
                "measured</th></tr>" + "".join(rows) + "</table>"
                "<p class='note'>Grey: the default (the scene leaves the key out).</p>")

    def scenes_html(self):
        out = []
        for test, spec in self.suite.get("tests", {}).items():
            folders = spec.get("folders", [])
            first = None
            for r in self.suite.get("runs", []):
                if r["test"] == test:
                    first = r["folder"]
                    break
            text = read_text(self.folder(first, "scene.toml")) if first else ""
            out.append(f"<details><summary><b>{html.escape(test)}</b>: "
                       f"<code>{html.escape(spec.get('scene', ''))}</code> in "
                       f"<code>{html.escape(', '.join(folders))}</code></summary>"
                       f"<pre>{html.escape(text)}</pre></details>")
        return "".join(out)

    def snapshots_html(self):
        items = []
        for r in self.suite.get("runs", []):
            folder = self.folder(r["folder"])
            try:
                names = sorted(n for n in os.listdir(folder) if n.endswith(".xdmf"))
            except OSError:
                continue
            if names and r["test"] != "sweeps":
                links = ", ".join(f"<a href='{html.escape(r['folder'])}/{html.escape(n)}'>"
                                  f"{html.escape(n)}</a>" for n in names)
                items.append(f"<li><code>{html.escape(r['folder'])}</code>: {links}</li>")
        return "<ul class='snap'>" + "".join(items) + "</ul>"

    # -- page ------------------------------------------------------------------------------

    def page(self):
        s = self.suite
        mode = s.get("mode", "?")
        fig_html = []
        nav = []
        for anchor, title, caption, paths in self.figures:
            nav.append(f"\n<a href='#{anchor}'>{html.escape(title)}</a>")
            imgs = "".join(
                f"<img alt='{html.escape(os.path.basename(p))}'"
                f"{' class=wide' if png_aspect(p) > 1.5 and len(paths) > 1 else ''} "
                f"src='data:image/png;base64,{base64.b64encode(open(p, 'rb').read()).decode()}'>"
                for p in paths)
            fig_html.append(f"<section class='fig' id='{anchor}'><h3>{html.escape(title)}</h3>"
                            f"<p>{html.escape(caption)}</p><div class='imgs{' one' if len(paths) == 1 else ''}'>"
                            f"{imgs}</div></section>")
        quick_note = ("<p class='warn'><b>Quick suite:</b> small specimens (a 150-grain cylinder "
                      "of 10 mm x 20 mm, a 100-grain disc), minutes on a laptop. Their strength "
                      "is not the calibrated specimen's: Tables 1 and 3 are met by the full suite "
                      "(<code>gbm suite --full</code>), and the colours here show how far a "
                      "small specimen is from them.</p>" if mode == "quick" else "")
        # Runs kept from an earlier suite may come from another build: their numbers are that
        # build's, and a summary key a later build added reads as a dash.
        others = {}
        for r in s.get("runs", []):
            b = (self.summary(r["folder"]) or {}).get("build")
            if b and b != s.get("build"):
                others.setdefault(str(b), []).append(str(r["folder"]))
        if others:
            quick_note += ("<p class='warn'><b>Runs from another build:</b> " + "; ".join(
                f"{len(f)} run{'s' if len(f) > 1 else ''} of build <code>{html.escape(b)}</code> "
                f"({html.escape(', '.join(sorted(f)[:4]))}{', ...' if len(f) > 4 else ''})"
                for b, f in sorted(others.items())) +
                " were kept from an earlier suite in this folder. Their numbers are that build's; "
                "a value a later build adds reads &ndash;. Run the suite in a new folder for one "
                "build's answers.</p>")
        problems = ("<div class='warn'><b>Not drawn:</b><ul>" + "".join(
            f"<li>{html.escape(p)}</li>" for p in self.problems) + "</ul></div>"
                    if self.problems else "")
        return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>gbm suite report ({html.escape(mode)})</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 1280px; margin: 0 auto; padding: 0 1.2em 3em;
       color: #222; line-height: 1.45; }}
h1 {{ margin-bottom: 0.1em; }} .sub {{ color: #555; margin-top: 0; }}
nav {{ position: sticky; top: 0; background: #fff; padding: 0.4em 0; border-bottom: 1px solid #ddd;
       font-size: 0.9em; z-index: 1; }}
nav a {{ margin-right: 1em; white-space: nowrap; }}
table {{ border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.92em; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.55em; text-align: right; vertical-align: top; }}
th {{ background: #f2f2f2; text-align: center; }} td:first-child {{ text-align: left; }}
td.ok {{ background: #d7f0dc; }} td.near {{ background: #fff1c2; }} td.off {{ background: #f8d3d6; }}
tr.off td {{ background: #f8d3d6; }} td.dflt {{ color: #888; }} td.why, td.tol {{ text-align: left; color: #444; }}
table.runs td:nth-child(2), table.runs td:nth-child(4) {{ text-align: left; }}
table.settings td {{ text-align: left; }}
.legend span {{ padding: 0 0.5em; margin-right: 0.6em; }}
.warn {{ background: #fff8e1; border-left: 4px solid #f0b400; padding: 0.5em 0.8em; }}
.fig .imgs {{ display: grid; gap: 0.6em; align-items: start;
             grid-template-columns: repeat(auto-fit, minmax(380px, 1fr)); }}
.fig .imgs.one {{ grid-template-columns: minmax(0, 960px); }}
.fig img {{ width: 100%; height: auto; border: 1px solid #eee; }}
.fig img.wide {{ grid-column: 1 / -1; max-width: 1100px; }}
pre {{ background: #f7f7f7; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }}
details {{ margin: 0.3em 0; }} .note {{ color: #666; font-size: 0.88em; }}
</style></head>
<body data-figures="0" data-figures-loaded="0" data-script-errors="0">
<h1>gbm standard suite</h1>
<p class="sub">{html.escape(mode)} suite &middot; build <code>{html.escape(str(s.get("build", "?")))}</code>
&middot; {s.get("threads", "?")} threads ({s.get("runs_at_once", "?")} at a time,
{s.get("threads_per_run", "?")} each) &middot; wall {fmt_wall(num(s, "wall_s"))} s
(the runs' own: {fmt_wall(self.runs_wall())} s) &middot;
finished {html.escape(str(s.get("finished_at", "?")))} &middot; Yunnan sandstone, the default material</p>
<nav><a href="#tables">Tables 1 and 3</a>{''.join(nav)}
<a href="#runs">Runs</a>
<a href="#settings">Settings</a></nav>
{quick_note}{problems}
<section id="tables"><h2>Table 1: short-term properties</h2>{self.table1()}
<h2>Table 3: creep</h2>{self.table3()}
<p class="legend"><span class="ok" style="background:#d7f0dc">inside its tolerance</span>
<span style="background:#fff1c2">within twice it</span><span style="background:#f8d3d6">outside</span>
Times to failure: within a factor of {TF_FACTOR} of the lab; at 70 %, no failure within 100 h
(the lab stopped its test there). Minimum strain rates: within a factor of {RATE_FACTOR:g} of the
paper's model. The creep before the runaway at 80 %: within a factor of {CREEP_FACTOR:g} of the
paper's (its only stated level).</p>{self.table_two_block()}{self.table_triaxial()}{self.table_temperature()}{self.table_minerals()}{self.table_intragranular()}</section>
<h2>Figures</h2>{''.join(fig_html)}
<section id="runs"><h2>Runs</h2>{self.table_runs()}</section>
<section id="settings"><h2>Settings</h2>
<h3>Speed-accuracy settings in force</h3>{self.settings()}
<h3>Scenes</h3>{self.scenes_html()}
<h3>3D snapshots</h3><p>XDMF files (with their HDF5 data in each run's <code>results.h5</code>);
open them in ParaView with the XDMF reader.</p>{self.snapshots_html()}
</section>
<script>
(function () {{
  var errors = 0;
  window.addEventListener("error", function () {{
    errors += 1;
    document.body.setAttribute("data-script-errors", String(errors));
  }});
  function check() {{
    var imgs = document.querySelectorAll(".fig img"), loaded = 0;
    for (var i = 0; i < imgs.length; i++)
      if (imgs[i].complete && imgs[i].naturalWidth > 0) loaded += 1;
    document.body.setAttribute("data-figures", String(imgs.length));
    document.body.setAttribute("data-figures-loaded", String(loaded));
  }}
  check();
  window.addEventListener("load", check);
}})();
</script>
</body></html>
"""


def main(argv=None):
    p = argparse.ArgumentParser(description="Write the HTML report of a gbm suite folder.")
    p.add_argument("suite_dir")
    p.add_argument("--out", default=None)
    args = p.parse_args(argv)
    if not os.path.exists(os.path.join(args.suite_dir, "suite.json")):
        print(f"report: error: no suite.json in {args.suite_dir}", file=sys.stderr)
        return 2
    r = Report(args.suite_dir)
    r.draw()
    out = args.out or os.path.join(args.suite_dir, "report.html")
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write(r.page())
    os.replace(tmp, out)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
