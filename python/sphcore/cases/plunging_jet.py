# SPDX-License-Identifier: BSD-3-Clause
"""plunging-jet (issue 27, 2D): a jet from an inlet falls into a pool held at its level by a level outlet.

The inlet (a free jet, no buffer zone) at height `fall` above the pool's surface, facing down, emits a sheet b =
`jet_width_over_dx` dx thick at V_j (`jet_speed`); it falls onto a pool of depth `pool_depth` and length
`pool_length`, held at its level by two level outlets, at x = 0 and x = pool_length (downstream reservoirs on both
sides, docs/inflow.md), the jet's axis at the pool's middle. Why two outlets and no end wall: with a wall behind
it the jet traps the water it throws back in a pocket that fills to the inlet (tried: the pocket rose 0.08 m in
2 s and the floor's force read 20 % over the balance). Units: m, the pool's floor at y = 0.

Checks (the validation, over the last half of the run, the steady state):
- **Impact velocity against free fall**: the jet's mean downward velocity in a slab at the height z_m =
  the pool's level + max(3h, fall / 2) (above the surface's disturbance: the pool around the jet carries voids
  that SPH without air keeps open, and its particles reach a few h above the level its volume gives), against
  the mean over the same particles of V_ff = sqrt(V_j^2 + 2 g (z_inlet - z)) (the slab spans four of the jet's
  layers: sampled every dx / V_j, a thinner one reads the same phase of their passage every time); the impact
  velocity on the level is then V_imp = sqrt(V^2 + 2 g (z_m - level)).
- **The floor's force**: the vertical force the water puts on the floor between the points 6h inside the
  outlets' level slabs (a force gauge: the wall particles' Lennard-Jones pushes, per metre of width), against the
  momentum balance of the column above that floor up to z_m: the weight of the water in it (a host gauge: the
  fluid's mass there x g, the pool's weight) plus the jet's momentum flux through z_m, rho q V(z_m) (q = V_j b,
  the inlet's discharge), where the flow leaves the column sideways (horizontally) at both ends. The same
  balance written with the impact velocity, W_pool + rho q V_imp, differs only by the weight of the jet between
  the surface and z_m.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from ..model import geometry
from ..model.errors import InputError
from ..model.gauges import DischargeGauge, ForceGauge, HostGauge
from ..model.inlets import Inlet
from ..model.outlets import Outlet
from ..model.parameters import COMMON, Parameter, in_range, intervals, positive
from ..model.scene import Scene

G = 9.81

#: `--set preset=long`: the documented GPU version (issue 27): a thicker, faster jet to its steady state
PRESETS = {
    "long": {
        "dx": 0.005,
        "jet_width_over_dx": 16,
        "jet_speed": 2.0,
        "fall": 0.5,
        "pool_depth": 0.4,
        "pool_length": 2.0,
        "t_end": 10.0,
        "output_interval": 0.25,
        "gauge_interval": 0.02,
    }
}


def parameters(variant: str) -> dict[str, Parameter]:
    p = dict(COMMON)
    p["dx"] = Parameter(0.015, "initial particle spacing (m)", positive)
    p["jet_width_over_dx"] = Parameter(8, "the jet's thickness b at the inlet over dx (whole rows)", in_range(4, 1000))
    p["jet_speed"] = Parameter(1.0, "the jet's speed V_j at the inlet (m/s)", positive)
    p["fall"] = Parameter(0.2, "height of the inlet above the pool's surface (m)", positive)
    p["pool_depth"] = Parameter(0.15, "the pool's depth, held by the level outlet (m)", positive)
    p["pool_length"] = Parameter(1.0, "the pool's length, outlet to outlet (m)", positive)
    p["wall_dx_over_dx"] = Parameter(0.5, "wall particle spacing over dx", in_range(0.05, 1.0))
    p["t_end"] = Parameter(4.0, "simulated time (s): the floor's force sloshes, its mean settles over 2 s", positive)
    p.update(intervals(0.1, 0.01))
    return p


def build(params: dict, variant: str) -> Scene:
    dx = params["dx"]
    h = params["h_over_dx"] * dx
    b = int(params["jet_width_over_dx"]) * dx
    vj = params["jet_speed"]
    depth = round(params["pool_depth"] / dx) * dx
    length = round(params["pool_length"] / dx) * dx
    x_jet = round(0.5 * length / dx) * dx
    z_inlet = depth + params["fall"]
    z_m = depth + max(3 * h, 0.5 * params["fall"])
    if z_m > z_inlet - 2 * dx:
        raise InputError(
            f"plunging-jet: the inlet {params['fall']:.3g} m above the pool leaves no room to measure the jet (at "
            f"{z_m - depth:.3g} m above the surface, 2 dx below the inlet at least): raise fall above "
            f"{3 * h + 2 * dx:.3g} m"
        )
    if depth < 6 * dx:
        raise InputError(f"plunging-jet: the pool must be at least 6 dx deep (pool_depth >= {6 * dx:.3g} m)")
    v_ff = math.sqrt(vj * vj + 2 * G * (z_inlet - z_m))
    zone = _core.level_outlet_defaults(h, dx)["zone"]
    floor_end = length + zone + 2 * dx
    ws = params["wall_dx_over_dx"] * dx
    top = z_inlet + 2 * dx
    walls = geometry.wall_polyline([(-zone - 2 * dx, 0.0), (floor_end, 0.0)], ws)
    fluid = geometry.lattice_box([-zone, 0.0], [length + zone, depth], dx)
    q = vj * b
    scene = Scene(
        case="plunging-jet",
        dim=2,
        params=params,
        lo=np.array([-zone - 6 * dx, -4 * dx]),
        hi=np.array([floor_end + 4 * dx, top + 2 * dx]),
        fluid=fluid,
        walls=walls,
        gravity=np.array([0.0, -G]),
        depth_max=depth,
        speed_expected=math.sqrt(vj * vj + 2 * G * params["fall"]),
        inlets=[Inlet(centre=[x_jet, z_inlet], normal=[0.0, -1.0], width=b, discharge=[(0.0, q)], dx=dx, name="jet")],
        outlets=[
            Outlet([0.0, 0.0], [-1.0, 0.0], name="left", level=depth),
            Outlet([length, 0.0], [1.0, 0.0], name="right", level=depth),
        ],
    )
    scene.fluid_rho = geometry.hydrostatic_density(fluid[:, 1], depth, params["rho0"], scene.sound_speed, G)
    slab = scene.outlets[0].slab_width(scene)
    x_start, x_end = slab + 6 * h, length - slab - 6 * h
    if x_end < x_jet + b / 2 + 6 * h:
        raise InputError(
            f"plunging-jet: the floor measured (from 6h inside the outlets' slabs, x = {x_start:.3g} to "
            f"{x_end:.3g} m) must reach 6h past the jet on both sides: raise pool_length"
        )
    mass = scene.fluid_mass
    # the jet's slab: its layers pass z_m dx V / V_j apart, one per dx / V_j seconds; a slab only 2h thick sampled
    # at that period reads the same phase every time (tried: the discharge read 21 % low), so it spans 4 layers
    slab_jet = max(2 * h, 4 * dx * v_ff / vj)

    def jet_gauges(state) -> dict:
        pos, vel = state["fluid_pos"], state["fluid_vel"]
        in_jet = (np.abs(pos[:, 1] - z_m) < 0.5 * slab_jet) & (np.abs(pos[:, 0] - x_jet) < b)
        column = (pos[:, 0] > x_start) & (pos[:, 0] < x_end) & (pos[:, 1] < z_m)
        fall = np.sqrt(vj * vj + 2 * G * np.maximum(z_inlet - pos[in_jet, 1], 0.0))
        return {
            "jet_speed_m_s": float(-vel[in_jet, 1].mean()) if in_jet.any() else float("nan"),
            "jet_free_fall_m_s": float(fall.mean()) if in_jet.any() else float("nan"),
            "column_weight_N_m": float(column.sum()) * mass * G,
        }

    scene.gauges.append(HostGauge(jet_gauges, fields=("pos", "vel")))
    scene.device_gauges = [
        ForceGauge("floor", (x_start, -0.5 * ws), (x_end, 0.5 * ws)),
        DischargeGauge("jet", ((x_jet - b, z_m), (x_jet + b, z_m)), (0.0, -1.0), thickness=slab_jet),
    ]
    scene.data.update(
        {
            "q": q,
            "z_m": z_m,
            "depth": depth,
        }
    )
    scene.validation = lambda g: jet_validation(scene, g)
    return scene


def jet_validation(scene: Scene, gauges: dict) -> dict:
    d = scene.data
    t = np.asarray(gauges["t_s"], dtype=float)
    window = t >= 0.5 * float(t[-1])
    if window.sum() < 4:
        return {"note": "too few samples in the last half of the run"}
    rho0 = scene.params["rho0"]
    v = float(np.nanmean(np.asarray(gauges["jet_speed_m_s"], dtype=float)[window]))
    v_ff = float(np.nanmean(np.asarray(gauges["jet_free_fall_m_s"], dtype=float)[window]))
    weight = float(np.mean(np.asarray(gauges["column_weight_N_m"], dtype=float)[window]))
    force = float(np.mean(np.asarray(gauges["fz_floor_N_m"], dtype=float)[window]))
    q_jet = float(np.mean(np.asarray(gauges["q_jet_m2s"], dtype=float)[window]))
    momentum = rho0 * d["q"] * v
    v_imp = math.sqrt(v * v + 2 * G * (d["z_m"] - d["depth"]))
    return {
        "measured_at_m": d["z_m"],
        "jet_speed_m_s": v,
        "free_fall_m_s": v_ff,
        "speed_error": v / v_ff - 1.0,
        "impact_speed_m_s": v_imp,
        "jet_discharge_m2s": q_jet,
        "jet_discharge_error": q_jet / d["q"] - 1.0,
        "floor_force_N_m": -force,
        "pool_weight_N_m": weight,
        "momentum_flux_N_m": momentum,
        "expected_force_N_m": weight + momentum,
        "force_error": -force / (weight + momentum) - 1.0,
        "momentum_share": momentum / (weight + momentum),
        "window_s": [float(t[window][0]), float(t[-1])],
    }
