# SPDX-License-Identifier: BSD-3-Clause
"""The solver factory: one C++ solver for a scene, or the same interface over domains (domain_solver.py), with
the scene's particles or a checkpoint's; and host copies of its state."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .. import _core
from ..model.errors import InputError
from ..model.scene import Scene, initial_arrays
from . import effect_sets
from .backends import check_backend, check_memory
from .domain_solver import make_domain_solver


class Solver(Protocol):
    """What the runner drives (run/runner.py): a C++ solver (_core.Solver) or the same interface over domains
    (domain_solver.DomainSolver); tests/python/test_public_api.py checks both against this list."""

    time: float
    steps: int
    size: int
    kernel_name: str
    particles_out: int
    particles_lost: int
    energy_removed: float
    energy_fed: float
    force_passes: int

    def advance(self, t_target: float, max_steps: int = ...) -> int: ...
    def add_particles(self, pos, vel, rho, kind) -> None: ...
    def fluid_energy(self, pos, vel, rho) -> float: ...
    def field(self, name: str, dim: int) -> np.ndarray: ...
    def fields(self) -> list[dict]: ...
    def monitor(self) -> dict: ...
    def divergence(self) -> dict | None: ...
    def dt_stats(self) -> dict: ...
    def phase_times(self) -> dict: ...
    def memory(self) -> dict: ...
    def counters(self) -> dict: ...
    def restore_counters(self, counters: dict) -> None: ...
    def set_wall_normals(self, first: int, normals) -> None: ...
    def set_inflow_buffers(self, rows) -> None: ...
    def set_gauges(self, probes, sections, patches) -> None: ...
    def sample_gauges(self) -> dict: ...


def effect_fields(solver) -> tuple[str, ...]:
    """The per-particle fields the solver's effects added (alpha of the vorticity viscosity; Solver.fields(),
    cpp/sphcore/fields.hpp): snapshots and checkpoints write them beside the built-in ones."""
    return tuple(f["name"] for f in solver.fields() if f["effect"] and f["checkpointed"])


def make_solver(
    scene: Scene,
    backend: str = "omp",
    precision: str = "double",
    particles: dict | None = None,
    domains: int | None = None,
    mpi: bool = False,
    boxes: tuple[int, ...] | None = None,
) -> Solver:
    """The solver of the scene with its particles: the scene's initial ones, or `particles` (a checkpoint's
    fields: pos, vel, rho, kind, id, and the effects' fields the run has) in the order given. With `domains` (> 1) or
    `mpi`, the same interface over a slab decomposition (domain_solver.py): that many domains in this process,
    or one per MPI rank; `boxes` (e.g. (2, 2)) cuts boxes instead of slabs (layout.py)."""
    check_backend(backend, precision)
    effect_sets.ensure(scene.effect_set(), scene.effect_spec(), backend)  # built on demand when not compiled
    if mpi or boxes is not None or (domains is not None and int(domains) > 1):
        if any(outlet.held for outlet in scene.outlets):
            raise InputError(
                f"scene {scene.case}: outlets held at a level run on one domain only (their control reads the "
                f"whole section each step): run it without --domains/--mpi, or use a plain outlet"
            )
        if not mpi and backend == "omp":  # every domain in this process's memory: at least the undivided run's
            check_memory(scene, backend, precision)
        solver = make_domain_solver(scene, backend, precision, domains, mpi, particles, boxes)
        set_wall_normals(solver, scene)
        return solver
    check_memory(scene, backend, precision)
    solver = _core.make_solver(scene.solver_config(backend, precision))
    if particles is None:
        solver.add_particles(*initial_arrays(scene))
    else:
        f = particles
        solver.add_particles(f["pos"].astype(float), f["vel"].astype(float), f["rho"].astype(float), f["kind"])
        solver.set_field("id", f["id"])
        for name in effect_fields(solver):
            if name in f:
                solver.set_field(name, f[name].astype(float))
    set_wall_normals(solver, scene)
    levels = [outlet.level_row(scene) for outlet in scene.outlets if outlet.held]
    if levels:
        solver.set_level_outlets(levels)
    return solver


def set_wall_normals(solver, scene: Scene) -> None:
    """The wall surface the penetration monitor measures against (walls follow the fluid in id order)."""
    if len(scene.walls):
        solver.set_wall_normals(len(scene.fluid), scene.wall_normals_or_estimate())


def state_of(solver, dim: int, extra_fields: tuple = (), fields: tuple | None = None) -> dict:
    """Host copies of the fields (all of them, with effect fields such as alpha; or only `fields`, which a
    scene's host gauges name), the particle kinds, and the fluid subset of each as fluid_<name>."""
    names = ("pos", "vel", "rho", "pressure", "id", *extra_fields) if fields is None else fields
    kind = solver.field("kind", dim)
    data = {name: solver.field(name, dim) for name in names if name != "kind"}
    data["kind"] = kind
    fluid = kind == 0
    for name in ("pos", "rho", "vel", "pressure", "id"):
        if name in data:
            data[f"fluid_{name}"] = data[name][fluid]
    return data
