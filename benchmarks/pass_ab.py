# SPDX-License-Identifier: BSD-3-Clause
"""Derivative passes of one state under several solver settings, timed in turns (issue 23's prediction-and-
outcome records): one solver per variant, each run to the same time t0, then passes of each in turn, so a busy
machine slows every variant alike. Prints per variant the median ms per pass, fluid force passes/s, real pairs/s
and the candidates the pass visits per fluid particle (performance.candidate_count; the neighbours are counted on
the first variant's state and kept for the others of the same h, whose states differ only by rounding).

  python3 benchmarks/pass_ab.py --case spheric-2 --dx 0.02 --at 0.1 --passes 30 \\
      --variant clip_rows=true --variant clip_rows=false [--variant cells_per_support=3] [--set KEY=VALUE ...]
      [--backend cuda] [--precision float]

A variant is one or more KEY=VALUE separated by commas, applied on top of --set. The passes re-evaluate the
derivatives of the state at t0 (nothing is integrated), with the grid of the last step's binning."""

from __future__ import annotations

import argparse
import statistics

import numpy as np
from performance import candidate_count, card, pair_counts, wall_radius

from sphcore import load_scene, make_solver, parse_overrides


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="spheric-2")
    ap.add_argument("--dx", type=float, default=0.02)
    ap.add_argument("--at", type=float, default=0.1, help="simulated time of the state the passes evaluate")
    ap.add_argument("--passes", type=int, default=30)
    ap.add_argument("--variant", action="append", required=True, metavar="KEY=VALUE[,KEY=VALUE]")
    ap.add_argument("--backend", default="omp", choices=("omp", "cuda"))
    ap.add_argument("--precision", default="float", choices=("float", "double"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    base = dict(parse_overrides(args.set), dx=args.dx, t_end=args.at, output_interval=0.0)
    runs = []
    for variant in args.variant:
        scene = load_scene(args.case, dict(base, **parse_overrides(variant.split(","))))
        solver = make_solver(scene, args.backend, args.precision)
        solver.advance(args.at)
        solver.set_profiling(True)  # each phase synchronised: the pass's time is its own
        config = scene.solver_config(args.backend, args.precision)
        pos, kind = solver.field("pos", 3), solver.field("kind", 3)
        fluid, support, cells = kind == 0, 2 * scene.h, config["cells_per_support"]
        if runs and scene.h == runs[0]["h"]:  # the same state to rounding: its neighbours, counted once
            neighbours = runs[0]["neighbours"]
            candidates = candidate_count(pos, fluid, support, cells, scene.lo, config["clip_rows"], wall_radius(config))
        else:
            neighbours, candidates = pair_counts(
                pos, fluid, support, cells, scene.lo, scene.hi, config["clip_rows"], wall_radius(config)
            )
        runs.append(
            {"variant": variant, "h": scene.h, "solver": solver, "neighbours": neighbours, "candidates": candidates,
             "fluid": int(np.count_nonzero(fluid)), "times": []}
        )  # fmt: skip
    for _ in range(args.passes):
        for run in runs:
            before = run["solver"].phase_times()["derivatives"]
            run["solver"].derivative_pass()
            run["times"].append(run["solver"].phase_times()["derivatives"] - before)
    print(
        f"{args.case}, dx = {args.dx:g} m, t = {args.at:g} s, {args.precision}, {args.backend} on {card(args.backend)}"
    )
    print(f"sets: {' '.join(args.set) or 'the case defaults'}; {args.passes} passes each, in turns")
    print(
        "| variant | fluid | ms per pass (median; min) | fluid force passes/s | real pairs/s | neighbours / fluid "
        "| candidates / fluid |"
    )
    print("|---|---|---|---|---|---|---|")
    for run in runs:
        med, n_fluid = statistics.median(run["times"]), run["fluid"]
        print(
            f"| {run['variant']} | {n_fluid} | {1e3 * med:.3f}; {1e3 * min(run['times']):.3f} | {n_fluid / med:.3g} "
            f"| {n_fluid * run['neighbours'] / med:.3g} | {run['neighbours']:.1f} | {run['candidates']:.1f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
