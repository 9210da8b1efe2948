# SPDX-License-Identifier: BSD-3-Clause
"""Run under mpirun (tests/python/test_mpi.py): `sphcore run dam-break-2d --mpi` (one domain per rank, through the
runner like any run) into OUT/ranks, then rank 0 runs the undivided case into OUT/one and prints one JSON line:
the ranks, steps, fluid particles each rank holds at the end and particles migrated (run.json), and whether ids,
kinds, positions, velocities, densities (the checkpoints') and the clock are bitwise equal. Exit status 0 when
they are."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np
from mpi4py import MPI

from sphcore.apps.cli import main as sphcore_main


def checkpoint(folder: Path) -> dict:
    with h5py.File(folder / "checkpoint.h5") as f:
        order = np.argsort(f["fields"]["id"][()])
        return {k: f["fields"][k][()][order] for k in ("id", "kind", "pos", "vel", "rho")}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True, help="a folder for the two runs")
    ap.add_argument("--t-end", type=float, default=0.03)
    ap.add_argument("--treatment", default="none")
    ap.add_argument("--backend", default="omp", choices=("omp", "cuda"), help="cuda: one GPU per rank, round robin")
    ap.add_argument("--precision", default="double", choices=("float", "double"))
    ap.add_argument("--dx", type=float, help="particle spacing (default: the case's)")
    ap.add_argument("--output-interval", type=float, default=0.0)
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    out = Path(args.out)
    sets = [
        f"t_end={args.t_end}",
        "deterministic=true",
        f"output_interval={args.output_interval}",
        f"density_treatment={args.treatment}",
    ] + ([f"dx={args.dx}"] if args.dx else [])
    argv = ["dam-break-2d", "--backend", args.backend, "--precision", args.precision, "--quiet", "--overwrite"]
    argv += [x for s in sets for x in ("--set", s)]
    code = sphcore_main(["run", *argv, "--mpi", "--out", str(out / "ranks")])
    if comm.Get_rank() != 0:
        return code
    code = code or sphcore_main(["run", *argv, "--out", str(out / "one")])
    ranks, one = (json.loads((out / d / "run.json").read_text()) for d in ("ranks", "one"))
    a, b = checkpoint(out / "ranks"), checkpoint(out / "one")
    equal = {k: bool(np.array_equal(a[k], b[k])) for k in a}
    equal["time"] = ranks["t_end_s"] == one["t_end_s"] and ranks["steps"] == one["steps"]
    print(
        json.dumps(
            {
                "ranks": comm.Get_size(),
                "domains": ranks["domains"],
                "backend": args.backend,
                "precision": args.precision,
                "steps": ranks["steps"],
                "counts": ranks["domain_fluid_counts"],
                "migrated": ranks["migrated"],
                "n_fluid": ranks["n_fluid"],
                "equal": equal,
                "returncode": code,
            }
        ),
        flush=True,
    )
    return 0 if code == 0 and all(equal.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
