# SPDX-License-Identifier: BSD-3-Clause
"""Strong and weak scaling of the 3D dam break over MPI ranks (issue 13): one slab domain per rank (one GPU per
rank with --backend cuda).

    python3 benchmarks/scaling.py --ranks 1 2 4 8 --mode weak --fluid-per-rank 5e7 --backend cuda
    python3 benchmarks/scaling.py --ranks 1 2 4 --mode strong --fluid 1e6

Launches `mpirun -n R` for each rank count (this script in --worker mode), times --steps steps after two warm-up
steps, and prints a Markdown table: ranks, fluid and total particles, ms per step, particle-steps per second
(all particles, as DualSPHysics counts) and the efficiency against one rank (strong: t1 / (R tR); weak: t1 / tR).
The dam break's dx is chosen for the fluid count: 27,000 fluid particles at dx = 10 mm, N ~ dx^-3.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

DX0, N0 = 0.01, 27000  # dam-break-3d's default spacing and its fluid count


def dx_for(fluid: float) -> float:
    return DX0 * (N0 / float(fluid)) ** (1.0 / 3.0)


def worker(args) -> None:
    from mpi4py import MPI

    from sphcore import load_scene
    from sphcore.engine.domains import MpiDomains

    comm = MPI.COMM_WORLD
    scene = load_scene("dam-break-3d", {"dx": args.dx, "output_interval": 0.0})
    domains = MpiDomains(scene, comm, args.backend, args.precision)
    domains.advance(1e30, 2)
    comm.Barrier()
    t0 = time.perf_counter()
    domains.advance(1e30, args.steps)
    comm.Barrier()
    per_step = (time.perf_counter() - t0) / args.steps
    if comm.Get_rank() == 0:
        print(
            json.dumps(
                {
                    "ranks": comm.Get_size(),
                    "fluid": len(scene.fluid),
                    "total": len(scene.fluid) + len(scene.walls),
                    "s_per_step": per_step,
                }
            ),
            flush=True,
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2, 4])
    ap.add_argument("--mode", choices=("strong", "weak"), default="strong")
    ap.add_argument("--fluid", type=float, default=1e5, help="strong: fluid particles in all")
    ap.add_argument("--fluid-per-rank", type=float, default=1e5, help="weak: fluid particles per rank")
    ap.add_argument("--backend", default="omp", choices=("omp", "cuda"))
    ap.add_argument("--precision", default="float", choices=("float", "double"))
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--dx", type=float, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args)
        return
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        sys.exit("scaling.py needs Open MPI's mpirun and mpi4py")
    rows = []
    for r in args.ranks:
        fluid = args.fluid if args.mode == "strong" else args.fluid_per_rank * r
        cmd = [mpirun, "--oversubscribe", "-n", str(r)]
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            cmd.append("--allow-run-as-root")
        cmd += [
            sys.executable,
            __file__,
            "--worker",
            "--dx",
            repr(dx_for(fluid)),
            "--backend",
            args.backend,
            "--precision",
            args.precision,
            "--steps",
            str(args.steps),
        ]
        done = subprocess.run(cmd, capture_output=True, text=True)
        lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
        if done.returncode != 0 or not lines:
            sys.exit(f"{' '.join(cmd)} failed:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
        rows.append(json.loads(lines[-1]))
    t1 = rows[0]["s_per_step"] if rows[0]["ranks"] == 1 else None
    print(f"{args.mode} scaling, dam-break-3d, {args.backend}/{args.precision}, {args.steps} steps after 2\n")
    print("| ranks | N fluid | N total | ms/step | particle-steps/s | efficiency |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        r, t = row["ranks"], row["s_per_step"]
        eff = "" if t1 is None else f"{(t1 / (r * t) if args.mode == 'strong' else t1 / t) * 100:.0f} %"
        print(f"| {r} | {row['fluid']} | {row['total']} | {t * 1e3:.1f} | {row['total'] / t:.3g} | {eff} |")


if __name__ == "__main__":
    main()
