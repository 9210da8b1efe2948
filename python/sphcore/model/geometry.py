# SPDX-License-Identifier: BSD-3-Clause
"""Particle lattices for fluid blocks and wall particles for straight walls (numpy only)."""

from __future__ import annotations

import numpy as np

from .. import _core
from .resources import check_build_room


def lattice_box(lo, hi, dx: float) -> np.ndarray:
    """Particle centres at lo + (i + 1/2) dx filling the box [lo, hi] (2D or 3D): each particle stands for a
    dx^d cell, so the block's volume is exact when its sides are whole multiples of dx."""
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    counts = np.maximum(np.floor((hi - lo) / dx + 1e-9).astype(int), 0)
    check_build_room(np.prod(counts.astype(float)), "a fluid block", dx)
    axes = [lo[d] + (np.arange(counts[d]) + 0.5) * dx for d in range(lo.size)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1) if counts.prod() > 0 else np.zeros((0, lo.size))


def bcc_box(lo, hi, dx: float, count: int, gap: float) -> np.ndarray:
    """`count` particle centres on a body-centred cubic lattice of number density 1/dx^3 (3D), the first and
    last points `gap` from the box's sides and floor, filled layer by layer from lo[2] up (the last layer takes an
    evenly spread subset). Why: a simple cubic lattice is not a stable packing in 3D; next to walls it collapses
    into a denser, disordered one whose kernel sums match the lattice's, so the water settles about 0.8 dx low
    (docs/physics.md). The body-centred lattice starts near the packing the particles keep."""
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    a0 = 2.0 ** (1.0 / 3.0) * dx  # cube side of a bcc cell holding 2 points at density 1/dx^3
    inner = hi[:2] - lo[:2] - 2 * gap
    if np.any(inner <= 0):
        raise ValueError(f"bcc_box: the box is narrower than twice the gap {gap:g} m")
    # sublattices A at gap + i a and B at gap + (i + 1/2) a: B's last point is `gap` from the far side
    n = np.maximum(1, np.round(inner / a0 + 0.5)).astype(int)
    a = inner / np.maximum(n - 0.5, 0.5)
    az = 2.0 * dx**3 / (a[0] * a[1])  # keeps 2 points per a_x a_y a_z cell: density exactly 1/dx^3
    check_build_room(count, "a fluid block", dx)
    layers, left, k = [], int(count), 0
    while left > 0:
        shift = 0.5 * (k % 2)
        xs = lo[0] + gap + (np.arange(n[0]) + shift) * a[0]
        ys = lo[1] + gap + (np.arange(n[1]) + shift) * a[1]
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        layer = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, lo[2] + gap + k * az / 2)])
        if len(layer) > left:
            layer = layer[np.round(np.linspace(0, len(layer) - 1, left)).astype(int)]
        layers.append(layer)
        left -= len(layer)
        k += 1
    return np.concatenate(layers) if layers else np.zeros((0, 3))


def wall_segment(p0, p1, spacing: float) -> np.ndarray:
    """Wall particles along the 2D segment p0 -> p1, ends included, at most `spacing` apart."""
    p0 = np.asarray(p0, dtype=float)
    p1 = np.asarray(p1, dtype=float)
    n = max(1, int(np.ceil(np.linalg.norm(p1 - p0) / spacing - 1e-9)))
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    return p0 + t * (p1 - p0)


def wall_polyline(points, spacing: float) -> np.ndarray:
    """Wall particles along a 2D polyline, shared corners once."""
    pieces = [wall_segment(points[i], points[i + 1], spacing)[(1 if i else 0) :] for i in range(len(points) - 1)]
    return np.concatenate(pieces, axis=0)


def wall_rectangle(p0, u, v, spacing: float) -> np.ndarray:
    """Wall particles on the 3D parallelogram p0 + s u + t v, s, t in [0, 1], edges included."""
    p0, u, v = (np.asarray(a, dtype=float) for a in (p0, u, v))
    nu = max(1, int(np.ceil(np.linalg.norm(u) / spacing - 1e-9)))
    nv = max(1, int(np.ceil(np.linalg.norm(v) / spacing - 1e-9)))
    check_build_room(float(nu + 1) * (nv + 1), "a wall", spacing)
    s, t = np.meshgrid(np.linspace(0, 1, nu + 1), np.linspace(0, 1, nv + 1), indexing="ij")
    return p0 + s.reshape(-1, 1) * u + t.reshape(-1, 1) * v


def unique_points(points: np.ndarray, tolerance: float) -> np.ndarray:
    """Drops points closer than tolerance to an earlier one (shared edges of wall panels)."""
    if len(points) == 0:
        return points
    keys = np.round(points / tolerance).astype(np.int64)
    _, first = np.unique(keys, axis=0, return_index=True)
    return points[np.sort(first)]


def merge_walls(points: np.ndarray, normals: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Drops wall particles closer than tolerance to an earlier one (unique_points), keeping the first
    one's position and the normalised sum of the merged ones' normals (edges and corners of tanks)."""
    if len(points) == 0:
        return points, normals
    keys = np.round(points / tolerance).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    total = np.zeros((len(first), points.shape[1]))
    np.add.at(total, inverse, normals)
    order = np.argsort(first)
    total = total[order]
    length = np.linalg.norm(total, axis=1)
    # opposite normals cancel (a thin wall wetted on both sides): keep the first one's
    keep = length > 1e-6
    total[~keep] = normals[first[order][~keep]]
    return points[first[order]], total / np.linalg.norm(total, axis=1)[:, None]


def hydrostatic_density(z: np.ndarray, surface_z, rho0: float, c0: float, g: float) -> np.ndarray:
    """Density at rest under a free surface at surface_z, inverting the Tait equation of state (gamma = 7):
    rho = rho0 (1 + rho0 g (H - z) / B)^(1/7), B = rho0 c0^2 / 7 (validation README 6.4); C++'s formula
    (_core.hydrostatic_density)."""
    depth = np.asarray(surface_z, dtype=float) - np.asarray(z, dtype=float)
    return np.asarray(_core.hydrostatic_density(depth, float(rho0), float(c0), float(g)), dtype=float)


def estimate_wall_normals(walls: np.ndarray, fluid: np.ndarray, spacing: float) -> np.ndarray:
    """Unit normals of wall particles, pointing into the fluid side: the direction of least spread of the wall
    particles within 2 spacings (a local plane or line fit), turned towards the nearest fluid particle when one
    is within 4 spacings, else towards the fluid's centroid. Right for the walls of tanks and channels (the
    built-in cases); a scene with thin walls wetted on both sides, or a mesh, gives its own normals."""
    n, d = walls.shape
    normals = np.zeros((n, d))
    if n == 0:
        return normals
    radius = 2.0 * spacing
    cells = np.floor(walls / radius).astype(np.int64)
    cov = np.zeros((n, d, d))
    mean = np.zeros((n, d))
    count = np.zeros(n)
    order, keys_sorted, encode = _cell_index(cells)
    for i, j in _candidate_pairs(cells, order, keys_sorted, encode):
        r = walls[j] - walls[i]
        near = np.einsum("ij,ij->i", r, r) <= radius * radius
        i, r = i[near], r[near]
        np.add.at(mean, i, r)
        np.add.at(count, i, 1.0)
        np.add.at(cov, i, r[:, :, None] * r[:, None, :])
    mean /= np.maximum(count, 1.0)[:, None]
    cov = cov / np.maximum(count, 1.0)[:, None, None] - mean[:, :, None] * mean[:, None, :]
    _, vectors = np.linalg.eigh(cov)
    normals = vectors[:, :, 0]  # eigenvalues ascending: the direction of least spread
    towards = np.broadcast_to(fluid.mean(axis=0), walls.shape).copy() if len(fluid) else np.zeros_like(walls)
    if len(fluid):
        nearest, index = nearest_point(walls, fluid, 4.0 * spacing)
        close = np.isfinite(nearest)
        towards[close] = fluid[index[close]]
    flip = np.einsum("ij,ij->i", normals, towards - walls) < 0
    normals[flip] *= -1.0
    return normals / np.maximum(np.linalg.norm(normals, axis=1), 1e-300)[:, None]


def _cell_index(cells: np.ndarray):
    """Sorted cell keys of integer cell coordinates, the order that sorts them, and the key function."""
    base = cells.min(axis=0) - 2
    span = cells.max(axis=0) - base + 3

    def encode(c):
        c = c - base
        key = np.zeros(len(c), dtype=np.int64)
        for axis in range(c.shape[1]):
            key = key * span[axis] + np.clip(c[:, axis], 0, span[axis] - 1)
        return key

    keys = encode(cells)
    order = np.argsort(keys, kind="stable")
    return order, keys[order], encode


def nearest_point(points: np.ndarray, targets: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Distance to and index of the nearest target within radius of each point (inf and -1 where none)."""
    cells_t = np.floor(targets / radius).astype(np.int64)
    cells_p = np.floor(points / radius).astype(np.int64)
    order, keys_sorted, encode = _cell_index(np.concatenate([cells_t, cells_p]))
    keep = order < len(targets)  # index only the targets
    order, keys_sorted = order[keep], keys_sorted[keep]
    best = np.full(len(points), np.inf)
    index = np.full(len(points), -1, dtype=np.int64)
    for i, j in _candidate_pairs(cells_p, order, keys_sorted, encode):
        dist = np.linalg.norm(targets[j] - points[i], axis=1)
        better = (dist < best[i]) & (dist <= radius)
        best[i[better]] = dist[better]
        index[i[better]] = j[better]
    return best, index


def _candidate_pairs(query_cells: np.ndarray, order: np.ndarray, keys_sorted: np.ndarray, encode):
    """Yields (i, j) index arrays: every indexed point j in the 3^d cells around query point i's cell, one
    slot of each cell at a time (vectorised over the queries)."""
    for offset in np.ndindex(*(3,) * query_cells.shape[1]):
        target = encode(query_cells + np.array(offset) - 1)
        lo = np.searchsorted(keys_sorted, target, side="left")
        width = np.searchsorted(keys_sorted, target, side="right") - lo
        for k in range(int(width.max(initial=0))):
            i = np.nonzero(width > k)[0]
            yield i, order[lo[i] + k]
