# SPDX-License-Identifier: BSD-3-Clause
"""channel-inflow (issue 11, 2D): a straight horizontal channel fed by an inlet at its upstream end and open
at its downstream end.

A floor from the back wall (x = 0) to x = channel_length; the water falls off the end and crosses the outlet
plane x = channel_length + 2 dx, where the solver removes it (particles_out; what drops out of the domain box
before reaching it is counted in particles_lost). The inlet is a vertical segment at x = inlet_x_over_dx dx
covering the depth d = inflow_depth above the floor, normal +x; it feeds Q = inflow_velocity x d (m^2/s), or
the piecewise-linear hydrograph `hydrograph` ("t:Q,t:Q,..."), with new particles at U(t) = Q(t)/d. The channel
starts filled to d, moving at U (Q / d at t = 0).

Gauges: section_n, the fluid particles that have crossed the section x = section_x since t = 0 plus those
already beyond it at t = 0, counted as (fluid beyond the section now) + particles_out + particles_lost: every
particle that leaves the domain leaves beyond the section (the back wall closes the upstream end). The discharge through the
section over a window is Q = dN dx^2 / dt: a measure independent of the insertion code. The runner adds in_n,
out_n and lost_n (cumulative particles in, out and lost). Device gauges (docs/gauges.md) at the same section:
q_section_m2s (the discharge from the fluid's velocities in a slab 2h thick) and level_section_m (the water
surface there). its validation reports the measured Q against the inlet's over the
steady window [steady_from, t_end].
"""

from __future__ import annotations

import numpy as np

from .. import _core
from ..model import geometry
from ..model.errors import InputError
from ..model.gauges import DischargeGauge, HostGauge, LevelGauge
from ..model.inlets import Inlet, parse_hydrograph
from ..model.outlets import Outlet
from ..model.parameters import COMMON, Parameter, in_range, intervals, non_negative, positive
from ..model.scene import Scene

G = 9.81


def parameters(variant: str) -> dict[str, Parameter]:
    p = dict(COMMON)
    p["dx"] = Parameter(0.005, "initial particle spacing (m)", positive)
    p["t_end"] = Parameter(1.6, "simulated time (s)", positive)
    p["channel_length"] = Parameter(0.4, "floor length from the back wall (m); the water leaves beyond it", positive)
    p["inflow_depth"] = Parameter(0.05, "inlet depth d above the floor (m), also the initial water depth", positive)
    p["inflow_velocity"] = Parameter(
        0.5, "inlet velocity U (m/s) for a constant Q = U d (0 and no hydrograph: no inlet, still water)", non_negative
    )
    p["hydrograph"] = Parameter(
        "", "Q(t) table 't:Q,t:Q,...' (s, m^2/s) or a .csv/.txt file of t, Q columns, piecewise linear; empty: Q = U d"
    )
    p["inlet_x_over_dx"] = Parameter(0.5, "inlet line's x over dx (0.5: dx/2 off the back wall)", in_range(-1e6, 1e6))
    p["inlet_height"] = Parameter(
        0.1,
        "height of the inlet's lower end above the floor (m): the inlet is a spout "
        "above the water, so its jet is free (no back pressure)",
        non_negative,
    )
    p["buffer_over_dx"] = Parameter(
        0.0,
        "length of the inlet's buffer zone over dx, moved at U (0: a free jet); "
        "a submerged inlet (inlet_height=0) needs one, e.g. 4",
        non_negative,
    )
    p["initial_depth"] = Parameter(0.0425, "initial water depth in the channel (m), moving at Q(0) / depth", positive)
    p["section_x"] = Parameter(0.2, "x of the measuring section (m)", positive)
    p["tailwater_level"] = Parameter(
        0.0,
        "> 0: the channel's end is an outlet held at this water level (m above the floor; a tailgate, "
        "docs/inflow.md) instead of a free overfall",
        non_negative,
    )
    p["steady_from"] = Parameter(0.6, "start of the steady window of the validation (s)", non_negative)
    p.update(intervals(0.1, 0.01))
    return p


def build(params: dict, variant: str) -> Scene:
    dx = params["dx"]
    d = params["inflow_depth"]
    length = params["channel_length"]
    U = params["inflow_velocity"]
    ws = params["wall_dx_over_dx"] * dx
    table = parse_hydrograph(params["hydrograph"]) if params["hydrograph"] else [(0.0, U * d)]
    u_max = max(q for _, q in table) / d
    if params["section_x"] >= length:
        raise InputError(
            f"channel-inflow: section_x = {params['section_x']:g} m must lie on the channel "
            f"(< channel_length = {length:g} m)"
        )
    z0 = params["inlet_height"]
    h0 = params["initial_depth"]
    tailwater = params["tailwater_level"]
    wall_top = max(z0 + d, tailwater) + 2 * dx
    # held at a level, the floor runs on under the outlet's zone, which starts full
    zone = _core.level_outlet_defaults(params["h_over_dx"] * dx, dx)["zone"] if tailwater > 0 else 0.0
    floor_end = length + zone + 2 * dx if tailwater > 0 else length
    walls = geometry.wall_polyline([(0.0, wall_top), (0.0, 0.0), (floor_end, 0.0)], ws)
    fluid = geometry.lattice_box([0.0, 0.0], [length + zone, h0], dx)
    lo = np.array([-4 * dx, -4 * dx])
    hi = np.array([floor_end + 4 * dx, wall_top + 2 * dx])
    x_in = params["inlet_x_over_dx"] * dx
    inlet = Inlet(
        centre=[x_in, z0 + 0.5 * d],
        normal=[1.0, 0.0],
        width=d,
        discharge=table,
        dx=dx,
        name="inlet",
        buffer=params["buffer_over_dx"] * dx,
    )
    still = not params["hydrograph"] and U == 0  # no inflow: a still channel (held at a tailwater level)
    vel = np.zeros_like(fluid)
    vel[:, 0] = inlet.q(0.0) / h0
    scene = Scene(
        case="channel-inflow",
        dim=2,
        params=params,
        lo=lo,
        hi=hi,
        fluid=fluid,
        walls=walls,
        gravity=np.array([0.0, -G]),
        depth_max=max(h0, d),
        speed_expected=np.sqrt(u_max**2 + 2 * G * (z0 + d)),
        fluid_vel=vel,
        inlets=[] if still else [inlet],
        outlets=[
            Outlet([length, 0.0], [1.0, 0.0], name="tailgate", level=tailwater)
            if tailwater > 0
            else Outlet([length + 2 * dx, 0.0], [1.0, 0.0], name="end")
        ],
    )
    scene.fluid_rho = geometry.hydrostatic_density(fluid[:, 1], h0, params["rho0"], scene.sound_speed, G)
    x_s = params["section_x"]

    def section_gauge(state) -> dict:
        beyond = int(np.count_nonzero(state["fluid_pos"][:, 0] > x_s))
        return {"section_n": beyond + int(state["particles_out"]) + int(state["particles_lost"])}

    scene.gauges.append(HostGauge(section_gauge, fields=("pos",)))
    top = float(hi[1]) - 1e-9
    scene.device_gauges = [
        DischargeGauge("section", [(x_s, 0.0), (x_s, top)], (1.0, 0.0)),
        LevelGauge("section", (x_s,), bottom=0.0, top=top),
    ]
    if tailwater > 0:  # the water surface just upstream of the tailgate, in the middle of its slab
        slab = scene.outlets[0].slab_width(scene)
        scene.device_gauges.append(LevelGauge("tailgate", (length - 0.5 * slab,), bottom=0.0, top=top))
    scene.validation = lambda g: discharge_validation(scene, g)
    return scene


def measured_discharge(scene: Scene, gauges: dict, t1: float, t2: float) -> tuple[float, float]:
    """(Q measured at the section, Q fed by the inlet) averaged over the gauge samples nearest [t1, t2]."""
    t = np.asarray(gauges["t_s"])
    n = np.asarray(gauges["section_n"], dtype=float)
    i, j = int(np.argmin(np.abs(t - t1))), int(np.argmin(np.abs(t - t2)))
    dx = scene.dx
    inlet = scene.inlets[0]
    q_meas = (n[j] - n[i]) * dx**scene.dim / (t[j] - t[i])
    q_target = (inlet.volume(t[j]) - inlet.volume(t[i])) / (t[j] - t[i])
    return float(q_meas), float(q_target)


def discharge_validation(scene: Scene, gauges: dict) -> dict:
    t = np.asarray(gauges["t_s"])
    t1 = min(scene.params["steady_from"], float(t[-1]))
    if t[-1] - t1 <= 0:
        return {"note": "no steady window: t_end <= steady_from"}
    out: dict = {"section_x_m": scene.params["section_x"], "window_s": [t1, float(t[-1])]}
    if scene.inlets:
        q, q0 = measured_discharge(scene, gauges, t1, float(t[-1]))
        out.update(Q_measured_m2_s=q, Q_inlet_m2_s=q0, Q_error=(q - q0) / q0 if q0 > 0 else None)
    if scene.params["tailwater_level"] > 0:  # the tailgate's level: imposed, at the section upstream, at the gate
        window = t >= t1
        target = float(np.mean(np.asarray(gauges["outlet_tailgate_target_m"])[window]))
        upstream = float(np.mean(np.asarray(gauges["level_tailgate_m"])[window]))
        section = float(np.mean(np.asarray(gauges["level_section_m"])[window]))
        gate = float(np.mean(np.asarray(gauges["outlet_tailgate_level_m"])[window]))
        out.update(
            tailwater_level_m=target,
            level_upstream_m=upstream,  # a level gauge in the tailgate's slab, independent of its control
            level_upstream_error_over_dx=(upstream - target) / scene.dx,
            level_gate_m=gate,  # what the tailgate's control measures
            level_gate_error_over_dx=(gate - target) / scene.dx,
            level_section_m=section,  # at section_x: above the tailwater by the losses between them
        )
    return out
