# SPDX-License-Identifier: BSD-3-Clause
"""Outlets (issue 11): planes through which fluid leaves the run.

An outlet is an infinite plane, a point on it and a unit normal pointing out of the domain. At every binning
the solver removes each fluid particle beyond any outlet, (x - point) . normal > 0, and counts it in
particles_out (cpp/sphcore/outlets.hpp). Fluid that leaves the domain box anywhere else is removed too but
counted in particles_lost: in a well-posed scene that stays 0, and a growing particles_lost says water escapes
where the scene did not plan it (over a wall, through a gap). Wall particles are never removed.

An outlet held at a level (`level=`: a constant, or a table of (t, level) pairs, piecewise linear; m in the
vertical coordinate) keeps the water surface at its section at that level (a tailgate, a downstream reservoir):
the zone of length `zone` (default 2h + dx) beyond the plane carries its fluid along the normal at a gate
velocity U set at every step, and the plane at the zone's end removes it (counted as particles_out). U is the
mean velocity through the section plus gain sqrt(g / depth) x (measured level - imposed level), at least 0 (the
water is held back) and at most the mean velocity plus 2 sqrt(g depth) (so a supercritical flow arriving faster
than 2 sqrt(g depth) still leaves); the level is measured from the fluid in a slab of width
`slab` (default 4h, at least 4 dx) upstream of the plane: its volume over the slab's plan area above the bed
(cpp/sphcore/outlets.hpp). `bed` (the section's bed elevation) and, in 3D, `width` (the section's width) default
to the initial fluid's in the slab.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core
from .errors import InputError

MAX_OUTLETS = 4  # cpp/sphcore/outlets.hpp max_outlets
MAX_LEVEL_OUTLETS = 4  # cpp/sphcore/outlets.hpp max_level_outlets


@dataclass
class Outlet:
    point: np.ndarray  # (dim,) m, a point of the plane
    normal: np.ndarray  # (dim,) unit, out of the domain
    name: str = "outlet"
    level: float | list | None = None  # m (vertical coordinate), or [(t, level), ...]: an outlet held at a level
    zone: float | None = None  # m, the carried zone beyond the plane (None: 2h + dx)
    slab: float | None = None  # m, where the level is measured, upstream of the plane (None: max(4h, 4 dx))
    gain: float | None = None  # of the gate law (see the module's docstring; None: C++'s default, 1)
    bed: float | None = None  # m, the section's bed elevation (None: the initial fluid's in the slab)
    width: float | None = None  # m, the section's width in 3D (None: the initial fluid's in the slab)

    def __post_init__(self) -> None:
        self.point = np.asarray(self.point, dtype=float)
        self.normal = np.asarray(self.normal, dtype=float)

    @property
    def held(self) -> bool:
        return self.level is not None

    def table(self) -> list[tuple[float, float]]:
        """The imposed level as (t, level) pairs."""
        if np.ndim(self.level) == 0:
            return [(0.0, float(self.level))]
        return [(float(t), float(z)) for t, z in self.level]

    def zone_length(self, scene) -> float:
        return float(self.zone) if self.zone is not None else _core.level_outlet_defaults(scene.h, scene.dx)["zone"]

    def slab_width(self, scene) -> float:
        return float(self.slab) if self.slab is not None else _core.level_outlet_defaults(scene.h, scene.dx)["slab"]

    def gain_value(self) -> float:
        return float(self.gain) if self.gain is not None else _core.level_outlet_defaults(1.0, 1.0)["gain"]

    def removal_point(self, scene) -> np.ndarray:
        """Where fluid is removed: the plane itself, or for a level outlet the end of its zone."""
        return self.point + (self.zone_length(scene) if self.held else 0.0) * self.normal

    def beyond(self, x: np.ndarray, scene=None) -> np.ndarray:
        point = self.point if scene is None else self.removal_point(scene)
        return (np.atleast_2d(x) - point) @ self.normal > 0

    def section(self, scene) -> tuple[float, float]:
        """(bed, width) of a level outlet's section: as given, or the initial fluid's in the slab (bottom of the
        lowest particle; the lateral extent plus dx in 3D; width 0 in 2D)."""
        axis = int(np.argmax(np.abs(scene.gravity)))
        s = (scene.fluid - self.point) @ self.normal if len(scene.fluid) else np.zeros(0)
        slab = scene.fluid[(s < 0) & (s > -self.slab_width(scene))]
        if (self.bed is None or (scene.dim == 3 and self.width is None)) and len(slab) == 0:
            raise InputError(
                f"scene {scene.case}: {self.name}: no fluid in the slab upstream of the level outlet at t = 0 to "
                f"find the section's bed{' and width' if scene.dim == 3 else ''}: give Outlet(bed=...)"
                f"{' and width=...' if scene.dim == 3 else ''}"
            )
        up = -np.sign(scene.gravity[axis])
        bed = float(self.bed) if self.bed is not None else float(up * (up * slab[:, axis]).min() - up * 0.5 * scene.dx)
        width = 0.0
        if scene.dim == 3:
            lateral = [a for a in range(3) if a != axis and abs(self.normal[a]) < 0.5][0]
            width = float(self.width) if self.width is not None else float(np.ptp(slab[:, lateral]) + scene.dx)
        return bed, width

    def level_row(self, scene) -> list[float]:
        """The solver's row of a level outlet (Solver.set_level_outlets)."""
        bed, width = self.section(scene)
        row = [float(v) for v in self.point] + [float(v) for v in self.normal]
        row += [self.zone_length(scene), self.slab_width(scene), bed, width, self.gain_value()]
        return row + [v for pair in self.table() for v in pair]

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
        if self.held:
            self.check_level(scene)
        n = int(np.count_nonzero(self.beyond(scene.fluid, scene))) if len(scene.fluid) else 0
        if n:
            raise InputError(
                f"scene {scene.case}: {self.name}: {n} fluid particles start beyond it and would be "
                f"removed at the first step: move the plane downstream or check its normal (it points "
                f"out of the domain)"
            )

    def check_level(self, scene) -> None:
        where = f"scene {scene.case}: {self.name} (held at a level)"
        try:
            table = self.table()
        except (TypeError, ValueError):
            raise InputError(
                f"{where}: level must be a number or a list of (t, level) pairs, got {self.level}"
            ) from None
        if not table or not all(np.isfinite(v) for pair in table for v in pair):
            raise InputError(f"{where}: level must be finite numbers, got {self.level}")
        if any(b[0] <= a[0] for a, b in zip(table, table[1:])):
            raise InputError(f"{where}: the level table's times must increase, got {[t for t, _ in table]}")
        g = scene.gravity / max(np.linalg.norm(scene.gravity), 1e-300)
        if abs(float(self.normal @ g)) > 1e-9:
            raise InputError(
                f"{where}: its normal {self.normal.tolist()} must be horizontal (perpendicular to gravity)"
            )
        for name, value in (("zone", self.zone), ("slab", self.slab), ("width", self.width)):
            if value is not None and not (np.isfinite(value) and value > 0):
                raise InputError(f"{where}: {name} must be a positive length, got {value}")
        if not (np.isfinite(self.gain_value()) and self.gain_value() >= 0):
            raise InputError(f"{where}: gain must be >= 0, got {self.gain}")
        end = self.removal_point(scene)
        if np.any(end < scene.lo) or np.any(end > scene.hi):
            raise InputError(
                f"{where}: its zone ends at {end.tolist()}, outside the domain box (lo {scene.lo.tolist()}, hi "
                f"{scene.hi.tolist()}): enlarge the box beyond the outlet by {self.zone_length(scene):g} m"
            )
        bed, _ = self.section(scene)
        axis = int(np.argmax(np.abs(scene.gravity)))
        up = -np.sign(scene.gravity[axis])
        for _, z in table:
            if up * (z - bed) <= 0:
                raise InputError(f"{where}: the level {z:g} m is not above the section's bed at {bed:g} m")

    def config_row(self, scene) -> list[float]:
        """The solver's outlet plane: where fluid is removed."""
        return [float(v) for v in self.removal_point(scene)] + [float(v) for v in self.normal]


def check_outlets(scene) -> None:
    if len(scene.outlets) > MAX_OUTLETS:
        raise InputError(f"scene {scene.case}: {len(scene.outlets)} outlets; at most {MAX_OUTLETS} are supported")
    if sum(outlet.held for outlet in scene.outlets) > MAX_LEVEL_OUTLETS:
        raise InputError(f"scene {scene.case}: at most {MAX_LEVEL_OUTLETS} outlets held at a level are supported")
    for outlet in scene.outlets:
        outlet.check(scene)
