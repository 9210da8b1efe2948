# SPDX-License-Identifier: BSD-3-Clause
"""Inlets (issue 11, 2D): a segment that feeds the domain with a discharge Q, constant or a hydrograph Q(t).

An inlet is a segment (centre, unit normal into the domain, width). It emits whole lattice layers of
width/dx particles, spaced dx across the inlet on the inlet line, at the imposed velocity U(t) = Q(t)/width
along the normal. A layer holds width*dx of fluid, so layer k is due at the time t_k where the inflow volume
V(t) = integral_0^t Q reaches (k + 1) width dx. Q(t) is piecewise linear in a table of (t, Q) (constant before
the first and after the last entry), so V(t) is exact and the inlet's whole state is the number of layers it
has emitted: the runner adds the next t_k as one more advance() target, inserts the due layers at the step
boundary where advance() returns (each moved U (t - t_k) along the normal, the distance it would have
travelled since it was due), and keeps that count in the checkpoint. Outflow is the solver's: particles that
leave the (non-periodic) domain box are removed and counted (solver.particles_lost).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError


def parse_hydrograph(text: str) -> list[tuple[float, float]]:
    """'t0:Q0,t1:Q1,...' (s, m^2/s) -> [(t0, Q0), ...]; times strictly increasing, Q >= 0."""
    table = []
    for item in text.replace(";", ",").split(","):
        item = item.strip()
        if not item:
            continue
        try:
            t, q = (float(v) for v in item.split(":"))
        except ValueError:
            raise InputError(f"hydrograph {text!r}: write T:Q pairs separated by commas, e.g. 0:0.02,1:0.02,1.2:0.03"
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


@dataclass
class Inlet:
    centre: np.ndarray  # (2,) m
    normal: np.ndarray  # (2,) unit, into the domain
    width: float  # m
    discharge: float | list = 0.0  # Q (m^2/s in 2D), or a table [(t, Q), ...] (piecewise linear)
    dx: float = 0.0  # particle spacing of the layers (the scene's dx when 0)
    layers: int = 0  # layers emitted so far (the inlet's state; checkpointed)
    name: str = "inlet"
    density: object = None  # callable (points (n, 2)) -> rho (n,) of new particles (None: rho0)
    _nodes: tuple = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self.centre = np.asarray(self.centre, dtype=float)
        self.normal = np.asarray(self.normal, dtype=float)
        table = [(0.0, float(self.discharge))] if np.isscalar(self.discharge) else \
            [(float(t), float(q)) for t, q in self.discharge]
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
    def layer_volume(self) -> float:
        return self.width * self.dx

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
    @property
    def tangent(self) -> np.ndarray:
        return np.array([-self.normal[1], self.normal[0]])

    def layer_points(self) -> np.ndarray:
        """One layer: width/dx particles dx apart across the inlet, centred on it, on the inlet line."""
        n = max(1, int(round(self.width / self.dx)))
        s = (np.arange(n) + 0.5) * self.dx - 0.5 * n * self.dx
        return self.centre + s[:, None] * self.tangent

    def check(self, scene) -> None:
        """An inlet outside the domain box, or one whose particles come closer than Scene.MIN_WALL_CLEARANCE r0
        to a wall particle, is an InputError."""
        if scene.dim != 2:
            raise InputError(f"scene {scene.case}: inlets are 2D only in this version (the scene is {scene.dim}D)")
        if self.centre.shape != (2,) or self.normal.shape != (2,) or not np.all(np.isfinite(self.centre)) \
                or abs(np.linalg.norm(self.normal) - 1) > 1e-9:
            raise InputError(f"scene {scene.case}: {self.name}: centre must be a point (x, z) and normal a unit vector "
                             f"into the domain, got centre {self.centre}, normal {self.normal}")
        if not (self.width >= self.dx > 0):
            raise InputError(f"scene {scene.case}: {self.name}: width {self.width:g} m must be at least dx = "
                             f"{self.dx:g} m")
        pts = self.layer_points()
        outside = np.any((pts < scene.lo) | (pts > scene.hi), axis=1)
        if np.any(outside):
            raise InputError(f"scene {scene.case}: {self.name} at {self.centre.tolist()} (width {self.width:g} m) lies "
                             f"outside the domain box (lo {scene.lo.tolist()}, hi {scene.hi.tolist()}): move the "
                             f"inlet inside it or enlarge the domain")
        if len(scene.walls):
            from .geometry import nearest_point

            r0 = scene.params["lj_r0_over_dx"] * scene.dx
            limit = scene.MIN_WALL_CLEARANCE * r0
            near, _ = nearest_point(pts, scene.walls, max(limit, scene.dx))
            if np.any(near < limit):
                i = int(np.argmin(near))
                raise InputError(f"scene {scene.case}: {self.name} overlaps a wall: its particle at {pts[i].tolist()} is "
                                 f"{near[i]:.3g} m from a wall particle, less than {scene.MIN_WALL_CLEARANCE} x the "
                                 f"wall range r0 = {r0:.3g} m; move the inlet off the wall")

    # ---- emission ------------------------------------------------------------------------------------
    def emit(self, time: float) -> tuple[np.ndarray, np.ndarray]:
        """(pos, vel) of every layer due by `time` (advancing self.layers); empty arrays if none."""
        pos, vel = [], []
        base = self.layer_points()
        while True:
            t_k = self.due_time(self.layers)
            if t_k > time:
                break
            u = self.q(t_k) / self.width
            pos.append(base + (u * (time - t_k)) * self.normal)
            vel.append(np.tile(u * self.normal, (len(base), 1)))
            self.layers += 1
        if not pos:
            return np.zeros((0, 2)), np.zeros((0, 2))
        return np.concatenate(pos), np.concatenate(vel)


class Inflow:
    """The runner's side of a scene's inlets: next insertion time, insertion, and the fluid balance."""

    def __init__(self, scene, solver):
        self.scene, self.solver = scene, solver
        self.inlets = list(scene.inlets)
        self.particles_in = 0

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
                rho = np.full(len(pos), float(self.scene.params["rho0"])) if inlet.density is None \
                    else np.asarray(inlet.density(pos), dtype=float)
                self.solver.add_particles(pos, vel, rho, np.zeros(len(pos), np.uint8))
                added += len(pos)
        self.particles_in += added
        return added

    def state(self) -> dict:
        return {"particles_in": self.particles_in, "layers": [inlet.layers for inlet in self.inlets]}

    def restore(self, state: dict) -> None:
        self.particles_in = int(state["particles_in"])
        for inlet, k in zip(self.inlets, state["layers"]):
            inlet.layers = int(k)
