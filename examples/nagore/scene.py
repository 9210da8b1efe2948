# SPDX-License-Identifier: BSD-3-Clause
"""The Nagore morning-glory spillway as a scene (issue 28; docs/spillway.md): the domain's mesh of geometry.py as
walls (every 0.2 dx, the spacing the gallery's friction was calibrated with), with the gallery's calibrated wall
friction on every wall (C_rough = 1.38803e-3: the 3D calibration of docs/friction.md, n = 0.016 at 378 m^3/s, dx =
0.5 m; `--set c_rough=0` for frictionless walls, or `--set friction_calibration=FILE` for another), the reservoir
started at the level USBR's straight-crest relation gives for the discharge and the gallery full, as the paper
started; an inlet on the reservoir's upstream side feeding the discharge; the
pool beyond the bucket's lip held at a level (the bucket half-submerged, 566.30 m); the sound speed ten times
the free fall's speed over the domain's height (23.4 m/s; crest to gallery, 21.8 m/s), not the reservoir's depth. Local coordinates (geometry.py): a level in m a.s.l. is z + datum_m, which
run.json keeps among the parameters.

    sphcore run examples/nagore/scene.py --set discharge=378 --out runs/nagore-378            # 0.5 m particles
    sphcore run examples/nagore/scene.py --set preset=coarse --set t_end=1 --out runs/nagore   # 2 CPU cores (1.25 m)

Gauges: the reservoir's level (`level_reservoir_m`, local z), the discharge down the shaft (`q_shaft_m3s`, a
horizontal section 4 m below the tangency point) and along the gallery (`q_gallery_m3s`, halfway), the level along
the gallery's axis (`level_gallery_<k>_m`), and the level outlet's own (`outlet_tailwater_level_m`)."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np

import sphcore

HERE = Path(__file__).resolve().parent
#: the Nagore gallery's C_rough, calibrated in 3D for n = 0.016 at 42 m^2/s over 9 m, S0 = 1 %, dx = 0.5 m, walls
#: 0.1 m apart along the flow (docs/friction.md; confirmed over 133 s: +2.9 % in velocity against Manning's)
GALLERY_C_ROUGH = 1.38803e-3
#: a run is settled once the mean discharges down the shaft and along the gallery are within this of the inflow
#: over SETTLE_S of simulated time (issue 28); capacity.py finds when by the same test (settle_stop)
SETTLE_TOLERANCE, SETTLE_S = 0.02, 20.0


def settle_stop(discharge: float) -> sphcore.SteadyStop:
    """The test a run at this inflow is settled by: its shaft's and gallery's mean discharges within
    SETTLE_TOLERANCE of it over SETTLE_S."""
    return sphcore.SteadyStop(("q_shaft_m3s", "q_gallery_m3s"), discharge, SETTLE_TOLERANCE, SETTLE_S)


def _geometry():
    if "nagore_geometry" in sys.modules:
        return sys.modules["nagore_geometry"]
    spec = importlib.util.spec_from_file_location("nagore_geometry", HERE / "geometry.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


G = _geometry()

#: USBR Design of Small Dams, Fig. 9-23 and 9-24 (../shared/validation/README.md section 4), approximate: the
#: basic coefficient C0 (m^0.5/s) against P / H0 and the ratio C / C0 against He / H0
C0_TABLE = ((0.0, 1.71), (0.2, 1.99), (0.4, 2.07), (0.6, 2.13), (1.0, 2.15), (1.5, 2.17), (2.0, 2.18))
C_RATIO_TABLE = ((0.2, 0.85), (0.4, 0.90), (0.6, 0.94), (0.8, 0.97), (1.0, 1.00), (1.2, 1.02), (1.4, 1.04))


def usbr_coefficient(head: float, crest_height: float, design_head: float = G.HO) -> float:
    """C (m^0.5/s) of Q = C L He^1.5 for a straight crest of height P above its approach floor, at head He."""
    p, c = zip(*C0_TABLE)
    c0 = float(np.interp(crest_height / design_head, p, c))
    r, k = zip(*C_RATIO_TABLE)
    return c0 * float(np.interp(head / design_head, r, k))


def usbr_head(discharge: float, length: float, crest_height: float) -> float:
    """The head He (m) over a straight crest of length L that passes Q by USBR's relation (fixed point)."""
    he = G.HO
    for _ in range(100):
        he = (discharge / (usbr_coefficient(he, crest_height) * length)) ** (2.0 / 3.0)
    return he


SPEC = dict(
    sphcore.COMMON_PARAMETERS,
    discharge=sphcore.Parameter(378.0, "discharge the reservoir's inlet feeds (m^3/s)", sphcore.in_range(10, 1000)),
    reservoir_level_m=sphcore.Parameter(
        0.0, "starting reservoir level (m a.s.l.; 0: USBR's straight-crest level for the discharge)"
    ),
    tailwater_m=sphcore.Parameter(
        566.30,
        "downstream level held in the pool beyond the lip (m a.s.l.; 566.30: the bucket half-submerged, halfway up "
        "its rise from the gallery's end, 563.09 m, to the lip, 569.50 m)",
    ),
    datum_m=sphcore.Parameter(
        G.DATUM_M, "level of the local z = 0 (m a.s.l.; fixed)", sphcore.in_range(563.77, 563.77)
    ),
    preset=sphcore.Parameter(
        "paper", "paper: 0.5 m particles; coarse: 1.25 m (2 CPU cores)", choices=("paper", "coarse")
    ),
    settle_stop=sphcore.Parameter(
        True,
        "end the run (before t_end) once the mean discharges down the shaft and along the gallery stay within 2 % "
        "of the inflow over 20 s (run.json's steady.settled_at_s says when)",
    ),
    conduit=sphcore.Parameter(
        "full",
        "water in the conduit at the start: full (the gallery, the bucket and the tail, as the paper) or empty "
        "(only the tail beyond the lip, to its held level)",
        choices=("full", "empty"),
    ),
)


def build(overrides: dict):
    o = dict(overrides)
    if o.get("preset") == "coarse":
        o.setdefault("dx", 1.25)
        o.setdefault("wall_dx_over_dx", 0.5)  # 2 CPU cores: 3.4e4 wall particles, not 1.8e5
    sp = G.build()
    d = sp.dims
    lo = sp.points.min(axis=0) - 1.0
    hi = sp.points.max(axis=0) + 1.0
    # the sound speed: automatic, 10 x the free fall's speed over the domain's height (sqrt(2 g 27.9 m) = 23.4 m/s;
    # crest to gallery floor alone, 24.2 m, would give 21.8 m/s): 234 m/s, not from the reservoir's depth
    friction = {} if o.get("friction_calibration") else {"c_rough": GALLERY_C_ROUGH}
    b = sphcore.SceneBuilder(
        3, 0.5, lo, hi, case="nagore", t_end=600.0, c_s=0.0, hydrostatic=False, overrides=o, spec=SPEC,
        output_interval=5.0, gauge_interval=0.5, wall_dx_over_dx=0.2, **friction,
    )  # fmt: skip
    p = b.params
    dx, datum = b.dx, p["datum_m"]
    z_floor = d["guessed"]["reservoir_floor_m"] - datum
    r_res = d["guessed"]["reservoir_radius_m"]
    crest_height = d["crest_m"] - d["guessed"]["reservoir_floor_m"]
    level = p["reservoir_level_m"] or d["crest_m"] + usbr_head(p["discharge"], d["crest_length_m"], crest_height)
    z_res, z_tail = level - datum, p["tailwater_m"] - datum
    x_lip, x_end = d["tail_m"]
    if not (z_floor + 2 * dx < z_res < d["guessed"]["tower_top_m"] - datum):
        raise sphcore.InputError(
            f"nagore: reservoir_level_m = {level:.2f} m is not between the reservoir's floor and the tower's top"
        )
    mesh = sphcore.load_mesh(sp.mesh(), domain_extent=b.hi - b.lo)  # once: the walls and the fill share it
    walls, _ = b.wall_mesh(mesh, resample=True, fluid_side="inside")
    r_face = float(sp.crest[-1, 0])
    x_in = -(r_res - 3.0)  # the inlet's plane, 3 m inside the reservoir's upstream wall
    zone = 2 * b.params["h_over_dx"] * dx + dx
    x_out = x_end - zone - 2 * dx  # the level outlet's plane: its zone ends before the tail's end wall

    x_g0, x_g1 = d["gallery_x_m"]

    def fill(x):
        r = np.hypot(x[:, 0], x[:, 1])
        reservoir = (x[:, 2] > z_floor) & (x[:, 2] < z_res) & (r > r_face + 0.5 * dx) & (x[:, 0] > x_in + dx)
        conduit = (x[:, 2] < z_floor - 1.0) & (x[:, 0] > d["bend_radius_m"]) & (x[:, 0] < x_out)
        tail = x[:, 2] < z_tail  # the tail up to the held level
        # full: the conduit to the gallery's end, the open bucket and the tail to the held level
        conduit &= (x[:, 0] > x_lip) & tail if p["conduit"] == "empty" else (x[:, 0] < x_g1) | tail
        keep = reservoir | conduit
        near, _ = sphcore.geometry.nearest_point(x[keep], walls, 0.45 * dx)  # lattice sites on a wall: not filled
        keep[np.flatnonzero(keep)[np.isfinite(near)]] = False
        return keep

    fluid = b.fluid_inside_mesh(mesh, where=fill)
    half = math.sqrt(r_res**2 - x_in**2) - 1.5 * dx
    height = z_res - z_floor - 1.5 * dx
    b.inlet(
        (x_in, 0.0, z_floor + 0.5 * dx + height / 2), (1.0, 0.0, 0.0), p["discharge"], width=2 * half,
        height=height, buffer=4 * dx, name="reservoir",
    )  # fmt: skip
    # The inlet's buffer in a closed box: a roof over it and a plate on each side, from behind the reservoir's wall
    # to the inlet's plane, open only through the plane. Without them reservoir water fell into the slot between
    # the buffer's back and the curved wall (1 m wide, 10 m deep), reached 15 m/s, was rammed by the buffer and
    # the next layer inserted on it, and drove particles through the floor (the GPU runs of 2026-12-21).
    x_back = -r_res - 0.5 * dx  # the domain box ends a dx behind the wall
    length, z_top = x_in - x_back, z_floor + height + dx
    x_mid_box = 0.5 * (x_back + x_in)
    # Each plate is two layers dx/2 apart, normals out of each face: water on both sides of it (the buffer's and
    # the reservoir's) is then in front of its nearest wall particle (the wall-penetration monitor's test).
    for face in (-1.0, 1.0):
        b.wall_plane((x_mid_box, 0.0, z_top + 0.25 * face * dx), (0.0, 0.0, face), (2 * half + 3 * dx, length))
        for side in (-1.0, 1.0):
            y = side * (half + (0.5 + 0.25 * face) * dx)
            b.wall_plane((x_mid_box, y, 0.5 * (z_floor + z_top)), (0.0, side * face, 0.0), (z_top - z_floor, length))
    z_pool = d["pool_floor_m"] - datum
    b.outlet((x_out, 0.0, z_tail), (1.0, 0.0, 0.0), name="tailwater", level=z_tail, bed=z_pool, width=G.GALLERY_WIDTH)
    b.level_gauge("reservoir", (0.0, 13.0), bottom=z_floor, top=float(hi[2]) - dx)
    b.level_line("gallery", (x_g0 + 1.0, 0.0), (x_g1 - 1.0, 0.0), 35, bottom=float(lo[2]) + 0.1, top=z_floor - 1.0)
    z_shaft = G.SHAFT_TANGENT_M - datum - 4.0
    ring = [(3.7 * math.cos(a), 3.7 * math.sin(a), z_shaft) for a in np.linspace(0, 2 * math.pi, 16, endpoint=False)]
    b.discharge_gauge("shaft", ring, (0.0, 0.0, -1.0))
    x_mid = 0.5 * (x_g0 + x_g1)
    floor = -G.GALLERY_SLOPE * (x_mid - x_g0)
    w, h = G.GALLERY_WIDTH / 2 - 0.1, G.GALLERY_HEIGHT - 0.1
    section = [(x_mid, -w, floor + 0.05), (x_mid, w, floor + 0.05), (x_mid, w, floor + h), (x_mid, -w, floor + h)]
    b.discharge_gauge("gallery", section, (1.0, 0.0, 0.0))
    scene = b.build()
    if p["settle_stop"]:
        scene.steady = settle_stop(p["discharge"])
    height_of = scene.fluid[:, 2]
    surface = np.where(
        height_of > z_floor, z_res, z_tail
    )  # the reservoir under its level, the conduit under the tail's
    scene.fluid_rho = sphcore.geometry.hydrostatic_density(height_of, surface, p["rho0"], scene.sound_speed, 9.81)
    scene.data["nagore"] = {"reservoir_level_m": level, "fluid_particles": len(fluid), "dims": d}
    return scene
