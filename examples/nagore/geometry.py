# SPDX-License-Identifier: BSD-3-Clause
"""The Nagore dam's morning-glory spillway (../shared/reference/METHOD.md, "The case study"; issue 28) built
procedurally as one watertight triangle mesh of the fluid's domain, normals into the fluid, in local coordinates:
z = 0 at the gallery floor's entrance (563.77 m a.s.l., DATUM_M), the shaft's axis at x = y = 0, the gallery
running along +x. Levels in m a.s.l. are z + DATUM_M.

What the paper gives and what is kept (METHOD.md):
- crest: circular, radius 6.98 m at 588 m, a tower on the upstream side (-x) cutting 37.91 deg of the circle.
  The paper's figures do not close: 6.98 m less a 37.91 deg cut leaves 39.24 m of crest, not the 38.23 m stated
  (which needs a 46.2 deg cut). **Kept: the radius and the angle** (39.24 m of crest).
- crest profile for Ho = 3.5 m, meeting a shaft of radius 3.80 m tangentially at 581.83 m. A WES profile cannot
  turn vertical over the 3.18 m between crest and shaft (it drops 1.46 m of the 6.17 m there), and neither can a
  circular arc tangent to the shaft's wall at 581.83 m (its centre is level with that point, so it rises at most
  the 3.18 m it runs). No circular-crest (USBR) coordinates are at hand, so **the WES crest (downstream y/Ho =
  -0.5 (x/Ho)^1.85 to 1.0 m from the apex, upstream the two circles of radius 0.5 Ho and 0.2 Ho) is joined to the
  shaft by a cubic curve tangent to both** (`crest_join`; the profile's coordinates: `crest_profile_table`).
- shaft circular, radius 3.80 m, from 581.83 m down to 575.31 m; then a bend (a quarter circle in the x-z plane)
  to the outlet, whose exit section is an ellipse 9.00 m wide (the major axis, horizontal) and 5.75 m high, tangent
  to the floor at 563.83 m; the section changes linearly along the bend from the shaft's circle to the ellipse.
- a transition from the ellipse to the rectangular gallery 9.00 x 5.75 m with chamfered top corners; the gallery
  68.15 m long on a 1 % slope from 563.77 m; a flip bucket with its lip at 569.50 m.

Guessed (METHOD.md does not say; each a parameter of `build`): the transition's length, 6 m on the same 1 % slope
(so that the ellipse's floor at 563.83 m meets the gallery's at 563.77 m); the chamfers, 1.0 m; the bucket, a
circular arc of radius 20 m tangent to the gallery's floor, rising to the lip (a lip angle of 47 deg); the bucket
open above its flow, as the real one is: its sections vertical, their roof rising from the gallery's roof at the
bucket's start to `tail_roof` (10 m) over the lip; beyond the lip the bucket's downstream face drops over 1 m to a
pool 9 m wide and 40 m long with its floor at the gallery's end level (563.09 m), under that roof (the downstream
reservoir, where the level is held, the jet's landing within it), closed at its end. Until 2026-12-22 the conduit's
roof followed the bucket's floor and the lip's tilted section was carried downstream with its floor at the lip's
level: a roof 3.9 m over the lip, below the 5.6 m critical depth of 42 m^2/s, and the level held over the lip, both
of which drowned the gallery in every GPU run (docs/spillway.md); the reservoir,
a cylinder of radius 18 m around the shaft with its floor at 580 m (P = 8 m below the crest, P / Ho = 2.3) and a lid
at 595 m; the tower, a solid sector from the shaft's wall to the crest's upstream face, up to 593 m (above every
studied reservoir level).

`build()` returns a `Spillway` (points, triangles, the kept dimensions); `write(path)` writes it with meshio (STL,
OBJ, VTK, ... by extension). The mesh is watertight (every edge in exactly two triangles, each once per sense) and
oriented with its normals into the fluid (the enclosed volume is negative under the outward convention):
tests/python/test_spillway.py checks it with the dimensions kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

DATUM_M = 563.77  #: m a.s.l. of local z = 0 (the gallery floor's entrance)
CREST_M = 588.0
CREST_RADIUS = 6.98
TOWER_CUT_DEG = 37.91
HO = 3.5
SHAFT_RADIUS = 3.80
SHAFT_TANGENT_M = 581.83
SHAFT_BOTTOM_M = 575.31
ELLIPSE_WIDTH, ELLIPSE_HEIGHT = 9.00, 5.75
ELLIPSE_FLOOR_M = 563.83
GALLERY_WIDTH, GALLERY_HEIGHT = 9.00, 5.75
GALLERY_LENGTH, GALLERY_SLOPE = 68.15, 0.01
LIP_M = 569.50


def wes_downstream(x: np.ndarray, ho: float = HO) -> np.ndarray:
    """The WES crest's downstream face below the apex, y = -0.5 Ho (x / Ho)^1.85 (x >= 0 downstream)."""
    return -0.5 * ho * (np.asarray(x) / ho) ** 1.85


def _wes_slope(x: float, ho: float = HO) -> float:
    return -0.5 * 1.85 * (x / ho) ** 0.85


def crest_join(x1: float = 1.0, n: int = 24, ho: float = HO) -> np.ndarray:
    """(r, z) of the curve from the WES face at x1 downstream of the apex to the shaft's wall at its tangency
    point, tangent to both: a cubic Hermite curve whose end tangents are the WES face's direction and the vertical,
    each of the chord's length. Not a circular arc: an arc tangent to the vertical wall at the tangency point has its
    centre level with that point, so it rises at most as far as it runs (3.18 m between crest and shaft), while the
    crest stands 6.17 m above the tangency point."""
    zc, zt = CREST_M - DATUM_M, SHAFT_TANGENT_M - DATUM_M
    J = np.array([CREST_RADIUS - x1, zc + float(wes_downstream(x1, ho))])
    T = np.array([SHAFT_RADIUS, zt])
    slope = -_wes_slope(x1, ho)  # dz/dr at J (> 0: the face rises outwards)
    d0 = -np.array([1.0, slope]) / math.hypot(1.0, slope)  # inwards and down
    d1 = np.array([0.0, -1.0])
    L = float(np.linalg.norm(T - J))
    s = np.linspace(0.0, 1.0, n)[:, None]
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * J + h10 * L * d0 + h01 * T + h11 * L * d1  # from J to T


def crest_profile(x1: float = 1.0, n_join: int = 24, n_wes: int = 12, n_up: int = 12) -> np.ndarray:
    """(r, z) of the crest from the shaft's tangency point (r = 3.80 m, local z of 581.83 m) out along the join
    (`crest_join`), the WES face from x1, the apex (r = 6.98 m, 588 m) and the upstream circles to the vertical
    upstream face's top."""
    zc = CREST_M - DATUM_M
    join = crest_join(x1, n_join)[::-1]  # from the shaft out to the WES face
    x = np.linspace(x1, 0.0, n_wes)[1:]
    wes = np.column_stack([CREST_RADIUS - x, zc + wes_downstream(x)])
    # upstream of the apex (r > Rs): the WES circles, R1 = 0.5 Ho to 0.175 Ho upstream, then R2 = 0.2 Ho to
    # 0.282 Ho, where the face turns vertical
    r1, r2 = 0.5 * HO, 0.2 * HO
    a1 = math.asin(0.175 * HO / r1)
    s = np.linspace(0.0, a1, n_up // 2 + 1)[1:]
    up1 = np.column_stack([CREST_RADIUS + r1 * np.sin(s), zc - r1 * (1 - np.cos(s))])
    # the second circle is tangent to the first at its end (its centre on the same normal) and vertical at its own
    # end, about 0.3 Ho upstream of the apex
    c2 = up1[-1] - r2 * np.array([np.sin(a1), np.cos(a1)])
    s2 = np.linspace(a1, math.pi / 2, n_up - n_up // 2 + 1)[1:]
    up2 = np.column_stack([c2[0] + r2 * np.sin(s2), c2[1] + r2 * np.cos(s2)])
    return np.vstack([join, wes, up1, up2])


def crest_profile_table() -> list[tuple[float, float, float]]:
    """The crest profile's coordinates as a list of (r in m, z local in m, level in m a.s.l.)."""
    return [(float(r), float(z), float(z) + DATUM_M) for r, z in crest_profile()]


def _resample(poly: np.ndarray, n: int) -> np.ndarray:
    """n points evenly by arc length along a polyline (its ends kept)."""
    seg = np.linalg.norm(np.diff(poly, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    u = np.linspace(0.0, s[-1], n)
    return np.column_stack([np.interp(u, s, poly[:, k]) for k in range(poly.shape[1])])


def _star_radius_polygon(poly: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """The distance from the origin to a star-shaped polygon (counter-clockwise vertices) along each angle."""
    out = np.empty(len(phi))
    for i, p in enumerate(phi):
        d = np.array([math.cos(p), math.sin(p)])
        best = math.inf
        for a, b in zip(poly, np.roll(poly, -1, axis=0)):
            e = b - a
            den = d[0] * (-e[1]) - d[1] * (-e[0])
            if abs(den) < 1e-14:
                continue
            t = (a[0] * (-e[1]) - a[1] * (-e[0])) / den  # ray parameter
            s = (d[0] * a[1] - d[1] * a[0]) / den  # edge parameter
            if t > 0 and -1e-12 <= s <= 1 + 1e-12:
                best = min(best, t)
        out[i] = best
    return out


def _ellipse_radius(a_u: float, b_v: float, phi: np.ndarray) -> np.ndarray:
    return 1.0 / np.sqrt((np.cos(phi) / a_u) ** 2 + (np.sin(phi) / b_v) ** 2)


@dataclass
class Spillway:
    points: np.ndarray  #: (n, 3) m, local coordinates
    triangles: np.ndarray  #: (m, 3) vertex indices, counter-clockwise seen from the fluid
    dims: dict = field(default_factory=dict)  #: the dimensions kept and guessed (m, m a.s.l., deg)
    crest: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  #: the crest profile (r, z)

    def mesh(self):
        """The mesh as a meshio.Mesh (what SceneBuilder.wall_mesh and fluid_inside_mesh take)."""
        import meshio

        return meshio.Mesh(self.points, [("triangle", self.triangles)])

    def write(self, path) -> None:
        self.mesh().write(str(path))


def build(
    n_around: int = 72,
    transition_length: float = 6.0,
    chamfer: float = 1.0,
    bucket_radius: float = 20.0,
    reservoir_radius: float = 18.0,
    reservoir_floor_m: float = 580.0,
    lid_m: float = 595.0,
    tower_top_m: float = 593.0,
    tail_length: float = 40.0,
    tail_roof: float = 10.0,
    tail_drop: float = 1.0,
    spacing: float = 1.0,
) -> Spillway:
    """The spillway's domain as a watertight mesh; `n_around`: points around every section (the cut's two angles
    are added), `spacing`: about the triangles' length along the conduit (m). The bucket's sections are vertical, its
    roof rising from the gallery's to `tail_roof` over the lip; beyond the lip its face drops over `tail_drop` (m along
    x) to a pool `tail_length` long with its floor at the gallery's end level and its roof `tail_roof` over the lip
    (where the downstream level is held), closed there."""
    zt = SHAFT_TANGENT_M - DATUM_M
    zb = SHAFT_BOTTOM_M - DATUM_M
    z_floor = reservoir_floor_m - DATUM_M
    z_lid, z_tower = lid_m - DATUM_M, tower_top_m - DATUM_M
    half_cut = math.radians(TOWER_CUT_DEG) / 2
    # angles around the shaft's axis (world x from the axis = 0; the tower centred on -x, at pi)
    base = np.linspace(0.0, 2 * math.pi, n_around, endpoint=False)
    cut = (math.pi - half_cut, math.pi + half_cut)
    angles = np.unique(np.concatenate([base, cut]))
    in_tower = (angles > cut[0] + 1e-9) & (angles < cut[1] - 1e-9)

    # ---- the revolved part: crest (or tower), reservoir floor, outer wall, lid -------------------------------
    crest = crest_profile()
    r_face = crest[-1, 0]
    face = np.array([[r_face, crest[-1, 1]], [r_face, z_floor]])
    apex = int(np.argmax(crest[:, 0] >= CREST_RADIUS - 1e-12))
    n_face = max(2, int(math.ceil((face[0, 1] - face[1, 1]) / spacing)) + 1)
    # the crest's profile and the tower's (in the cut) have the same number of points, and share the upstream
    # face's (the tower stands on it), so the tower's radial walls are exactly where the two differ
    s1 = _resample(crest[: apex + 1], 24)  # the shaft's wall to the apex
    s2 = _resample(crest[apex:], 12)  # the apex over the upstream circles to the face's top
    t1 = _resample(np.array([[SHAFT_RADIUS, zt], [SHAFT_RADIUS, z_tower]]), 24)  # the tower's inner face
    t2 = _resample(np.array([[SHAFT_RADIUS, z_tower], [r_face, z_tower], face[0]]), 12)  # its top, its outer face
    down = _resample(face, n_face)  # the upstream face, down to the reservoir's floor
    n_floor = max(2, int(math.ceil((reservoir_radius - r_face) / spacing)) + 1)
    n_wall = max(2, int(math.ceil((z_lid - z_floor) / spacing)) + 1)
    n_lid = max(2, int(math.ceil(reservoir_radius / spacing)) + 1)
    rest = np.vstack(
        [
            np.column_stack([np.linspace(r_face, reservoir_radius, n_floor), np.full(n_floor, z_floor)])[1:],
            np.column_stack([np.full(n_wall, reservoir_radius), np.linspace(z_floor, z_lid, n_wall)])[1:],
            np.column_stack([np.linspace(reservoir_radius, 0.0, n_lid), np.full(n_lid, z_lid)])[1:],
        ]
    )
    crest_prof = np.vstack([s1, s2[1:], down[1:], rest])
    tower_prof = np.vstack([t1, t2[1:], down[1:], rest])
    # each angle's ring; at the cut's two angles both profiles (the tower's radial walls between them)
    rings = []
    for a, tower in zip(angles, in_tower):
        prof = tower_prof if tower else crest_prof
        if abs(a - cut[0]) < 1e-9:
            rings += [(a, crest_prof), (a, tower_prof)]
        elif abs(a - cut[1]) < 1e-9:
            rings += [(a, tower_prof), (a, crest_prof)]
        else:
            rings.append((a, prof))
    pts, tris = [], []

    def ring3d(a, prof):
        return np.column_stack([prof[:, 0] * math.cos(a), prof[:, 0] * math.sin(a), prof[:, 1]])

    rev = [ring3d(a, prof) for a, prof in rings]
    k = len(crest_prof)
    for r in rev:
        pts.append(r)
    for i in range(len(rev)):
        j = (i + 1) % len(rev)
        for m in range(k - 1):
            a0, a1 = i * k + m, i * k + m + 1
            b0, b1 = j * k + m, j * k + m + 1
            tris += [(a0, b0, b1), (a0, b1, a1)]
    offset = len(rev) * k

    # ---- the conduit: shaft, bend, transition, gallery, bucket (one loft) ---------------------------------
    centre_z_exit = ELLIPSE_FLOOR_M - DATUM_M + ELLIPSE_HEIGHT / 2
    bend_r = zb - centre_z_exit
    path, tangent, size = [], [], []  # centre, tangent, section (kind, s)
    n_shaft = max(2, int(math.ceil((zt - zb) / spacing)) + 1)
    for z in np.linspace(zt, zb, n_shaft):
        path.append((0.0, 0.0, z))
        tangent.append((0.0, 0.0, -1.0))
        size.append(("circle", 0.0))
    n_bend = max(3, int(math.ceil(bend_r * math.pi / 2 / spacing)) + 1)
    for s in np.linspace(0.0, 1.0, n_bend)[1:]:
        a = s * math.pi / 2
        path.append((bend_r * (1 - math.cos(a)), 0.0, zb - bend_r * math.sin(a)))
        tangent.append((math.sin(a), 0.0, -math.cos(a)))
        size.append(("bend", s))
    x0 = bend_r
    floor0 = ELLIPSE_FLOOR_M - DATUM_M
    n_tr = max(2, int(math.ceil(transition_length / spacing)) + 1)
    slope_t = np.array([1.0, 0.0, -GALLERY_SLOPE]) / math.hypot(1.0, GALLERY_SLOPE)
    for s in np.linspace(0.0, 1.0, n_tr)[1:]:
        x = x0 + s * transition_length
        floor = floor0 - GALLERY_SLOPE * s * transition_length
        height = ELLIPSE_HEIGHT + s * (GALLERY_HEIGHT - ELLIPSE_HEIGHT)
        path.append((x, 0.0, floor + height / 2))
        tangent.append(tuple(slope_t))
        size.append(("transition", s))
    x_gallery = x0 + transition_length
    gallery_floor0 = floor0 - GALLERY_SLOPE * transition_length
    n_gal = max(2, int(math.ceil(GALLERY_LENGTH / spacing)) + 1)
    for s in np.linspace(0.0, 1.0, n_gal)[1:]:
        x = x_gallery + s * GALLERY_LENGTH
        path.append((x, 0.0, gallery_floor0 - GALLERY_SLOPE * s * GALLERY_LENGTH + GALLERY_HEIGHT / 2))
        tangent.append(tuple(slope_t))
        size.append(("gallery", 1.0))
    # the bucket: the floor on an arc of bucket_radius tangent to the 1 % floor, up to the lip
    end_floor = gallery_floor0 - GALLERY_SLOPE * GALLERY_LENGTH
    x_end = x_gallery + GALLERY_LENGTH
    start = -math.atan(GALLERY_SLOPE)
    rise = (LIP_M - DATUM_M) - end_floor
    # the floor z(angle) = end_floor + R (cos(start) - cos(angle)) along the arc from `start`
    lip = math.acos(math.cos(start) - rise / bucket_radius)
    n_bk = max(3, int(math.ceil(bucket_radius * (lip - start) / spacing)) + 1)
    cx = x_end - bucket_radius * math.sin(start)
    cz = end_floor + bucket_radius * math.cos(start)
    # vertical sections (the floor rises to 47 deg, so no two cross), the roof rising linearly in x from the
    # gallery's at the bucket's start to tail_roof over the lip: the bucket is open above its flow
    x_lip = cx + bucket_radius * math.sin(lip)
    z_lip = LIP_M - DATUM_M
    roof0, roof1 = end_floor + GALLERY_HEIGHT, z_lip + tail_roof
    for a in np.linspace(start, lip, n_bk)[1:]:
        x, z = cx + bucket_radius * math.sin(a), cz - bucket_radius * math.cos(a)
        roof = roof0 + (roof1 - roof0) * (x - x_end) / (x_lip - x_end)
        path.append((x, 0.0, 0.5 * (z + roof)))
        tangent.append((1.0, 0.0, 0.0))
        size.append(("open", roof - z))
    # the bucket's downstream face, down to the pool's floor (the gallery's end level) under the open roof, then the
    # pool: the domain's end
    n_tail = max(2, int(math.ceil(tail_length / spacing)) + 1)
    for x in np.linspace(x_lip + tail_drop, x_lip + tail_length, n_tail):
        path.append((x, 0.0, 0.5 * (end_floor + roof1)))
        tangent.append((1.0, 0.0, 0.0))
        size.append(("open", roof1 - end_floor))

    def rect(height: float) -> np.ndarray:  # (u up, v across): counter-clockwise in (u, v)
        half_w, half_h = GALLERY_WIDTH / 2, height / 2
        return np.array(
            [
                [-half_h, -half_w],
                [-half_h, half_w],
                [half_h - chamfer, half_w],
                [half_h, half_w - chamfer],
                [half_h, -half_w + chamfer],
                [half_h - chamfer, -half_w],
            ]
        )

    r_rect = _star_radius_polygon(rect(GALLERY_HEIGHT), angles)
    r_ellipse = _ellipse_radius(ELLIPSE_HEIGHT / 2, ELLIPSE_WIDTH / 2, angles)
    y_hat = np.array([0.0, 1.0, 0.0])
    loft = []
    for c, t, (kind, s) in zip(path, tangent, size):
        t = np.asarray(t) / np.linalg.norm(t)
        e_u = np.cross(t, y_hat)
        if kind == "circle":
            r = np.full(len(angles), SHAFT_RADIUS)
        elif kind == "bend":
            a_u = SHAFT_RADIUS + s * (ELLIPSE_HEIGHT / 2 - SHAFT_RADIUS)
            b_v = SHAFT_RADIUS + s * (ELLIPSE_WIDTH / 2 - SHAFT_RADIUS)
            r = _ellipse_radius(a_u, b_v, angles)
        elif kind == "transition":
            r = (1 - s) * r_ellipse + s * r_rect
        elif kind == "open":
            r = _star_radius_polygon(rect(s), angles)
        else:
            r = r_rect
        ring = np.asarray(c) + r[:, None] * (np.cos(angles)[:, None] * e_u + np.sin(angles)[:, None] * y_hat)
        loft.append(ring)
    end_centre = np.asarray(path[-1])
    # the shaft's first ring is the revolved part's first profile point at every angle: share it (the revolved
    # rings at the cut are doubled: each loft angle maps to its first revolved ring)
    n_a = len(angles)
    first_of_angle = {}
    for i, (a, _) in enumerate(rings):
        first_of_angle.setdefault(round(a, 12), i * k)
    top = np.array([first_of_angle[round(a, 12)] for a in angles])
    loft_pts = np.vstack(loft[1:])
    pts.append(loft_pts)

    def index(ring: int, q: int) -> int:
        return int(top[q]) if ring == 0 else offset + (ring - 1) * n_a + q

    for ring in range(len(loft) - 1):
        for q in range(n_a):
            q1 = (q + 1) % n_a
            a0, a1, b0, b1 = index(ring, q), index(ring, q1), index(ring + 1, q), index(ring + 1, q1)
            tris += [(a0, b1, a1), (a0, b0, b1)]  # the revolved part's sense across the shared ring
    # the tail's end section closes the domain: a fan from its centre
    last = len(loft) - 1
    centre_index = offset + len(loft_pts)
    pts.append(end_centre.reshape(1, 3))
    for q in range(n_a):
        q1 = (q + 1) % n_a
        tris.append((index(last, q), centre_index, index(last, q1)))

    points = np.vstack(pts)
    triangles = np.asarray(tris, dtype=np.int64)
    points, triangles = _merge(points, triangles)
    # normals into the fluid: the signed volume under the outward convention is negative
    if _signed_volume(points, triangles) > 0:
        triangles = triangles[:, ::-1].copy()
    dims = {
        "datum_m": DATUM_M,
        "crest_m": CREST_M,
        "crest_radius_m": CREST_RADIUS,
        "tower_cut_deg": TOWER_CUT_DEG,
        "crest_length_m": CREST_RADIUS * (2 * math.pi - math.radians(TOWER_CUT_DEG)),
        "shaft_radius_m": SHAFT_RADIUS,
        "shaft_tangent_m": SHAFT_TANGENT_M,
        "shaft_bottom_m": SHAFT_BOTTOM_M,
        "bend_radius_m": bend_r,
        "ellipse_m": [ELLIPSE_WIDTH, ELLIPSE_HEIGHT],
        "ellipse_floor_m": ELLIPSE_FLOOR_M,
        "gallery_m": [GALLERY_WIDTH, GALLERY_HEIGHT],
        "gallery_length_m": GALLERY_LENGTH,
        "gallery_slope": GALLERY_SLOPE,
        "gallery_x_m": [x_gallery, x_end],
        "lip_m": LIP_M,
        "lip_angle_deg": math.degrees(lip),
        "lip_x_m": float(x_lip),
        "tail_m": [float(x_lip), float(x_lip) + tail_length],
        "tail_roof_m": LIP_M + tail_roof,
        "pool_floor_m": end_floor + DATUM_M,
        "guessed": {
            "transition_length_m": transition_length,
            "chamfer_m": chamfer,
            "bucket_radius_m": bucket_radius,
            "tail_length_m": tail_length,
            "tail_roof_over_lip_m": tail_roof,
            "tail_drop_m": tail_drop,
            "reservoir_radius_m": reservoir_radius,
            "reservoir_floor_m": reservoir_floor_m,
            "lid_m": lid_m,
            "tower_top_m": tower_top_m,
        },
        "crest_join_wes_x_m": 1.0,
    }
    return Spillway(points, triangles, dims, crest)


def _merge(points: np.ndarray, triangles: np.ndarray, tol: float = 1e-7):
    """Merges coincident points and drops the triangles that collapse (a repeated vertex)."""
    key = np.round(points / tol).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    tri = inverse[triangles]
    keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    return points[first], tri[keep]


def _signed_volume(points: np.ndarray, triangles: np.ndarray) -> float:
    a, b, c = points[triangles[:, 0]], points[triangles[:, 1]], points[triangles[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


if __name__ == "__main__":
    import sys

    sp = build()
    out = sys.argv[1] if len(sys.argv) > 1 else "nagore_spillway.stl"
    sp.write(out)
    print(
        f"{out}: {len(sp.points)} points, {len(sp.triangles)} triangles; crest length {sp.dims['crest_length_m']:.2f} m"
    )
    for r, z, level in crest_profile_table():
        print(f"  r = {r:7.3f} m   z = {z:7.3f} m   {level:8.3f} m a.s.l.")
