#!/usr/bin/python3
"""perf/scaling_model.py's model of a distributed cycle, on numbers worked by hand: the compute
term is the largest rank's grid points at the measured rate, the halo one message each way per
neighbour plus the bytes received, the reductions 2 alpha log2 N; the surface law's fit recovers
an exact power law."""

import importlib.util
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location(
    "scaling_model", os.path.join(HERE, "..", "..", "perf", "scaling_model.py"))
sm = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sm)

failures = []


def close(what, got, want, tol=1e-12):
    if abs(got - want) > tol * max(1.0, abs(want)):
        failures.append(f"{what}: got {got}, want {want}")


row = {"ranks": 4, "max_rank_grid_points": 1000, "max_neighbours": 3,
       "max_rank_bytes_received_per_cycle": 72000, "max_rank_ghost_points": 1000}
t, compute, comm = sm.cycle_time(row, ns_per_point=100.0, alpha=1e-6, beta=1e9)
close("compute: 1,000 points at 100 ns", compute, 1e-4)
close("halo and reductions: 2 x 3 messages, 72 kB at 1 GB/s, 2 x log2(4) latencies", comm,
      6e-6 + 72e-6 + 4e-6)
close("cycle", t, compute + comm)
one = dict(row, ranks=1, max_neighbours=0, max_rank_bytes_received_per_cycle=0)
close("one rank: no communication", sm.cycle_time(one, 100.0, 1e-6, 1e9)[2], 0.0)
rows = [dict(row, max_rank_grid_points=p, max_rank_ghost_points=3.0 * p ** (2 / 3))
        for p in (1e3, 1e4, 1e5)]
a, b = sm.surface_fit(rows)
close("surface law: the factor", a, 3.0, 1e-9)
close("surface law: the exponent", b, 2 / 3, 1e-9)

if failures:
    print("\n".join(failures))
    sys.exit(1)
print("scaling_model.py: every check passed")
