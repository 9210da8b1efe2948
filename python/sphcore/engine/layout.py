# SPDX-License-Identifier: BSD-3-Clause
"""How the domain is cut into boxes, one per domain (issue 13, docs/decomposition.md).

The cuts are recursive, level by level: the fluid is cut into shape[0] slabs along axes[0] at its quantiles
(equal counts), then each slab into shape[1] pieces along axes[1] at the quantiles of its own fluid, and so on.
So every box holds the same number of fluid particles (to one particle per cut), whatever the flow does: a dam
break's column is cut where the water is, not where the tank is. Slabs are shape (n,), boxes (nx, ny) or
(nx, ny, nz). Domain indices run depth first (mixed radix over the levels). A domain owns what lies in its box
(lo <= x < hi on every cut axis; the outer boxes reach to infinity, so nothing is owned twice or by nobody) and
needs, as halos, every particle within `halo_width` of its box. On a periodic axis the distance to a box is
measured round the period as well: the first slab's halos include the fluid just below the far end, at its own
position (each domain's solver wraps its neighbour search round the period, as the undivided solver does).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from ..model.errors import InputError


def default_axes(extent: np.ndarray, levels: int) -> list[int]:
    """The longest axes, longest first."""
    if levels > len(extent):
        raise InputError(
            f"domains: {levels} cut axes asked for, but the scene has only {len(extent)} axes: cut "
            f"fewer axes (fewer box levels)"
        )
    return [int(a) for a in np.argsort(-np.asarray(extent), kind="stable")[:levels]]


def parse_boxes(text: str) -> tuple[int, ...]:
    """'2x2' or '4x2x1' -> (2, 2) or (4, 2, 1)."""
    try:
        shape = tuple(int(v) for v in str(text).lower().split("x"))
    except ValueError:
        raise InputError(f"--boxes {text!r}: write the boxes per axis as NXxNY or NXxNYxNZ, e.g. 2x2") from None
    if not shape or any(v < 1 for v in shape) or len(shape) > 3:
        raise InputError(f"--boxes {text!r}: one to three counts, each at least 1, e.g. 2x2")
    return shape


class BoxLayout:
    """The boxes of n = prod(shape) domains; see the module docstring."""

    def __init__(
        self,
        shape: tuple[int, ...],
        axes: list[int],
        dim: int,
        halo_width: float,
        periods: dict[int, tuple[float, float]] | None = None,
    ):
        """periods: {axis: (lo, hi)} of the periodic axes."""
        if len(shape) != len(axes) or len(set(axes)) != len(axes) or any(not 0 <= a < dim for a in axes):
            raise InputError(f"domains: boxes {shape} need as many distinct cut axes (< {dim}), got {axes}")
        self.shape, self.axes, self.dim, self.halo_width = tuple(int(s) for s in shape), list(axes), dim, halo_width
        self.periods = {int(a): (float(lo), float(hi)) for a, (lo, hi) in (periods or {}).items()}
        self.n = math.prod(self.shape)
        self.lo = np.full((self.n, dim), -np.inf)
        self.hi = np.full((self.n, dim), np.inf)

    def balance(self, pos: np.ndarray) -> None:
        """Cuts at the quantiles of these (all domains') fluid positions, level by level."""
        boxes: list[tuple[np.ndarray, np.ndarray]] = []

        def split(points: np.ndarray, level: int, lo: np.ndarray, hi: np.ndarray) -> None:
            if level == len(self.shape):
                boxes.append((lo, hi))
                return
            a, k = self.axes[level], self.shape[level]
            x = points[:, a]
            cuts = np.quantile(x, np.arange(1, k) / k) if len(x) else np.zeros(k - 1)
            edges = np.concatenate([[lo[a]], cuts, [hi[a]]])
            for j in range(k):
                sub_lo, sub_hi = lo.copy(), hi.copy()
                sub_lo[a], sub_hi[a] = edges[j], edges[j + 1]
                inside = (x >= edges[j]) & (x < edges[j + 1]) if j < k - 1 else (x >= edges[j])
                split(points[inside], level + 1, sub_lo, sub_hi)

        split(np.asarray(pos, float).reshape(-1, self.dim), 0, np.full(self.dim, -np.inf), np.full(self.dim, np.inf))
        self.lo = np.array([b[0] for b in boxes])
        self.hi = np.array([b[1] for b in boxes])

    def owners(self, pos: np.ndarray) -> np.ndarray:
        """The domain whose box holds each position (cpp/sphcore/domain_boxes.hpp, as the solvers decide it)."""
        pos = np.asarray(pos, float).reshape(-1, self.dim)
        return _core.domain_owners(pos, self.lo, self.hi, *self._period())

    def near(self, pos: np.ndarray, d: int, extra: float = 0.0) -> np.ndarray:
        """Which positions lie within a halo width (plus `extra`) of domain d's box (inside it or not)."""
        pos = np.asarray(pos, float).reshape(-1, self.dim)
        return _core.domain_near(pos, self.lo, self.hi, d, self.halo_width + extra, *self._period()).astype(bool)

    def _period(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        lo, hi = np.zeros(self.dim), np.zeros(self.dim)
        periodic = np.zeros(self.dim, dtype=bool)
        for a, (p_lo, p_hi) in self.periods.items():
            lo[a], hi[a], periodic[a] = p_lo, p_hi, True
        return lo, hi, periodic
