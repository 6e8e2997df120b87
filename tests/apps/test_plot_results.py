#!/usr/bin/python3
"""Standalone test of apps/plot_results.py.

Run from the repository root (needs Debian's Python with numpy, h5py and matplotlib):
    /usr/bin/python3 tests/apps/test_plot_results.py [--keep DIR]

Builds synthetic results.h5 files that follow the layout in io/results.hpp (a UCS run with a clear
peak and growing cracks, a Brazilian run, a UCS run interrupted after 2 records with no cracks and
no snapshots, a creep run of 200 steps and one of a single step), runs the script on each and checks the PNG files it writes; checks that a missing
run folder and a wrong format give exit code 2. With --keep DIR the run folders (and their PNGs)
are written under DIR and kept; otherwise a temporary folder is used and removed. Exits non-zero
on failure.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.normpath(os.path.join(HERE, "..", "..", "apps", "plot_results.py"))
PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

UCS_COLUMNS = [
    ("cycle", ""), ("time", "s"), ("platen_displacement", "m"), ("axial_strain", ""),
    ("lateral_strain", ""), ("volumetric_strain", ""), ("axial_stress", "Pa"),
    ("platen_stress", "Pa"), ("platen_strain", ""), ("cracks_tensile", ""), ("cracks_shear", ""),
    ("max_ratio", ""),
]
BRAZILIAN_COLUMNS = [
    ("cycle", ""), ("time", "s"), ("platen_displacement", "m"), ("load", "N"),
    ("tensile_stress", "Pa"), ("cracks_tensile", ""), ("cracks_shear", ""), ("max_ratio", ""),
]

CREEP_COLUMNS = [
    ("phase", ""), ("step", ""), ("cycle", ""), ("time", "s"), ("real_time", "s"), ("dt", "s"),
    ("axial_strain", ""), ("lateral_strain", ""), ("volumetric_strain", ""),
    ("axial_stress", "Pa"), ("platen_stress", "Pa"), ("platen_strain", ""),
    ("broken_fraction", ""), ("cracks_tensile", ""), ("cracks_shear", ""),
    ("axial_strain_rate", "1/s"), ("lateral_strain_rate", "1/s"), ("max_ratio", ""),
    ("step_cycles", ""), ("forced", ""), ("step_work", ""), ("active_fraction", ""),
]

SCENE = """# synthetic scene for tests
[scene]
name = "{name}"

[specimen]
shape = "{shape}"
diameter = "50 mm"
height = "{height}"
"""


# ------------------------------------------------------------------------ synthetic results.h5


def _s(text, fixed):
    """A string attribute: fixed-length bytes (as the C++ writer stores it) or variable str."""
    return np.bytes_(text.encode()) if fixed else text


def write_results(path, protocol, columns, series, cracks=None, snapshots=(), scene="",
                  fixed_strings=True, fmt="gbm-results-1"):
    """Writes results.h5 as specified in io/results.hpp."""
    n = len(series[columns[0][0]])
    with h5py.File(path, "w") as f:
        f.attrs["scene"] = _s(scene, fixed_strings)
        f.attrs["build"] = _s("gbm test-build", fixed_strings)
        f.attrs["protocol"] = _s(protocol, fixed_strings)
        f.attrs["format"] = _s(fmt, fixed_strings)
        g = f.create_group("series")
        g.attrs["order"] = _s(",".join(c for c, _ in columns), fixed_strings)
        for name, unit in columns:
            d = g.create_dataset(name, data=np.asarray(series[name], dtype=np.float64),
                                 maxshape=(None,), chunks=(max(1, min(n, 256)),))
            d.attrs["unit"] = _s(unit, fixed_strings)
        c = f.create_group("cracks")
        cracks = cracks or {}
        m = len(cracks.get("mode", []))
        spec = [("sub_contact", np.uint32, ""), ("cycle", np.int64, ""), ("time", np.float64, "s"),
                ("mode", np.uint8, ""), ("x", np.float64, "m"), ("y", np.float64, "m"),
                ("z", np.float64, "m"), ("nx", np.float64, ""), ("ny", np.float64, ""),
                ("nz", np.float64, ""), ("area", np.float64, "m2"),
                ("axial_strain", np.float64, "")]
        for name, dtype, unit in spec:
            data = np.asarray(cracks.get(name, np.zeros(m)), dtype=dtype)
            d = c.create_dataset(name, data=data, maxshape=(None,), chunks=(1024,))
            d.attrs["unit"] = _s(unit, fixed_strings)
        if snapshots is not None:
            sg = f.create_group("snapshots")
            for snap in snapshots:
                h = sg.create_group(snap["name"])
                h.attrs["cycle"] = np.int64(snap["cycle"])
                h.attrs["time"] = np.float64(snap["time"])
                h.attrs["label"] = _s(snap["label"], fixed_strings)
                pts = np.asarray(snap["points"], dtype=np.float64)
                z = 0
                data = {
                    "points": (pts, "m"), "displacement": (np.zeros_like(pts), "m"),
                    "zones": (np.zeros((z, 4), np.uint32), ""),
                    "zone_grain": (np.zeros(z, np.uint32), ""),
                    "zone_stress": (np.zeros((z, 6)), "Pa"),
                    "crack_vertices": (np.zeros((0, 3)), "m"),
                    "crack_mode": (np.zeros(0, np.uint8), ""),
                    "crack_time": (np.zeros(0), "s"),
                }
                for name, (a, unit) in data.items():
                    d = h.create_dataset(name, data=a)
                    d.attrs["unit"] = _s(unit, fixed_strings)


def cylinder_points(rng, n, radius, height, axis=2, centre=(0.0, 0.0, 0.0)):
    """Grid-point-like cloud filling a cylinder (a third of it on the surface)."""
    ns = n // 3
    r = np.concatenate([radius * np.sqrt(rng.random(n - ns)), np.full(ns, radius)])
    t = rng.random(n) * 2 * np.pi
    h = rng.random(n) * height
    a, b = r * np.cos(t), r * np.sin(t)
    others = [d for d in range(3) if d != axis]
    p = np.zeros((n, 3))
    p[:, others[0]], p[:, others[1]], p[:, axis] = a, b, h
    return p + np.asarray(centre)


def creep_run(rng, steps, load=20, tf=2.0e5):
    """A creep record: a load-up to 40 MPa, then `steps` event steps of a decelerating, then
    accelerating strain (primary, secondary, tertiary) up to failure at tf."""
    n = load + steps
    phase = np.concatenate([np.zeros(load), np.ones(steps)])
    t_hold = tf * (1 - (1 - np.linspace(0, 1, steps + 1)[1:]) ** 1.5) if steps else np.zeros(0)
    real = np.concatenate([np.zeros(load), t_hold])
    dt = np.concatenate([np.zeros(load), np.diff(np.concatenate([[0.0], t_hold]))])
    e0 = 3.4e-3
    x = t_hold / tf
    creep = 1.5e-5 * (1 - np.exp(-x / 0.05)) + 2e-5 * x + 4e-5 * x ** 12
    ea = np.concatenate([np.linspace(0.0, e0, load), e0 + creep])
    el = -0.26 * ea - np.concatenate([np.zeros(load), 2.5 * creep])
    stress = np.concatenate([np.linspace(0.0, 40e6, load), np.full(steps, 40e6)])
    cracks = np.concatenate([np.linspace(0, 2e4, load), 2e4 + 1.5e4 * (creep / creep.max())
                             if steps else np.zeros(0)])
    series = {
        "phase": phase, "step": np.concatenate([np.zeros(load), np.arange(1, steps + 1)]),
        "cycle": np.arange(n) * 100.0, "time": np.arange(n) * 100.0, "real_time": real, "dt": dt,
        "axial_strain": ea, "lateral_strain": el, "volumetric_strain": ea + 2 * el,
        "axial_stress": stress * 0.997, "platen_stress": stress + rng.normal(0, 2e3, n),
        "platen_strain": ea * 1.02, "broken_fraction": cracks / 1.5e5,
        "cracks_tensile": np.floor(0.8 * cracks), "cracks_shear": np.floor(0.2 * cracks),
        "axial_strain_rate": np.zeros(n), "lateral_strain_rate": np.zeros(n),
        "max_ratio": np.full(n, 1e-4), "step_cycles": np.full(n, 100.0),
        "forced": np.concatenate([np.zeros(load), np.ones(steps)]),
        "step_work": np.full(n, 40.0), "active_fraction": np.full(n, 0.4),
    }
    summary = {"failed": True, "time_to_failure_s": tf, "target_stress_MPa": 40.0,
               "strain_at_load_up": e0, "lateral_strain_at_load_up": -0.26 * e0,
               "loading": "compression", "integrator": "event", "creep_steps": steps}
    return series, summary


def ucs_run(rng, n=300):
    eps_peak, eps_end, peak = 6e-3, 9e-3, 62e6
    e = np.linspace(0.0, eps_end, n)
    pre = 1 - (1 - e / eps_peak) ** 2
    post = 0.15 + 0.85 * np.exp(-((e - eps_peak) / 1.1e-3) ** 2)
    stress = peak * np.where(e <= eps_peak, pre, post)
    lat = -0.22 * e - 1.8 * np.maximum(0.0, e - 0.5 * eps_peak) ** 2 / eps_peak
    vol = e + 2 * lat
    s = e / eps_end
    tens = np.floor(2400 * s ** 3.5)
    shear = np.floor(700 * s ** 5)
    cycle = np.arange(n) * 200.0
    series = {
        "cycle": cycle, "time": cycle * 2e-7, "platen_displacement": e * 0.1,
        "axial_strain": e, "lateral_strain": lat, "volumetric_strain": vol,
        "axial_stress": stress, "platen_stress": stress * 1.03 + rng.normal(0, 0.3e6, n),
        "platen_strain": e * 1.04, "cracks_tensile": tens, "cracks_shear": shear,
        "max_ratio": np.abs(rng.normal(1e-3, 3e-4, n)),
    }
    # a few NaN values, as a diverging record might write
    series["axial_stress"][40] = np.nan
    series["lateral_strain"][41] = np.nan
    series["max_ratio"][5] = np.nan

    nt, ns = int(tens[-1]), int(shear[-1])
    m = nt + ns
    mode = np.concatenate([np.full(nt, 1), np.full(ns, 2)]).astype(np.uint8)
    # cracks concentrated around an inclined band through the cylinder, the rest scattered
    r = 0.025 * np.sqrt(rng.random(m))
    t = rng.random(m) * 2 * np.pi
    x, y = r * np.cos(t), r * np.sin(t)
    band = rng.random(m) < 0.7
    z = np.where(band, 0.05 + 1.2 * x + rng.normal(0, 0.006, m), rng.random(m) * 0.1)
    z = np.clip(z, 0.0, 0.1)
    order = rng.permutation(m)
    cr = {
        "sub_contact": np.arange(m), "cycle": np.sort(rng.integers(0, int(cycle[-1]), m)),
        "mode": mode[order], "x": x, "y": y, "z": z,
        "nx": np.zeros(m), "ny": np.zeros(m), "nz": np.ones(m), "area": np.full(m, 1e-7),
        "axial_strain": np.sort(rng.random(m)) * eps_end,
    }
    cr["time"] = cr["cycle"] * 2e-7
    snaps = [
        {"name": "initial", "cycle": 0, "time": 0.0, "label": "initial",
         "points": cylinder_points(rng, 3000, 0.025, 0.1)},
        {"name": "final", "cycle": int(cycle[-1]), "time": float(cycle[-1] * 2e-7),
         "label": "end of test", "points": cylinder_points(rng, 12000, 0.025, 0.1)},
    ]
    return series, cr, snaps


def brazilian_run(rng, n=200):
    diameter, thickness = 0.05, 0.025
    d_peak, d_end, p_peak = 0.3e-3, 0.38e-3, 15.5e3
    d = np.linspace(0.0, d_end, n)
    pre = 1 - (1 - d / d_peak) ** 2
    post = 0.08 + 0.92 * np.exp(-((d - d_peak) / 0.02e-3) ** 2)
    load = p_peak * np.where(d <= d_peak, pre, post)
    s = d / d_end
    tens = np.floor(900 * s ** 6)
    shear = np.floor(120 * s ** 8)
    cycle = np.arange(n) * 500.0
    series = {
        "cycle": cycle, "time": cycle * 2e-7, "platen_displacement": d, "load": load,
        "tensile_stress": 2 * load / (np.pi * diameter * thickness),
        "cracks_tensile": tens, "cracks_shear": shear,
        "max_ratio": np.abs(rng.normal(1e-3, 3e-4, n)),
    }
    nt, ns = int(tens[-1]), int(shear[-1])
    m = nt + ns
    mode = np.concatenate([np.full(nt, 1), np.full(ns, 2)]).astype(np.uint8)
    # disc axis along y; load along z; the splitting crack near x = 0
    zc = np.where(mode == 1, rng.uniform(-0.022, 0.022, m),
                  rng.choice([-1.0, 1.0], m) * rng.uniform(0.017, 0.0245, m))
    xc = np.where(mode == 1, rng.normal(0.0, 0.0015, m), rng.normal(0.0, 0.003, m))
    yc = rng.uniform(0.0, thickness, m)
    cr = {"sub_contact": np.arange(m), "cycle": np.sort(rng.integers(0, int(cycle[-1]), m)),
          "mode": mode, "x": xc, "y": yc, "z": zc, "nx": np.ones(m), "ny": np.zeros(m),
          "nz": np.zeros(m), "area": np.full(m, 1e-7), "axial_strain": np.zeros(m)}
    cr["time"] = cr["cycle"] * 2e-7
    snaps = [{"name": "final", "cycle": int(cycle[-1]), "time": float(cycle[-1] * 2e-7),
              "label": "end of test",
              "points": cylinder_points(rng, 8000, diameter / 2, thickness, axis=1)}]
    return series, cr, snaps


def interrupted_run():
    series = {
        "cycle": np.array([0.0, 200.0]), "time": np.array([0.0, 4e-5]),
        "platen_displacement": np.array([0.0, 1e-6]), "axial_strain": np.array([0.0, 1e-5]),
        "lateral_strain": np.array([0.0, -2.2e-6]),
        "volumetric_strain": np.array([0.0, 5.6e-6]), "axial_stress": np.array([0.0, 0.27e6]),
        "platen_stress": np.array([0.0, 0.28e6]), "platen_strain": np.array([0.0, 1.04e-5]),
        "cracks_tensile": np.zeros(2), "cracks_shear": np.zeros(2),
        "max_ratio": np.array([np.nan, 2e-3]),
    }
    return series


# ------------------------------------------------------------------------------------ checks


FAILURES = []


def check(cond, message):
    if not cond:
        FAILURES.append(message)
        print("FAIL:", message)


def run_script(*args):
    return subprocess.run([PYTHON, SCRIPT, *args], capture_output=True, text=True, timeout=120)


def check_pngs(label, out_dir, names, proc):
    check(proc.returncode == 0,
          f"{label}: exit code {proc.returncode}, stderr:\n{proc.stderr.strip()}")
    printed = [line.strip() for line in proc.stdout.splitlines() if line.strip()]
    for name in names:
        path = os.path.join(out_dir, name)
        if not os.path.isfile(path):
            check(False, f"{label}: {name} not written")
            continue
        check(any(os.path.abspath(p) == os.path.abspath(path) for p in printed),
              f"{label}: {path} not printed (stdout: {printed})")
        with open(path, "rb") as fh:
            head = fh.read(8)
        check(head == PNG_SIGNATURE, f"{label}: {name} is not a PNG (starts {head!r})")
        size = os.path.getsize(path)
        check(size > 10_000, f"{label}: {name} is only {size} bytes")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--keep", metavar="DIR", help="write the run folders under DIR and keep them")
    args = ap.parse_args()
    start = time.time()
    if args.keep:
        root = os.path.abspath(args.keep)
        os.makedirs(root, exist_ok=True)
    else:
        root = tempfile.mkdtemp(prefix="gbm_plot_test_")
    rng = np.random.default_rng(42)
    ucs_png = ["stress_strain.png", "cracks.png", "specimen.png", "fracture.png"]
    bra_png = ["load_displacement.png", "cracks.png", "specimen.png"]
    try:
        # 1. UCS with a peak, growing cracks, NaN values and two snapshots (fixed-length strings)
        d = os.path.join(root, "ucs")
        os.makedirs(d, exist_ok=True)
        series, cracks, snaps = ucs_run(rng)
        write_results(os.path.join(d, "results.h5"), "ucs", UCS_COLUMNS, series, cracks, snaps,
                      scene=SCENE.format(name="synthetic-sandstone", shape="cylinder",
                                         height="100 mm"))
        # A summary with the localisation keys, so that fracture.png draws its band.
        with open(os.path.join(d, "summary.json"), "w", encoding="utf-8") as fh:
            json.dump({"localisation_band_mm": 8.0, "localisation_post_peak_share": 0.3,
                       "localisation_even_share": 0.16, "localisation_index": 1.9,
                       "localisation_band_angle_to_axis_deg": 30.0,
                       "localisation_band_normal_x": 0.866, "localisation_band_normal_y": 0.0,
                       "localisation_band_normal_z": 0.5, "localisation_band_offset_mm": 1.0}, fh)
        check_pngs("ucs", d, ucs_png, run_script(d))

        # 2. Brazilian disc, output into another folder via --out (variable-length strings)
        d = os.path.join(root, "brazilian")
        out = os.path.join(root, "brazilian_plots")
        os.makedirs(d, exist_ok=True)
        series, cracks, snaps = brazilian_run(rng)
        write_results(os.path.join(d, "results.h5"), "brazilian", BRAZILIAN_COLUMNS, series,
                      cracks, snaps, fixed_strings=False,
                      scene=SCENE.format(name="synthetic-disc", shape="cylinder",
                                         height="25 mm"))
        check_pngs("brazilian", out, bra_png, run_script(d, "--out", out))

        # 3. UCS interrupted after 2 records: no cracks, no snapshots group
        d = os.path.join(root, "interrupted")
        os.makedirs(d, exist_ok=True)
        write_results(os.path.join(d, "results.h5"), "ucs", UCS_COLUMNS, interrupted_run(),
                      cracks=None, snapshots=None, scene="")
        check_pngs("interrupted", d, ucs_png, run_script(d))

        # 4. creep: a curve of 200 steps draws four panels; one step (a face that fails at once)
        #    draws one note instead of empty axes
        for label, steps, loading in (("creep", 200, "compression"), ("creep_one_step", 1,
                                                                         "tension")):
            d = os.path.join(root, label)
            os.makedirs(d, exist_ok=True)
            series, summary = creep_run(rng, steps)
            summary["loading"] = loading
            write_results(os.path.join(d, "results.h5"), "creep", CREEP_COLUMNS, series,
                          snapshots=None, scene="")
            with open(os.path.join(d, "summary.json"), "w", encoding="utf-8") as fh:
                json.dump(summary, fh)
            check_pngs(label, d, ["creep.png"], run_script(d))
        # The one-step figure is one small panel, the curve's four large ones.
        small = os.path.getsize(os.path.join(root, "creep_one_step", "creep.png"))
        large = os.path.getsize(os.path.join(root, "creep", "creep.png"))
        check(small < large / 2, f"creep one step: {small} bytes against the curve's {large}")

        # 5. a missing run folder, and a folder without results.h5: exit code 2
        for label, path in (("missing folder", os.path.join(root, "does_not_exist")),
                            ("no results.h5", os.path.join(root, "empty"))):
            if label == "no results.h5":
                os.makedirs(path, exist_ok=True)
            p = run_script(path)
            check(p.returncode == 2, f"{label}: exit code {p.returncode}, expected 2")
            check("results" in p.stderr, f"{label}: unclear message: {p.stderr.strip()!r}")

        # 6. a wrong format attribute: exit code 2
        d = os.path.join(root, "wrong_format")
        os.makedirs(d, exist_ok=True)
        write_results(os.path.join(d, "results.h5"), "ucs", UCS_COLUMNS, interrupted_run(),
                      fmt="gbm-geometry-1")
        p = run_script(d)
        check(p.returncode == 2, f"wrong format: exit code {p.returncode}, expected 2")
        check("gbm-results-1" in p.stderr, f"wrong format: unclear message: {p.stderr.strip()!r}")
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)

    elapsed = time.time() - start
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed ({elapsed:.1f} s)")
        return 1
    print(f"all checks passed ({elapsed:.1f} s)" + (f"; output kept in {root}" if args.keep else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
