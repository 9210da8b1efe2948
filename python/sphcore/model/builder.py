# SPDX-License-Identifier: BSD-3-Clause
"""Scenes from real geometry (issue 10): a builder for scene files, in SI units.

    b = SceneBuilder(3, dx=0.02, lo=(-0.1, -0.1, -0.1), hi=(1.1, 0.4, 0.6), t_end=1.0, overrides=overrides)
    b.fluid_box((0, 0, 0), (0.3, 0.3, 0.3))            # or b.fluid_inside_mesh("column.stl")
    b.wall_mesh("tank.stl", resample=True, fluid_side="inside")
    b.wall_mesh("obstacle.stl", resample=True, fluid_side="outside")
    scene = b.build()

Fluid regions: boxes, and the inside of a closed (watertight) triangle mesh, filled on a lattice of spacing dx
(the parity of a vertical ray's crossings). Walls: boxes (the tank faces), planes (3D rectangles), 2D polylines
and triangle meshes read with meshio (STL, OBJ, PLY, VTK, VTU, Gmsh), with wall particles on the mesh nodes or
resampled on the triangles; every wall particle gets a unit normal pointing into the fluid. Everything is checked
here or in Scene.validate before it reaches the C++ core; docs/scenes.md lists the rules and the messages.

meshio is imported only where a mesh file is read (the GPU machines may lack it)."""

from __future__ import annotations

import math
import os
import warnings

import numpy as np

from . import geometry
from .errors import InputError
from .gauges import DischargeGauge, ForceGauge, LevelGauge, LevelLineGauge, PointGauge
from .inlets import Inlet
from .outlets import Outlet
from .parameters import COMMON, resolve
from .scene import Scene

MESH_FORMATS = "STL (.stl), OBJ (.obj), PLY (.ply), VTK (.vtk), VTU (.vtu), Gmsh (.msh)"
#: A mesh larger than this (m) is probably in millimetres.
UNITS_LIMIT_M = 100.0
#: Resampling a mesh into more wall particles than this is refused (a mesh in millimetres, a spacing too fine).
MAX_WALL_PARTICLES = 50_000_000


# ---- meshes -------------------------------------------------------------------------------------------------
class TriMesh:
    """A triangle surface: points (n, 3) and triangles (m, 3) (indices), duplicate points merged, with the name
    it was read from (for messages)."""

    def __init__(self, points: np.ndarray, triangles: np.ndarray, name: str = "mesh"):
        self.points = np.asarray(points, dtype=float)
        self.triangles = np.asarray(triangles, dtype=np.int64)
        self.name = name

    @property
    def extent(self) -> np.ndarray:
        return self.points.max(axis=0) - self.points.min(axis=0)

    def face_vectors(self) -> np.ndarray:
        """(b - a) x (c - a) per triangle: the face normal by the right-hand rule, of length twice the area."""
        a, b, c = (self.points[self.triangles[:, k]] for k in range(3))
        return np.cross(b - a, c - a)

    def area(self) -> float:
        return float(0.5 * np.linalg.norm(self.face_vectors(), axis=1).sum())

    def signed_volume(self) -> float:
        """Positive for a closed mesh whose triangles wind outward (normals out of the enclosed volume)."""
        a, b, c = (self.points[self.triangles[:, k]] for k in range(3))
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)

    def edge_counts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Undirected edges (k, 2), how many triangles share each, and the sum of their directions (+1 for a->b
        with a < b, -1 for b->a): a consistently oriented closed mesh has counts 2 and sums 0."""
        t = self.triangles
        directed = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        sign = np.where(directed[:, 0] < directed[:, 1], 1, -1)
        und = np.sort(directed, axis=1)
        edges, inverse, counts = np.unique(und, axis=0, return_inverse=True, return_counts=True)
        sums = np.zeros(len(edges), dtype=np.int64)
        np.add.at(sums, inverse.ravel(), sign)
        return edges, counts, sums

    def open_edges(self) -> int:
        """Edges not shared by exactly two triangles (0 for a watertight mesh)."""
        _, counts, _ = self.edge_counts()
        return int(np.count_nonzero(counts != 2))

    def inconsistent_edges(self) -> int:
        """Edges shared by two triangles that traverse them the same way (inconsistent winding)."""
        _, counts, sums = self.edge_counts()
        return int(np.count_nonzero((counts == 2) & (sums != 0)))


def _merge_points(points: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merges points that coincide up to 1e-9 of the mesh size (STL repeats every vertex per facet); drops
    unused points and degenerate triangles."""
    size = float(np.ptp(points, axis=0).max()) if len(points) else 1.0
    keys = np.round(points / max(size * 1e-9, 1e-300)).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    tri = inverse[triangles]
    good = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    tri = tri[good]
    used = np.unique(tri)
    remap = np.full(len(first), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return points[first][used], remap[tri]


def load_mesh(source, scale: float = 1.0, dx: float | None = None, domain_extent=None) -> TriMesh:
    """A TriMesh from a file name (meshio: STL, OBJ, PLY, VTK, VTU, Gmsh), a meshio.Mesh or a TriMesh, scaled
    by `scale`. Quads are split into triangles. Bad files are InputErrors naming the file and the formats; a
    mesh larger than 10 x the domain (UNITS_LIMIT_M without a domain) warns that it may be in millimetres."""
    if not (isinstance(scale, (int, float)) and math.isfinite(scale) and scale > 0):
        raise InputError(f"mesh scale={scale!r} must be a positive finite number (0.001 turns millimetres into m)")
    if isinstance(source, TriMesh):
        mesh = TriMesh(source.points * scale, source.triangles, source.name)
    else:
        if isinstance(source, (str, os.PathLike)):
            name = os.fspath(source)
            if not os.path.isfile(name):
                raise InputError(
                    f"mesh file {name} does not exist (or is not a file); sphcore reads {MESH_FORMATS} through meshio"
                )

            import meshio  # only where a mesh file is read (heavy: a tenth of a second; the GPU machines lack it)

            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)  # meshio's STL probe of ASCII files
                    m = meshio.read(name)
            except Exception as exc:  # meshio raises many kinds
                raise InputError(
                    f"cannot read mesh file {name}: {type(exc).__name__}: {exc}; sphcore reads "
                    f"{MESH_FORMATS} through meshio (the format comes from the file's extension)"
                ) from None
        elif hasattr(source, "points") and hasattr(source, "cells"):
            name, m = "meshio mesh", source
        else:
            raise InputError(
                f"a mesh must be a file name, a meshio.Mesh or a sphcore.model.builder.TriMesh, not "
                f"{type(source).__name__}"
            )
        tris = []
        for block in m.cells:
            data = np.asarray(block.data, dtype=np.int64)
            if block.type == "triangle":
                tris.append(data)
            elif block.type == "quad":
                tris.append(np.concatenate([data[:, [0, 1, 2]], data[:, [0, 2, 3]]]))
        points = np.asarray(m.points, dtype=float)
        if points.ndim != 2 or points.shape[1] not in (2, 3) or not tris:
            kinds = ", ".join(sorted({b.type for b in m.cells})) or "none"
            raise InputError(
                f"mesh {name} has no triangles or quads (cell types: {kinds}): sphcore needs a surface "
                f"mesh ({MESH_FORMATS})"
            )
        if points.shape[1] == 2:
            points = np.column_stack([points, np.zeros(len(points))])
        if not np.all(np.isfinite(points)):
            raise InputError(f"mesh {name} has NaN or infinite point coordinates")
        pts, tri = _merge_points(points, np.concatenate(tris))
        mesh = TriMesh(pts * scale, tri, name)
    if len(mesh.triangles) == 0:
        raise InputError(f"mesh {mesh.name} has no triangles of non-zero area")
    _check_units(mesh, scale, domain_extent)
    return mesh


def _check_units(mesh: TriMesh, scale: float, domain_extent) -> None:
    ext = mesh.extent
    lo, hi = mesh.points.min(axis=0), mesh.points.max(axis=0)
    # against the scene's domain when there is one (a spillway's mesh is rightly 100 m and more), else absolute
    if domain_extent is not None:
        big = ext.max() > 10 * float(np.max(domain_extent))
    else:
        big = ext.max() > UNITS_LIMIT_M
    if big:
        spans = " x ".join(f"{e:.4g}" for e in ext)
        warnings.warn(
            f"mesh {mesh.name} spans {spans} (bounding box {np.round(lo, 6).tolist()} to "
            f"{np.round(hi, 6).tolist()}"
            + (f", after scale={scale:g}" if scale != 1.0 else "")
            + "): is it in millimetres? sphcore works in metres; scale it with scale=0.001",
            UserWarning,
            stacklevel=3,
        )


def inside_closed_mesh(points: np.ndarray, mesh: TriMesh) -> np.ndarray:
    """Which points lie inside a watertight triangle mesh: the parity of the crossings of a vertical ray from each
    point up to the mesh, found once per (x, y) column of points (a lattice's points share their columns) among
    the triangles whose footprint covers it (a grid of buckets). Either winding; O(columns x triangles per
    bucket), where a generalised winding number (solid angles) costs O(points x triangles)."""
    tri = mesh.points[mesh.triangles]  # (m, 3, 3)
    inside = np.zeros(len(points), dtype=bool)
    if len(points) == 0 or len(tri) == 0:
        return inside
    extent = float(np.max(mesh.extent)) or 1.0
    # a column's ray is moved by a tiny irrational fraction of the mesh's size, off the triangles' shared edges
    shift = extent * np.array([1.1102230246251565e-9, 2.718281828459045e-9])
    cols, which = np.unique(points[:, :2], axis=0, return_inverse=True)
    which = which.reshape(-1)
    cxy = cols + shift
    lo_t, hi_t = tri[:, :, :2].min(axis=1), tri[:, :, :2].max(axis=1)
    cell = max(float(np.median(np.max(hi_t - lo_t, axis=1))), extent * 1e-6)
    origin = lo_t.min(axis=0)
    i0 = np.floor((lo_t - origin) / cell).astype(np.int64)
    i1 = np.floor((hi_t - origin) / cell).astype(np.int64)
    buckets: dict[tuple[int, int], list[int]] = {}
    for t in range(len(tri)):
        for ix in range(i0[t, 0], i1[t, 0] + 1):
            for iy in range(i0[t, 1], i1[t, 1] + 1):
                buckets.setdefault((ix, iy), []).append(t)
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    order = np.argsort(which, kind="stable")
    starts = np.searchsorted(which[order], np.arange(len(cols) + 1))
    keys = np.floor((cxy - origin) / cell).astype(np.int64)
    for k in range(len(cols)):
        cand = buckets.get((int(keys[k, 0]), int(keys[k, 1])))
        if not cand:
            continue
        cand = np.asarray(cand)
        p = cxy[k]
        ta, tb, tc = a[cand], b[cand], c[cand]
        # barycentric coordinates of the column in each triangle's footprint
        d = (tb[:, 1] - tc[:, 1]) * (ta[:, 0] - tc[:, 0]) + (tc[:, 0] - tb[:, 0]) * (ta[:, 1] - tc[:, 1])
        ok = np.abs(d) > 1e-300
        with np.errstate(divide="ignore", invalid="ignore"):
            u = ((tb[:, 1] - tc[:, 1]) * (p[0] - tc[:, 0]) + (tc[:, 0] - tb[:, 0]) * (p[1] - tc[:, 1])) / d
            v = ((tc[:, 1] - ta[:, 1]) * (p[0] - tc[:, 0]) + (ta[:, 0] - tc[:, 0]) * (p[1] - tc[:, 1])) / d
            w = 1.0 - u - v
        hit = ok & (u >= 0) & (v >= 0) & (w >= 0)
        if not hit.any():
            continue
        z = np.sort(u[hit] * ta[hit, 2] + v[hit] * tb[hit, 2] + w[hit] * tc[hit, 2])
        members = order[starts[k] : starts[k + 1]]
        above = len(z) - np.searchsorted(z, points[members, 2], side="right")
        inside[members] = above % 2 == 1
    return inside


def _oriented_faces(mesh: TriMesh, fluid_side: str | None, flip: bool, what: str) -> np.ndarray:
    """Unit face normals pointing to the fluid side. A closed mesh is oriented by its signed volume, an open one
    (a tank) by the surface's centroid (outward: away from it on average)."""
    fv = mesh.face_vectors()
    n = fv / np.maximum(np.linalg.norm(fv, axis=1), 1e-300)[:, None]
    if fluid_side not in (None, "inside", "outside"):
        raise InputError(
            f"{what}: fluid_side={fluid_side!r}: choose 'inside' (a tank: the fluid is inside the "
            f"surface), 'outside' (an obstacle) or None (the triangles' winding as given)"
        )
    if fluid_side is not None:
        bad = mesh.inconsistent_edges()
        if bad:
            raise InputError(
                f"{what}: mesh {mesh.name} is not consistently oriented ({bad} edges are traversed the "
                f"same way by both their triangles): fix its triangle winding, or pass fluid_side=None "
                f"to take the normals as given"
            )
        if mesh.open_edges() == 0:
            outward = mesh.signed_volume() >= 0
        else:
            centre = mesh.points[mesh.triangles].mean(axis=(0, 1))
            faces_c = mesh.points[mesh.triangles].mean(axis=1)
            area = 0.5 * np.linalg.norm(fv, axis=1)
            outward = float((area * np.einsum("ij,ij->i", n, faces_c - centre)).sum()) >= 0
        if outward != (fluid_side == "outside"):
            n = -n
    return -n if flip else n


# ---- the builder ----------------------------------------------------------------------------------------------
class SceneBuilder:
    """Collects fluid regions and walls in SI units and builds a validated Scene.

    dim: 2 or 3; dx: particle spacing (m); lo, hi: the domain box (m); periodic: one bool per axis; gravity:
    a vector (default -9.81 along the last axis); still_water_level: the height of the still water surface
    (along -gravity, m): sets the initial hydrostatic density (default: the top of the fluid) and the
    hydrostatic density filter's level; parameters: any of sphcore.model.parameters.COMMON (effects included:
    viscosity=, c_rough=, density_treatment=, kernel=), defaults that `overrides` (`--set`) replace."""

    def __init__(
        self,
        dim: int,
        dx: float,
        lo,
        hi,
        periodic=None,
        gravity=None,
        case: str = "my-scene",
        still_water_level: float | None = None,
        hydrostatic: bool = True,
        overrides: dict | None = None,
        spec: dict | None = None,
        **parameters,
    ):
        if dim not in (2, 3):
            raise InputError(f"scene {case}: dim must be 2 or 3, not {dim!r}")
        self.dim, self.case = dim, case
        self.params = resolve(spec or COMMON, dict(dict(parameters, dx=dx), **(overrides or {})), case)
        self.lo = self._vector(lo, "lo")
        self.hi = self._vector(hi, "hi")
        if np.any(self.hi <= self.lo):
            raise InputError(
                f"scene {case}: the domain box has no extent (lo {self.lo.tolist()}, hi "
                f"{self.hi.tolist()}): every hi must exceed its lo"
            )
        if np.any(self.hi - self.lo < self.dx):
            raise InputError(
                f"scene {case}: dx = {self.dx} m is larger than the domain "
                f"({(self.hi - self.lo).tolist()} m): choose a smaller dx"
            )
        periodic = tuple(bool(p) for p in (periodic or (False,) * dim))
        if len(periodic) != dim:
            raise InputError(f"scene {case}: periodic needs {dim} values (one per axis), got {len(periodic)}")
        self.periodic = periodic + (False,) * (3 - dim)
        if gravity is None:
            gravity = [0.0] * (dim - 1) + [-9.81]
        self.gravity = self._vector(gravity, "gravity")
        self.still_water_level = still_water_level
        self.hydrostatic = hydrostatic
        self._fluid: list[np.ndarray] = []
        self._walls: list[np.ndarray] = []
        self._normals: list[np.ndarray] = []
        self._inlets: list[Inlet] = []
        self._outlets: list[Outlet] = []
        self._gauges: list = []

    @property
    def dx(self) -> float:
        return float(self.params["dx"])

    @property
    def wall_spacing(self) -> float:
        """The default wall particle spacing, wall_dx_over_dx x dx."""
        return self.params["wall_dx_over_dx"] * self.dx

    def _vector(self, v, what: str) -> np.ndarray:
        a = np.asarray(v, dtype=float).ravel()
        if a.size != self.dim or not np.all(np.isfinite(a)):
            raise InputError(f"scene {self.case}: {what} must be {self.dim} finite numbers (m), got {v!r}")
        return a

    def _need3d(self, what: str) -> None:
        if self.dim != 3:
            raise InputError(
                f"scene {self.case}: {what} is 3D only (meshes are surfaces); in 2D use fluid_box, "
                f"wall_box and wall_polyline"
            )

    # ---- fluid ----------------------------------------------------------------------------------------------
    def fluid_box(self, lo, hi, lattice: str = "cubic") -> np.ndarray:
        """Fluid on the lattice lo + (i + 1/2) dx filling the box (its volume is exact for whole multiples of dx).
        lattice="bcc" (3D): as many particles on a body-centred lattice of the same number density, dx/2 from the
        box's sides and floor, filled from the floor up; a cubic lattice repacks in 3D and a block of water at rest
        settles about 0.8 dx low (docs/physics.md), the bcc one about 0.1 dx."""
        lo, hi = self._vector(lo, "fluid_box lo"), self._vector(hi, "fluid_box hi")
        if lattice not in ("cubic", "bcc"):
            raise InputError(f"scene {self.case}: fluid_box lattice must be 'cubic' or 'bcc' (got {lattice!r})")
        pts = geometry.lattice_box(lo, hi, self.dx)
        if len(pts) == 0:
            raise InputError(
                f"scene {self.case}: fluid_box {lo.tolist()} to {hi.tolist()} holds no particle: it is "
                f"thinner than dx = {self.dx} m along some axis"
            )
        if lattice == "bcc":
            if self.dim != 3:
                raise InputError(
                    f"scene {self.case}: fluid_box(lattice='bcc') is 3D only (the square lattice is "
                    f"stable in 2D): leave lattice at 'cubic'"
                )
            if np.any(hi[:2] - lo[:2] < 2 * self.dx):
                raise InputError(
                    f"scene {self.case}: fluid_box(lattice='bcc') needs a box at least 2 dx wide "
                    f"along x and y (got {(hi - lo)[:2].tolist()} m at dx = {self.dx} m)"
                )
            pts = geometry.bcc_box(lo, hi, self.dx, len(pts), 0.5 * self.dx)
        self._fluid.append(pts)
        return pts

    def fluid_inside_mesh(self, mesh, scale: float = 1.0, origin=None, where=None) -> np.ndarray:
        """Fluid on the lattice origin + (i + 1/2) dx (origin: the mesh's lowest corner) inside a closed triangle
        mesh (`inside_closed_mesh`: the parity of a vertical ray's crossings). The mesh must be watertight: every
        edge shared by exactly two triangles.
        `where`: a function of the (n, 3) lattice points returning which to fill (a reservoir below its level, a
        full gallery, ...), applied before the inside test."""
        self._need3d("fluid_inside_mesh")
        m = load_mesh(mesh, scale, self.dx, self.hi - self.lo)
        open_edges = m.open_edges()
        if open_edges:
            raise InputError(
                f"scene {self.case}: mesh {m.name} is not watertight: {open_edges} open edge(s) (edges "
                f"not shared by exactly two triangles), so its inside is undefined; fluid_inside_mesh "
                f"needs a closed surface: close the mesh, or fill with fluid_box"
            )
        lo, hi = m.points.min(axis=0), m.points.max(axis=0)
        origin = lo if origin is None else self._vector(origin, "origin")
        start = origin + np.floor((lo - origin) / self.dx) * self.dx
        pts = geometry.lattice_box(start, hi + self.dx, self.dx)
        if where is not None:
            keep = np.asarray(where(pts), dtype=bool)
            if keep.shape != (len(pts),):
                raise InputError(
                    f"scene {self.case}: fluid_inside_mesh's where() must return one bool per point "
                    f"(got shape {keep.shape} for {len(pts)} points)"
                )
            pts = pts[keep]
        pts = pts[inside_closed_mesh(pts, m)]
        if len(pts) == 0:
            raise InputError(
                f"scene {self.case}: mesh {m.name} holds no lattice point at dx = {self.dx} m (it spans "
                f"{m.extent.tolist()} m): choose a smaller dx"
            )
        self._fluid.append(pts)
        return pts

    # ---- walls ----------------------------------------------------------------------------------------------
    def _add_walls(self, pts: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        normals = normals / np.maximum(np.linalg.norm(normals, axis=1), 1e-300)[:, None]
        self._walls.append(pts)
        self._normals.append(normals)
        return pts, normals

    def wall_polyline(self, points, fluid_side: str = "left", spacing: float | None = None):
        """2D: wall particles along a polyline, at most `spacing` apart (default wall_dx_over_dx dx); normals
        perpendicular to the segments, on the fluid's side ("left" or "right" of the direction of travel),
        averaged at the corners."""
        if self.dim != 2:
            raise InputError(f"scene {self.case}: wall_polyline is 2D; in 3D use wall_box, wall_plane or wall_mesh")
        if fluid_side not in ("left", "right"):
            raise InputError(f"scene {self.case}: wall_polyline fluid_side={fluid_side!r}: choose 'left' or 'right'")
        s = self.wall_spacing if spacing is None else spacing
        pts_all, nrm_all = [], []
        sign = 1.0 if fluid_side == "left" else -1.0
        points = [self._vector(p, "polyline point") for p in points]
        for i in range(len(points) - 1):
            seg = geometry.wall_segment(points[i], points[i + 1], s)[(1 if i else 0) :]
            t = points[i + 1] - points[i]
            n = sign * np.array([-t[1], t[0]]) / max(np.linalg.norm(t), 1e-300)
            nrm = np.tile(n, (len(seg), 1))
            if i:
                nrm_all[-1][-1] = nrm_all[-1][-1] + n  # the shared corner: both segments' normals
            pts_all.append(seg)
            nrm_all.append(nrm)
        return self._add_walls(np.concatenate(pts_all), np.concatenate(nrm_all))

    def wall_box(self, lo, hi, open_top: bool = True, spacing: float | None = None):
        """The walls of a tank on the faces of the box [lo, hi] (the top face left out with open_top; the top is
        the face against gravity's last axis), normals inward. 2D: the polyline up - down - across - up."""
        lo, hi = self._vector(lo, "wall_box lo"), self._vector(hi, "wall_box hi")
        s = self.wall_spacing if spacing is None else spacing
        if self.dim == 2:
            (x0, z0), (x1, z1) = lo, hi
            path = [(x0, z1), (x0, z0), (x1, z0), (x1, z1)]
            if not open_top:
                path.append((x0, z1))
            return self.wall_polyline(path, "left", s)
        L = hi - lo
        e = np.eye(3) * L
        panels = [  # (corner, u, v, inward normal)
            (lo, e[0], e[1], (0, 0, 1)),
            (lo, e[0], e[2], (0, 1, 0)),
            (lo + e[1], e[0], e[2], (0, -1, 0)),
            (lo, e[1], e[2], (1, 0, 0)),
            (lo + e[0], e[1], e[2], (-1, 0, 0)),
        ]
        if not open_top:
            panels.append((lo + e[2], e[0], e[1], (0, 0, -1)))
        pts = [geometry.wall_rectangle(c, u, v, s) for c, u, v, _ in panels]
        nrm = [np.tile(np.asarray(n, float), (len(p), 1)) for p, (_, _, _, n) in zip(pts, panels)]
        p, n = geometry.merge_walls(np.concatenate(pts), np.concatenate(nrm), 0.25 * s)
        return self._add_walls(p, n)

    def wall_plane(self, point, normal, size, spacing: float | None = None):
        """3D: a rectangular wall of size (a, b) centred on `point`, perpendicular to `normal` (which points into
        the fluid)."""
        self._need3d("wall_plane")
        point, normal = self._vector(point, "wall_plane point"), self._vector(normal, "wall_plane normal")
        nn = np.linalg.norm(normal)
        if nn == 0:
            raise InputError(f"scene {self.case}: wall_plane normal is zero")
        normal = normal / nn
        helper = np.eye(3)[int(np.argmin(np.abs(normal)))]
        u = np.cross(normal, helper)
        u /= np.linalg.norm(u)
        v = np.cross(normal, u)
        a, b = float(size[0]), float(size[1])
        s = self.wall_spacing if spacing is None else spacing
        pts = geometry.wall_rectangle(point - 0.5 * a * u - 0.5 * b * v, a * u, b * v, s)
        return self._add_walls(pts, np.tile(normal, (len(pts), 1)))

    def wall_mesh(self, mesh, resample=True, fluid_side: str | None = "inside", flip: bool = False, scale: float = 1.0):
        """3D: wall particles on a triangle mesh (file, meshio.Mesh or TriMesh). resample: True (the wall spacing
        wall_dx_over_dx dx), a spacing in m, or None/False (one particle per mesh node, as given). fluid_side:
        "inside" (a tank), "outside" (an obstacle) or None (normals by the triangles' winding, right-hand rule);
        flip reverses. Normals: face normals (averaged where a resampled point lies on several faces); on the
        nodes, area-weighted vertex normals."""
        self._need3d("wall_mesh")
        m = load_mesh(mesh, scale, self.dx, self.hi - self.lo)
        what = f"scene {self.case}: wall_mesh"
        normals = _oriented_faces(m, fluid_side, flip, what)
        if resample is None or resample is False:
            area = 0.5 * np.linalg.norm(m.face_vectors(), axis=1)
            vn = np.zeros_like(m.points)
            for k in range(3):
                np.add.at(vn, m.triangles[:, k], normals * area[:, None])
            edges, _, _ = m.edge_counts()
            longest = float(np.linalg.norm(m.points[edges[:, 0]] - m.points[edges[:, 1]], axis=1).max())
            if longest > 2.0 * self.wall_spacing:
                warnings.warn(
                    f"{what}: the nodes of mesh {m.name} are up to {longest:.3g} m apart, more than 2 x the "
                    f"wall spacing {self.wall_spacing:.3g} m: fluid can pass between the wall particles; "
                    f"use resample=True (or a finer mesh)",
                    UserWarning,
                    stacklevel=2,
                )
            return self._add_walls(m.points.copy(), vn)
        s = self.wall_spacing if resample is True else float(resample)
        if not (math.isfinite(s) and s > 0):
            raise InputError(f"{what}: resample={resample!r} must be True, None or a positive spacing in m")
        estimate = 2.0 * m.area() / (s * s)
        if estimate > MAX_WALL_PARTICLES:
            raise InputError(
                f"{what}: resampling mesh {m.name} (area {m.area():.4g} m^2, spans "
                f"{' x '.join(f'{e:.4g}' for e in m.extent)}) at {s:.3g} m would make about "
                f"{estimate:.3g} wall particles: is it in millimetres? scale it with scale=0.001, or "
                f"choose a larger spacing"
            )
        pts, nrm = _resample(m, normals, s)
        return self._add_walls(pts, nrm)

    # ---- inflow and outflow ---------------------------------------------------------------------------------
    def _unit(self, v, what: str) -> np.ndarray:
        v = self._vector(v, what)
        n = float(np.linalg.norm(v))
        if not (n > 0 and math.isfinite(n)):
            raise InputError(f"scene {self.case}: {what} must be a nonzero vector, got {v.tolist()}")
        return v / n

    def inlet(
        self,
        centre,
        normal,
        discharge,
        width: float = 0.0,
        height: float = 0.0,
        diameter: float = 0.0,
        tangent=None,
        name: str | None = None,
        density=None,
        buffer: float = 0.0,
    ) -> Inlet:
        """An inlet (inflow.py) feeding `discharge` Q (m^2/s in 2D, m^3/s in 3D; a number or a table
        [(t, Q), ...], piecewise linear) along `normal` (into the domain; normalised here): 2D a segment of
        `width`; 3D a rectangle `width` x `height` (width along `tangent`, default horizontal) or, with
        `diameter`, a circle. `buffer`: the length (m) of the zone downstream of the inlet whose fluid moves at
        the inlet's velocity (a submerged inlet needs one, e.g. 4 dx; 0: a free jet)."""
        inlet = Inlet(
            centre=self._vector(centre, "inlet centre"),
            normal=self._unit(normal, "inlet normal"),
            width=float(width),
            height=float(height),
            diameter=float(diameter),
            discharge=discharge,
            dx=self.dx,
            name=name or f"inlet{len(self._inlets) + 1}",
            density=density,
            tangent=None if tangent is None else self._unit(tangent, "inlet tangent"),
            buffer=float(buffer),
        )
        self._inlets.append(inlet)
        return inlet

    def outlet(self, point, normal, name: str | None = None, **held) -> Outlet:
        """An outlet plane (outlets.py) through `point`, `normal` pointing out of the domain (normalised here):
        fluid beyond it leaves the run and is counted in particles_out. `level=` (and zone, slab, gain, bed, width)
        holds the water at its section at that level (docs/inflow.md)."""
        outlet = Outlet(
            self._vector(point, "outlet point"),
            self._unit(normal, "outlet normal"),
            name=name or f"outlet{len(self._outlets) + 1}",
            **held,
        )
        self._outlets.append(outlet)
        return outlet

    # ---- gauges (computed on the device; gauge_set.py, docs/gauges.md) ----------------------------------------
    def point_gauge(self, name: str, point) -> PointGauge:
        """Velocity and pressure at a point (columns vx_/vz_<name>_m_s, p_<name>_Pa)."""
        return self._gauge(PointGauge(name, tuple(self._vector(point, f"gauge {name} point"))))

    def level_gauge(self, name: str, point, bottom: float | None = None, top: float | None = None) -> LevelGauge:
        """Free-surface level above a horizontal position (column level_<name>_m)."""
        return self._gauge(LevelGauge(name, tuple(np.atleast_1d(np.asarray(point, float))), bottom, top))

    def level_line(
        self, name: str, start, end, n: int, bottom: float | None = None, top: float | None = None
    ) -> LevelLineGauge:
        """Levels at n points from start to end (columns level_<name>_<k>_m; profiles in gauges.h5)."""
        return self._gauge(
            LevelLineGauge(
                name,
                tuple(np.atleast_1d(np.asarray(start, float))),
                tuple(np.atleast_1d(np.asarray(end, float))),
                int(n),
                bottom,
                top,
            )
        )

    def discharge_gauge(self, name: str, points, direction, thickness: float | None = None) -> DischargeGauge:
        """Discharge through a segment (2D: two points) or plane polygon (3D), positive along `direction`
        (column q_<name>_m2s in 2D, q_<name>_m3s in 3D)."""
        return self._gauge(
            DischargeGauge(name, np.asarray(points, float), tuple(np.asarray(direction, float)), thickness)
        )

    def force_gauge(self, name: str, lo, hi) -> ForceGauge:
        """The fluid's force on the wall particles in the box [lo, hi] (columns fx_<name>_N, ...)."""
        return self._gauge(
            ForceGauge(name, tuple(self._vector(lo, f"gauge {name} lo")), tuple(self._vector(hi, f"gauge {name} hi")))
        )

    def _gauge(self, gauge):
        self._gauges.append(gauge)
        return gauge

    # ---- the scene ------------------------------------------------------------------------------------------
    def build(self) -> Scene:
        """The Scene: fluid (hydrostatic density under the still-water level or the fluid's top unless
        hydrostatic=False), walls with their normals, depth_max from the fluid's extent along gravity. Raises
        InputError on bad input (Scene.validate's checks included); Scene.validate's warnings come when the
        scene is validated again before a run (`sphcore run`), or call scene.validate()."""
        d = self.dim
        fluid = np.concatenate(self._fluid) if self._fluid else np.zeros((0, d))
        if len(self._fluid) > 1:
            fluid = geometry.unique_points(fluid, 0.25 * self.dx)  # overlapping regions: one particle per site
        walls = np.concatenate(self._walls) if self._walls else np.zeros((0, d))
        normals = np.concatenate(self._normals) if self._normals else np.zeros((0, d))
        if len(self._walls) > 1:
            walls, normals = geometry.merge_walls(walls, normals, 0.25 * self.wall_spacing)
        g = float(np.linalg.norm(self.gravity))
        up = -self.gravity / g if g > 0 else np.eye(d)[d - 1]
        height = fluid @ up if len(fluid) else np.zeros(0)
        if self.still_water_level is not None:
            surface = float(self.still_water_level)
        else:
            surface = float(height.max()) + 0.5 * self.dx if len(fluid) else 0.0
        depth = max(surface - float(height.min()) + 0.5 * self.dx, self.dx) if len(fluid) else self.dx
        scene = Scene(
            case=self.case,
            dim=d,
            params=dict(self.params),
            lo=self.lo.copy(),
            hi=self.hi.copy(),
            fluid=fluid,
            walls=walls,
            gravity=self.gravity.copy(),
            depth_max=depth,
            periodic=self.periodic,
            still_water_level=self.still_water_level,
            wall_normals=normals if len(walls) else None,
            inlets=list(self._inlets),
            outlets=list(self._outlets),
            device_gauges=list(self._gauges),
        )
        if self.hydrostatic and g > 0 and len(fluid):
            scene.fluid_rho = geometry.hydrostatic_density(height, surface, self.params["rho0"], scene.sound_speed, g)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # they come once, from the validation before the run
            scene.validate()
        return scene


def _resample(m: TriMesh, normals: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray]:
    """Points on every triangle at most about s apart: a grid along the two edges from the vertex with the
    largest angle (the right angle of a rectangle's half, so a rectangle split in two gives the same regular grid
    as geometry.wall_rectangle), merged where triangles share edges."""
    tri = m.points[m.triangles]
    pts, nrm = [], []
    for t, n in zip(tri, normals):
        # the vertex at the largest angle: opposite the longest edge
        lengths = [np.linalg.norm(t[(k + 2) % 3] - t[(k + 1) % 3]) for k in range(3)]
        k = int(np.argmax(lengths))
        a, b, c = t[k], t[(k + 1) % 3], t[(k + 2) % 3]
        nu = max(1, int(np.ceil(np.linalg.norm(b - a) / s - 1e-9)))
        nv = max(1, int(np.ceil(np.linalg.norm(c - a) / s - 1e-9)))
        i, j = np.meshgrid(np.arange(nu + 1), np.arange(nv + 1), indexing="ij")
        u, v = (i / nu).ravel(), (j / nv).ravel()
        inside = u + v <= 1 + 1e-9
        p = a + u[inside, None] * (b - a) + v[inside, None] * (c - a)
        pts.append(p)
        nrm.append(np.tile(n, (len(p), 1)))
    return geometry.merge_walls(np.concatenate(pts), np.concatenate(nrm), 0.25 * s)
