# SPDX-License-Identifier: BSD-3-Clause
"""Gauges computed on the device during a run (issue 12, docs/gauges.md): velocity and pressure at points,
free-surface levels at points and along lines, discharge through sections, force on wall patches.

Each gauge is declared with a name (letters, digits, '-', '_'); the runner samples them all every
`gauge_interval` through one `Solver.sample_gauges()` call (cpp/sphcore/gauges.hpp), which returns only the
values, and writes them to gauges.csv and gauges.h5 under CONTRACT.md's column names:

| gauge | columns |
|---|---|
| PointGauge | `vx_<name>_m_s`, `vy_...` (3D), `vz_<name>_m_s`, `p_<name>_Pa` (Shepard-interpolated) |
| WallPressureGauge | `p_<name>_Pa`: the pressure at a point on a wall, read 1.5 h into the water along the wall's normal and carried back to the wall hydrostatically |
| LevelGauge | `level_<name>_m` |
| LevelLineGauge | `level_<name>_<k>_m`, k = 0 .. n-1 (and the whole profile per sample in gauges.h5) |
| DischargeGauge | `q_<name>_m3s` (3D) or `q_<name>_m2s` (2D, per metre of width) |
| ForceGauge | `fx_<name>_N`, ... (3D) or `fx_<name>_N_m`, `fz_<name>_N_m` (2D, per metre of width) |

Free surface: a level gauge is a vertical column of probes dz apart (default dx/4) from `bottom` to `top`
(default: the domain box); at each the fill fraction phi = sum_b V_b W(x - x_b) (about 1 in the water, 0 in the
air) is computed, and the level is the highest height where phi crosses 1/2, linearly interpolated between the
two probes around it (NaN when the column is dry). The kernel sum falls to 1/2 at the free surface of a
half-space of water, so this reads the surface itself, not the top particle's centre.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from .errors import InputError

NAME = re.compile(r"^[A-Za-z0-9_-]+$")


def _axis_names(dim: int) -> str:
    """The coordinate names of a column: x, y, z in 3D; x, z in 2D (z up)."""
    return "xyz" if dim == 3 else "xz"


def _pad3(x) -> list[float]:
    """A vector as the 3 doubles the solver's gauge specs take (zeros beyond dim)."""
    return [float(c) for c in x] + [0.0] * (3 - len(x))


def _vertical(scene) -> tuple[int, np.ndarray]:
    """The vertical axis (against gravity; the last axis without gravity) and its unit vector."""
    g = np.asarray(scene.gravity, dtype=float)
    axis = int(np.argmax(np.abs(g))) if np.any(g != 0) else scene.dim - 1
    up = np.zeros(scene.dim)
    up[axis] = 1.0
    return axis, up


def _inside(scene, pts: np.ndarray) -> bool:
    return bool(np.all((pts >= scene.lo) & (pts <= scene.hi)))


class _Gauge:
    name: str

    def check_name(self, scene) -> None:
        if not isinstance(self.name, str) or not NAME.match(self.name):
            raise InputError(f"scene {scene.case}: gauge name {self.name!r}: use letters, digits, '-' and '_' only")

    def _where(self, scene) -> str:
        return f"scene {scene.case}: {type(self).__name__} {self.name!r}"


@dataclass
class PointGauge(_Gauge):
    """Velocity and pressure at a point, Shepard-interpolated over the fluid within 2h; `dry` (NaN unless set)
    where no fluid is within 2h (a wall pressure sensor the water has not reached reads 0: dry=0.0)."""

    name: str
    point: tuple
    dry: float = float("nan")

    def probes(self, scene) -> np.ndarray:
        p = np.asarray(self.point, dtype=float).reshape(1, -1)
        if p.shape != (1, scene.dim) or not np.all(np.isfinite(p)):
            raise InputError(f"{self._where(scene)}: point must have {scene.dim} coordinates, got {self.point}")
        if not _inside(scene, p):
            raise InputError(
                f"{self._where(scene)}: point {p[0].tolist()} is outside the domain box (lo "
                f"{scene.lo.tolist()}, hi {scene.hi.tolist()})"
            )
        return p

    def columns(self, scene) -> list[str]:
        return [f"v{a}_{self.name}_m_s" for a in _axis_names(scene.dim)] + [f"p_{self.name}_Pa"]

    def values(self, scene, probes: np.ndarray) -> list[float]:
        v = probes[0]
        dry = not v[scene.dim + 1] > 0
        return [float(self.dry) if dry else float(x) for x in v[: scene.dim + 1]]


@dataclass
class WallPressureGauge(PointGauge):
    """The fluid's pressure at a point on a wall (a pressure sensor, a structure's load): Shepard-interpolated at
    `offset_over_h` h into the water along the wall's normal `normal` (pointing into the water), then carried back
    to the wall hydrostatically: p_wall = p_probe + rho0 g . (x_wall - x_probe) = p_probe - rho0 (g . n) d. The
    offset: nearer than about 1.25 h the wall cuts the probe's support and the reading runs up to 5 % high; measured
    in still-tank-2d (docs/gauges.md), 1.5 h (the default) read the floor and side walls within 0.9-1.6 % of
    rho0 g (eta - z), 2 h within 1.3-2.2 %. `dry` (0 by default, as a sensor reads) while no fluid is within 2h of
    the probe point."""

    normal: tuple = ()
    offset_over_h: float = 1.5
    dry: float = 0.0

    def _unit_normal(self, scene) -> np.ndarray:
        n = np.asarray(self.normal, dtype=float).reshape(-1)
        length = float(np.linalg.norm(n)) if n.shape == (scene.dim,) else 0.0
        if not (np.isfinite(length) and length > 0):
            raise InputError(
                f"{self._where(scene)}: normal must be {scene.dim} finite coordinates, not all zero, pointing from "
                f"the wall into the water; got {self.normal}"
            )
        return n / length

    def _offset(self, scene) -> float:
        if not (np.isfinite(self.offset_over_h) and 0.0 <= self.offset_over_h <= 10.0):
            raise InputError(f"{self._where(scene)}: offset_over_h must be in [0, 10], got {self.offset_over_h}")
        return float(self.offset_over_h) * scene.h

    def probes(self, scene) -> np.ndarray:
        wall = super().probes(scene)
        probe = wall + self._offset(scene) * self._unit_normal(scene)
        if not _inside(scene, probe):
            raise InputError(
                f"{self._where(scene)}: the probe point {probe[0].tolist()}, {self.offset_over_h:g} h from the wall "
                f"along the normal, is outside the domain box: check the normal's direction (into the water)"
            )
        return probe

    def columns(self, scene) -> list[str]:
        return [f"p_{self.name}_Pa"]

    def values(self, scene, probes: np.ndarray) -> list[float]:
        v = probes[0]
        if not v[scene.dim + 1] > 0:
            return [float(self.dry)]
        g = np.asarray(scene.gravity, dtype=float)[: scene.dim]
        lift = float(scene.params["rho0"]) * float(g @ self._unit_normal(scene)) * self._offset(scene)
        return [float(v[scene.dim]) - lift]


class _Columns(_Gauge):
    """Vertical columns of probes, bottom to top, dz apart, and the level read from their fill fractions."""

    bottom: float | None
    top: float | None
    dz: float | None

    def _heights(self, scene) -> np.ndarray:
        axis, _ = _vertical(scene)
        lo = scene.lo[axis] if self.bottom is None else float(self.bottom)
        hi = scene.hi[axis] if self.top is None else float(self.top)
        dz = 0.25 * scene.dx if self.dz is None else float(self.dz)
        if not (hi > lo and dz > 0):
            raise InputError(
                f"{self._where(scene)}: the column needs top > bottom and dz > 0 (got bottom {lo}, top {hi}, dz {dz})"
            )
        return np.minimum(lo + dz * np.arange(int(np.floor((hi - lo) / dz + 1e-9)) + 1), hi)

    def _horizontal(self, scene, point) -> np.ndarray:
        """A point's horizontal coordinates (dim - 1 of them; a full point's vertical coordinate is dropped)."""
        axis, _ = _vertical(scene)
        p = np.atleast_1d(np.asarray(point, dtype=float))
        if p.shape not in ((scene.dim - 1,), (scene.dim,)) or not np.all(np.isfinite(p)):
            raise InputError(
                f"{self._where(scene)}: point must have {scene.dim - 1} (horizontal) or {scene.dim} "
                f"coordinates, got {point}"
            )
        return np.delete(p, axis) if p.shape == (scene.dim,) else p

    def _column(self, scene, horizontal: np.ndarray) -> np.ndarray:
        axis, _ = _vertical(scene)
        z = self._heights(scene)
        pts = np.insert(np.repeat(horizontal.reshape(1, -1), len(z), axis=0), axis, z, axis=1)
        if not _inside(scene, pts):
            raise InputError(
                f"{self._where(scene)}: the column at {horizontal.tolist()} from {z[0]:g} to {z[-1]:g} m "
                f"leaves the domain box (lo {scene.lo.tolist()}, hi {scene.hi.tolist()})"
            )
        return pts

    @staticmethod
    def level(heights: np.ndarray, fill: np.ndarray) -> float:
        """The highest height where fill crosses 1/2 (linear between the probes around it); NaN if dry."""
        wet = np.nonzero(fill >= 0.5)[0]
        if wet.size == 0:
            return float("nan")
        i = int(wet[-1])
        if i == len(fill) - 1:
            return float(heights[i])
        f0, f1 = fill[i], fill[i + 1]
        return float(heights[i] + (f0 - 0.5) / (f0 - f1) * (heights[i + 1] - heights[i]))


@dataclass
class LevelGauge(_Columns):
    """Free-surface elevation above a point: the highest height of the column where the fill fraction crosses
    1/2. `point`: the horizontal position (x in 2D; x, y in 3D), or a full point whose vertical coordinate is
    ignored. `bottom`, `top`: the column's extent (default: the domain box); `dz` its probe spacing (dx / 4)."""

    name: str
    point: tuple
    bottom: float | None = None
    top: float | None = None
    dz: float | None = None

    def probes(self, scene) -> np.ndarray:
        return self._column(scene, self._horizontal(scene, self.point))

    def columns(self, scene) -> list[str]:
        return [f"level_{self.name}_m"]

    def values(self, scene, probes: np.ndarray) -> list[float]:
        return [self.level(self._heights(scene), probes[:, scene.dim + 1])]


@dataclass
class LevelLineGauge(_Columns):
    """Levels at n points evenly spaced from `start` to `end` (horizontal positions, as LevelGauge's point):
    columns level_<name>_<k>_m, and in gauges.h5 the profile per sample."""

    name: str
    start: tuple
    end: tuple
    n: int
    bottom: float | None = None
    top: float | None = None
    dz: float | None = None

    def points(self, scene) -> np.ndarray:
        a, b = self._horizontal(scene, self.start), self._horizontal(scene, self.end)
        if not (isinstance(self.n, (int, np.integer)) and self.n >= 2):
            raise InputError(f"{self._where(scene)}: n must be an integer >= 2 (got {self.n!r})")
        return a + np.linspace(0.0, 1.0, int(self.n))[:, None] * (b - a)

    def probes(self, scene) -> np.ndarray:
        return np.concatenate([self._column(scene, p) for p in self.points(scene)])

    def columns(self, scene) -> list[str]:
        return [f"level_{self.name}_{k}_m" for k in range(int(self.n))]

    def values(self, scene, probes: np.ndarray) -> list[float]:
        heights = self._heights(scene)
        fill = probes[:, scene.dim + 1].reshape(int(self.n), len(heights))
        return [self.level(heights, f) for f in fill]


@dataclass
class DischargeGauge(_Gauge):
    """Discharge through a section: in 2D a segment (two points), in 3D a plane polygon (3 to 16 points, in
    order around it). `direction`: the sense counted positive (any vector with a component across the
    section). Q = sum_b V_b (v_b . n) / delta over the fluid within delta / 2 of the section (`thickness` delta,
    default 2h), a volume average of the flux over the slab."""

    name: str
    points: tuple
    direction: tuple
    thickness: float | None = None

    def spec(self, scene) -> dict:
        d = scene.dim
        where = self._where(scene)
        pts = np.asarray(self.points, dtype=float)
        direction = np.asarray(self.direction, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != d or not np.all(np.isfinite(pts)) or direction.shape != (d,):
            raise InputError(f"{where}: points must be an (n, {d}) array and direction a {d}-vector")
        if not _inside(scene, pts):
            raise InputError(
                f"{where}: the section leaves the domain box (lo {scene.lo.tolist()}, hi {scene.hi.tolist()})"
            )
        centre = pts.mean(axis=0)
        if d == 2:
            if len(pts) != 2 or np.linalg.norm(pts[1] - pts[0]) == 0:
                raise InputError(f"{where}: a 2D section is a segment of two distinct points")
            u = (pts[1] - pts[0]) / np.linalg.norm(pts[1] - pts[0])
            normal = np.array([u[1], -u[0]])
            v = np.zeros(2)
        else:
            if not 3 <= len(pts) <= 16:
                raise InputError(f"{where}: a 3D section is a polygon of 3 to 16 points")
            _, _, vt = np.linalg.svd(pts - centre)
            u, v, normal = vt[0], vt[1], vt[2]
            if np.max(np.abs((pts - centre) @ normal)) > 1e-6 * max(1.0, float(np.ptp(pts))):
                raise InputError(f"{where}: the polygon's points are not in one plane")
        if abs(normal @ direction) < 1e-9 * max(np.linalg.norm(direction), 1e-300):
            raise InputError(
                f"{where}: direction {direction.tolist()} lies in the section; give the sense of flow "
                f"to count positive (across it)"
            )
        if normal @ direction < 0:
            normal, v = -normal, -v
        thickness = 2.0 * scene.h if self.thickness is None else float(self.thickness)
        if not thickness > 0:
            raise InputError(f"{where}: thickness must be positive")
        rel = pts - centre
        verts = (
            [[float(a), 0.0] for a in sorted([rel[0] @ u, rel[1] @ u])]
            if d == 2
            else [[float(p @ u), float(p @ v)] for p in rel]
        )
        return {
            "centre": _pad3(centre),
            "normal": _pad3(normal),
            "u": _pad3(u),
            "v": _pad3(v),
            "thickness": thickness,
            "vertices": verts,
        }

    def columns(self, scene) -> list[str]:
        return [f"q_{self.name}_{'m3s' if scene.dim == 3 else 'm2s'}"]


@dataclass
class ForceGauge(_Gauge):
    """The fluid's force on the wall particles inside the box [lo, hi] (N; N per metre of width in 2D): minus
    their Lennard-Jones pushes on the fluid (the friction term, when on, is not included)."""

    name: str
    lo: tuple
    hi: tuple

    def spec(self, scene) -> dict:
        lo, hi = np.asarray(self.lo, dtype=float), np.asarray(self.hi, dtype=float)
        if lo.shape != (scene.dim,) or hi.shape != (scene.dim,) or np.any(hi < lo):
            raise InputError(f"{self._where(scene)}: lo and hi must be {scene.dim}-vectors with hi >= lo")
        inside = np.all((scene.walls >= lo) & (scene.walls <= hi), axis=1) if len(scene.walls) else np.zeros(0, bool)
        if not np.any(inside):
            raise InputError(
                f"{self._where(scene)}: no wall particle lies in the box lo {lo.tolist()}, hi "
                f"{hi.tolist()}: put the box around the wall patch"
            )
        return {"lo": _pad3(lo), "hi": _pad3(hi)}

    def columns(self, scene) -> list[str]:
        unit = "N" if scene.dim == 3 else "N_m"
        return [f"f{a}_{self.name}_{unit}" for a in _axis_names(scene.dim)]


def check_gauges(scene) -> list[str]:
    """Checks a scene's device gauges (their types, names and places) and returns their columns in order."""
    names: set[str] = set()
    columns: list[str] = []
    for g in scene.device_gauges:
        if not isinstance(g, _Gauge):
            raise InputError(
                f"scene {scene.case}: device_gauges holds {g!r}; use PointGauge, WallPressureGauge, "
                f"LevelGauge, LevelLineGauge, DischargeGauge or ForceGauge"
            )
        g.check_name(scene)
        own = g.columns(scene)
        clash = [c for c in own if c in names]
        if clash:
            raise InputError(
                f"scene {scene.case}: two gauges are named {g.name!r} and both give the column "
                f"{clash[0]}: give each its own name"
            )
        names.update(own)
        columns += own
        if isinstance(g, (PointGauge, _Columns)):
            g.probes(scene)
        else:
            g.spec(scene)
    return columns


#: the fields a host gauge may ask for: every particle's (walls too), and the fluid's as fluid_<name>
HOST_FIELDS = ("pos", "vel", "rho", "pressure", "id", "kind")


@dataclass
class HostGauge:
    """A gauge computed in Python from the few fields it names (`fields`, of HOST_FIELDS): at each sample the
    runner copies only those (and the particle kinds) to the host, not every field, and hands `function` a dict
    with each as `<name>` (all particles) and `fluid_<name>` (the fluid's), and the counters particles_in,
    particles_out, particles_lost. `function(state) -> {column: value}`. What the device gauges can measure
    (PointGauge, LevelGauge, ...) they measure on the backend, with no copy at all."""

    function: object
    fields: tuple = ("pos",)

    def __post_init__(self) -> None:
        if not callable(self.function):
            raise InputError(f"HostGauge: function must be callable (state -> dict of columns), not {self.function!r}")
        self.fields = tuple(self.fields)
        unknown = [f for f in self.fields if f not in HOST_FIELDS]
        if unknown:
            raise InputError(f"HostGauge: unknown field {unknown[0]!r}: a host gauge may read {', '.join(HOST_FIELDS)}")

    def __call__(self, state: dict) -> dict:
        return self.function(state)


def host_gauge_fields(gauges: list) -> tuple[str, ...] | None:
    """The fields a scene's host gauges need together, None when one is a bare callable (it gets every field)."""
    needed: set[str] = set()
    for g in gauges:
        if not isinstance(g, HostGauge):
            return None
        needed.update(g.fields)
    return tuple(f for f in HOST_FIELDS if f in needed)
