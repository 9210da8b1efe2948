# SPDX-License-Identifier: BSD-3-Clause
"""What resolution costs and buys in a still tank (issue 5, docs/physics.md): run still-tank-3d (or another
tank) at dx = H/n for each n, and print the wall time next to the bulk pressure error against the nominal depth
and against the settled surface, the surface drop and the top speed.

Usage: python3 benchmarks/still_tank_resolution.py [--case still-tank-3d] [--n 12 18 24] [--backend omp]
       [--precision double] [--t-end 1.5] [--set alpha=0.1 ...]
Prints a markdown table (the errors are over rho0 g H, as in tests/python/test_hydrostatic.py)."""

from __future__ import annotations

import argparse
import platform
import tempfile

from sphcore import load_scene, parse_overrides, run_scene

DEPTH_M = {"still-tank-2d": 0.5, "still-tank-3d": 0.3, "wedge-tank-2d": 0.5}


def run_one(case: str, n: int, t_end: float, backend: str, precision: str, extra: dict) -> dict:
    dx = DEPTH_M[case] / n
    scene = load_scene(case, dict(extra, dx=dx, t_end=t_end, output_interval=0.0))
    with tempfile.TemporaryDirectory() as out:
        record = run_scene(scene, out, backend=backend, precision=precision, progress=False, checkpoints=False)
    v = record["validation"]
    return {
        "n": n,
        "dx": dx,
        "particles": record["n_fluid"] + record["n_wall"],
        "steps": record["steps"],
        "wall_s": record["wall_time_s"],
        "rate": record["particle_steps_per_s"],
        "bulk": v["max_error_bulk"],
        "bulk_vs_surface": v["max_error_bulk_vs_surface"],
        "wall_band": v["max_error_wall"],
        "drop": v["surface_drop_over_dx"],
        "speed": v["speed_max_over_sqrt_gH"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="still-tank-3d", choices=sorted(DEPTH_M))
    ap.add_argument("--n", nargs="+", type=int, default=[12, 18, 24], help="dx = H/n")
    ap.add_argument("--backend", default="omp")
    ap.add_argument("--precision", default="double")
    ap.add_argument("--t-end", type=float, default=1.5)
    ap.add_argument("--set", nargs="*", default=["alpha=0.1"], help="case parameters, key=value")
    args = ap.parse_args()
    extra = parse_overrides(args.set)
    print(
        f"# {args.case}: resolution against error ({args.backend}, {args.precision}, t_end {args.t_end} s, "
        f"{' '.join(args.set)}; {platform.node()})\n"
    )
    print(
        "| H/dx | particles | steps | wall s | particle-steps/s | bulk error | bulk vs settled surface "
        "| near-wall band | surface drop / dx | top speed / sqrt(gH) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in args.n:
        r = run_one(args.case, n, args.t_end, args.backend, args.precision, extra)
        print(
            f"| {r['n']} | {r['particles']} | {r['steps']} | {r['wall_s']:.1f} | {r['rate']:.3g} "
            f"| {100 * r['bulk']:.2f} % | {100 * r['bulk_vs_surface']:.2f} % | {100 * r['wall_band']:.2f} % "
            f"| {r['drop']:.3f} | {100 * r['speed']:.2f} % |",
            flush=True,
        )


if __name__ == "__main__":
    main()
