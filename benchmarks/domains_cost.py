# SPDX-License-Identifier: BSD-3-Clause
"""What splitting a run into slab domains in one process costs, and whether it changes the result (issue 13).

    python3 benchmarks/domains_cost.py [--case dam-break-3d] [--backend cuda] [--steps 100] [--domains 1 2 4] [--dx 0.004]

Runs the case for --steps steps undivided and on each number of domains (DomainSet, deterministic binning),
prints a Markdown table: wall time per step, the ratio to the undivided run, the fluid particles migrated and
whether positions, velocities and densities are bitwise the undivided run's."""

from __future__ import annotations

import argparse
import time

import numpy as np

from sphcore import load_scene, make_solver
from sphcore.engine.domains import DomainSet


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="dam-break-3d")
    ap.add_argument("--backend", default="omp", choices=("omp", "cuda"))
    ap.add_argument("--precision", default="double", choices=("float", "double"))
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--domains", type=int, nargs="+", default=[2, 4])
    ap.add_argument("--dx", type=float, help="particle spacing (m); the case's default when not given")
    args = ap.parse_args()
    params = {"deterministic": True, "output_interval": 0.0}
    if args.dx:
        params["dx"] = args.dx
    scene = load_scene(args.case, params)
    solver = make_solver(scene, args.backend, args.precision)
    solver.advance(1e30, 2)  # warm-up: first binning, allocations
    t0 = time.perf_counter()
    solver.advance(1e30, args.steps)
    whole_s = (time.perf_counter() - t0) / args.steps
    order = np.argsort(solver.field("id", scene.dim))
    whole = {k: solver.field(k, scene.dim)[order] for k in ("pos", "vel", "rho")}
    n = len(scene.fluid) + len(scene.walls)
    print(
        f"{args.case}: {len(scene.fluid)} fluid + {len(scene.walls)} wall particles, {args.backend}/{args.precision}, "
        f"{args.steps} steps after 2\n"
    )
    print("| domains | ms/step | relative to undivided | particle-steps/s | migrated | bitwise the undivided run |")
    print("|---|---|---|---|---|---|")
    print(f"| 1 (undivided solver) | {whole_s * 1e3:.2f} | 1.00 | {n / whole_s:.3g} | - | - |")
    for count in args.domains:
        domains = DomainSet(load_scene(args.case, params), count, args.backend, args.precision)
        domains.advance(1e30, 2)
        t0 = time.perf_counter()
        domains.advance(1e30, args.steps)
        per = (time.perf_counter() - t0) / args.steps
        state = domains.state()
        equal = all(np.array_equal(state[k], whole[k]) for k in whole)
        print(
            f"| {count} | {per * 1e3:.2f} | {per / whole_s:.2f} | {n / per:.3g} | {domains.migrated} | "
            f"{'yes' if equal else 'no'} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
