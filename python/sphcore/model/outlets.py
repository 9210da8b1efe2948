# SPDX-License-Identifier: BSD-3-Clause
"""Outlets (issue 11): planes through which fluid leaves the run.

An outlet is an infinite plane, a point on it and a unit normal pointing out of the domain. At every binning
the solver removes each fluid particle beyond any outlet, (x - point) . normal > 0, and counts it in
particles_out (cpp/sphcore/outlets.hpp). Fluid that leaves the domain box anywhere else is removed too but
counted in particles_lost: in a well-posed scene that stays 0, and a growing particles_lost says water escapes
where the scene did not plan it (over a wall, through a gap). Wall particles are never removed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError

MAX_OUTLETS = 4  # cpp/sphcore/outlets.hpp max_outlets


@dataclass
class Outlet:
    point: np.ndarray  # (dim,) m, a point of the plane
    normal: np.ndarray  # (dim,) unit, out of the domain
    name: str = "outlet"

    def __post_init__(self) -> None:
        self.point = np.asarray(self.point, dtype=float)
        self.normal = np.asarray(self.normal, dtype=float)

    def beyond(self, x: np.ndarray) -> np.ndarray:
        return (np.atleast_2d(x) - self.point) @ self.normal > 0

    def check(self, scene) -> None:
        d = scene.dim
        if (
            self.point.shape != (d,)
            or self.normal.shape != (d,)
            or not np.all(np.isfinite(self.point))
            or not np.all(np.isfinite(self.normal))
            or abs(np.linalg.norm(self.normal) - 1) > 1e-9
        ):
            raise InputError(
                f"scene {scene.case}: {self.name}: point must be a point of {d} coordinates and normal a "
                f"unit vector out of the domain, got point {self.point}, normal {self.normal}"
            )
        if np.any(self.point < scene.lo) or np.any(self.point > scene.hi):
            raise InputError(
                f"scene {scene.case}: {self.name} at {self.point.tolist()} lies outside the domain box "
                f"(lo {scene.lo.tolist()}, hi {scene.hi.tolist()}): put the outlet plane inside it"
            )
        for axis in range(d):
            if scene.periodic[axis] and abs(self.normal[axis]) > 1e-12:
                raise InputError(
                    f"scene {scene.case}: {self.name}: its normal has a component along the periodic "
                    f"axis {'xyz'[axis]}; an outlet must be parallel to periodic axes"
                )
        n = int(np.count_nonzero(self.beyond(scene.fluid))) if len(scene.fluid) else 0
        if n:
            raise InputError(
                f"scene {scene.case}: {self.name}: {n} fluid particles start beyond it and would be "
                f"removed at the first step: move the plane downstream or check its normal (it points "
                f"out of the domain)"
            )

    def config_row(self) -> list[float]:
        return [float(v) for v in self.point] + [float(v) for v in self.normal]


def check_outlets(scene) -> None:
    if len(scene.outlets) > MAX_OUTLETS:
        raise InputError(f"scene {scene.case}: {len(scene.outlets)} outlets; at most {MAX_OUTLETS} are supported")
    for outlet in scene.outlets:
        outlet.check(scene)
