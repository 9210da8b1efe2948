# SPDX-License-Identifier: BSD-3-Clause
"""hydraulic-jump (issue 27, 2D): a supercritical inflow into a horizontal, frictionless channel held downstream
at Bélanger's conjugate depth by a level outlet (docs/inflow.md).

A submerged inlet with a buffer zone at the back wall feeds depth y1 at V1 = F1 sqrt(g y1) (`froude`, F1 = 3 by
default; `inflow_depth_over_dx` rows, 4 by default); the outlet at x = channel_length holds the level
y2 = y1 (sqrt(1 + 8 F1^2) - 1) / 2 (`tailwater_factor` x that). The channel starts with the jump in place at
x = toe_start: y1 moving at V1 upstream of it, y2 moving at q / y2 downstream (the same discharge q = V1 y1).
Why a level outlet and not a sill: the tailwater is the outlet's own control, so the jump's position answers to
the tailwater alone; with the tailwater imposed at the conjugate depth, y2 is then nearly imposed too, and the
check of Bélanger is where the toe settles and what y1 the flow keeps upstream of it.

Gauges: a line of device level gauges along the channel, every dx (level_surface_<k>_m); the validation, over
the last half of the run: the toe (per sample, the first point past the inlet's zone whose depth exceeds
y1 + (y2 - y1) / 4; its mean and its drift, the difference of its running mean between the halves of the window),
y1 and F1 = q / (y1 sqrt(g y1)) between 2 and 5 y1 upstream of the mean toe, y2 over the last third of the way
from the toe + 6 y2 to the outlet's slab, and y2 / y1 against Bélanger at the measured F1; the roller's length,
from the mean toe to where the time-averaged surface velocity (a host gauge: in bins 2 dx long, the mean u of the
fluid within 1.5 dx of the bin's highest particle; u_surface_<k>_m_s) turns from backward to forward, against
Hager, Bremen and Kawagoshi (1990), L_r / y1 = 160 tanh(F1 / 20) - 12 (issue 27 bounds it at 20 % for F1 >= 4.5
only; at F1 = 3 the jump oscillates).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from ..model import geometry
from ..model.errors import InputError
from ..model.gauges import HostGauge, LevelLineGauge
from ..model.inlets import Inlet
from ..model.outlets import Outlet
from ..model.parameters import COMMON, Parameter, in_range, intervals, positive
from ..model.scene import Scene
from ..support.plots import pyplot, save_png

G = 9.81


def belanger(froude: float) -> float:
    """The conjugate depth ratio y2 / y1 = (sqrt(1 + 8 F1^2) - 1) / 2 (a horizontal frictionless channel)."""
    return 0.5 * (math.sqrt(1.0 + 8.0 * froude * froude) - 1.0)


def parameters(variant: str) -> dict[str, Parameter]:
    p = dict(COMMON)
    p["dx"] = Parameter(0.01, "initial particle spacing (m)", positive)
    p["froude"] = Parameter(3.0, "inflow Froude number F1", in_range(1.5, 12.0))
    p["inflow_depth_over_dx"] = Parameter(4, "inflow depth y1 over dx (whole rows, at least 4)", in_range(4, 1000))
    p["tailwater_factor"] = Parameter(1.0, "the outlet's level over Bélanger's y2", in_range(0.5, 2.0))
    p["channel_length_over_y2"] = Parameter(10.0, "channel length over y2 (back wall to the outlet)", in_range(4, 200))
    p["toe_start_over_y2"] = Parameter(3.0, "where the jump starts, over y2 from the back wall", in_range(1.0, 100.0))
    p["buffer_over_dx"] = Parameter(4.0, "length of the inlet's buffer zone over dx", in_range(1.0, 100.0))
    p["wall_dx_over_dx"] = Parameter(
        0.2,
        "bed particle spacing over dx (at 0.5 the first row locks into the bed and drags the flow: docs/friction.md)",
        in_range(0.1, 1.0),
    )
    p["t_end"] = Parameter(2.0, "simulated time (s)", positive)
    p.update(intervals(0.1, 0.01))
    return p


def build(params: dict, variant: str) -> Scene:
    dx = params["dx"]
    rows = int(params["inflow_depth_over_dx"])
    y1 = rows * dx
    F1 = params["froude"]
    V1 = F1 * math.sqrt(G * y1)
    q = V1 * y1
    y2 = belanger(F1) * y1 * params["tailwater_factor"]
    length = round(params["channel_length_over_y2"] * y2 / dx) * dx
    x0 = round(params["toe_start_over_y2"] * y2 / dx) * dx
    buffer = params["buffer_over_dx"] * dx
    if x0 < buffer + 6 * y1 or x0 > length - 6 * y2:
        raise InputError(
            f"hydraulic-jump: the jump's start x = {x0:.3g} m leaves no room: it needs 6 y1 (= {6 * y1:.3g} m) past "
            f"the inlet's buffer and 6 y2 (= {6 * y2:.3g} m) before the outlet; change toe_start_over_y2 or "
            f"channel_length_over_y2"
        )
    ws = params["wall_dx_over_dx"] * dx
    zone = _core.level_outlet_defaults(params["h_over_dx"] * dx, dx)["zone"]
    floor_end = length + zone + 2 * dx
    wall_top = 2.0 * y2
    walls = geometry.wall_polyline([(0.0, wall_top), (0.0, 0.0), (floor_end, 0.0)], ws)
    upstream = geometry.lattice_box([0.0, 0.0], [x0, y1], dx)
    downstream = geometry.lattice_box([x0, 0.0], [length + zone, round(y2 / dx) * dx], dx)
    fluid = np.concatenate([upstream, downstream])
    vel = np.zeros_like(fluid)
    vel[: len(upstream), 0] = V1
    vel[len(upstream) :, 0] = q / (round(y2 / dx) * dx)
    inlet = Inlet(
        centre=[0.5 * dx, 0.5 * y1],
        normal=[1.0, 0.0],
        width=y1,
        discharge=[(0.0, q)],
        dx=dx,
        name="inlet",
        buffer=buffer,
    )
    scene = Scene(
        case="hydraulic-jump",
        dim=2,
        params=params,
        lo=np.array([-4 * dx, -4 * dx]),
        hi=np.array([floor_end + 4 * dx, wall_top + 2 * dx]),
        fluid=fluid,
        walls=walls,
        gravity=np.array([0.0, -G]),
        depth_max=y2,
        speed_expected=V1,
        fluid_vel=vel,
        inlets=[inlet],
        outlets=[Outlet([length, 0.0], [1.0, 0.0], name="tailgate", level=y2)],
    )
    rho = np.empty(len(fluid))
    rho[: len(upstream)] = geometry.hydrostatic_density(upstream[:, 1], y1, params["rho0"], scene.sound_speed, G)
    rho[len(upstream) :] = geometry.hydrostatic_density(
        downstream[:, 1], round(y2 / dx) * dx, params["rho0"], scene.sound_speed, G
    )
    scene.fluid_rho = rho
    n = int(math.floor(length / dx))
    top = float(scene.hi[1]) - 1e-9
    scene.device_gauges = [LevelLineGauge("surface", (0.5 * dx,), (0.5 * dx + (n - 1) * dx,), n, bottom=0.0, top=top)]
    # the surface velocity in bins 2 dx long: the mean u of the fluid within 1.5 dx of the bin's highest particle
    step = 2 * dx
    n_bins = int(math.floor(length / step))

    def surface_velocity(state) -> dict:
        pos, vel = state["fluid_pos"], state["fluid_vel"]
        k = np.floor(pos[:, 0] / step).astype(int)
        inside = (k >= 0) & (k < n_bins)
        k, y, u = k[inside], pos[inside, 1], vel[inside, 0]
        top = np.full(n_bins, -np.inf)
        np.maximum.at(top, k, y)
        near = y > top[k] - 1.5 * dx
        count = np.bincount(k[near], minlength=n_bins)
        total = np.bincount(k[near], u[near], minlength=n_bins)
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
        return {f"u_surface_{i}_m_s": float(v) for i, v in enumerate(mean)}

    scene.gauges.append(HostGauge(surface_velocity, fields=("pos", "vel")))
    scene.data.update(
        {
            "y1": y1,
            "y2": y2,
            "V1": V1,
            "q": q,
            "x": 0.5 * dx + np.arange(n) * dx,
            "x_surface": (np.arange(n_bins) + 0.5) * step,
            "buffer": buffer,
            "slab": scene.outlets[0].slab_width(scene),
            "length": length,
        }
    )
    scene.validation = lambda g: jump_validation(scene, g)
    scene.reports.append(report)
    return scene


def report(scene: Scene, run_dir, g: dict) -> list[str]:
    """surface.png: the mean water surface over the last half against the measured y1, the measured y2 and
    Bélanger's y2 from the measured y1 and F1, the mean toe and the roller's end."""
    v = jump_validation(scene, g)
    if "y1_m" not in v:
        return []
    d = scene.data
    x = np.asarray(d["x"])
    t = np.asarray(g["t_s"], dtype=float)
    window = t >= 0.5 * float(t[-1])
    levels = np.column_stack([np.asarray(g[f"level_surface_{k}_m"], dtype=float) for k in range(len(x))])
    mean = np.nanmean(levels[window], axis=0)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4), dpi=110)
    ax.plot(x, mean, color="tab:blue", label="water surface (mean, last half)")
    ax.axhline(
        v["y1_m"], color="0.4", ls=":", lw=0.8, label=f"y1 measured {v['y1_m']:.4g} m (F1 = {v['froude_measured']:.2f})"
    )
    ax.axhline(v["y2_m"], color="tab:blue", ls=":", lw=0.8, label=f"y2 measured {v['y2_m']:.4g} m")
    ax.axhline(
        v["belanger_ratio"] * v["y1_m"],
        color="tab:red",
        ls="--",
        lw=0.8,
        label=f"Bélanger's y2 {v['belanger_ratio'] * v['y1_m']:.4g} m ({v['belanger_error']:+.1%})",
    )
    ax.axvline(v["toe_m"], color="0.4", lw=0.8, label=f"mean toe {v['toe_m']:.3g} m")
    if v.get("roller_length_m"):
        ax.axvline(
            v["toe_m"] + v["roller_length_m"],
            color="tab:green",
            lw=0.8,
            label=f"roller's end (L_r = {v['roller_length_m']:.3g} m; Hager {v['roller_length_hager_m']:.3g} m)",
        )
    ax.set_xlabel("x (m)")
    ax.set_ylabel("level above the bed (m)")
    ax.set_title(f"hydraulic jump, F1 = {scene.params['froude']:g} nominal, dx = {scene.dx:.3g} m")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_png(fig, run_dir / "surface.png")
    return ["surface.png"]


def hager_roller_length(froude: float) -> float:
    """The roller's length over y1, Hager, Bremen and Kawagoshi (1990): L_r / y1 = 160 tanh(F1 / 20) - 12
    (2 < F1 < 16, wide channels; validation README)."""
    return 160.0 * math.tanh(froude / 20.0) - 12.0


def roller(scene: Scene, gauges: dict, window: np.ndarray, toe: float, y1: float, froude: float) -> dict:
    """The roller's length: from the mean toe to where the time-averaged surface velocity turns from backward
    (the roller's top flows towards the toe) to forward, against Hager et al.'s; None where no backward surface
    flow is found past the toe."""
    xs = np.asarray(scene.data["x_surface"])
    key = "u_surface_{}_m_s"
    if key.format(0) not in gauges:
        return {}
    u = np.column_stack([np.asarray(gauges[key.format(k)], dtype=float) for k in range(len(xs))])
    mean = np.nanmean(u[window], axis=0)
    past = np.nonzero(xs > toe)[0]
    back = [i for i in past if mean[i] < 0]
    out = {"roller_length_hager_m": hager_roller_length(froude) * y1}
    if not back:
        out["roller_length_m"] = None
        return out
    end = None
    for i in range(back[0], len(xs)):
        if mean[i] >= 0:
            end = float(xs[i - 1] + (xs[i] - xs[i - 1]) * (-mean[i - 1]) / (mean[i] - mean[i - 1]))
            break
    out["roller_length_m"] = None if end is None else end - toe
    if end is not None:
        out["roller_length_error"] = (end - toe) / out["roller_length_hager_m"] - 1.0
    return out


def equilibrium_toe(x: np.ndarray, mean: np.ndarray, upstream: np.ndarray, q: float, y2: float) -> dict:
    """Where Bélanger puts the toe: the first x of the supercritical reach (upstream) whose conjugate depth,
    belanger(F(x)) y1(x) from the mean depth y1(x) there, falls to the measured y2; the supercritical flow thickens
    (its F falls) downstream, so its conjugate depth falls too. None where the reach's conjugate depths stay above
    y2 (Bélanger puts the toe further downstream) or below it (further upstream)."""
    xs, ys = x[upstream], mean[upstream]
    good = np.isfinite(ys) & (ys > 0)
    xs, ys = xs[good], ys[good]
    if len(xs) < 2:
        return {}
    conjugate = np.array([belanger(q / (y * math.sqrt(G * y))) * y for y in ys])
    below = np.nonzero(conjugate <= y2)[0]
    out = {"conjugate_depth_range_m": [float(conjugate.min()), float(conjugate.max())]}
    if below.size == 0:
        out["belanger_toe_m"] = None
        out["belanger_toe_note"] = (
            "the conjugate depths upstream stay above y2: Bélanger puts the toe further downstream"
        )
    elif below[0] == 0:
        out["belanger_toe_m"] = None
        out["belanger_toe_note"] = (
            "the conjugate depths upstream are below y2 already: Bélanger puts the toe further upstream"
        )
    else:
        i = int(below[0])
        f = (conjugate[i - 1] - y2) / (conjugate[i - 1] - conjugate[i])
        out["belanger_toe_m"] = float(xs[i - 1] + f * (xs[i] - xs[i - 1]))
    return out


def jump_validation(scene: Scene, gauges: dict) -> dict:
    d = scene.data
    x = np.asarray(d["x"])
    t = np.asarray(gauges["t_s"], dtype=float)
    levels = np.column_stack([np.asarray(gauges[f"level_surface_{k}_m"], dtype=float) for k in range(len(x))])
    window = t >= 0.5 * float(t[-1])
    if window.sum() < 4:
        return {"note": "too few samples in the last half of the run"}
    y1n, y2n = d["y1"], d["y2"]
    past_inlet = x > d["buffer"] + 2 * scene.dx
    threshold = y1n + 0.25 * (y2n - y1n)
    toes = []
    for row in levels[window]:
        above = np.nonzero(past_inlet & (row > threshold))[0]
        toes.append(float(x[above[0]]) if above.size else float("nan"))
    toes = np.asarray(toes)
    half = len(toes) // 2
    toe = float(np.nanmean(toes))
    mean = np.nanmean(levels[window], axis=0)
    up = (x >= toe - 5 * y1n) & (x <= toe - 2 * y1n) & past_inlet
    down_start = toe + 6 * y2n
    down_end = d["length"] - d["slab"]
    down = (x >= down_start + (down_end - down_start) * 2 / 3) & (x <= down_end)
    out = {
        "froude_nominal": scene.params["froude"],
        "y1_nominal_m": y1n,
        "y2_tailwater_m": y2n,
        "toe_m": toe,
        "toe_drift_m": float(np.nanmean(toes[half:]) - np.nanmean(toes[:half])) if half > 0 else None,
        "window_s": [float(t[window][0]), float(t[-1])],
    }
    if not up.any() or not down.any():
        out["note"] = "the toe is too near the inlet or the outlet to measure y1 and y2"
        return out
    y1 = float(mean[up].mean())
    y2 = float(mean[down].mean())
    F1 = d["q"] / (y1 * math.sqrt(G * y1))
    ratio = y2 / y1
    out.update(roller(scene, gauges, window, toe, y1, F1))
    out.update(equilibrium_toe(x, mean, past_inlet & (x < toe - 2 * y1n), d["q"], y2))
    out.update(
        y1_m=y1,
        y2_m=y2,
        froude_measured=F1,
        depth_ratio=ratio,
        belanger_ratio=belanger(F1),
        belanger_error=ratio / belanger(F1) - 1.0,
    )
    return out
