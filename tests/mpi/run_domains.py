# SPDX-License-Identifier: BSD-3-Clause
"""Run under mpirun (tests/python/test_mpi.py): the dam break on one domain per rank (sphcore.domains.MpiDomains)
against the undivided solver, which rank 0 also runs. Rank 0 prints one JSON line: the ranks, steps, fluid
particles owned by each rank, particles migrated, and whether ids, kinds, positions, velocities, densities and
the clock are bitwise equal. Exit status 0 when they are. With --out DIR: Domains.run writes its snapshot series
and checkpoint there, and rank 0 prints the run's summary."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np
from mpi4py import MPI

from sphcore.cases_loader import load_scene
from sphcore.domains import MpiDomains
from sphcore.runner import make_solver


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--treatment", default="none")
    ap.add_argument("--out", default="", help="run to t_end with snapshots into this folder instead (Domains.run)")
    ap.add_argument("--t-end", type=float, default=0.02)
    ap.add_argument("--backend", default="omp", choices=("omp", "cuda"), help="cuda: one GPU per rank, round robin")
    ap.add_argument("--precision", default="double", choices=("float", "double"))
    ap.add_argument("--dx", type=float, help="particle spacing (default: the case's)")
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    params = {"deterministic": True, "output_interval": 0.0, "density_treatment": args.treatment}
    if args.dx:
        params["dx"] = args.dx
    if args.out:
        params.update(t_end=args.t_end, output_interval=args.t_end / 4)
    domains = MpiDomains(load_scene("dam-break-2d", params), comm, args.backend, args.precision, rebalance_every=10)
    if args.out:
        summary = domains.run(args.out)
        if comm.Get_rank() == 0:
            print(json.dumps(summary), flush=True)
        return 0
    domains.advance(1e30, args.steps)
    state = domains.state()
    counts = domains.counts()
    migrated = comm.allreduce(domains.migrated)
    if comm.Get_rank() != 0:
        return 0
    scene = load_scene("dam-break-2d", params)
    solver = make_solver(scene, args.backend, args.precision)
    solver.advance(1e30, args.steps)
    ids = solver.field("id", scene.dim)
    order = np.argsort(ids)
    equal = {"id": bool(np.array_equal(state["id"], ids[order])),
             "kind": bool(np.array_equal(state["kind"], solver.field("kind", scene.dim)[order])),
             "time": domains.time == solver.time}
    for k in ("pos", "vel", "rho"):
        equal[k] = bool(np.array_equal(state[k], solver.field(k, scene.dim)[order]))
    print(json.dumps({"ranks": comm.Get_size(), "backend": args.backend, "precision": args.precision,
                      "steps": domains.steps, "counts": counts, "migrated": migrated, "n_fluid": len(scene.fluid),
                      "equal": equal}), flush=True)
    return 0 if all(equal.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
