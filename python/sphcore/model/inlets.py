# SPDX-License-Identifier: BSD-3-Clause
"""Inlets (issue 11): a segment (2D), a rectangle or a circle (3D) that feeds the domain with a discharge Q,
constant or a hydrograph Q(t).

An inlet is a centre, a unit normal into the domain and a shape: in 2D a segment of `width`; in 3D a
rectangle of `width` along `tangent` (default: horizontal) by `height` along normal x tangent, or a circle of
`diameter`. It emits whole lattice layers: the points dx apart of a square lattice centred on the inlet that
fall inside its shape (n points), at the imposed velocity U(t) = Q(t) / A along the normal, where
A = n dx^(dim-1) is the area the layer's particles cover (the nominal area when the width and height are
multiples of dx; a circle takes the round(pi D^2 / (4 dx^2)) lattice points nearest its centre, so A is
within dx^2 / 2 of pi D^2 / 4). A layer holds
n dx^dim of fluid, so layer k is due at the time t_k where the inflow volume V(t) = integral_0^t Q reaches
(k + 1) n dx^dim, and consecutive layers are dx apart along the normal. Q(t) is piecewise linear in a table of (t, Q) (constant before
the first and after the last entry), so V(t) is exact and the inlet's whole state is the number of layers it
has emitted: the runner adds the next t_k as one more advance() target, inserts the due layers at the step
boundary where advance() returns (each moved U (t - t_k) along the normal, the distance it would have
travelled since it was due), and keeps that count in the checkpoint. Outflow is the solver's (outflow.py):
fluid that crosses an outlet plane is removed and counted in particles_out, fluid that leaves the domain box
elsewhere in particles_lost.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError
from .geometry import nearest_point


def parse_hydrograph(text: str) -> list[tuple[float, float]]:
    """'t0:Q0,t1:Q1,...' (s, m^2/s) -> [(t0, Q0), ...]; times strictly increasing, Q >= 0. A text that names an
    existing file (.csv or .txt) reads it instead: two columns t, Q, comma- or space-separated, a header line and
    lines starting with # allowed."""
    if text.strip().lower().endswith((".csv", ".txt")):
        path = Path(text.strip()).expanduser()
        if not path.is_file():
            raise InputError(f"hydrograph file {text!r} does not exist")
        table = []
        for number, line in enumerate(path.read_text().splitlines(), 1):
            items = line.replace(",", " ").split()
            if not items or line.lstrip().startswith("#"):
                continue
            try:
                t, q = (float(v) for v in items[:2])
            except ValueError:
                if not table and number == 1:
                    continue  # a header
                raise InputError(f"hydrograph file {text}, line {number}: write two numbers, t (s) and Q") from None
            table.append((t, q))
        check_table(table, text)
        return table
    table = []
    for item in text.replace(";", ",").split(","):
        item = item.strip()
        if not item:
            continue
        try:
            t, q = (float(v) for v in item.split(":"))
        except ValueError:
            raise InputError(
                f"hydrograph {text!r}: write T:Q pairs separated by commas, e.g. 0:0.02,1:0.02,1.2:0.03"
            ) from None
        table.append((t, q))
    check_table(table, text)
    return table


def check_table(table, what) -> None:
    if not table:
        raise InputError(f"hydrograph {what!r} is empty: give at least one T:Q pair")
    t = [a for a, _ in table]
    q = [b for _, b in table]
    if not all(math.isfinite(v) for v in t + q) or any(v < 0 for v in q):
        raise InputError(f"hydrograph {what!r}: times and discharges must be finite, discharges >= 0")
    if any(b <= a for a, b in zip(t, t[1:])):
        raise InputError(f"hydrograph {what!r}: times must be strictly increasing")


SHAPES = ("segment", "rectangle", "circle")


@dataclass
class Inlet:
    centre: np.ndarray  # (dim,) m
    normal: np.ndarray  # (dim,) unit, into the domain
    width: float = 0.0  # m: the segment (2D), the rectangle's side along `tangent` (3D)
    discharge: float | list = 0.0  # Q (m^2/s in 2D, m^3/s in 3D), or a table [(t, Q), ...] (piecewise linear)
    dx: float = 0.0  # particle spacing of the layers (the scene's dx when 0)
    layers: int = 0  # layers emitted so far (the inlet's state; checkpointed)
    name: str = "inlet"
    density: object = None  # callable (points (n, dim)) -> rho (n,) of new particles (None: rho0)
    height: float = 0.0  # m: the rectangle's side along normal x tangent (3D)
    diameter: float = 0.0  # m: a circle (3D)
    tangent: np.ndarray | None = None  # (3,) unit, the rectangle's width direction (None: horizontal)
    shape: str = ""  # "segment" (2D), "rectangle" or "circle" (3D); "": from dim and whether diameter is set
    buffer: float = 0.0  # m: length of the buffer zone downstream of the inlet moved at U (0: a free jet)
    _nodes: tuple = field(default=None, repr=False)
    _layer: np.ndarray = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self.centre = np.asarray(self.centre, dtype=float)
        self.normal = np.asarray(self.normal, dtype=float)
        if not self.shape:
            self.shape = "segment" if self.centre.size == 2 else ("circle" if self.diameter > 0 else "rectangle")
        table = (
            [(0.0, float(self.discharge))]
            if np.isscalar(self.discharge)
            else [(float(t), float(q)) for t, q in self.discharge]
        )
        check_table(table, self.name)
        t = np.array([a for a, _ in table])
        q = np.array([b for _, b in table])
        # V at the nodes (trapezoids; the integral of a piecewise-linear Q is exact)
        v = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(t))])
        self._nodes = (t, q, v)

    # ---- the discharge and its integral ---------------------------------------------------------------
    def q(self, t: float) -> float:
        tt, qq, _ = self._nodes
        return float(np.interp(t, tt, qq))

    @property
    def q_max(self) -> float:
        """The largest discharge of the table."""
        return float(self._nodes[1].max())

    def volume(self, t: float) -> float:
        """V(t) = integral_0^t Q (m^2 in 2D), exact for the piecewise-linear table."""
        tt, qq, vv = self._nodes
        if t <= tt[0]:
            return float(qq[0] * t)  # Q constant at its first value before the table starts (from t = 0)
        v0 = float(qq[0] * tt[0]) if tt[0] > 0 else 0.0
        i = int(np.searchsorted(tt, t, side="right")) - 1
        if i >= len(tt) - 1:
            return v0 + float(vv[-1] + qq[-1] * (t - tt[-1]))
        s = t - tt[i]
        slope = (qq[i + 1] - qq[i]) / (tt[i + 1] - tt[i])
        return v0 + float(vv[i] + qq[i] * s + 0.5 * slope * s * s)

    @property
    def dim(self) -> int:
        return int(self.centre.size)

    @property
    def layer_volume(self) -> float:
        """n dx^dim: the fluid one layer of n particles carries."""
        return len(self.layer_points()) * self.dx**self.dim

    @property
    def area(self) -> float:
        """n dx^(dim-1): the area the layer's particles cover, which sets U = Q / area."""
        return len(self.layer_points()) * self.dx ** (self.dim - 1)

    def velocity(self, t: float) -> float:
        return self.q(t) / self.area

    def due_time(self, k: int) -> float:
        """The time layer k (0-based) is due: V(t) = (k + 1) width dx (bisection: deterministic, exact to
        rounding); inf when Q stays 0 before reaching it."""
        target = (k + 1) * self.layer_volume
        tt, qq, _ = self._nodes
        if qq[-1] <= 0 and self.volume(tt[-1]) < target:
            return math.inf
        lo, hi = 0.0, max(float(tt[-1]), 1e-9)
        while self.volume(hi) < target:
            hi *= 2.0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if mid <= lo or mid >= hi:
                break
            if self.volume(mid) < target:
                lo = mid
            else:
                hi = mid
        return hi

    def next_time(self) -> float:
        return self.due_time(self.layers)

    # ---- geometry ------------------------------------------------------------------------------------
    def axes(self) -> tuple[np.ndarray, ...]:
        """The unit vectors spanning the inlet: the segment's direction (2D); the rectangle's width and height
        directions, or any two for a circle (3D)."""
        n = self.normal
        if self.dim == 2:
            return (np.array([-n[1], n[0]]),)
        if self.tangent is not None:
            t = np.asarray(self.tangent, dtype=float)
        else:  # horizontal (z up), or x when the inlet faces up or down
            t = np.cross([0.0, 0.0, 1.0], n)
            t = t if np.linalg.norm(t) > 1e-9 else np.array([1.0, 0.0, 0.0])
        t = t - (t @ n) * n
        t = t / np.linalg.norm(t)
        return t, np.cross(n, t)

    @staticmethod
    def _offsets(length: float, dx: float) -> np.ndarray:
        m = max(1, int(round(length / dx)))
        return (np.arange(m) + 0.5) * dx - 0.5 * m * dx

    def layer_points(self) -> np.ndarray:
        """One layer: the lattice points dx apart, centred on the inlet, that lie in its shape, on its plane."""
        if self._layer is not None and self._layer[0] == (self.dx, self.width, self.height, self.diameter):
            return self._layer[1]
        dx, axes = self.dx, self.axes()
        if self.shape == "segment":
            s = self._offsets(self.width, dx)[:, None]
        elif self.shape == "rectangle":
            a, b = np.meshgrid(self._offsets(self.width, dx), self._offsets(self.height, dx), indexing="ij")
            s = np.column_stack([a.ravel(), b.ravel()])
        else:  # circle: the round(pi R^2 / dx^2) lattice points nearest the centre (area within dx^2 / 2)
            a, b = np.meshgrid(*(self._offsets(self.diameter + 2 * dx, dx),) * 2, indexing="ij")
            s = np.column_stack([a.ravel(), b.ravel()])
            n = max(1, int(round(math.pi * (0.5 * self.diameter / dx) ** 2)))
            s = s[np.argsort((s**2).sum(axis=1), kind="stable")[:n]]
        pts = self.centre + s @ np.array(axes)
        self._layer = ((self.dx, self.width, self.height, self.diameter), pts)
        return pts

    def check(self, scene) -> None:
        """An inlet outside the domain box, or one whose particles come closer than Scene.MIN_WALL_CLEARANCE r0
        to a wall particle, is an InputError."""
        d = scene.dim
        where = f"scene {scene.case}: {self.name}"
        if (
            self.centre.shape != (d,)
            or self.normal.shape != (d,)
            or not np.all(np.isfinite(self.centre))
            or not np.all(np.isfinite(self.normal))
            or abs(np.linalg.norm(self.normal) - 1) > 1e-9
        ):
            raise InputError(
                f"{where}: centre must be a point of {d} coordinates and normal a unit vector into the "
                f"domain, got centre {self.centre}, normal {self.normal}"
            )
        allowed = ("segment",) if d == 2 else ("rectangle", "circle")
        if self.shape not in allowed:
            raise InputError(f"{where}: shape {self.shape!r} is not a {d}D inlet; use {' or '.join(allowed)}")
        sizes = {"segment": ("width",), "rectangle": ("width", "height"), "circle": ("diameter",)}[self.shape]
        for size in sizes:
            if not (getattr(self, size) >= self.dx > 0):
                raise InputError(f"{where}: {size} {getattr(self, size):g} m must be at least dx = {self.dx:g} m")
        if not (self.buffer >= 0 and math.isfinite(self.buffer)):
            raise InputError(f"{where}: buffer {self.buffer!r} must be a length >= 0 (m)")
        if self.shape == "rectangle" and self.tangent is not None:
            t = np.asarray(self.tangent, dtype=float)
            if t.shape != (3,) or not np.all(np.isfinite(t)) or np.linalg.norm(np.cross(t, self.normal)) < 1e-6:
                raise InputError(f"{where}: tangent {t} must be a 3D vector not parallel to the normal")
        pts = self.layer_points()
        outside = np.any((pts < scene.lo) | (pts > scene.hi), axis=1)
        if np.any(outside):
            raise InputError(
                f"{where} at {self.centre.tolist()} ({self.shape}) lies outside the domain box (lo "
                f"{scene.lo.tolist()}, hi {scene.hi.tolist()}): move the inlet inside it or enlarge "
                f"the domain"
            )
        if len(scene.walls):
            r0 = scene.params["lj_r0_over_dx"] * scene.dx
            limit = scene.MIN_WALL_CLEARANCE * r0
            near, _ = nearest_point(pts, scene.walls, max(limit, scene.dx))
            if np.any(near < limit):
                i = int(np.argmin(near))
                raise InputError(
                    f"{where} overlaps a wall: its particle at {pts[i].tolist()} is "
                    f"{near[i]:.3g} m from a wall particle, less than {scene.MIN_WALL_CLEARANCE} x the "
                    f"wall range r0 = {r0:.3g} m; move the inlet off the wall"
                )

    # ---- the buffer zone ------------------------------------------------------------------------------
    def buffer_row(self) -> list[float]:
        """The solver's row for this inlet's buffer zone (Solver.set_inflow_buffers): the fluid within `buffer`
        downstream of the inlet's plane, over its extent, moves at U of the latest layer (at t = 0 before any),
        so a resumed run sets the same velocity."""
        t_ref = self.due_time(self.layers - 1) if self.layers > 0 else 0.0
        axes = self.axes()
        tangent = axes[0]
        bitangent = axes[1] if len(axes) > 1 else np.zeros(self.dim)
        u = self.velocity(t_ref) * self.normal
        half_h = 0.5 * self.height if self.shape == "rectangle" else 0.0
        radius = 0.5 * self.diameter if self.shape == "circle" else 0.0
        return [float(v) for part in (self.centre, self.normal, tangent, bitangent, u) for v in part] + [
            float(self.buffer),
            0.5 * float(self.width),
            float(half_h),
            float(radius),
        ]

    # ---- emission ------------------------------------------------------------------------------------
    def emit(self, time: float) -> tuple[np.ndarray, np.ndarray]:
        """(pos, vel) of every layer due by `time` (advancing self.layers); empty arrays if none."""
        pos, vel = [], []
        base = self.layer_points()
        while True:
            t_k = self.due_time(self.layers)
            if t_k > time:
                break
            u = self.velocity(t_k)
            pos.append(base + (u * (time - t_k)) * self.normal)
            vel.append(np.tile(u * self.normal, (len(base), 1)))
            self.layers += 1
        if not pos:
            return np.zeros((0, self.dim)), np.zeros((0, self.dim))
        return np.concatenate(pos), np.concatenate(vel)
