# SPDX-License-Identifier: BSD-3-Clause
"""The runner's side of a scene's inlets (model/inlets.py): the next insertion time, the insertion of due
layers at a step boundary, and the fluid balance kept in the checkpoint."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..model.inlets import Inlet, parse_hydrograph

__all__ = ["Inflow", "Inlet", "parse_hydrograph"]


class Inflow:
    """The runner's side of a scene's inlets: next insertion time, insertion, and the fluid balance."""

    def __init__(self, scene, solver):
        self.scene, self.solver = scene, solver
        # the run's own copies: the layers emitted are this run's state, not the scene's (a scene runs twice alike)
        self.inlets = [dataclasses.replace(inlet) for inlet in scene.inlets]
        self.particles_in = 0
        self.energy_in = 0.0  # J (J/m in 2D): what the new layers brought in (their kinetic, potential, internal)
        self.set_buffers()

    def set_buffers(self) -> None:
        rows = [v for inlet in self.inlets if inlet.buffer > 0 for v in inlet.buffer_row()]
        if rows:
            self.solver.set_inflow_buffers(rows)

    def __bool__(self) -> bool:
        return bool(self.inlets)

    def next_time(self) -> float:
        return min((inlet.next_time() for inlet in self.inlets), default=math.inf)

    def insert(self) -> int:
        t = float(self.solver.time)
        added = 0
        for inlet in self.inlets:
            pos, vel = inlet.emit(t)
            if len(pos):
                rho = (
                    np.full(len(pos), float(self.scene.params["rho0"]))
                    if inlet.density is None
                    else np.asarray(inlet.density(pos), dtype=float)
                )
                self.solver.add_particles(pos, vel, rho, np.zeros(len(pos), np.uint8))
                self.energy_in += float(self.solver.fluid_energy(pos, vel, rho))
                added += len(pos)
        self.particles_in += added
        if added:
            self.set_buffers()  # U of the newest layer (a hydrograph changes it)
        return added

    def state(self) -> dict:
        return {
            "particles_in": self.particles_in,
            "energy_in_J": self.energy_in,
            "layers": [inlet.layers for inlet in self.inlets],
        }

    def restore(self, state: dict) -> None:
        self.particles_in = int(state["particles_in"])
        self.energy_in = float(state.get("energy_in_J", 0.0))  # checkpoints from before the open energy budget
        for inlet, k in zip(self.inlets, state["layers"]):
            inlet.layers = int(k)
        self.set_buffers()
