# SPDX-License-Identifier: BSD-3-Clause
"""Slab domain decomposition, driven in one process (issue 13, docs/decomposition.md).

`DomainSet` splits a scene into slabs along one axis (the longest by default) and runs one solver per slab:
each holds the fluid it owns, halo copies (kind 2) of the fluid of other slabs within a halo width of its own
slab, and the walls. Every step it recomputes the owners (particles migrate with their ids), rebuilds the
halos, moves the cuts to the fluid's quantiles every `rebalance_every` steps (load balance by particle count),
then runs the step in pieces: before each of the three derivative passes the halos take their owners' current
state, and the time step is the smallest of all domains'. With the grid's deterministic order (each cell by id)
the result is bitwise the undivided run's (tests/python/test_domains.py).

This is the algorithm with a copy for transport: the MPI driver sends the same particle sets between ranks
(mpi4py) instead. Not yet supported here: density filters (they need global statistics), inlets and outlets,
the vorticity viscosity's per-particle alpha, gauges and output (gather `state()` and write it).
"""

from __future__ import annotations

import math

import numpy as np

from . import _core
from .errors import InputError
from .runner import check_backend
from .scene import Scene, initial_arrays

FLUID, WALL, HALO = 0, 1, 2


class DomainSet:
    """`n` slab domains of `scene` on one backend; `state()` gathers all particles in id order."""

    def __init__(self, scene: Scene, n: int, backend: str = "omp", precision: str = "double", axis: int | None = None,
                 rebalance_every: int = 10):
        if n < 1:
            raise InputError(f"DomainSet: the number of domains must be at least 1 (got {n})")
        if scene.density_filter != "none":
            raise InputError("DomainSet: density filters need statistics over all domains, not supported yet: run "
                             "with density_treatment=none or delta")
        if scene.viscosity == "vorticity" or getattr(scene, "inlets", None) or getattr(scene, "outlets", None):
            raise InputError("DomainSet: the vorticity viscosity, inlets and outlets are not supported yet")
        check_backend(backend, precision)
        self.scene, self.n, self.dim = scene, int(n), scene.dim
        extent = np.asarray(scene.hi, float) - np.asarray(scene.lo, float)
        self.axis = int(np.argmax(extent)) if axis is None else int(axis)
        # one kernel support plus what a particle can move in a step (far below dx/2): a particle that enters
        # another domain's support during the step is already its halo
        self.halo_width = 2.0 * scene.h + 0.5 * scene.dx
        self.rebalance_every = max(1, int(rebalance_every))
        pos, vel, rho, kind = initial_arrays(scene)
        ids = np.arange(len(pos), dtype=np.uint64)
        wall = kind == WALL
        self._walls = {"pos": pos[wall], "vel": vel[wall], "rho": rho[wall], "id": ids[wall]}
        self._fluid = {"pos": pos[~wall], "vel": vel[~wall], "rho": rho[~wall], "id": ids[~wall]}
        self.solvers = []
        for _ in range(self.n):
            solver = _core.make_solver(scene.solver_config(backend, precision))
            self.solvers.append(solver)
        self.cuts = self._balanced_cuts(self._fluid["pos"][:, self.axis])
        self.steps = 0
        self.time = 0.0
        self.migrated = 0  # fluid particles that changed domain, over the run

    # ---- decomposition ------------------------------------------------------------------------------------
    def _balanced_cuts(self, x: np.ndarray) -> np.ndarray:
        """n - 1 cuts at the fluid's quantiles (equal counts), kept at least a halo width apart."""
        if self.n == 1 or len(x) == 0:
            return np.zeros(0)
        cuts = np.quantile(x, np.arange(1, self.n) / self.n)
        for k in range(1, len(cuts)):
            cuts[k] = max(cuts[k], cuts[k - 1] + self.halo_width)
        return cuts

    def owners(self, x: np.ndarray) -> np.ndarray:
        return np.searchsorted(self.cuts, x, side="right")

    def _load(self, owner: np.ndarray) -> None:
        """Each domain gets its fluid, the halo copies it needs and the walls, in id order."""
        x = self._fluid["pos"][:, self.axis]
        edges = np.concatenate([[-np.inf], self.cuts, [np.inf]])
        for d, solver in enumerate(self.solvers):
            own = owner == d
            near = ~own & (x >= edges[d] - self.halo_width) & (x < edges[d + 1] + self.halo_width)
            take = own | near
            kind = np.concatenate([np.where(own[take], FLUID, HALO), np.full(len(self._walls["id"]), WALL)])
            parts = {k: np.concatenate([self._fluid[k][take], self._walls[k]]) for k in ("pos", "vel", "rho", "id")}
            order = np.argsort(parts["id"], kind="stable")
            solver.clear_particles()
            solver.add_particles(parts["pos"][order], parts["vel"][order], parts["rho"][order],
                                 kind[order].astype(np.uint8))
            solver.set_field("id", parts["id"][order])

    def _gather_fluid(self) -> None:
        """The owned fluid of every domain, in id order, as the next step's starting state."""
        parts = {k: [] for k in ("pos", "vel", "rho", "id")}
        for solver in self.solvers:
            kind = solver.field("kind", self.dim)
            own = kind == FLUID
            for k in ("pos", "vel", "rho"):
                parts[k].append(solver.field(k, self.dim)[own])
            parts["id"].append(solver.field("id", self.dim)[own])
        ids = np.concatenate(parts["id"])
        order = np.argsort(ids, kind="stable")
        if len(np.unique(ids)) != len(ids):
            raise RuntimeError("DomainSet: a fluid particle is owned by two domains")
        self._fluid = {k: np.concatenate(v)[order] for k, v in parts.items()}

    def _refresh_halos(self) -> None:
        """Every halo copy takes its owner's current position, velocity and density."""
        state = []
        for solver in self.solvers:
            f = {k: solver.field(k, self.dim) for k in ("pos", "vel", "rho", "id", "kind")}
            state.append(f)
        own_ids = np.concatenate([f["id"][f["kind"] == FLUID] for f in state])
        own = {k: np.concatenate([f[k][f["kind"] == FLUID] for f in state]) for k in ("pos", "vel", "rho")}
        order = np.argsort(own_ids)
        sorted_ids = own_ids[order]
        for solver, f in zip(self.solvers, state):
            halo = np.flatnonzero(f["kind"] == HALO)
            if len(halo) == 0:
                continue
            at = np.searchsorted(sorted_ids, f["id"][halo])
            if np.any(at >= len(sorted_ids)) or np.any(sorted_ids[np.minimum(at, len(sorted_ids) - 1)] != f["id"][halo]):
                raise RuntimeError("DomainSet: a halo particle has no owner")
            src = order[at]
            for k in ("pos", "vel", "rho"):
                f[k][halo] = own[k][src]
                solver.set_field(k, f[k])

    # ---- stepping -----------------------------------------------------------------------------------------
    def step(self) -> None:
        x = self._fluid["pos"][:, self.axis]
        if self.steps % self.rebalance_every == 0:
            self.cuts = self._balanced_cuts(x)
        owner = self.owners(x)
        if self.steps > 0:
            self.migrated += int(np.sum(owner != self._owner))
        self._owner = owner
        self._load(owner)
        if not all(s.begin_step() for s in self.solvers):
            raise RuntimeError(f"DomainSet: a position is not finite at step {self.steps}")
        for stage in range(3):
            if stage > 0:
                self._refresh_halos()
            for s in self.solvers:
                s.derivative_pass()
            if stage == 0:
                dt = min(s.local_dt() for s in self.solvers)  # a domain without fluid has no limit but sound
                if not dt > 0 or not math.isfinite(dt):
                    raise RuntimeError(f"DomainSet: the run diverged at step {self.steps} (time step {dt})")
            for s in self.solvers:
                s.update_stage(stage, dt)
        for s in self.solvers:
            s.end_step(dt)
        self.time += dt
        self.steps += 1
        self._gather_fluid()

    def advance(self, t_target: float, max_steps: int) -> int:
        done = 0
        while self.time < t_target and done < max_steps:
            self.step()
            done += 1
        return done

    def counts(self) -> list[int]:
        """Fluid particles owned by each domain now."""
        owner = self.owners(self._fluid["pos"][:, self.axis])
        return [int(np.sum(owner == d)) for d in range(self.n)]

    def state(self) -> dict:
        """All particles in id order: the fluid (owned copies only) and the walls."""
        parts = {k: np.concatenate([self._fluid[k], self._walls[k]]) for k in ("pos", "vel", "rho", "id")}
        kind = np.concatenate([np.zeros(len(self._fluid["id"]), np.uint8), np.ones(len(self._walls["id"]), np.uint8)])
        order = np.argsort(parts["id"], kind="stable")
        out = {k: v[order] for k, v in parts.items()}
        out["kind"] = kind[order]
        return out
