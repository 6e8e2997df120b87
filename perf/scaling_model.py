#!/usr/bin/python3
"""A model of one distributed cycle's time on N ranks (docs/scaling.md), from measured numbers:

- the decomposition of a specimen over N ranks (`gbm-perf partition`): the largest rank's grid
  points, its ghost points, the bytes it receives per cycle and its neighbours;
- the measured cycle of one rank at one thread, as nanoseconds per grid point and cycle
  (`gbm-perf cycle`: its 1-thread cycles/s and the specimen's grid points);
- a network: a message latency alpha (s) and a bandwidth beta (bytes/s).

    t(N) = t_point * P_max(N) + 2 * n_max(N) * alpha + R_max(N) / beta + 2 * alpha * log2(N)

The compute term is the largest rank's grid points at the single rank's rate; the halo is a
forward and a reverse exchange with each neighbour (one message each way per neighbour), the
bytes received by the busiest rank; the last term is the reductions of every cycle (the platen
forces, the unbalanced-force ratio) as an allreduce of a few numbers. Weak scaling keeps the
grains per rank: its halo comes from the surface law fitted to the measured decompositions,
ghosts = a * P^b, and its neighbours from their plateau.

    /usr/bin/python3 perf/scaling_model.py PARTITION.json [PARTITION.json ...] \
        --ns-per-point 85.8 [--alpha 1.5e-6] [--beta 12.5e9] [--weak-grains 5300]

prints Markdown tables: for each decomposition measured, the strong scaling of its specimen;
then the weak scaling to 1,024 ranks.
"""

import argparse
import json
import math
import sys


def cycle_time(row, ns_per_point, alpha, beta):
    """The modelled cycle (s) of a decomposition row, and its parts."""
    n = row["ranks"]
    compute = ns_per_point * 1e-9 * row["max_rank_grid_points"]
    halo = 2 * row["max_neighbours"] * alpha + row["max_rank_bytes_received_per_cycle"] / beta
    reduce = 2 * alpha * math.log2(n) if n > 1 else 0.0
    return compute + halo + reduce, compute, halo + reduce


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
    p.add_argument("--weak-grains", type=int, default=5300, help="grains per rank, weak scaling")
    a = p.parse_args(argv)
    everything = []
    points_per_grain = []
    for path in a.partitions:
        d = json.load(open(path))
        rows = d["decompositions"]
        everything += rows
        points_per_grain.append(d["grid_points"] / d["grains"])
        one = a.ns_per_point * 1e-9 * d["grid_points"]
        print(f"\nStrong scaling, {d['grains']:,} grains ({d['grid_points']:,} grid points; "
              f"1 rank: {one * 1e3:.3g} ms per cycle):\n")
        print("| ranks | grid points, largest rank | ghosts, largest rank | received per cycle (kB) "
              "| neighbours | compute (us) | halo + reductions (us) | cycle (us) | speed-up | "
              "efficiency |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            t, c, h = cycle_time(r, a.ns_per_point, a.alpha, a.beta)
            s = one / t
            print(f"| {r['ranks']} | {r['max_rank_grid_points']:,} | {r['max_rank_ghost_points']:,} "
                  f"| {r['max_rank_bytes_received_per_cycle'] / 1e3:.1f} | {r['max_neighbours']} "
                  f"| {c * 1e6:.1f} | {h * 1e6:.1f} | {t * 1e6:.1f} | {s:.1f} "
                  f"| {s / r['ranks']:.2f} |")
    # Weak scaling: the grains per rank held, the halo from the surface law.
    big = [r for r in everything if r["ranks"] >= 8]
    k, b = surface_fit(big)
    neighbours = max(r["max_neighbours"] for r in big)
    points = a.weak_grains * sum(points_per_grain) / len(points_per_grain)
    ghosts = k * points ** b
    print(f"\nWeak scaling, {a.weak_grains:,} grains ({points:,.0f} grid points) per rank; "
          f"ghosts = {k:.3g} P^{b:.3f} (fitted to {len(big)} decompositions of 8 ranks or more), "
          f"{ghosts:,.0f} per rank; neighbours {neighbours} at most:\n")
    print("| ranks | grains | cycle (ms) | halo + reductions (us) | efficiency |")
    print("|---|---|---|---|---|")
    one = a.ns_per_point * 1e-9 * points
    for n in (1, 2, 4, 8, 16, 64, 256, 1024):
        nb = 0 if n == 1 else min(n - 1, neighbours)
        g = 0 if n == 1 else ghosts
        halo = 2 * nb * a.alpha + g * 72 / a.beta + (2 * a.alpha * math.log2(n) if n > 1 else 0)
        t = one + halo
        print(f"| {n} | {n * a.weak_grains:,} | {t * 1e3:.3f} | {halo * 1e6:.1f} | {one / t:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
