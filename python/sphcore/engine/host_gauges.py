# SPDX-License-Identifier: BSD-3-Clause
"""Gauges computed from particle snapshots (host copies): the surge front and the residual column height
of the dam breaks, as CONTRACT.md defines them."""

from __future__ import annotations

import numpy as np

from .. import _core


def _connected_extent(values: np.ndarray, start: float, gap: float) -> float:
    """Walks sorted values upward from `start` while consecutive values are closer than `gap`; returns the
    last value reached (the bulk's extent, ignoring pieces that broke away further on)."""
    v = np.sort(values[values >= start - gap])
    if v.size == 0:
        return float("nan")
    jumps = np.nonzero(np.diff(v) > gap)[0]
    return float(v[jumps[0]] if jumps.size else v[-1])


def surge_front(x: np.ndarray, x_start: float, dx: float, gap: float) -> float:
    """The furthest fluid particle still connected to the bulk along x, plus dx/2 (CONTRACT.md): fluid
    positions are walked from the reservoir (x_start) downstream; a gap wider than `gap` (the kernel support)
    ends the bulk."""
    return _connected_extent(x, x_start, gap) + 0.5 * dx


def column_height(
    x: np.ndarray, z: np.ndarray, x_wall: float, width: float, dx: float, gap: float, z_floor: float = 0.0
) -> float:
    """Height of the water column at a wall: the highest fluid particle within `width` of the wall that is
    connected to the floor through particles closer than `gap` in z, plus dx/2."""
    near = np.abs(x - x_wall) <= width
    if not np.any(near):
        return 0.0
    return _connected_extent(z[near], z_floor, gap) + 0.5 * dx - z_floor


def shepard(
    points: np.ndarray,
    positions: np.ndarray,
    values: np.ndarray,
    volumes: np.ndarray,
    h: float,
    kernel: str = "wendland",
    periodic_lengths=None,
) -> np.ndarray:
    """Shepard (zeroth-order normalised) SPH interpolation of particle values at probe points:
    f(x) = sum_b f_b V_b W(x - x_b) / sum_b V_b W(x - x_b), V_b = m_b / rho_b. NaN where no particle is
    within the support 2h. `periodic_lengths` (one entry per axis, 0 or None: not periodic) wraps distances."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    positions = np.asarray(positions, dtype=float)
    values = np.asarray(values, dtype=float)
    volumes = np.broadcast_to(np.asarray(volumes, dtype=float), values.shape)
    out = np.full(len(points), np.nan)
    for i, x in enumerate(points):
        d = positions - x
        if periodic_lengths is not None:
            for axis, length in enumerate(periodic_lengths):
                if length:
                    d[:, axis] -= length * np.round(d[:, axis] / length)
        r = np.sqrt((d**2).sum(axis=1))
        near = r < 2.0 * h
        if not np.any(near):
            continue
        w = np.asarray(_core.kernel_value(kernel, positions.shape[1], h, r[near])) * volumes[near]
        out[i] = float((w * values[near]).sum() / w.sum())
    return out


def binned_mean(coordinate: np.ndarray, values: np.ndarray, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean of `values` in each bin of `coordinate` between consecutive `edges`; returns (bin centres, means),
    NaN for empty bins (e.g. a channel's velocity profile u(z) binned by z)."""
    edges = np.asarray(edges, dtype=float)
    index = np.digitize(coordinate, edges) - 1
    inside = (index >= 0) & (index < len(edges) - 1)
    sums = np.bincount(index[inside], weights=values[inside], minlength=len(edges) - 1)
    counts = np.bincount(index[inside], minlength=len(edges) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        means = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    return 0.5 * (edges[:-1] + edges[1:]), means


def speed_max(velocities: np.ndarray) -> float:
    """Largest particle speed (m/s), 0 for no particles."""
    v = np.asarray(velocities, dtype=float)
    return float(np.sqrt((v**2).sum(axis=1)).max()) if len(v) else 0.0
