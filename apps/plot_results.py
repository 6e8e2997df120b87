#!/usr/bin/python3
"""Plot the results of a gbm laboratory test run.

Usage:
    /usr/bin/python3 apps/plot_results.py RUN_DIR [--out DIR]

Reads RUN_DIR/results.h5 (layout in io/results.hpp, format "gbm-results-1") and writes PNG
figures into DIR (default RUN_DIR), printing the path of every file written, one per line.

- protocol "ucs":       stress_strain.png, cracks.png, specimen.png, fracture.png
- protocol "brazilian": load_displacement.png, cracks.png, specimen.png
- protocol "creep":     creep.png (the paper's Figs. 10-11: strains, damage, strain rates and
                        cracks by mode against real time, from the end of the load-up),
                        cracks.png, specimen.png
- any other protocol:   series.png (every column against the record index), cracks.png and
                        specimen.png

fracture.png shows where the cracks after the peak lie: a section through the specimen's axis
across the densest band that summary.json reports (localisation_*), and the profile of the
cracks along the band's normal against an even spread (the grid points of the last snapshot).

Copes with runs that stopped early (few records), an empty or missing /cracks, missing snapshots
(the specimen outline is then left out) and NaN values. Exits with code 2 and a message on stderr
when results.h5 is missing, unreadable or not of format "gbm-results-1".

Needs numpy, h5py and matplotlib (Debian: python3-numpy, python3-h5py, python3-matplotlib).
"""

import argparse
import math
import os
import re
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from mpl_toolkits.mplot3d import Axes3D  # noqa: E402,F401  (registers the 3d projection)

import h5py  # noqa: E402

FORMAT = "gbm-results-1"
DPI = 150
TENSION, SHEAR = 1, 2
COLOUR_TENSION = "tab:red"
COLOUR_SHEAR = "tab:blue"
COLOUR_TOTAL = "black"
COLOUR_DAMAGE = "tab:purple"
MAX_OUTLINE_POINTS = 4000

plt.rcParams.update({
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.35,
})


class ResultsError(Exception):
    """A results file that cannot be plotted (exit code 2)."""


# ----------------------------------------------------------------------------------- reading


def _text(value):
    """An HDF5 string attribute (bytes, numpy bytes or str, maybe a 1-element array) as str."""
    if value is None:
        return ""
    if isinstance(value, np.ndarray):
        if value.size == 0:
            return ""
        value = value.reshape(-1)[0]
    if isinstance(value, (bytes, np.bytes_)):
        return bytes(value).split(b"\0", 1)[0].decode("utf-8", errors="replace")
    return str(value)


def _attr(obj, name, default=""):
    return _text(obj.attrs[name]) if name in obj.attrs else default


class Run:
    """The contents of a results.h5 that the figures need."""

    def __init__(self):
        self.path = ""
        self.protocol = ""
        self.scene_name = ""
        self.scene_text = ""
        self.series = {}  # name -> 1-D float64 array, all of length n
        self.units = {}  # name -> unit string
        self.order = []
        self.cracks = {}  # name -> 1-D array, all of equal length
        self.snapshot_name = ""
        self.snapshot_label = ""
        self.points = None  # (n, 3) float64, m, of the last snapshot, or None

    @property
    def records(self):
        return len(next(iter(self.series.values()))) if self.series else 0

    def has(self, name):
        return name in self.series and self.series[name].size > 0

    def col(self, name):
        """A series column as float64 (all NaN when the column is missing)."""
        if name in self.series:
            return self.series[name]
        return np.full(self.records, np.nan)

    @property
    def crack_count(self):
        return len(self.cracks["mode"]) if "mode" in self.cracks else 0


def _scene_name(scene_text):
    if not scene_text:
        return ""
    try:
        import tomllib

        name = tomllib.loads(scene_text).get("scene", {}).get("name", "")
        if isinstance(name, str):
            return name
    except Exception:  # not TOML, or a Python without tomllib: fall back to a regex
        pass
    m = re.search(r"^\s*\[scene\][^\[]*?^\s*name\s*=\s*[\"']([^\"']*)[\"']", scene_text,
                  re.MULTILINE | re.DOTALL)
    return m.group(1) if m else ""


def _snapshot_key(item):
    name, group = item
    cycle = group.attrs.get("cycle", None)
    time = group.attrs.get("time", None)
    try:
        cycle = float(np.asarray(cycle).reshape(-1)[0])
    except Exception:
        cycle = -math.inf
    try:
        time = float(np.asarray(time).reshape(-1)[0])
    except Exception:
        time = -math.inf
    if not math.isfinite(cycle):
        cycle = -math.inf
    if not math.isfinite(time):
        time = -math.inf
    return (cycle, time, name)


def load_run(run_dir):
    path = os.path.join(run_dir, "results.h5")
    if not os.path.isdir(run_dir):
        raise ResultsError(f"run folder not found: {run_dir}")
    if not os.path.isfile(path):
        raise ResultsError(f"results file not found: {path}")
    run = Run()
    run.path = path
    try:
        try:
            # Without HDF5's file lock, so a run that is still writing can be plotted.
            f = h5py.File(path, "r", locking=False)
        except (TypeError, ValueError):  # h5py or HDF5 too old for the locking option
            f = h5py.File(path, "r")
    except OSError as e:
        raise ResultsError(f"cannot open {path} as HDF5: {e}") from e
    with f:
        fmt = _attr(f, "format", None)
        if fmt is None:
            raise ResultsError(f"{path}: no 'format' attribute (expected \"{FORMAT}\")")
        if fmt != FORMAT:
            raise ResultsError(f"{path}: format is \"{fmt}\", expected \"{FORMAT}\"")
        run.protocol = _attr(f, "protocol").strip().lower()
        run.scene_text = _attr(f, "scene")
        run.scene_name = _scene_name(run.scene_text)

        # /series
        if "series" in f and isinstance(f["series"], h5py.Group):
            g = f["series"]
            order = [s.strip() for s in _attr(g, "order").split(",") if s.strip()]
            names = [n for n in order if n in g] + sorted(n for n in g if n not in order)
            cols = {}
            for n in names:
                d = g[n]
                if not isinstance(d, h5py.Dataset):
                    continue
                try:
                    a = np.asarray(d[()], dtype=np.float64).reshape(-1)
                except (TypeError, ValueError):
                    continue
                cols[n] = a
                run.units[n] = _attr(d, "unit")
            if cols:
                # The columns should have equal length; if a kill left one longer, cut to the
                # shortest so records line up.
                n = min(len(a) for a in cols.values())
                run.series = {k: v[:n] for k, v in cols.items()}
                run.order = [k for k in names if k in cols]

        # /cracks
        if "cracks" in f and isinstance(f["cracks"], h5py.Group):
            g = f["cracks"]
            cols = {}
            for n in ("mode", "x", "y", "z", "axial_strain", "time", "cycle", "real_time"):
                if n in g and isinstance(g[n], h5py.Dataset):
                    cols[n] = np.asarray(g[n][()]).reshape(-1)
            if "mode" in cols:
                n = min(len(a) for a in cols.values())
                run.cracks = {k: v[:n] for k, v in cols.items()}

        # /snapshots: the last one (largest cycle, then time) that has points
        if "snapshots" in f and isinstance(f["snapshots"], h5py.Group):
            snaps = [(n, g) for n, g in f["snapshots"].items()
                     if isinstance(g, h5py.Group) and "points" in g]
            for name, g in sorted(snaps, key=_snapshot_key, reverse=True):
                try:
                    p = np.asarray(g["points"][()], dtype=np.float64)
                except (TypeError, ValueError):
                    continue
                if p.ndim == 2 and p.shape[1] == 3 and p.shape[0] > 0:
                    p = p[np.all(np.isfinite(p), axis=1)]
                    if len(p):
                        run.points = p
                        run.snapshot_name = name
                        run.snapshot_label = _attr(g, "label")
                        break
    return run


# ----------------------------------------------------------------------------------- helpers


def _finite_max(a):
    """(index, value) of the largest finite entry, or (None, nan)."""
    a = np.asarray(a, dtype=np.float64)
    ok = np.isfinite(a)
    if not ok.any():
        return None, math.nan
    i = int(np.nanargmax(np.where(ok, a, -np.inf)))
    return i, float(a[i])


def _last_finite(a, default=math.nan):
    a = np.asarray(a, dtype=np.float64)
    ok = np.flatnonzero(np.isfinite(a))
    return float(a[ok[-1]]) if ok.size else default


def _strain_scale(*arrays):
    """(factor, axis label suffix) for strain: per cent for large strains, 1e-3 otherwise."""
    m = 0.0
    for a in arrays:
        a = np.asarray(a, dtype=np.float64)
        a = a[np.isfinite(a)]
        if a.size:
            m = max(m, float(np.max(np.abs(a))))
    if m >= 0.02:
        return 100.0, "%"
    return 1e3, r"$\times 10^{-3}$"


def _fmt(v):
    """A value with 3 significant digits, or one decimal from 10 upwards (62.0, 7.89, 0.27)."""
    return f"{v:.1f}" if abs(v) >= 10 else f"{v:.3g}"


def _plot(ax, x, y, **kw):
    """Plots the records where both x and y are finite, so a NaN record leaves no gap."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    ok = np.isfinite(x) & np.isfinite(y)
    return ax.plot(x[ok], y[ok], **kw)


def _annotate_peak(ax, x, y, text):
    """A text box just above the peak, on the side of the plot with more room."""
    lo, hi = ax.get_xlim()
    right = (x - lo) > 0.5 * (hi - lo)
    ax.annotate(text, xy=(x, y), xytext=(-18 if right else 18, 16), textcoords="offset points",
                ha="right" if right else "left", va="bottom", fontsize=10, multialignment="left",
                bbox=dict(boxstyle="round", fc="lightyellow", ec="0.5"),
                arrowprops=dict(arrowstyle="->", color="0.3", lw=0.9))


def _legend_below(ax, handles=None, ncol=2):
    kw = dict(loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=ncol, framealpha=0.9)
    if handles is not None:
        kw["handles"] = handles
        kw["labels"] = [h.get_label() for h in handles]
    ax.legend(**kw)


def _line_style(n):
    """Markers on short series so a run with a handful of records still shows its points."""
    return {"marker": "o", "markersize": 3.5} if n <= 25 else {}


def _title(run, what):
    proto = {"ucs": "UCS", "brazilian": "Brazilian", "creep": "Creep"}.get(run.protocol, run.protocol or "test")
    scene = run.scene_name or os.path.basename(os.path.dirname(os.path.abspath(run.path)))
    return f"{scene} \u2014 {proto}: {what}"


def _note(ax, text, x=0.5, y=0.5, **kw):
    opts = dict(transform=ax.transAxes, ha="center", va="center", fontsize=10, color="0.35",
                bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.9))
    opts.update(kw)
    ax.text(x, y, text, **opts)


def _save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    written.append(path)


def _records_note(run):
    n = run.records
    return f"{n} record{'s' if n != 1 else ''}"


def _peak_index(run):
    """The record of the peak load: axial stress (UCS), load (Brazilian)."""
    for name in ("axial_stress", "load", "platen_stress", "tensile_stress"):
        if run.has(name):
            i, _ = _finite_max(run.col(name))
            if i is not None:
                return i
    return None


def _displacement_mm(run):
    """Platen displacement in mm, sign flipped when it is recorded as negative (downwards)."""
    d = run.col("platen_displacement") * 1e3
    fin = d[np.isfinite(d)]
    flipped = bool(fin.size and np.median(fin) < 0)
    return (-d if flipped else d), flipped


# ----------------------------------------------------------------------------------- figures


def plot_stress_strain(run, out_dir, written):
    n = run.records
    stress = run.col("axial_stress") / 1e6
    ea, el, ev = run.col("axial_strain"), run.col("lateral_strain"), run.col("volumetric_strain")
    if not run.has("volumetric_strain") and run.has("axial_strain") and run.has("lateral_strain"):
        ev = ea + 2.0 * el
    k, unit = _strain_scale(ea, el, ev)
    style = _line_style(n)

    fig, ax = plt.subplots(figsize=(8, 5.6), layout="constrained")
    ax.axvline(0.0, color="0.3", lw=0.8)
    ax.axhline(0.0, color="0.3", lw=0.8)
    _plot(ax, ea * k, stress, color="tab:red", lw=1.8, label=r"axial strain $\varepsilon_a$",
          **style)
    _plot(ax, el * k, stress, color="tab:blue", lw=1.8,
          label=r"lateral strain $\varepsilon_l$ (extension < 0)", **style)
    _plot(ax, ev * k, stress, color="tab:green", lw=1.8,
          label=r"volumetric strain $\varepsilon_v = \varepsilon_a + 2\varepsilon_l$"
          " (compaction > 0)", **style)
    if run.has("platen_stress"):
        _plot(ax, ea * k, run.col("platen_stress") / 1e6, color="0.45", lw=0.9, ls="--",
              label=r"platen stress (force / area) vs $\varepsilon_a$")

    i, peak = _finite_max(stress)
    if i is not None and peak <= 0:
        _note(ax, "no compressive stress yet", y=0.7)
    elif i is not None and math.isfinite(ea[i]):
        x, y = ea[i] * k, peak
        ax.plot([x], [y], marker="*", ms=14, color="gold", mec="k", zorder=5, ls="none")
        for arr, c in ((el, "tab:blue"), (ev, "tab:green")):
            if math.isfinite(arr[i]):
                ax.plot([arr[i] * k], [y], marker="o", ms=5, color=c, mec="k", zorder=5)
        ax.axhline(y, color="0.5", lw=0.8, ls=":")
        ymax = max(peak, float(np.nanmax(run.col("platen_stress") / 1e6))
                   if run.has("platen_stress") and np.isfinite(run.col("platen_stress")).any()
                   else peak)
        if peak > 0:
            ax.set_ylim(min(0.0, float(np.nanmin(stress))), ymax * 1.25)
        if i == int(np.flatnonzero(np.isfinite(stress))[-1]) and run.records > 1:
            text = f"highest stress so far = {_fmt(peak)} MPa\n(run ended before the peak)"
        elif run.has("lateral_stress") and np.nanmax(run.col("lateral_stress")) > 0:
            # A triaxial test: its peak is the strength under its confinement, not a UCS.
            p = float(np.nanmedian(run.col("lateral_stress"))) / 1e6
            text = f"peak axial stress = {_fmt(peak)} MPa\n(confining pressure {_fmt(p)} MPa)"
        else:
            text = f"UCS = {_fmt(peak)} MPa"
        text += "\n" + rf"at $\varepsilon_a$ = {ea[i] * k:.3g} {unit}"
        _annotate_peak(ax, x, y, text)
    elif n == 0 or not np.isfinite(stress).any():
        _note(ax, "no axial stress recorded" if n else "no records")

    ax.set_xlabel(f"strain ({unit})")
    ax.set_ylabel("axial stress (MPa, compression positive)")
    ax.set_title(_title(run, "stress\u2013strain") + f"  ({_records_note(run)})")
    if n:
        _legend_below(ax)
    _save(fig, out_dir, "stress_strain.png", written)


def plot_load_displacement(run, out_dir, written):
    n = run.records
    d, flipped = _displacement_mm(run)
    load = run.col("load") / 1e3
    style = _line_style(n)

    fig, ax = plt.subplots(figsize=(8, 5.6), layout="constrained")
    _plot(ax, d, load, color="tab:red", lw=1.8, label="platen load $P$", **style)
    i, peak = _finite_max(load)
    if i is not None and peak <= 0:
        _note(ax, "no load yet", y=0.7)
    elif i is not None and math.isfinite(d[i]):
        _, st = _finite_max(run.col("tensile_stress"))
        ax.plot([d[i]], [peak], marker="*", ms=14, color="gold", mec="k", zorder=5, ls="none",
                label="peak")
        ax.axhline(peak, color="0.5", lw=0.8, ls=":")
        if peak > 0:
            ax.set_ylim(min(0.0, float(np.nanmin(load))), peak * 1.32)
        last = i == int(np.flatnonzero(np.isfinite(load))[-1]) and run.records > 1
        text = (f"highest load so far = {_fmt(peak)} kN (run ended before the peak)" if last
                else f"peak load $P$ = {_fmt(peak)} kN") + f", at {d[i]:.3g} mm"
        if math.isfinite(st):
            text += f"\ntensile strength $\\sigma_t = 2P/(\\pi D t)$ = {_fmt(st / 1e6)} MPa"
        _annotate_peak(ax, d[i], peak, text)
        # Right axis: the tensile stress, when it is proportional to the load as it should be.
        ts, ld = run.col("tensile_stress"), run.col("load")
        ok = np.isfinite(ts) & np.isfinite(ld) & (np.abs(ld) > 0)
        if ok.any():
            ratio = ts[ok] / ld[ok]  # Pa per N
            r = float(np.median(ratio))
            if r > 0 and np.allclose(ratio, r, rtol=1e-3):
                f = r * 1e3 / 1e6  # MPa per kN
                sec = ax.secondary_yaxis("right", functions=(lambda v: v * f, lambda v: v / f))
                sec.set_ylabel(r"tensile stress $2P/(\pi D t)$ (MPa)")
    elif n == 0 or not np.isfinite(load).any():
        _note(ax, "no load recorded" if n else "no records")

    ax.set_xlabel("platen displacement (mm)" + (", magnitude" if flipped else ""))
    ax.set_ylabel("load $P$ (kN)")
    ax.set_title(_title(run, "load\u2013displacement") + f"  ({_records_note(run)})")
    if n:
        _legend_below(ax)
    _save(fig, out_dir, "load_displacement.png", written)


def plot_series_generic(run, out_dir, written):
    """Every column against the record index, for protocols this script does not know."""
    names = [c for c in run.order if c not in ("cycle",)] or ["(none)"]
    cols = 2
    rows = max(1, math.ceil(len(names) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(10, 2.4 * rows + 0.6), layout="constrained",
                             squeeze=False)
    x = run.col("cycle") if run.has("cycle") else np.arange(run.records, dtype=float)
    for ax, name in zip(axes.flat, names):
        if name in run.series:
            ax.plot(x, run.series[name], lw=1.2, **_line_style(run.records))
            u = run.units.get(name, "")
            ax.set_ylabel(f"{name} ({u})" if u else name)
        else:
            _note(ax, "no records")
        ax.set_xlabel("cycle" if run.has("cycle") else "record")
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    fig.suptitle(_title(run, "time series"))
    _save(fig, out_dir, "series.png", written)


def plot_cracks(run, out_dir, written):
    n = run.records
    if run.protocol == "ucs" or (run.protocol != "brazilian" and run.has("axial_strain")):
        raw = run.col("axial_strain")
        k, unit = _strain_scale(raw)
        x = raw * k
        xlabel = f"axial strain ({unit})"
        xunit, peak_what = f" {unit}", "peak stress"
    else:
        x, flipped = _displacement_mm(run)
        xlabel = "platen displacement (mm)" + (", magnitude" if flipped else "")
        xunit, peak_what = " mm", "peak load"

    tens, shear = run.col("cracks_tensile"), run.col("cracks_shear")
    have_series = run.has("cracks_tensile") or run.has("cracks_shear")
    if have_series:
        tot = np.where(np.isfinite(tens), tens, 0.0) + np.where(np.isfinite(shear), shear, 0.0)
        tot[~(np.isfinite(tens) | np.isfinite(shear))] = np.nan
    else:
        tot = np.full(n, np.nan)
    final = _last_finite(tot, 0.0)
    damage = tot / final if final > 0 else np.where(np.isfinite(tot), 0.0, np.nan)
    style = _line_style(n)

    fig, ax = plt.subplots(figsize=(8, 5.2), layout="constrained")
    _plot(ax, x, tot, color=COLOUR_TOTAL, lw=2.2, label="total", **style)
    _plot(ax, x, tens, color=COLOUR_TENSION, lw=1.5, label="tensile", **style)
    _plot(ax, x, shear, color=COLOUR_SHEAR, lw=1.5, label="shear", **style)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("cumulative number of cracks (broken sub-contacts)")
    ax.set_ylim(bottom=0, top=max(1.0, final) * 1.08)

    ax2 = ax.twinx()
    ax2.grid(False)
    _plot(ax2, x, damage, color=COLOUR_DAMAGE, lw=1.4, ls=":",
          label="damage $D$ (right axis; total rescaled)", **style)
    ax2.set_ylim(0, 1.08)
    ax2.set_ylabel("damage $D$ = cracks so far / cracks at the end", color=COLOUR_DAMAGE)
    ax2.tick_params(axis="y", colors=COLOUR_DAMAGE)

    handles = ax.get_lines() + ax2.get_lines()
    i = _peak_index(run)
    if i is not None and math.isfinite(x[i]):
        ax.axvline(x[i], color="0.35", lw=1.0, ls="--")
        if i == int(np.flatnonzero(np.isfinite(x))[-1]) and n > 1:
            peak_what = peak_what.replace("peak", "highest") + " so far"
        handles = handles + [Line2D([], [], color="0.35", lw=1.0, ls="--",
                                    label=f"{peak_what}, at {x[i]:.3g}{xunit}")]
    ax.legend(handles=handles, labels=[h.get_label() for h in handles], loc="upper left",
              framealpha=0.9)
    if n == 0:
        _note(ax, "no records")
    elif not have_series:
        _note(ax, "no crack counts in the series")
    elif final <= 0:
        _note(ax, "no cracks", y=0.35)
    counts = ""
    if have_series and math.isfinite(final):
        counts = (f"  (end: {_last_finite(tens, 0):.0f} tensile, "
                  f"{_last_finite(shear, 0):.0f} shear)")
    ax.set_title(_title(run, "cracking") + counts)
    _save(fig, out_dir, "cracks.png", written)


def _circle(centre, axis, radius, u, v, m=97):
    t = np.linspace(0.0, 2.0 * np.pi, m)
    return centre[None, :] + radius * (np.cos(t)[:, None] * u[None, :]
                                       + np.sin(t)[:, None] * v[None, :])


def plot_specimen(run, out_dir, written):
    c = run.cracks
    mm = 1e3
    fig = plt.figure(figsize=(7, 8.5))
    ax = fig.add_subplot(projection="3d")
    extent = []  # point sets (mm) that define the axis ranges

    # Cylinder axis: z for UCS; for a Brazilian disc the thinnest direction of the specimen.
    pts = run.points * mm if run.points is not None else None
    axis_dir = 2
    if pts is not None and run.protocol == "brazilian":
        axis_dir = int(np.argmin(np.ptp(pts, axis=0)))
    # View: z (the loading axis) vertical; a disc is seen obliquely from the side of its face.
    elev, azim = 14.0, -55.0
    if axis_dir == 1:
        elev, azim = 12.0, -74.0
    elif axis_dir == 0:
        elev, azim = 12.0, -16.0
    if run.protocol == "brazilian" and axis_dir == 2:
        # A disc with its axis along z, loaded along x: look down the axis, where the split shows.
        elev, azim = 80.0, -90.0
    ax.set_proj_type("ortho")
    ax.view_init(elev=elev, azim=azim)
    eye = np.array([math.cos(math.radians(elev)) * math.cos(math.radians(azim)),
                    math.cos(math.radians(elev)) * math.sin(math.radians(azim)),
                    math.sin(math.radians(elev))])
    if pts is not None:
        ranges = np.ptp(pts, axis=0)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        extent.append(np.vstack([lo, hi]))
        # Faint subsample of the points near the outer surface.
        others = [d for d in range(3) if d != axis_dir]
        centre = 0.5 * (lo + hi)
        r = np.hypot(pts[:, others[0]] - centre[others[0]], pts[:, others[1]] - centre[others[1]])
        rmax = float(r.max()) if r.size else 0.0
        surf = pts[(r >= 0.85 * rmax)
                   | (pts[:, axis_dir] <= lo[axis_dir] + 0.02 * ranges[axis_dir])
                   | (pts[:, axis_dir] >= hi[axis_dir] - 0.02 * ranges[axis_dir])]
        if len(surf) > MAX_OUTLINE_POINTS:
            rng = np.random.default_rng(0)
            surf = surf[rng.choice(len(surf), MAX_OUTLINE_POINTS, replace=False)]
        ax.scatter(surf[:, 0], surf[:, 1], surf[:, 2], s=1.0, c="0.6", alpha=0.12,
                   depthshade=False, linewidths=0)
        # Wire outline of the circumscribing cylinder: both end circles and the two generators
        # on its silhouette as seen from the view direction.
        if rmax > 0:
            u = np.zeros(3)
            v = np.zeros(3)
            u[others[0]] = 1.0
            v[others[1]] = 1.0
            for h in (lo[axis_dir], hi[axis_dir]):
                cc = centre.copy()
                cc[axis_dir] = h
                ring = _circle(cc, axis_dir, rmax, u, v)
                ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color="0.4", lw=1.0)
            t0 = math.atan2(-float(eye @ u), float(eye @ v))
            for t in (t0, t0 + math.pi):
                p0 = centre + rmax * (math.cos(t) * u + math.sin(t) * v)
                p1 = p0.copy()
                p0[axis_dir], p1[axis_dir] = lo[axis_dir], hi[axis_dir]
                ax.plot(*zip(p0, p1), color="0.4", lw=1.0)

    n_t = n_s = 0
    handles = []
    if "mode" in c and all(k in c for k in ("x", "y", "z")) and len(c["mode"]):
        xyz = np.column_stack([c["x"], c["y"], c["z"]]).astype(np.float64) * mm
        mode = np.asarray(c["mode"]).astype(np.int64)
        ok = np.all(np.isfinite(xyz), axis=1)
        xyz, mode = xyz[ok], mode[ok]
        for m, colour, name in ((TENSION, COLOUR_TENSION, "tension"),
                                (SHEAR, COLOUR_SHEAR, "shear")):
            sel = xyz[mode == m]
            if m == TENSION:
                n_t = len(sel)
            else:
                n_s = len(sel)
            size = 6 if len(xyz) < 3000 else 3
            if len(sel):
                ax.scatter(sel[:, 0], sel[:, 1], sel[:, 2], s=size, c=colour, alpha=0.75,
                           depthshade=True, linewidths=0)
            handles.append(Line2D([], [], ls="none", marker="o", ms=6, color=colour,
                                  label=f"{name}: {len(sel):,}"))
        other = int(np.sum((mode != TENSION) & (mode != SHEAR)))
        if other:
            sel = xyz[(mode != TENSION) & (mode != SHEAR)]
            ax.scatter(sel[:, 0], sel[:, 1], sel[:, 2], s=6, c="tab:orange", linewidths=0)
            handles.append(Line2D([], [], ls="none", marker="o", ms=6, color="tab:orange",
                                  label=f"other mode: {other:,}"))
        if len(xyz):
            extent.append(xyz)
    if pts is not None:
        handles.append(Line2D([], [], color="0.45", lw=0.9,
                              label="specimen outline"
                              + (f" ({run.snapshot_label})" if run.snapshot_label else "")))

    # Equal aspect from the data ranges.
    if extent:
        allp = np.vstack(extent)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        span = hi - lo
        pad = max(float(span.max()) * 0.02, 1e-6)
        span = np.maximum(span, max(float(span.max()) * 0.05, 1e-3))
        mid = 0.5 * (lo + hi)
        lims = [(mid[d] - span[d] / 2 - pad, mid[d] + span[d] / 2 + pad) for d in range(3)]
        ax.set_xlim(*lims[0])
        ax.set_ylim(*lims[1])
        ax.set_zlim(*lims[2])
        ax.set_box_aspect([lims[d][1] - lims[d][0] for d in range(3)], zoom=1.1)
    else:
        ax.set_box_aspect((1, 1, 1))

    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    if run.protocol == "brazilian" and axis_dir == 2:
        ax.set_zticks([])  # seen down the axis: the thickness has no useful scale
        ax.set_zlabel("")
    total = n_t + n_s
    if handles:
        fig.legend(handles=handles, loc="lower center", ncol=len(handles), framealpha=0.9,
                   fontsize=9, title=f"crack centres ({total:,})" if "mode" in c else None)
    notes = []
    if total == 0:
        notes.append("no cracks recorded")
    if pts is None:
        notes.append("no snapshot: outline not drawn")
    if notes:
        # In the middle of an empty plot; in a corner when it would hide cracks.
        x, y, ha = (0.5, 0.5, "center") if total == 0 else (0.02, 0.10, "left")
        fig.text(x, y, "\n".join(notes), ha=ha, va="center", fontsize=10, color="0.35",
                 bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.9))
    fig.suptitle(_title(run, "crack centres by mode"), y=0.97)
    fig.subplots_adjust(left=0.0, right=0.94, bottom=0.07, top=0.97)
    _save(fig, out_dir, "specimen.png", written)


# ----------------------------------------------------------------------------------- main


def _summary(run_dir):
    """summary.json of the run folder as a dict ({} when missing or unreadable)."""
    import json

    try:
        with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
            d = json.load(f)
        return d if isinstance(d, dict) else {}
    except (OSError, ValueError):
        return {}


def _number(d, key):
    v = d.get(key)
    return float(v) if isinstance(v, (int, float)) and math.isfinite(float(v)) else math.nan


def plot_fracture(run, summary, out_dir, written):
    """The cracks after the peak: a section across the densest band, and their profile."""
    mm = 1e3
    c = run.cracks
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 6.5), gridspec_kw={"width_ratios": [1.1, 1]})
    peak = _peak_index(run)
    normal = np.array([_number(summary, f"localisation_band_normal_{k}") for k in "xyz"])
    offset = _number(summary, "localisation_band_offset_mm")
    width = _number(summary, "localisation_band_mm")
    index = _number(summary, "localisation_index")
    have_band = bool(np.all(np.isfinite(normal)) and math.isfinite(offset) and width > 0)
    if not all(k in c for k in ("x", "y", "z", "cycle")) or peak is None or not run.has("cycle"):
        for a in (ax, bx):
            _note(a, "no cracks or no records")
        fig.suptitle(_title(run, "fracture after the peak"))
        _save(fig, out_dir, "fracture.png", written)
        return
    peak_cycle = run.col("cycle")[peak]
    xyz = np.stack([c["x"], c["y"], c["z"]], axis=1) * mm
    after = c["cycle"] > peak_cycle
    post = xyz[after]
    modes = c["mode"][after]
    # Section plane: the axis (z) and the horizontal direction of the band's normal.
    if have_band and math.hypot(normal[0], normal[1]) > 1e-6:
        e1 = np.array([normal[0], normal[1], 0.0]) / math.hypot(normal[0], normal[1])
    else:
        e1 = np.array([1.0, 0.0, 0.0])
    e2 = np.cross([0.0, 0.0, 1.0], e1)
    centre = np.median(run.points * mm, axis=0) if run.points is not None else np.zeros(3)
    thickness = width if math.isfinite(width) and width > 0 else 8.0
    near = np.abs((post - centre) @ e2) <= 0.5 * thickness
    u, z = (post - centre) @ e1, post[:, 2]
    for mode, colour, label in ((TENSION, COLOUR_TENSION, "tensile"), (SHEAR, COLOUR_SHEAR, "shear")):
        sel = near & (modes == mode)
        ax.scatter(u[sel], z[sel], s=2, c=colour, alpha=0.5, linewidths=0,
                   label=f"{label} ({int(sel.sum()):,})")
    if run.points is not None:
        pu, pz = (run.points * mm - centre) @ e1, run.points[:, 2] * mm
        ax.set_xlim(pu.min() - 2, pu.max() + 2)
        ax.set_ylim(pz.min() - 2, pz.max() + 2)
    if have_band:
        # The band's edges where they cut the section plane: n . (x - 0) = offset +- w / 2, with
        # x = centre + u e1 + (z - centre_z) e_z, so a u + b z = o +- w / 2.
        a = float(normal @ e1)
        b = float(normal[2])
        base = float(normal @ centre) - b * centre[2]
        uu = np.array(ax.get_xlim())
        for edge in (-0.5 * width, 0.5 * width):
            if abs(b) > 1e-6:
                ax.plot(uu, (offset + edge - base - a * uu) / b, color="0.2", lw=1.2, ls="--")
            else:
                ax.axvline((offset + edge - base) / a, color="0.2", lw=1.2, ls="--")
    ax.set_aspect("equal")
    ax.set_xlabel("distance across the section (mm)")
    ax.set_ylabel("height z (mm)")
    ax.set_title(f"section {thickness:.1f} mm thick through the axis, cracks after the peak")
    ax.legend(loc="upper right", markerscale=4)
    # Profile along the band's normal: cracks after the peak against the specimen's volume.
    if have_band and len(post):
        s_cracks = post @ normal
        lo, hi = s_cracks.min(), s_cracks.max()
        if run.points is not None:
            s_even = (run.points * mm) @ normal
            lo, hi = min(lo, s_even.min()), max(hi, s_even.max())
        bins = np.linspace(lo, hi, max(10, int((hi - lo) / (width / 4)) + 1))
        bx.hist(s_cracks, bins=bins, density=True, color="tab:orange", alpha=0.7,
                label=f"cracks after the peak ({len(post):,})")
        if run.points is not None:
            bx.hist(s_even, bins=bins, density=True, histtype="step", color="0.2", lw=1.5,
                    label="an even spread (grid points)")
        bx.axvspan(offset - 0.5 * width, offset + 0.5 * width, color="0.5", alpha=0.2,
                   label=f"densest band, {width:.1f} mm")
        bx.set_xlabel("position along the band's normal (mm)")
        bx.set_ylabel("density (1/mm)")
        share = _number(summary, "localisation_post_peak_share")
        even = _number(summary, "localisation_even_share")
        angle = _number(summary, "localisation_band_angle_to_axis_deg")
        bx.set_title(f"band at {angle:.0f} deg to the axis: {100 * share:.1f} % of the cracks, "
                     f"{100 * even:.1f} % evenly", fontsize=10)
        bx.legend(loc="upper right")
    else:
        _note(bx, "no localisation in summary.json" if len(post) else "no cracks after the peak")
    head = f"localisation index {index:.2f}" if math.isfinite(index) else "localisation"
    fig.suptitle(_title(run, "fracture after the peak") + f": {head}")
    fig.tight_layout()
    _save(fig, out_dir, "fracture.png", written)


def _window_rates(t, e, end, windows=20):
    """Least-squares strain rates over `windows` equal windows in linear time, with their standard
    errors, as monitor::creep_curve computes them (the records inside each window and the strains
    interpolated at its edges; only windows that end by the last record)."""
    t, e = np.asarray(t, float), np.asarray(e, float)
    starts, rates, errors = [], [], []
    if len(t) < 2 or not end > 0:
        return np.array(starts), np.array(rates), np.array(errors)
    length = end / windows
    for k in range(windows):
        a, b = k * length, (k + 1) * length
        if b > t[-1] * (1 + 1e-12):
            break
        inside = (t > a) & (t < b)
        x = np.concatenate([[a], t[inside], [b]])
        y = np.concatenate([[np.interp(a, t, e)], e[inside], [np.interp(b, t, e)]])
        y = y - y[0]
        x = x - a
        sxx = float(((x - x.mean()) ** 2).sum())
        slope = float(((x - x.mean()) * (y - y.mean())).sum() / sxx)
        err = 0.0
        if len(x) > 2:
            r = y - y.mean() - slope * (x - x.mean())
            err = math.sqrt(float((r * r).sum()) / (len(x) - 2) / sxx)
        starts.append(a)
        rates.append(slope)
        errors.append(err)
    return np.array(starts), np.array(rates), np.array(errors)


def plot_creep(run, summary, out_dir, written):
    """Strains, damage, strain rates and cracks against real time (the paper's Figs. 10-11)."""
    phase = run.col("phase")
    hold = phase >= 1
    if not hold.any() or hold.sum() < 2:
        # One step has no curve: the event integrator's single step of a face that fails at once.
        # One small panel with the reason and no axes, so that it does not read as empty plots.
        why = ("no creep step recorded" if not hold.any() else
               "one creep step: the specimen failed within it,\nso there is no creep curve"
               + ("\n(face.png shows the front)" if summary.get("loading") in ("tension", "shear")
                  else ""))
        fig, ax = plt.subplots(figsize=(6, 2.2), layout="constrained")
        _note(ax, why)
        ax.axis("off")
        tf = _number(summary, "time_to_failure_s")
        fig.suptitle(_title(run, "creep") + (f": failed after {tf:.4g} s" if math.isfinite(tf)
                                             else ""))
        _save(fig, out_dir, "creep.png", written)
        return
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5), layout="constrained")
    (a, b), (c, d) = axes
    t0 = run.col("real_time")[hold][0] - run.col("dt")[hold][0]
    t = run.col("real_time")[hold] - t0
    hours = t / 3600.0
    ea, el = run.col("axial_strain")[hold], run.col("lateral_strain")[hold]
    ev = run.col("volumetric_strain")[hold]
    failed = bool(summary.get("failed", False))
    tf = _number(summary, "time_to_failure_s")
    end = tf if failed and math.isfinite(tf) else float(t[-1])
    # Creep strain: the change since the end of the load-up (its strains are in the title), so
    # that strains of 1e-5 over 1e-3 read.
    da, dl, dv = ea - ea[0], el - el[0], ev - ev[0]
    k, unit = _strain_scale(da, dl, dv)
    _plot(a, hours, da * k, color="tab:red", lw=1.6, label=r"axial $\Delta\varepsilon_a$")
    _plot(a, hours, dl * k, color="tab:blue", lw=1.6, label=r"lateral $\Delta\varepsilon_l$")
    _plot(a, hours, dv * k, color="tab:green", lw=1.6,
          label=r"volumetric $\Delta\varepsilon_v$")
    a.axhline(0.0, color="0.3", lw=0.8)
    a.set_xlabel("real time (h)")
    a.set_ylabel(f"strain since the load-up ({unit}, compression positive)")
    if failed and len(da) > 2:
        # The failing step runs away (over several short steps under the coupled integrator);
        # the scale is that of the creep before the last 2 % of the time to failure.
        keep = t < 0.98 * end
        keep = keep if keep.sum() >= 2 else np.arange(len(da)) < len(da) - 1
        before = np.concatenate([da[keep], dl[keep], dv[keep]]) * k
        lo, hi = float(np.nanmin(before)), float(np.nanmax(before))
        pad = 0.15 * (hi - lo) if hi > lo else 1.0
        a.set_ylim(lo - pad, hi + pad)
    a.text(0.98, 0.97, f"at the load-up: axial {ea[0]:.3e}, lateral {el[0]:.3e}", ha="right", va="top",
           transform=a.transAxes, fontsize=9, color="0.3")
    target = _number(summary, "target_stress_MPa")
    head = f"held at {target:.1f} MPa" if math.isfinite(target) else "creep"
    if failed and math.isfinite(tf):
        head += f": failed after {tf:.3g} s ({tf / 3600:.3g} h)"
        for ax in (a, b, d):
            ax.axvline(tf / 3600.0, color="0.3", lw=0.9, ls="--")
    else:
        head += f": no failure in {end:.3g} s"
    a.set_title(head)
    a.legend(loc="best")
    # Damage: the paper's D = cracks so far / cracks at the end. From the crack catalogue's real
    # times when it has them: a step at each crack, where a line between the records would spread
    # a burst inside one long step over the whole step.
    cr = run.cracks
    b2 = b.twinx()
    if "real_time" in cr and "mode" in cr and len(cr["mode"]):
        order = np.argsort(cr["real_time"], kind="stable")
        when = np.concatenate([[0.0], np.maximum(cr["real_time"][order] - t0, 0.0) / 3600.0,
                               [hours[-1]]])
        mode = np.asarray(cr["mode"])[order].astype(np.int64)
        count = lambda sel: np.concatenate([[0], np.cumsum(sel), [int(np.sum(sel))]])
        total = max(len(mode), 1)
        b.step(when, count(np.ones(len(mode), bool)) / total, where="post", color="k", lw=1.6,
               label="damage D")
        b2.step(when, count(mode == TENSION), where="post", color="tab:orange", lw=1.2,
                label="tensile cracks")
        b2.step(when, count(mode == SHEAR), where="post", color="tab:purple", lw=1.2,
                label="shear cracks")
    else:
        cracks = run.col("cracks_tensile")[hold] + run.col("cracks_shear")[hold]
        total = cracks[-1] if len(cracks) and cracks[-1] > 0 else 1.0
        _plot(b, hours, cracks / total, color="k", lw=1.6, label="damage D")
        _plot(b2, hours, run.col("cracks_tensile")[hold], color="tab:orange", lw=1.2,
              label="tensile cracks")
        _plot(b2, hours, run.col("cracks_shear")[hold], color="tab:purple", lw=1.2,
              label="shear cracks")
    b.set_xlabel("real time (h)")
    b.set_ylabel("damage D (cracks / cracks at the end)")
    b.set_ylim(0, 1.05)
    b2.set_ylabel("cracks")
    hb, lb = b.get_legend_handles_labels()
    h2, l2 = b2.get_legend_handles_labels()
    b.legend(hb + h2, lb + l2, loc="upper left")
    b.set_title("damage and cracks by mode")
    # Strain rates over fixed windows in linear time, the servo's jitter taken out (as the
    # protocol does: d sigma / E axially, nu d sigma / E laterally, secant E and nu at the load-up).
    # The curve starts at the end of the load-up (time 0), the last record before the hold.
    first = int(np.argmax(hold))
    with_start = hold.copy()
    if first > 0:
        with_start[first - 1] = True
    tr = run.col("real_time")[with_start] - t0
    if first > 0:
        tr[0] = 0.0
    ear, elr = run.col("axial_strain")[with_start], run.col("lateral_strain")[with_start]
    ok = tr < end if failed else np.ones_like(tr, dtype=bool)
    e0 = _number(summary, "strain_at_load_up")
    l0 = _number(summary, "lateral_strain_at_load_up")
    target_pa = _number(summary, "target_stress_MPa") * 1e6
    jitter = np.zeros_like(tr)
    nu = 0.0
    if math.isfinite(e0) and e0 > 0 and math.isfinite(target_pa):
        jitter = (run.col("platen_stress")[with_start] - target_pa) / (target_pa / e0)
        nu = -l0 / e0 if math.isfinite(l0) else 0.0
    windows = int(_number(summary, "strain_rate_windows")) if math.isfinite(
        _number(summary, "strain_rate_windows")) else 20
    windows = max(windows, 20)
    for e, col, name in ((ear - jitter, "tab:red", "axial"),
                         (-elr - nu * jitter, "tab:blue", "lateral")):
        ws, wr, we = _window_rates(tr[ok], e[ok], end, windows)
        pos = wr > 0
        if pos.any():
            mid = (ws[pos] + 0.5 * end / windows) / 3600.0
            c.errorbar(mid, wr[pos], yerr=we[pos], color=col, lw=1.2, marker="o", ms=3,
                       capsize=2, label=f"{name} strain rate ({windows} windows)")
    if c.get_legend_handles_labels()[0]:
        c.set_yscale("log")
    for key, col in (("min_axial_strain_rate_per_s", "tab:red"),
                     ("min_lateral_strain_rate_per_s", "tab:blue")):
        v = _number(summary, key)
        if math.isfinite(v) and v > 0:
            c.axhline(v, color=col, lw=0.8, ls=":")
    v = _number(summary, "min_axial_strain_rate_per_s")
    c.set_title(f"strain rates (minimum axial {v:.3g} 1/s)" if math.isfinite(v)
                else "strain rates")
    c.set_xlabel("real time (h)")
    c.set_ylabel("strain rate (1/s)")
    if c.get_legend_handles_labels()[0]:
        c.legend(loc="best")
    else:
        _note(c, "no positive strain rate")
    # The creep step and the relaxation cycles.
    _plot(d, hours, run.col("dt")[hold], color="0.2", lw=1.0, label="creep step dt (s)")
    d.set_yscale("log")
    d.set_xlabel("real time (h)")
    d.set_ylabel("creep step dt (s)")
    d2 = d.twinx()
    _plot(d2, hours, run.col("step_cycles")[hold], color="tab:cyan", lw=0.8,
          label="relaxation cycles")
    d2.set_ylabel("relaxation cycles per step")
    integ = summary.get("integrator", "")
    d.set_title(f"{integ} integrator: {int(hold.sum()):,} steps")
    fig.suptitle(_title(run, "creep"))
    _save(fig, out_dir, "creep.png", written)


# ------------------------------------------------------------------------- the two-block face


def _face_plane(points, grain_of_point):
    """(centre, normal, u, v) of the face two grains share: the plane through the grid-point
    positions that both grains have (their faces' vertices coincide), or None."""
    key = np.round(points / 1e-9).astype(np.int64)
    a = {tuple(k) for k in key[grain_of_point == 0]}
    b = {tuple(k) for k in key[grain_of_point == 1]}
    shared = np.array(sorted(a & b), dtype=np.float64) * 1e-9
    if len(shared) < 3:
        return None
    centre = shared.mean(axis=0)
    _, _, vt = np.linalg.svd(shared - centre)
    normal = vt[2]
    # From grain 0 towards grain 1, so that the normal stress reads tension-positive.
    g1 = points[grain_of_point == 1].mean(axis=0)
    if np.dot(g1 - centre, normal) < 0:
        normal = -normal
    return centre, normal, vt[0], vt[1]


def _read_face(path):
    """The snapshots' face stresses and the cracks of a two-grain specimen, or None."""
    try:
        f = h5py.File(path, "r", locking=False)
    except (TypeError, ValueError):
        f = h5py.File(path, "r")
    with f:
        if "snapshots" not in f or "cracks" not in f:
            return None
        snaps = [(n, g) for n, g in f["snapshots"].items()
                 if isinstance(g, h5py.Group) and all(k in g for k in
                                                      ("points", "displacement", "zones",
                                                       "zone_grain", "zone_stress"))]
        if not snaps:
            return None
        snaps.sort(key=_snapshot_key)
        name, g = snaps[0]
        zone_grain = np.asarray(g["zone_grain"][()])
        if zone_grain.size == 0 or int(zone_grain.max()) != 1:
            return None  # not two grains
        zones = np.asarray(g["zones"][()], dtype=np.int64)
        reference = np.asarray(g["points"][()]) - np.asarray(g["displacement"][()])
        grain_of_point = np.full(len(reference), -1)
        grain_of_point[zones.reshape(-1)] = np.repeat(zone_grain, 4)
        plane = _face_plane(reference, grain_of_point)
        if plane is None:
            return None
        centre, normal, u, v = plane
        # The zones of grain 0 with a face on the plane, and that face's three vertices.
        dist = np.abs((reference - centre) @ normal)
        tol = 1e-6 * np.ptp(reference, axis=0).max()
        on = dist[zones] < tol
        pick = (zone_grain == 0) & (on.sum(axis=1) == 3)
        tris = np.array([z[o] for z, o in zip(zones[pick], on[pick])])
        uv = np.stack([(reference - centre) @ u, (reference - centre) @ v], axis=1)
        frames = []
        for name, g in snaps:
            s = np.asarray(g["zone_stress"][()])[pick]  # xx, yy, zz, xy, yz, zx
            sigma = np.stack([s[:, [0, 3, 5]], s[:, [3, 1, 4]], s[:, [5, 4, 2]]], axis=1)
            traction = sigma @ normal
            sn = traction @ normal
            tau = np.linalg.norm(traction - np.outer(sn, normal), axis=1)
            frames.append((name, _attr(g, "label"), float(g.attrs.get("cycle", 0)), sn, tau))
        c = f["cracks"]
        cracks = {k: np.asarray(c[k][()]).reshape(-1)
                  for k in ("x", "y", "z", "cycle", "real_time", "area", "mode") if k in c}
    xyz = np.stack([cracks.get(k, np.zeros(0)) for k in ("x", "y", "z")], axis=1)
    cracks["u"] = (xyz - centre) @ u
    cracks["v"] = (xyz - centre) @ v
    return {"uv": uv, "tris": tris, "frames": frames, "cracks": cracks}


def plot_face(run, summary, out_dir, written):
    """The shared face of a two-block test (the paper's Fig. 9): the normal stress on it at each
    snapshot, and where and when its sub-contacts broke."""
    face = _read_face(run.path)
    if face is None:
        return
    from matplotlib.collections import EllipseCollection
    from matplotlib.tri import Triangulation

    uv, tris = face["uv"] * 1e3, face["tris"]
    # One panel per distinct state: snapshots taken at the same cycle show the same stresses.
    # The stress that loads the face: its normal stress in tension, its shear stress in shear.
    shear = re.search(r"^\s*loading\s*=\s*[\"']shear[\"']", run.scene_text, re.MULTILINE)
    frames = []
    for name, label, cycle, sn, tau in face["frames"]:
        value = tau if shear else sn
        if frames and frames[-1][2] == cycle:
            frames[-1] = (frames[-1][0] + " = " + name, frames[-1][1], cycle, value)
        else:
            frames.append((name, label, cycle, value))
    frames = frames[:4]
    ncol = max(len(frames), 3)  # the second row: order, front in cycles, front in real time
    fig, axes = plt.subplots(2, ncol, figsize=(4.2 * ncol, 7.8), layout="constrained",
                             squeeze=False)
    tri = Triangulation(uv[:, 0], uv[:, 1], tris) if len(tris) else None
    top = max(float(np.nanmax(sn)) for _, _, _, sn in frames) / 1e6 if len(tris) else 1.0
    top = top if math.isfinite(top) and top > 0 else 1.0
    for ax, (name, label, cycle, sn) in zip(axes[0], frames):
        if tri is None:
            _note(ax, "no zone on the face")
            continue
        pc = ax.tripcolor(tri, facecolors=sn / 1e6, cmap="viridis" if shear else "RdYlBu_r",
                          vmin=0 if shear else -top, vmax=top)
        ax.set_aspect("equal")
        ax.set_title(f"{name}\n(cycle {cycle:,.0f})", fontsize=9)
        ax.set_xlabel("u (mm)")
        ax.set_ylabel("v (mm)")
        ax.grid(False)
    for ax in axes[0][len(frames):]:
        ax.axis("off")
    fig.colorbar(pc, ax=axes[0].tolist(), shrink=0.85,
                 label="shear stress on the face (MPa)" if shear
                 else "normal stress on the face (MPa, tension positive)")
    # Where and when the sub-contacts broke.
    tf = _number(summary, "time_to_failure_s")
    cr = face["cracks"]
    a, b, g = axes[1][0], axes[1][1], axes[1][2]
    for ax in axes[1][3:]:
        ax.axis("off")
    n = len(cr.get("cycle", []))
    # The shares are of the whole face (a two-grain specimen's sub-contacts are all on it), not
    # of the sub-contacts that broke.
    face_n = _number(summary, "sub_contacts")
    face_n = int(face_n) if math.isfinite(face_n) and face_n >= n else n
    if n == 0:
        _note(a, "no sub-contact broke")
        _note(b, "no sub-contact broke")
        _note(g, "no sub-contact broke")
    else:
        cycle = cr["cycle"].astype(np.float64)
        pre = cycle == 0  # the pre-existing crack, of zero strength from the start
        times = np.unique(cr["real_time"][~pre]) if (~pre).any() else np.zeros(0)
        start = cycle[~pre].min() if (~pre).any() else 0.0
        r = np.sqrt(cr.get("area", np.full(n, 1e-8)) / math.pi) * 1e3 * 1.6
        if tri is not None:
            a.triplot(tri, color="0.85", lw=0.3)
        if pre.any():
            a.add_collection(EllipseCollection(r[pre], r[pre], 0, units="xy", facecolors="0.45",
                                               offsets=np.stack([cr["u"][pre], cr["v"][pre]], 1) * 1e3,
                                               transOffset=a.transData, label="pre-existing crack"))
        if (~pre).any():
            ec = EllipseCollection(r[~pre], r[~pre], 0, units="xy", cmap="viridis",
                                   offsets=np.stack([cr["u"][~pre], cr["v"][~pre]], 1) * 1e3,
                                   transOffset=a.transData)
            ec.set_array(cycle[~pre] - start)
            a.add_collection(ec)
            fig.colorbar(ec, ax=a, shrink=0.85, label="cycles after the first breakage")
        a.autoscale_view()
        a.set_aspect("equal")
        a.set_xlabel("u (mm)")
        a.set_ylabel("v (mm)")
        a.grid(False)
        steps = len(times)
        when = (f"at real time {times[0]:.4g} s" if steps == 1 else
                f"in {steps} creep steps, {times[0]:.4g} to {times[-1]:.4g} s" if steps else "")
        a.set_title(f"breakage order: {int((~pre).sum())} sub-contacts\n{when}"
                    + (", pre-crack grey" if pre.any() else ""), fontsize=9)
        # The front: the broken share of the face and its distance from the pre-crack against
        # the cycles of the failing relaxation.
        order = np.argsort(cycle[~pre], kind="stable")
        c = cycle[~pre][order] - start
        b.plot(c, (pre.sum() + np.arange(1, len(c) + 1)) / face_n, color="k", lw=1.5,
               label="broken share of the face")
        b.set_xlabel(f"cycles after the first breakage (cycle {start:,.0f})")
        b.set_ylabel("broken share of the sub-contacts")
        b.set_ylim(0, 1.05)
        if pre.any():
            p = np.stack([cr["u"][pre], cr["v"][pre]], 1)
            q = np.stack([cr["u"][~pre], cr["v"][~pre]], 1)[order]
            d = np.min(np.linalg.norm(q[:, None, :] - p[None, :, :], axis=2), axis=1) * 1e3
            b2 = b.twinx()
            b2.plot(c, np.maximum.accumulate(d), color="tab:red", lw=1.2,
                    label="front: farthest break from the pre-crack")
            b2.set_ylabel("distance from the pre-crack (mm)", color="tab:red")
            h1, l1 = b.get_legend_handles_labels()
            h2, l2 = b2.get_legend_handles_labels()
            b.legend(h1 + h2, l1 + l2, loc="lower right", fontsize=8)
        b.set_title("the crack front against mechanical cycles", fontsize=9)
        # The front against real time (the paper's Fig. 9 reads it so): the broken share of the
        # face when each sub-contact broke, and the real times at which 10 % and 90 % of its
        # intact sub-contacts had broken, as the run measured them (monitor::crack_front).
        rt = np.sort(cr["real_time"][~pre])
        share = (pre.sum() + np.arange(1, len(rt) + 1)) / face_n
        g.step(rt, share, where="post", color="k", lw=1.5, label="broken share of the face")
        for key in ("front_10_percent_s", "front_90_percent_s"):
            t = _number(summary, key)
            if math.isfinite(t):
                g.axvline(t, color="0.5", lw=0.8, ls=":")
        spread = _number(summary, "front_spread")
        spread = (f": 10-90 % of the intact face over {spread:.2f} t_f"
                  if math.isfinite(spread) else "")
        g.set_xlabel("real time (s)")
        g.set_ylabel("broken share of the sub-contacts")
        g.set_ylim(0, 1.05)
        g.set_title("the crack front against real time" + spread, fontsize=9)
    tf = _number(summary, "time_to_failure_s")
    head = "the shared face"
    if summary.get("failed") and math.isfinite(tf):
        head += f": failed after {tf:.4g} s"
    fig.suptitle(_title(run, head))
    _save(fig, out_dir, "face.png", written)


def main(argv=None):
    p = argparse.ArgumentParser(description="Plot the results.h5 of a gbm run folder.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="run folder holding results.h5")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="folder for the PNG files (default: RUN_DIR)")
    args = p.parse_args(argv)
    try:
        run = load_run(args.run_dir)
    except ResultsError as e:
        print(f"plot_results: error: {e}", file=sys.stderr)
        return 2
    out = args.out or args.run_dir
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        print(f"plot_results: error: cannot create output folder {out}: {e}", file=sys.stderr)
        return 2

    written = []
    if run.protocol == "ucs":
        plot_stress_strain(run, out, written)
        plot_fracture(run, _summary(args.run_dir), out, written)
    elif run.protocol == "brazilian":
        plot_load_displacement(run, out, written)
    elif run.protocol == "creep":
        plot_creep(run, _summary(args.run_dir), out, written)
        plot_face(run, _summary(args.run_dir), out, written)
    else:
        print(f"plot_results: warning: protocol \"{run.protocol}\" unknown; "
              "plotting the raw series", file=sys.stderr)
        plot_series_generic(run, out, written)
    plot_cracks(run, out, written)
    plot_specimen(run, out, written)
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    with np.errstate(invalid="ignore", divide="ignore"):
        sys.exit(main())
