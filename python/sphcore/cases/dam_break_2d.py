# SPDX-License-Identifier: BSD-3-Clause
"""2D dam breaks on a dry bed.

martin-moyce (`dam-break-2d`, the README's main job): Martin & Moyce (1952), column of width a = 0.05715 m
and height 2a (n^2 = 2) against a back wall at x = 0, on a floor long enough that the front never meets a
wall while there is data (the floor ends at floor_length, where water leaves the domain).

koshizuka-oka (`dam-break-2d-ko`): Koshizuka & Oka (1996), column L x 2L, L = 0.146 m, in a tank 4L long.

Coordinates: x from the back wall along the flow, z up. Gauges: front_x_m (CONTRACT.md) and
column_height_m (water height at the back wall).
"""

from __future__ import annotations

import math

import numpy as np

from ..engine.host_gauges import column_height, surge_front
from ..model import geometry
from ..model.gauges import HostGauge
from ..model.parameters import COMMON, Parameter, in_range, intervals, positive
from ..model.scene import Scene
from ..model.validation import front_error, reference
from ..support.plots import pyplot, save_png

G = 9.81
A_MM = 0.05715
L_KO = 0.146


def parameters(variant: str) -> dict[str, Parameter]:
    p = dict(COMMON)
    if variant == "martin-moyce":
        p["dx"] = Parameter(A_MM / 40, "initial particle spacing (m); a/40 by default", positive)
        p["t_end"] = Parameter(0.4, "simulated time (s); the front data end near t = 0.5 s", positive)
        p["column_width"] = Parameter(A_MM, "column width a (m)", positive)
        p["floor_length"] = Parameter(1.0, "floor length from the back wall (m)", positive)
    else:
        p["dx"] = Parameter(L_KO / 40, "initial particle spacing (m); L/40 by default", positive)
        p["t_end"] = Parameter(0.4, "simulated time (s); the front meets the far wall near t = 0.3 s", positive)
        p["column_width"] = Parameter(L_KO, "column width L (m)", positive)
        p["tank_length_over_width"] = Parameter(4.0, "tank length over L", in_range(1.5, 50.0))
    p["column_aspect"] = Parameter(2.0, "column height over width (n^2)", in_range(0.25, 10.0))
    p.update(intervals(0.02, 0.001))
    return p


def build(params: dict, variant: str) -> Scene:
    dx = params["dx"]
    a = params["column_width"]
    height = params["column_aspect"] * a
    ws = params["wall_dx_over_dx"] * dx
    r0 = params["lj_r0_over_dx"] * dx
    # The fluid block keeps its exact size; its first particles sit dx/2 from the walls, so r0 <= dx/2 keeps
    # them clear of the wall range at the start.
    fluid = geometry.lattice_box([0.0, 0.0], [a, height], dx)
    # Fluid particles closer than r0 to a wall are moved out to r0 (only matters for r0 > dx/2).
    fluid = np.maximum(fluid, r0)
    wall_top = 1.5 * height
    if variant == "martin-moyce":
        length = params["floor_length"]
        walls = geometry.wall_polyline([(0.0, wall_top), (0.0, 0.0), (length, 0.0)], ws)
        lo = np.array([-4 * dx, -4 * dx])
        hi = np.array([length + 4 * dx, 2.0 * height])
        case = "dam-break-2d"
    else:
        length = params["tank_length_over_width"] * a
        walls = geometry.wall_polyline([(0.0, wall_top), (0.0, 0.0), (length, 0.0), (length, wall_top)], ws)
        lo = np.array([-4 * dx, -4 * dx])
        hi = np.array([length + 4 * dx, 2.0 * height])
        case = "dam-break-2d-ko"
    scene = Scene(
        case=case,
        dim=2,
        params=params,
        lo=lo,
        hi=hi,
        fluid=fluid,
        walls=walls,
        gravity=np.array([0.0, -G]),
        depth_max=height,
    )
    scene.fluid_rho = geometry.hydrostatic_density(fluid[:, 1], height, params["rho0"], scene.sound_speed, G)
    support = 2 * scene.h

    def dam_gauges(state) -> dict:
        fx, fz = state["fluid_pos"][:, 0], state["fluid_pos"][:, 1]
        return {
            "front_x_m": surge_front(fx, 0.0, dx, support),
            "column_height_m": column_height(fx, fz, 0.0, dx, dx, support),
        }

    scene.gauges.append(HostGauge(dam_gauges, fields=("pos",)))
    scene.reports.append(lambda sc, run_dir, g: front_report(sc, run_dir, g, variant))
    scene.validation = lambda g: front_validation(scene, g, variant)
    return scene


def front_validation(scene: Scene, gauges: dict, variant: str) -> dict:
    """Front error against the experiment (T <= 2.5, one fitted shift), recorded in run.json."""
    T, Z = nondimensional_front(scene, np.asarray(gauges["t_s"]), np.asarray(gauges["front_x_m"]))
    if variant == "martin-moyce":
        ref = reference("mm1952_front_n2_2_a2.25in_table2.csv")
        name = "Martin & Moyce 1952 Table 2"
    else:
        ref = reference("ko1996_front_experiment_pysph.csv")
        name = "Koshizuka & Oka 1996"
    return {"front": dict(front_error(T, Z, ref["T_nondim"], ref["Z_nondim"]), reference=name)}


def nondimensional_front(scene: Scene, t: np.ndarray, front: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = scene.params["column_width"]
    n2 = scene.params["column_aspect"]
    return t * math.sqrt(n2 * G / a), front / a


def front_report(scene: Scene, run_dir, gauges: dict, variant: str) -> list[str]:
    """front.png: the simulated front Z(T) against the experiment."""
    plt = pyplot()

    t = np.asarray(gauges["t_s"])
    T, Z = nondimensional_front(scene, t, np.asarray(gauges["front_x_m"]))
    fig, ax = plt.subplots(figsize=(6, 4.2), dpi=120)
    ax.plot(T, Z, "-", color="tab:blue", label=f"sphcore (dx = {scene.dx * 1000:.3g} mm)")
    if variant == "martin-moyce":
        t2 = reference("mm1952_front_n2_2_a2.25in_table2.csv")
        f3 = reference("mm1952_front_n2_2_a2.25in_fig3_pysph.csv")
        ax.plot(t2["T_nondim"], t2["Z_nondim"], "o", mfc="none", color="k", label="Martin & Moyce 1952, Table 2")
        ax.plot(f3["T_nondim"], f3["Z_nondim"], "s", mfc="none", color="0.4", label="Martin & Moyce 1952, Fig. 3")
        ax.set_title("Dam break, n$^2$ = 2, a = 2.25 in: surge front")
    else:
        ko = reference("ko1996_front_experiment_pysph.csv")
        ax.plot(ko["T_nondim"], ko["Z_nondim"], "o", mfc="none", color="k", label="Koshizuka & Oka 1996")
        ax.set_title("Dam break, L = 0.146 m: surge front")
    ax.set_xlabel("T = t sqrt(n$^2$ g / a)")
    ax.set_ylabel("Z = x / a")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_png(fig, run_dir / "front.png")
    return ["front.png"]
