#!/usr/bin/python3
"""A model of one distributed cycle's time on N ranks (docs/scaling.md), from measured numbers:

- the decomposition of a specimen over N ranks (`gbm-perf partition`, or `gbm-perf ranks
  --decompose`): the largest rank's grid points, its ghost points, the bytes it receives per
  cycle and its neighbours, and the model's grid points, zones and sub-contacts;
- the measured cycle of one rank at one thread, as nanoseconds per grid point and cycle
  (`gbm-perf ranks` or `gbm-perf cycle` at 1 thread: its cycles/s and the grid points);
- a network: a message latency alpha (s) and a bandwidth beta (bytes/s).

The cycle as built (Solver::distribute: every rank holds the whole model, cycles its share and
gathers the rest):

    t(N) = t_point P_max                                  compute, the largest rank's points
         + 2 n_max alpha + R_max / beta                   halo: forward and reverse exchange
         + alpha log2 N + 80 N / beta                     agreement: 10 doubles from each rank
         + (alpha log2 N + 40 P (N-1)/N / beta) / m       measures of every grid point, 1 in m
         + (alpha log2 N + S (N-1)/N / beta) / c          the whole state, once per c cycles

with P the model's grid points, S = 8 (19 P + 6 Z + 13 C) bytes its state (Z zones, C
sub-contacts), m the cycles per measuring cycle and c the cycles per cycle() call. The last
three terms grow with the whole model, not a rank's share: they are what a rank-local model with
reductions of a few numbers per rank would remove,

    t_local(N) = t_point P_max + 2 n_max alpha + R_max / beta + 2 alpha log2 N,

which is printed beside it. Weak scaling keeps the grains per rank: its halo comes from the
surface law fitted to the measured decompositions, ghosts = a * P^b, and its neighbours from
their plateau.

    /usr/bin/python3 perf/scaling_model.py PARTITION.json [PARTITION.json ...] \
        --ns-per-point 67.2 [--alpha 1.5e-6] [--beta 12.5e9] [--measure-every 10] \
        [--cycles-per-call 100] [--weak-grains 5300]

prints Markdown tables: for each decomposition measured, the strong scaling of its specimen;
then the weak scaling to 1,024 ranks.
"""

import argparse
import json
import math
import sys

AGREEMENT_BYTES = 80  # 10 doubles from every rank, every cycle
MEASURE_BYTES = 40  # 5 doubles per grid point on a measuring cycle


def state_bytes(points, zones, contacts):
    """The bytes of the state a distributed solver gathers (distributed.cpp, synchronise)."""
    return 8 * (19 * points + 6 * zones + 13 * contacts)


def cycle_time(row, ns_per_point, alpha, beta, model=None, measure_every=10, cycles_per_call=100):
    """The modelled cycle (s) of a decomposition row: (as built, compute, halo and agreement,
    gathers, rank-local). Without `model` (grid_points, zones, sub_contacts) the gathers are 0."""
    n = row["ranks"]
    compute = ns_per_point * 1e-9 * row["max_rank_grid_points"]
    halo = 2 * row["max_neighbours"] * alpha + row["max_rank_bytes_received_per_cycle"] / beta
    latency = alpha * math.log2(n) if n > 1 else 0.0
    agree = latency + AGREEMENT_BYTES * n / beta if n > 1 else 0.0
    gathers = 0.0
    if model is not None and n > 1:
        share = (n - 1) / n
        p = model["grid_points"]
        s = state_bytes(p, model["zones"], model["sub_contacts"])
        gathers = (latency + MEASURE_BYTES * p * share / beta) / measure_every
        gathers += (latency + s * share / beta) / cycles_per_call
    local = compute + halo + 2 * latency
    return compute + halo + agree + gathers, compute, halo + agree, gathers, local


def surface_fit(rows):
    """ghosts = a * points^b over the decompositions (least squares in logs)."""
    xs = [math.log(r["max_rank_grid_points"]) for r in rows if r["max_rank_ghost_points"] > 0]
    ys = [math.log(r["max_rank_ghost_points"]) for r in rows if r["max_rank_ghost_points"] > 0]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return math.exp(my - b * mx), b


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("partitions", nargs="+")
    p.add_argument("--ns-per-point", type=float, required=True,
                   help="measured 1-thread cycle, ns per grid point")
    p.add_argument("--alpha", type=float, default=1.5e-6, help="message latency (s)")
    p.add_argument("--beta", type=float, default=12.5e9, help="bandwidth (bytes/s)")
    p.add_argument("--measure-every", type=int, default=10, help="cycles per measuring cycle")
    p.add_argument("--cycles-per-call", type=int, default=100,
                   help="cycles per cycle() call, each ending in the state's gathering")
    p.add_argument("--weak-grains", type=int, default=5300, help="grains per rank, weak scaling")
    a = p.parse_args(argv)
    everything = []
    per_grain = []
    for path in a.partitions:
        d = json.load(open(path))
        rows = d["decompositions"]
        everything += rows
        per_grain.append((d["grid_points"] / d["grains"], d["zones"] / d["grains"],
                          d["sub_contacts"] / d["grains"]))
        one = a.ns_per_point * 1e-9 * d["grid_points"]
        print(f"\nStrong scaling, {d['grains']:,} grains ({d['grid_points']:,} grid points; "
              f"1 rank: {one * 1e3:.3g} ms per cycle):\n")
        print("| ranks | grid points, largest rank | ghosts, largest rank | received per cycle (kB) "
              "| neighbours | compute (us) | halo + agreement (us) | gathers (us) | cycle as built "
              "(us) | efficiency as built | rank-local cycle (us) | efficiency rank-local |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            t, c, h, g, local = cycle_time(r, a.ns_per_point, a.alpha, a.beta, d,
                                           a.measure_every, a.cycles_per_call)
            print(f"| {r['ranks']} | {r['max_rank_grid_points']:,} | {r['max_rank_ghost_points']:,} "
                  f"| {r['max_rank_bytes_received_per_cycle'] / 1e3:.1f} | {r['max_neighbours']} "
                  f"| {c * 1e6:.1f} | {h * 1e6:.1f} | {g * 1e6:.1f} | {t * 1e6:.1f} "
                  f"| {one / t / r['ranks']:.2f} | {local * 1e6:.1f} "
                  f"| {one / local / r['ranks']:.2f} |")
    # Weak scaling: the grains per rank held, the halo from the surface law.
    big = [r for r in everything if r["ranks"] >= 8]
    k, b = surface_fit(big)
    neighbours = max(r["max_neighbours"] for r in big)
    ppg = sum(x[0] for x in per_grain) / len(per_grain)
    zpg = sum(x[1] for x in per_grain) / len(per_grain)
    cpg = sum(x[2] for x in per_grain) / len(per_grain)
    points = a.weak_grains * ppg
    ghosts = k * points ** b
    print(f"\nWeak scaling, {a.weak_grains:,} grains ({points:,.0f} grid points) per rank; "
          f"ghosts = {k:.3g} P^{b:.3f} (fitted to {len(big)} decompositions of 8 ranks or more), "
          f"{ghosts:,.0f} per rank; neighbours {neighbours} at most:\n")
    print("| ranks | grains | cycle as built (ms) | efficiency as built | rank-local cycle (ms) "
          "| efficiency rank-local |")
    print("|---|---|---|---|---|---|")
    one = a.ns_per_point * 1e-9 * points
    for n in (1, 2, 4, 8, 16, 64, 256, 1024):
        # Each ghost is read forward (48 bytes); about as many cut sub-contacts send 24 back.
        row = {"ranks": n, "max_rank_grid_points": points,
               "max_neighbours": 0 if n == 1 else min(n - 1, neighbours),
               "max_rank_bytes_received_per_cycle": 0 if n == 1 else ghosts * 72}
        model = {"grid_points": n * points, "zones": n * a.weak_grains * zpg,
                 "sub_contacts": n * a.weak_grains * cpg}
        t, _, _, _, local = cycle_time(row, a.ns_per_point, a.alpha, a.beta, model,
                                       a.measure_every, a.cycles_per_call)
        print(f"| {n} | {n * a.weak_grains:,} | {t * 1e3:.3f} | {one / t:.3f} "
              f"| {local * 1e3:.3f} | {one / local:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
