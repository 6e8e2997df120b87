#!/usr/bin/python3
"""perf/scaling_model.py's model of a distributed cycle, on numbers worked by hand: the compute
term is the largest rank's grid points at the measured rate, the halo one message each way per
neighbour plus the bytes received, the agreement a latency per doubling and 80 bytes a rank, the
gathers of the measures and of the state amortised over their cycles, the rank-local cycle
without them; the surface law's fit recovers an exact power law."""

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
t, compute, comm, gathers, local = sm.cycle_time(row, ns_per_point=100.0, alpha=1e-6, beta=1e9)
close("compute: 1,000 points at 100 ns", compute, 1e-4)
close("halo and agreement: 2 x 3 messages, 72 kB at 1 GB/s, log2(4) latencies, 4 x 80 bytes",
      comm, 6e-6 + 72e-6 + 2e-6 + 320e-9)
close("no model: no gathers", gathers, 0.0)
close("cycle", t, compute + comm)
close("rank-local: compute, halo and 2 log2(4) latencies", local, 1e-4 + 78e-6 + 4e-6)
model = {"grid_points": 4000, "zones": 6000, "sub_contacts": 5000}
close("the state's bytes", sm.state_bytes(4000, 6000, 5000), 8 * (76000 + 36000 + 65000))
_, _, _, g, _ = sm.cycle_time(row, 100.0, 1e-6, 1e9, model, measure_every=10, cycles_per_call=100)
close("gathers: measures of 4,000 points 1 cycle in 10, the state 1 in 100, 3/4 received", g,
      (2e-6 + 40 * 4000 * 0.75 / 1e9) / 10 + (2e-6 + 8 * 177000 * 0.75 / 1e9) / 100)
one = dict(row, ranks=1, max_neighbours=0, max_rank_bytes_received_per_cycle=0)
close("one rank: no communication", sm.cycle_time(one, 100.0, 1e-6, 1e9, model)[2], 0.0)
close("one rank: no gathers", sm.cycle_time(one, 100.0, 1e-6, 1e9, model)[3], 0.0)
rows = [dict(row, max_rank_grid_points=p, max_rank_ghost_points=3.0 * p ** (2 / 3))
        for p in (1e3, 1e4, 1e5)]
a, b = sm.surface_fit(rows)
close("surface law: the factor", a, 3.0, 1e-9)
close("surface law: the exponent", b, 2 / 3, 1e-9)

if failures:
    print("\n".join(failures))
    sys.exit(1)
print("scaling_model.py: every check passed")
