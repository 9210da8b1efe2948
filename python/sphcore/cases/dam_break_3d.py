# SPDX-License-Identifier: BSD-3-Clause
"""3D dam break of Lobovsky et al. (2014), H = 300 mm (`dam-break-3d`).

Tank 1.61 x 0.15 x 0.6 m (x from the reservoir wall, y across, z up), water column 0.6 x 0.15 x 0.3 m at
x = 0. Gauges (CONTRACT.md names): pressure at the four sensors of the downstream wall (x = 1.61 m,
centreline y = 0.075 m, z = 3, 15, 30, 80 mm), wall pressure gauges (Shepard-interpolated 1.5 h into the water,
carried to the wall; docs/gauges.md): p_sensor1_Pa ... p_sensor4_Pa; beside them the point probes the sensors
were before issue 25 (1.5 dx inside the fluid, not carried): p_probe1_Pa ... p_probe4_Pa; water levels at H1-H4 (x = 0.300, 0.865, 1.114, 1.3625 m): the highest fluid
particle connected to the bulk within a vertical column of radius h, plus dx/2: level_H1_m ... level_H4_m; the
water's force on the downstream wall, fx_wall_N ... (the validation reports its peak and when); beside the levels, the
device's level gauges at the same points (level_fill_H1_m ...: the highest height where the fill fraction crosses
1/2, NaN while dry; they see the top of an overturning jet, as the experiment's probes do, and cost no copy). `--set preset=long`
runs to t sqrt(g / H) = 15, past the second impact.
"""

from __future__ import annotations

import math

import numpy as np

from ..engine.host_gauges import column_height
from ..model import geometry
from ..model.gauges import ForceGauge, HostGauge, LevelGauge, PointGauge, WallPressureGauge
from ..model.parameters import COMMON, Parameter, intervals, positive
from ..model.scene import Scene
from ..model.validation import reference
from ..support.plots import pyplot, save_png

G = 9.81
TANK = (1.61, 0.15, 0.6)
COLUMN = (0.6, 0.3)
#: `--set preset=long`: past the second wall impact, to t sqrt(g / H) = 15 (issue 27)
PRESETS = {"long": {"t_end": round(15.0 / math.sqrt(9.81 / COLUMN[1]), 3), "output_interval": 0.1}}
SENSOR_Z = (0.003, 0.015, 0.030, 0.080)
LEVEL_X = (0.300, 0.865, 1.114, 1.3625)


def parameters(variant: str) -> dict[str, Parameter]:
    p = dict(COMMON)
    p["dx"] = Parameter(0.01, "initial particle spacing (m); 0.01 gives 27,000 fluid particles", positive)
    p["t_end"] = Parameter(1.5, "simulated time (s); the first impact is near t = 0.42 s", positive)
    p["wall_height"] = Parameter(TANK[2], "height of the tank walls (m)", positive)
    # Wall particles every dx/4: at dx/2 the corrugation of the Lennard-Jones wall drags the flow in this
    # narrow tank (measured at dx = 25 mm: front at H4 at t* = 2.40 against 2.17 at dx/4; experiment 2.15).
    p["wall_dx_over_dx"] = Parameter(0.25, "wall particle spacing over dx", COMMON["wall_dx_over_dx"].check)
    p.update(intervals(0.05, 0.0025))
    return p


def tank_walls(length: float, width: float, height: float, spacing: float) -> np.ndarray:
    """Wall particles on the floor and the four side walls of an open box [0, L] x [0, W] x [0, H]."""
    L, W, H = length, width, height
    panels = [
        geometry.wall_rectangle((0, 0, 0), (L, 0, 0), (0, W, 0), spacing),  # floor
        geometry.wall_rectangle((0, 0, 0), (L, 0, 0), (0, 0, H), spacing),  # y = 0
        geometry.wall_rectangle((0, W, 0), (L, 0, 0), (0, 0, H), spacing),  # y = W
        geometry.wall_rectangle((0, 0, 0), (0, W, 0), (0, 0, H), spacing),  # x = 0
        geometry.wall_rectangle((L, 0, 0), (0, W, 0), (0, 0, H), spacing),  # x = L
    ]
    return geometry.unique_points(np.concatenate(panels), 0.25 * spacing)


def build(params: dict, variant: str = "lobovsky") -> Scene:
    dx = params["dx"]
    ws = params["wall_dx_over_dx"] * dx
    L, W, _ = TANK
    cx, cz = COLUMN
    fluid = geometry.lattice_box([0.0, 0.0, 0.0], [cx, W, cz], dx)
    r0 = params["lj_r0_over_dx"] * dx
    fluid = np.clip(fluid, r0, None)
    fluid[:, 1] = np.minimum(fluid[:, 1], W - r0)
    walls = tank_walls(L, W, params["wall_height"], ws)
    lo = np.array([-4 * dx, -4 * dx, -4 * dx])
    hi = np.array([L + 4 * dx, W + 4 * dx, max(params["wall_height"], 2 * cz) + 4 * dx])
    scene = Scene(
        case="dam-break-3d",
        dim=3,
        params=params,
        lo=lo,
        hi=hi,
        fluid=fluid,
        walls=walls,
        gravity=np.array([0.0, 0.0, -G]),
        depth_max=cz,
    )
    scene.fluid_rho = geometry.hydrostatic_density(fluid[:, 2], cz, params["rho0"], scene.sound_speed, G)
    h = scene.h
    probes = np.array([[L - 1.5 * dx, W / 2, z] for z in SENSOR_Z])

    # the wall pressure sensors, on the device (0 while dry), and the point probes they were before (issue 25)
    scene.device_gauges = [
        WallPressureGauge(f"sensor{i + 1}", (L, W / 2, z), normal=(-1.0, 0.0, 0.0)) for i, z in enumerate(SENSOR_Z)
    ] + [PointGauge(f"probe{i + 1}", tuple(x), dry=0.0) for i, x in enumerate(probes)]
    # the levels as the device measures them (fill fraction), beside the host's connected column below
    scene.device_gauges += [
        LevelGauge(f"fill_H{i + 1}", (x, W / 2), bottom=0.0, top=params["wall_height"]) for i, x in enumerate(LEVEL_X)
    ]
    # the water's force on the downstream wall (its particles above the floor's row), for the impacts' peaks
    scene.device_gauges.append(
        ForceGauge(
            "wall", (L - 0.5 * ws, -0.5 * ws, 0.5 * ws), (L + 0.5 * ws, W + 0.5 * ws, params["wall_height"] + ws)
        )
    )

    def gauges(state) -> dict:
        pos = state["fluid_pos"]
        row = {}
        for i, x in enumerate(LEVEL_X):
            radial = np.sqrt((pos[:, 0] - x) ** 2 + (pos[:, 1] - W / 2) ** 2)
            column = radial <= h
            level = column_height(np.zeros(column.sum()), pos[column, 2], 0.0, 1.0, dx, 2 * h) if column.any() else 0.0
            row[f"level_H{i + 1}_m"] = float(level)
        return row

    scene.gauges.append(HostGauge(gauges, fields=("pos",)))
    scene.reports.append(report)
    scene.validation = lambda g: impact_validation(scene, g)
    return scene


#: The first impact on sensor 1 in the experiment, t sqrt(g / H) (event 5's pressure rises there), and the
#: pressure, over rho0 g H, above which a run's sensor 1 counts as hit
EXPERIMENT_IMPACT_T = 2.4
IMPACT_THRESHOLD = 0.05


def first_impact_time(t: np.ndarray, p1: np.ndarray, threshold: float) -> float | None:
    """The first time sensor 1's pressure exceeds threshold (Pa), or None."""
    hit = np.nonzero(p1 > threshold)[0]
    return float(t[hit[0]]) if hit.size else None


def first_impact(t: np.ndarray, p1: np.ndarray, rho0: float) -> dict:
    """The first impact on sensor 1 against the experiment's: its time (s and t sqrt(g / H)) and the relative
    error of the latter (None where the sensor was never hit). "Hit": above IMPACT_THRESHOLD rho0 g H. The
    measured pressure jumps at once (event 5: from 0 to > 0.5 rho g H within one sample at t* = 2.445); the
    kernel-interpolated gauge rises over a few dx of front travel."""
    H = COLUMN[1]
    t_hit = first_impact_time(np.asarray(t), np.asarray(p1), IMPACT_THRESHOLD * rho0 * G * H)
    scaled = t_hit * math.sqrt(G / H) if t_hit is not None else None
    return {
        "t_s": t_hit,
        "t_nondim": scaled,
        "experiment_t_nondim": EXPERIMENT_IMPACT_T,
        "relative_error": abs(scaled - EXPERIMENT_IMPACT_T) / EXPERIMENT_IMPACT_T if scaled is not None else None,
    }


def impact_validation(scene: Scene, g: dict) -> dict:
    H = COLUMN[1]
    t = np.asarray(g["t_s"])
    out = {"impact": first_impact(t, g["p_sensor1_Pa"], scene.params["rho0"])}
    if "fx_wall_N" in g and len(t):
        fx = np.asarray(g["fx_wall_N"], dtype=float)
        k = int(np.nanargmax(fx))
        out["wall_force"] = {
            "peak_N": float(fx[k]),
            "peak_t_nondim": float(t[k] * math.sqrt(G / H)),
            "peak_over_column_weight": float(fx[k] / (scene.params["rho0"] * G * COLUMN[0] * TANK[1] * H)),
            "dx_m": scene.dx,
        }
    return out


def report(scene: Scene, run_dir, g: dict) -> list[str]:
    """pressure.png (sensors 1-4 against the experiment's event 5 and sensor 2's percentile band) and
    levels.png (H1-H4 against Fig. 16)."""
    plt = pyplot()

    H = COLUMN[1]
    rgh = scene.params["rho0"] * G * H
    T = np.asarray(g["t_s"]) * math.sqrt(G / H)
    ev = reference("lobovsky2014_H300_pressure_event5_fig18_every10.csv")
    pct = reference("lobovsky2014_H300_sensor2_percentiles_fig31_every10.csv")
    fig, axes = plt.subplots(4, 1, figsize=(7, 9), dpi=110, sharex=True)
    for i, ax in enumerate(axes):
        ax.plot(ev["t_nondim"], ev[f"p{i + 1}_nondim"], color="0.6", lw=0.8, label="Lobovsky et al. 2014, event 5")
        if i == 1:
            ax.fill_between(
                pct["t_nondim"],
                pct["p2_pct2p5_nondim"],
                pct["p2_pct97p5_nondim"],
                color="tab:orange",
                alpha=0.3,
                label="2.5-97.5 % of repetitions",
            )
        ax.plot(T, np.asarray(g[f"p_sensor{i + 1}_Pa"]) / rgh, color="tab:blue", lw=1.2, label="sphcore")
        ax.set_ylabel(f"p{i + 1} / (rho g H)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("t sqrt(g/H)")
    axes[-1].set_xlim(0, max(7, float(T.max()) if T.size else 7))
    fig.suptitle(f"Dam break 3D, H = 0.3 m: wall pressure (dx = {scene.dx * 1000:.3g} mm)")
    fig.tight_layout()
    save_png(fig, run_dir / "pressure.png")

    lv = reference("lobovsky2014_H300_water_levels_fig16.csv")
    cols = ["h1_nondim_etsin01", "h2_nondim_etsin02", "h3_nondim_etsin02", "h4_nondim_etsin02"]
    fig, axes = plt.subplots(4, 1, figsize=(7, 8), dpi=110, sharex=True)
    for i, ax in enumerate(axes):
        ax.plot(lv["t_nondim"], lv[cols[i]], "k.", ms=2, label="Lobovsky et al. 2014")
        ax.plot(T, np.asarray(g[f"level_H{i + 1}_m"]) / H, color="tab:blue", label="sphcore")
        ax.set_ylabel(f"H{i + 1}: h / H")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("t sqrt(g/H)")
    fig.tight_layout()
    save_png(fig, run_dir / "levels.png")
    return ["pressure.png", "levels.png"]
