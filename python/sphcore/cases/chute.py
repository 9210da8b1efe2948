# SPDX-License-Identifier: BSD-3-Clause
"""chute (issue 27, 2D): a straight rectangular chute on a slope theta, fed by an inlet at its head, leaving
through a free outlet at its foot; the spillway chute's supercritical flow.

Coordinates: x along the bed from the head's back wall (x = 0) downstream, y normal to the bed from the bed's
wall particles (y = 0) up; gravity is tilted, g = (g sin theta, -g cos theta) (`slope_deg`, 30 by default). The
inlet at the back wall (with a buffer zone) feeds the depth d0 = `inflow_depth_over_dx` rows at the Froude number
F0 = V0 / sqrt(g d0 cos theta) (`inflow_froude`, supercritical: the chute has no control at its head); the
outlet plane at x = L (L = `length_over_depth` d0) removes the water past it (no level: supercritical flow needs
none), the bed runs on 2h + dx beyond it. The bed is one row of wall particles 0.1 dx apart by default (coarser
beds lock the first fluid row into their corrugation: docs/friction.md). The chute starts filled with the
gradually varied flow's profile (below) for its own friction, at the inlet's discharge.

The reference: the energy equation along the bed, d E / d s = sin theta - S_f, E = d cos theta + q^2 / (2 g d^2)
(d normal to the bed, q = V0 d0), integrated from d0 at the end of the inlet's buffer zone, where the water is
released (the buffer carries it at V0; RK4, `chute_profile`). Frictionless
(`c_rough` 0, the default) S_f = 0: the specific energy z + d cos theta + V^2 / 2g is the inlet's at every
section (z the bed's elevation above the foot). With wall friction (`c_rough` > 0, or a `friction_calibration`
from `sphcore calibrate-friction`) S_f is Manning's for `manning_n` (the calibration's n when one is given),
written as friction-channel-2d calibrates it (uniform flow where n^2 V^2 / R^(4/3) = tan theta, so S_f =
cos theta n^2 V^2 / R^(4/3) per metre along the bed; R = d, the wide channel of 2D). At the defaults (d0 = 8 dx,
F0 = 2.5, L = 16 d0) the frictionless profile reaches F = 7.1 at the outlet (4.0 rows deep); `preset=long` (d0 =
0.5 m, dx = 0.025 m, L = 40 m, 20 m of drop) reaches 20.6 m/s and F = 20 (5.0 rows), the spillway's regime.

Gauges: the clear-water depth (SPH here has no air) along the chute in bins 2 dx long (depth_<k>_m: the fluid's
volume m / rho over the bin's length; a level gauge's surface reads a thin fast sheet a few per cent off), and
at three sections (0.3, 0.55, 0.8 L) the discharge (q_s<k>_m2s) and the depth (depth_s<k>_m), both averaged
over the same slab 2h thick. The validation, over
the last half of the run: at each section the mean depth d, the discharge Q against the inlet's, V = Q / d, the
specific energy E against the inlet's and (with friction) d against the profile's; the largest error of the
depth along the chute (from 2h past the inlet's buffer to 4h before the outlet) against the profile; the Froude
number at the foot (0.95 L).
"""

from __future__ import annotations

import math

import numpy as np

from ..model import geometry
from ..model.errors import InputError
from ..model.gauges import DischargeGauge, HostGauge
from ..model.inlets import Inlet
from ..model.outlets import Outlet
from ..model.parameters import COMMON, Parameter, in_range, intervals, non_negative, positive
from ..model.scene import Scene
from ..support.plots import pyplot, save_png

G = 9.81
SECTIONS = (0.3, 0.55, 0.8)  # over the chute's length
FOOT = 0.95

#: `--set preset=long`: the documented GPU version (issue 27): about 20 m/s at the foot
PRESETS = {
    "long": {
        "dx": 0.025,
        "inflow_depth_over_dx": 20,
        "length_over_depth": 80.0,
        "t_end": 5.0,
        "output_interval": 0.25,
        "gauge_interval": 0.02,
    }
}


def chute_profile(s: np.ndarray, q: float, d0: float, theta: float, manning_n: float = 0.0) -> np.ndarray:
    """Depths (normal to the bed) at the distances s >= 0 along a wide chute on slope theta: d E / d s = sin theta
    - S_f, E = d cos theta + q^2 / (2 g d^2), from d0 at s = 0 (RK4, steps of at most d0 / 20), S_f = cos theta
    n^2 (q / d)^2 / d^(4/3) (friction-channel-2d's Manning law; n = 0: frictionless). The flow stays on the branch
    it starts on (supercritical here); raises InputError where it would pass critical depth."""
    s = np.asarray(s, dtype=float)
    ct, st = math.cos(theta), math.sin(theta)
    crit = (q * q / (G * ct)) ** (1.0 / 3.0)

    def slope(d: float) -> float:
        sf = ct * manning_n**2 * (q / d) ** 2 / d ** (4.0 / 3.0)
        return (st - sf) / (ct - q * q / (G * d**3))

    if not d0 < crit:
        raise InputError(
            f"chute: the inflow depth {d0:.4g} m is not supercritical (critical depth {crit:.4g} m): raise "
            f"inflow_froude above 1"
        )
    order = np.argsort(s)
    out = np.empty_like(s)
    d, at = d0, 0.0
    step = d0 / 20.0
    for i in order:
        target = float(s[i])
        while at < target - 1e-15:
            h = min(step, target - at)
            k1 = slope(d)
            k2 = slope(d + 0.5 * h * k1)
            k3 = slope(d + 0.5 * h * k2)
            k4 = slope(d + h * k3)
            d += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
            at += h
            if not (0 < d < crit):
                raise InputError(
                    f"chute: the supercritical profile reaches critical depth at s = {at:.3g} m (the friction holds "
                    f"the flow back more than the slope drives it; a jump would form): steepen slope_deg, lower "
                    f"manning_n or shorten length_over_depth"
                )
        out[i] = d
    return out


def parameters(variant: str) -> dict[str, Parameter]:
    p = dict(COMMON)
    p["dx"] = Parameter(0.01, "initial particle spacing (m)", positive)
    p["slope_deg"] = Parameter(30.0, "the chute's slope theta (degrees)", in_range(1.0, 70.0))
    p["inflow_depth_over_dx"] = Parameter(8, "inflow depth d0 over dx (whole rows, at least 4)", in_range(4, 1000))
    p["inflow_froude"] = Parameter(
        2.5, "inflow Froude number V0 / sqrt(g d0 cos theta) (supercritical)", in_range(1.2, 20.0)
    )
    p["length_over_depth"] = Parameter(16.0, "chute length L (back wall to the outlet) over d0", in_range(6.0, 1e4))
    p["buffer_over_dx"] = Parameter(4.0, "length of the inlet's buffer zone over dx", in_range(1.0, 100.0))
    p["wall_dx_over_dx"] = Parameter(
        0.1,
        "bed particle spacing over dx (coarser beds lock the first row into their corrugation: docs/friction.md)",
        in_range(0.05, 1.0),
    )
    p["manning_n"] = Parameter(
        0.0,
        "Manning n of the reference profile with friction (0: the calibration's n when friction_calibration is given)",
        non_negative,
    )
    p["t_end"] = Parameter(1.0, "simulated time (s)", positive)
    p.update(intervals(0.1, 0.01))
    return p


def _reference_n(scene: Scene) -> float:
    """The Manning n of the reference profile: 0 without friction; manning_n, else the calibration's n."""
    if scene.c_rough == 0.0:
        return 0.0
    n = float(scene.params["manning_n"])
    calibration = scene.data.get("friction_calibration")
    if n == 0.0 and calibration:
        n = float(calibration.get("conditions", {}).get("manning_n", 0.0))
    if n == 0.0:
        raise InputError(
            "chute: wall friction is on (c_rough > 0) but no Manning n is known for the reference profile: give "
            "--set manning_n=N, or the friction as --set friction_calibration=calibration.json"
        )
    return n


def build(params: dict, variant: str) -> Scene:
    dx = params["dx"]
    theta = math.radians(params["slope_deg"])
    ct, st = math.cos(theta), math.sin(theta)
    rows = int(params["inflow_depth_over_dx"])
    d0 = rows * dx
    V0 = params["inflow_froude"] * math.sqrt(G * d0 * ct)
    q = V0 * d0
    length = round(params["length_over_depth"] * d0 / dx) * dx
    buffer = params["buffer_over_dx"] * dx
    h = params["h_over_dx"] * dx
    if buffer + 8 * h > SECTIONS[0] * length:
        raise InputError(
            f"chute: the first section at {SECTIONS[0]} L = {SECTIONS[0] * length:.3g} m lies within 8h of the "
            f"inlet's buffer ({buffer:.3g} m): raise length_over_depth"
        )
    ws = params["wall_dx_over_dx"] * dx
    beyond = 2 * h + dx
    floor_end = length + beyond
    wall_top = 3.0 * d0
    walls = geometry.wall_polyline([(0.0, wall_top), (0.0, 0.0), (floor_end, 0.0)], ws)
    frictionless = chute_profile(np.array([length - buffer]), q, d0, theta)[0]
    v_foot = q / frictionless
    scene = Scene(
        case="chute",
        dim=2,
        params=params,
        lo=np.array([-4 * dx, -4 * dx]),
        hi=np.array([floor_end + 4 * dx, wall_top + 2 * dx]),
        fluid=np.zeros((0, 2)),
        walls=walls,
        gravity=np.array([G * st, -G * ct]),
        depth_max=d0,
        speed_expected=v_foot,
        inlets=[
            Inlet(
                centre=[0.5 * dx, 0.5 * d0],
                normal=[1.0, 0.0],
                width=d0,
                discharge=[(0.0, q)],
                dx=dx,
                name="inlet",
                buffer=buffer,
            )
        ],  # the new layers' density: hydrostatic under d0 (set below, once the sound speed is known)
        outlets=[Outlet([length, 0.0], [1.0, 0.0], name="foot")],
        coordinates="x along the bed from the head, y normal to it from the bed",
    )
    c0, rho0 = scene.sound_speed, params["rho0"]
    scene.inlets[0].density = lambda pts: geometry.hydrostatic_density(pts[:, 1], d0, rho0, c0, G * ct)
    n_ref = _reference_n(scene)
    # the chute filled with its own profile, column by column of whole rows, at the inlet's discharge
    xs = (np.arange(int(round(length / dx))) + 0.5) * dx
    depth = chute_profile(np.maximum(xs - buffer, 0.0), q, d0, theta, n_ref)
    counts = np.maximum(np.rint(depth / dx).astype(int), 1)
    fluid = np.column_stack([np.repeat(xs, counts), np.concatenate([(np.arange(c) + 0.5) * dx for c in counts])])
    surface = np.repeat(counts * dx, counts)
    scene.fluid = fluid
    scene.fluid_vel = np.column_stack([q / surface, np.zeros(len(fluid))])
    scene.fluid_rho = geometry.hydrostatic_density(fluid[:, 1], surface, params["rho0"], scene.sound_speed, G * ct)
    # depths: the clear-water depth of bins 2 dx long along the bed, the fluid's volume (m / rho) over the bin's
    # length; the discharge gauges average over a slab 2h thick, and so does the depth of a section
    step = 2 * dx
    n_bins = int(math.floor(length / step))
    edges = np.arange(n_bins + 1) * step
    sections = [round(f * length / dx) * dx for f in SECTIONS]
    slab = 2 * h
    mass = scene.fluid_mass

    def depth_gauges(state) -> dict:
        pos, rho = state["fluid_pos"], state["fluid_rho"]
        volume = mass / rho
        bins = np.bincount(np.clip(np.floor(pos[:, 0] / step).astype(int), 0, n_bins), volume, n_bins + 1)
        out = {f"depth_{k}_m": float(v) / step for k, v in enumerate(bins[:n_bins])}
        for k, s in enumerate(sections):
            out[f"depth_s{k}_m"] = float(volume[np.abs(pos[:, 0] - s) < 0.5 * slab].sum()) / slab
        return out

    scene.gauges.append(HostGauge(depth_gauges, fields=("pos", "rho")))
    scene.device_gauges = [
        DischargeGauge(f"s{k}", ((s, 0.0), (s, wall_top)), (1.0, 0.0), thickness=slab) for k, s in enumerate(sections)
    ]
    scene.data.update(
        {
            "theta_rad": theta,
            "d0": d0,
            "V0": V0,
            "q": q,
            "length": length,
            "buffer": buffer,
            "x": 0.5 * (edges[1:] + edges[:-1]),
            "sections": sections,
            "manning_n_reference": n_ref,
            "frictionless_foot_depth_m": float(frictionless),
            "frictionless_foot_speed_m_s": float(v_foot),
        }
    )
    scene.validation = lambda g: chute_validation(scene, g)
    scene.reports.append(report)
    return scene


def report(scene: Scene, run_dir, g: dict) -> list[str]:
    """energy_line.png: along the chute, the bed, the water surface and the energy line E = z + d cos theta + V^2
    / 2g of the mean depths over the last half (V = q / d), against the inlet's energy and the reference profile's
    surface."""
    d = scene.data
    window, depth, profile, e_in = _along(scene, g)
    if window.sum() < 2:
        return []
    x = np.asarray(d["x"])
    theta, length, q = d["theta_rad"], d["length"], d["q"]
    released = x > d["buffer"]
    bed = (length - x) * math.sin(theta)
    energy = bed + depth * math.cos(theta) + (q / depth) ** 2 / (2 * G)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    ax.plot(x, bed, color="0.3", lw=1.5, label="bed")
    ax.plot(x, bed + depth * math.cos(theta), color="tab:blue", label="water surface (mean, last half)")
    ax.plot(
        x[released],
        bed[released] + profile[released] * math.cos(theta),
        "--",
        color="tab:blue",
        lw=0.8,
        label="reference profile's surface",
    )
    ax.plot(x[released], energy[released], color="tab:red", label="energy line z + d cos(theta) + V^2/2g")
    ax.axhline(e_in, color="tab:red", ls=":", lw=0.8, label="the inlet's energy")
    ax.set_xlabel("distance along the bed from the head (m)")
    ax.set_ylabel("elevation above the foot's bed (m)")
    n_ref = d["manning_n_reference"]
    ax.set_title(
        f"chute {math.degrees(theta):.0f} deg, d0 = {d['d0']:.3g} m, dx = {scene.dx:.3g} m"
        + (f", friction (n = {n_ref:g})" if n_ref else ", frictionless")
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, run_dir / "energy_line.png")
    return ["energy_line.png"]


def _along(scene: Scene, gauges: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """What the validation and the plot both read: the window (the last half of the run), the bins' mean depths
    over it, the reference profile at the bins and the inlet's energy, both from the buffer's end, where the
    water is released."""
    d = scene.data
    theta, length, x = d["theta_rad"], d["length"], np.asarray(d["x"])
    t = np.asarray(gauges["t_s"], dtype=float)
    window = t >= 0.5 * float(t[-1])
    depths = np.column_stack([np.asarray(gauges[f"depth_{k}_m"], dtype=float) for k in range(len(x))])
    mean = np.nanmean(depths[window], axis=0) if window.any() else np.full(len(x), np.nan)
    start = d["buffer"]
    profile = chute_profile(np.maximum(x - start, 0.0), d["q"], d["d0"], theta, d["manning_n_reference"])
    e_in = specific_energy((length - start) * math.sin(theta), d["d0"], d["V0"], theta)
    return window, mean, profile, e_in


def specific_energy(z: float, depth: float, speed: float, theta: float) -> float:
    """E = z + d cos theta + V^2 / 2g (m): z the bed's elevation, d normal to the bed."""
    return z + depth * math.cos(theta) + speed * speed / (2 * G)


def chute_validation(scene: Scene, gauges: dict) -> dict:
    d = scene.data
    theta, length, q = d["theta_rad"], d["length"], d["q"]
    x = np.asarray(d["x"])
    t = np.asarray(gauges["t_s"], dtype=float)
    window, mean, profile, e_in = _along(scene, gauges)
    if window.sum() < 4:
        return {"note": "too few samples in the last half of the run"}
    n_ref = d["manning_n_reference"]
    start = d["buffer"]
    sections = []
    for k, s in enumerate(d["sections"]):
        depth = float(np.mean(np.asarray(gauges[f"depth_s{k}_m"], dtype=float)[window]))
        qs = float(np.mean(np.asarray(gauges[f"q_s{k}_m2s"], dtype=float)[window]))
        speed = qs / depth
        e = specific_energy((length - s) * math.sin(theta), depth, speed, theta)
        expected = float(chute_profile(np.array([s - start]), q, d["d0"], theta, n_ref)[0])
        sections.append(
            {
                "s_m": s,
                "depth_m": depth,
                "profile_depth_m": expected,
                "depth_error": depth / expected - 1.0,
                "discharge_m2s": qs,
                "discharge_error": qs / q - 1.0,
                "speed_m_s": speed,
                "froude": speed / math.sqrt(G * depth * math.cos(theta)),
                "energy_m": e,
                "energy_error": e / e_in - 1.0,
                # the same loss over the inlet's specific energy above its own bed (d0 cos theta + V0^2 / 2g)
                "energy_loss_over_inlet_head": (e_in - e) / (e_in - (length - start) * math.sin(theta)),
            }
        )
    along = (x > d["buffer"] + 2 * scene.h) & (x < length - 4 * scene.h)
    errors = mean[along] / profile[along] - 1.0
    foot = FOOT * length
    d_foot = float(np.interp(foot, x, mean))
    v_foot = q / d_foot
    return {
        "slope_deg": math.degrees(theta),
        "inflow_depth_m": d["d0"],
        "inflow_speed_m_s": d["V0"],
        "inflow_discharge_m2s": q,
        "inlet_energy_m": e_in,
        "manning_n_reference": n_ref,
        "c_rough": scene.c_rough,
        "sections": sections,
        "max_energy_error": max(abs(s["energy_error"]) for s in sections),
        "max_discharge_error": max(abs(s["discharge_error"]) for s in sections),
        "max_depth_error": float(np.nanmax(np.abs(errors))),
        "mean_depth_error": float(np.nanmean(errors)),
        "foot_depth_m": d_foot,
        "foot_speed_m_s": v_foot,
        "foot_froude": v_foot / math.sqrt(G * d_foot * math.cos(theta)),
        "window_s": [float(t[window][0]), float(t[-1])],
    }
