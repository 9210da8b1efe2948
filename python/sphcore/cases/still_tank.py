# SPDX-License-Identifier: BSD-3-Clause
"""Tanks of water at rest: the hydrostatic test of the density treatments (docs/physics.md).

still-tank-2d: rectangular tank, 1 m long, water depth H = 0.5 m, dx = H/25 by default.
still-tank-3d: rectangular tank 0.4 m (x) by 0.2 m (y), water depth H = 0.3 m, dx = H/12 by default (coarse, so
    the test runs in CI).
wedge-tank-2d: tank 1 m long, still-water level H = 0.5 m, bed flat over the first 0.1 m from the left wall,
    then rising 1:2 (1 up, 2 along) to z = 0.45 m at the right wall (0.05 m of water there).

Coordinates: x along the tank from the left wall, z up from the (deepest) floor, y across (3D). The fluid starts
at least dx/2 from every wall with the hydrostatic density of its depth: in 2D on the lattice (i + 1/2) dx (the
wedge keeps every point whose cell centre is in the water and moves the ones nearer than dx/2 to the bed out to
dx/2, so the water's area is kept); in 3D on a body-centred lattice of the same number of particles (lattice=bcc;
the cubic lattice repacks and settles 0.8 dx low, docs/physics.md).

Gauges: p_<probe>_Pa, the Shepard-interpolated pressure at each probe (scene.probes: name -> position, depth
and band: "bulk" at least 2h from walls and the free surface, "wall" within 2h of a wall); speed_max_m_s and
speed_p99_m_s (the fastest fluid particle, the 99th percentile of their speeds); ke_J (kinetic energy, per metre of width in 2D); escaped_n (fluid particles beyond a wall). The run's
"validation" compares the probes, averaged over t >= t_average, with p = rho0 g (H - z) (validation README
6.4), errors normalised by rho0 g H. Report: pressure.png.
"""

from __future__ import annotations

import math

import numpy as np

from ..engine.host_gauges import shepard, speed_max
from ..model import geometry
from ..model.errors import InputError
from ..model.gauges import HostGauge, LevelGauge
from ..model.parameters import COMMON, Parameter, in_range, intervals, non_negative, positive
from ..model.scene import Scene
from ..support.plots import pyplot, save_png

G = 9.81


def parameters(variant: str) -> dict[str, Parameter]:
    p = dict(COMMON)
    if variant == "3d":
        p["depth"] = Parameter(0.3, "water depth H (m)", positive)
        p["tank_length"] = Parameter(0.4, "tank length along x (m)", positive)
        p["tank_width"] = Parameter(0.2, "tank width along y (m)", positive)
        p["dx"] = Parameter(0.025, "initial particle spacing (m); H/12 by default (coarse)", positive)
        p["t_end"] = Parameter(1.5, "simulated time (s); about 2 periods of the first sloshing mode (0.72 s)", positive)
        p["lattice"] = Parameter(
            "bcc",
            "start lattice of the water: bcc (body-centred, number density 1/dx^3, dx/2 "
            "from the walls) or cubic (the (i + 1/2) dx lattice, which repacks and "
            "settles about 0.8 dx low)",
            choices=("bcc", "cubic"),
        )
    else:
        p["depth"] = Parameter(
            0.5, "water depth H (m) (wedge-tank-2d: still-water level above the deepest floor)", positive
        )
        p["tank_length"] = Parameter(1.0, "tank length along x (m)", positive)
        p["dx"] = Parameter(0.02, "initial particle spacing (m); H/25 by default", positive)
        p["t_end"] = Parameter(
            3.0, "simulated time (s); about 2.5 periods of the first sloshing mode (1.18 s)", positive
        )
    if variant == "wedge":
        p["bed_toe"] = Parameter(0.1, "length of flat bed next to the left wall (m)", non_negative)
        p["bed_slope"] = Parameter(0.5, "bed slope (rise over run) towards the right wall", in_range(0.01, 10.0))
    p["t_average"] = Parameter(
        0.0,
        "start of the time window the validation averages over (s; 0: the last third, t >= 2 t_end / 3)",
        non_negative,
    )
    p.update(intervals(0.1, 0.01))
    return p


# ---- geometry ------------------------------------------------------------------------------------------
def bed_polyline(params: dict, variant: str) -> list[tuple[float, float]]:
    """The 2D tank's floor from the left wall's foot to the right wall's foot."""
    length = params["tank_length"]
    if variant != "wedge":
        return [(0.0, 0.0), (length, 0.0)]
    toe = min(params["bed_toe"], length)
    rise = (length - toe) * params["bed_slope"]
    return [(0.0, 0.0), (toe, 0.0), (length, rise)] if toe > 0 else [(0.0, 0.0), (length, rise)]


def bed_height(x: np.ndarray, params: dict, variant: str) -> np.ndarray:
    pts = np.array(bed_polyline(params, variant))
    return np.interp(x, pts[:, 0], pts[:, 1])


def _foot_on_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The nearest point of the segment a-b to each of the 2D points."""
    ab = b - a
    t = np.clip(((points - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return a + t[:, None] * ab


def distance_to_polyline(points: np.ndarray, polyline) -> np.ndarray:
    """Distance from 2D points to a polyline (the union of its segments)."""
    pts = np.asarray(polyline, dtype=float)
    out = np.full(len(points), np.inf)
    for a, b in zip(pts[:-1], pts[1:]):
        out = np.minimum(out, np.sqrt(((points - _foot_on_segment(points, a, b)) ** 2).sum(axis=1)))
    return out


def clear_of_polyline(points: np.ndarray, polyline, clearance: float) -> np.ndarray:
    """The 2D points, each one nearer than `clearance` to a segment of the polyline moved straight away from it
    to that distance."""
    out = np.array(points, dtype=float)
    pts = np.asarray(polyline, dtype=float)
    for a, b in zip(pts[:-1], pts[1:]):
        foot = _foot_on_segment(out, a, b)
        away = out - foot
        d = np.sqrt((away**2).sum(axis=1))
        near = (d < clearance) & (d > 0)
        out[near] = foot[near] + away[near] * (clearance / d[near])[:, None]
    return out


def wall_distance(points: np.ndarray, params: dict, variant: str) -> np.ndarray:
    """Distance from points to the nearest wall (floor/bed and side walls; not the open top)."""
    H = params["depth"]
    if variant == "3d":
        L, W = params["tank_length"], params["tank_width"]
        x, y, z = points[:, 0], points[:, 1], points[:, 2]
        return np.minimum.reduce([x, L - x, y, W - y, z])
    L = params["tank_length"]
    top = 2.0 * H
    poly = [(0.0, top)] + bed_polyline(params, variant) + [(L, top)]
    return distance_to_polyline(points, poly)


def build(params: dict, variant: str) -> Scene:
    dx = params["dx"]
    H = params["depth"]
    L = params["tank_length"]
    ws = params["wall_dx_over_dx"] * dx
    r0 = params["lj_r0_over_dx"] * dx
    wall_top = 1.2 * H
    name = {"2d": "still-tank-2d", "3d": "still-tank-3d", "wedge": "wedge-tank-2d"}[variant]
    sides = {"depth": H, "tank_length": L}
    if variant == "3d":
        sides["tank_width"] = params["tank_width"]
    for key, length in sides.items():
        n = length / dx
        if n < 4 or abs(n - round(n)) > 1e-6 * n:
            raise InputError(
                f"{name}: dx = {dx:g} m must divide {key} = {length:g} m into at least 4 whole spacings "
                f"(the fluid fills the tank to its walls), e.g. dx = {length / max(4, round(n)):g} m"
            )
    if variant == "3d":
        W = params["tank_width"]
        fluid = geometry.lattice_box([0.0, 0.0, 0.0], [L, W, H], dx)
        if params["lattice"] == "bcc":  # as many particles as the cubic lattice, so the same mass
            fluid = geometry.bcc_box([0.0, 0.0, 0.0], [L, W, H], dx, len(fluid), 0.5 * dx)
        fluid = np.clip(fluid, r0, [L - r0, W - r0, np.inf])
        panels = [
            geometry.wall_rectangle([0, 0, 0], [L, 0, 0], [0, W, 0], ws),  # floor
            geometry.wall_rectangle([0, 0, 0], [0, W, 0], [0, 0, wall_top], ws),  # x = 0
            geometry.wall_rectangle([L, 0, 0], [0, W, 0], [0, 0, wall_top], ws),  # x = L
            geometry.wall_rectangle([0, 0, 0], [L, 0, 0], [0, 0, wall_top], ws),  # y = 0
            geometry.wall_rectangle([0, W, 0], [L, 0, 0], [0, 0, wall_top], ws),  # y = W
        ]
        walls = geometry.unique_points(np.concatenate(panels), 0.25 * ws)
        lo = np.array([-4 * dx, -4 * dx, -4 * dx])
        hi = np.array([L + 4 * dx, W + 4 * dx, 1.5 * H])
        gravity = np.array([0.0, 0.0, -G])
    else:
        box = geometry.lattice_box([0.0, 0.0], [L, H], dx)
        if variant == "wedge":
            # Each lattice point whose dx^2 cell's centre lies in the water stands for that cell, so the water's
            # area is kept to the staircase's midpoint error (dropping the points nearer than dx/2 to the slope
            # instead loses 3 % of the water and its surface settles 0.46 dx low); the points nearer than dx/2 to
            # the bed move out to dx/2, the flat walls' clearance.
            box = box[box[:, 1] > bed_height(box[:, 0], params, variant)]
            box = clear_of_polyline(box, bed_polyline(params, variant), 0.5 * dx)
        fluid = np.column_stack([np.clip(box[:, 0], r0, L - r0), np.maximum(box[:, 1], r0)])
        bed = bed_polyline(params, variant)
        walls = geometry.wall_polyline([(0.0, wall_top)] + bed + [(L, max(wall_top, bed[-1][1] + 0.2 * H))], ws)
        lo = np.array([-4 * dx, -4 * dx])
        hi = np.array([L + 4 * dx, 1.5 * H])
        gravity = np.array([0.0, -G])
    scene = Scene(
        case=name,
        dim=len(lo),
        params=params,
        lo=lo,
        hi=hi,
        fluid=fluid,
        walls=walls,
        gravity=gravity,
        depth_max=H,
        still_water_level=H,
    )
    scene.fluid_rho = geometry.hydrostatic_density(fluid[:, -1], H, params["rho0"], scene.sound_speed, G)
    scene.probes = probes(scene, variant)
    mass = scene.fluid_mass
    kernel = params["kernel"]
    h = scene.h
    names = list(scene.probes)
    points = np.array([scene.probes[n]["pos"] for n in names])

    def tank_gauges(state) -> dict:
        pos, rho = state["fluid_pos"], state["fluid_rho"]
        vel = state["fluid_vel"]
        pressure = state["fluid_pressure"]
        p = shepard(points, pos, pressure, mass / rho, h, kernel)
        row = {f"p_{n}_Pa": float(v) for n, v in zip(names, p)}
        row["speed_max_m_s"] = speed_max(vel)
        row["speed_p99_m_s"] = float(np.percentile(np.sqrt((vel**2).sum(axis=1)), 99)) if len(vel) else 0.0
        row["ke_J"] = float(0.5 * mass * (vel**2).sum())
        row["escaped_n"] = int(escaped(pos, params, variant).sum())
        return row

    scene.gauges.append(HostGauge(tank_gauges, fields=("pos", "vel", "rho", "pressure")))
    # the water surface the fluid settles to, at the tank's centre (docs/physics.md, "Where the surface settles")
    centre = (
        (0.5 * params["tank_length"],) if variant != "3d" else (0.5 * params["tank_length"], 0.5 * params["tank_width"])
    )
    scene.device_gauges = [LevelGauge("surface", centre)]
    scene.reports.append(lambda sc, run_dir, g: pressure_report(sc, run_dir, g))
    scene.validation = lambda g: hydrostatic_validation(scene, g)
    return scene


def escaped(pos: np.ndarray, params: dict, variant: str) -> np.ndarray:
    """Fluid particles beyond a wall (a wall's particles sit on its plane; the fluid must stay inside)."""
    L = params["tank_length"]
    out = (pos[:, 0] < 0) | (pos[:, 0] > L)
    if variant == "3d":
        out |= (pos[:, 1] < 0) | (pos[:, 1] > params["tank_width"]) | (pos[:, 2] < 0)
    else:
        out |= pos[:, 1] < bed_height(pos[:, 0], params, variant)
    return out


def probes(scene: Scene, variant: str) -> dict[str, dict]:
    """Pressure probes: "bulk" ones at least 2h from every wall and from the still surface, "wall" ones at h
    from a wall (the near-wall band, where the walls' missing SPH neighbours bias the pressure)."""
    p = scene.params
    H, L, h = p["depth"], p["tank_length"], scene.h
    s = 2 * h
    out: dict[str, dict] = {}

    def add(name, pos, band):
        pos = np.asarray(pos, dtype=float)
        out[name] = {"pos": pos, "depth": float(H - pos[-1]), "band": band}

    if variant == "wedge":
        # vertical lines over the deep flat bed and over the slope, each level at least 2h from the bed
        columns = {"d": s, "m": 0.45 * L, "s": 0.75 * L}
        for tag, x in columns.items():
            zb = float(bed_height(np.array([x]), p, variant)[0])
            lowest = zb + s * math.sqrt(1 + p["bed_slope"] ** 2)  # 2h from the bed, measured across it
            if tag == "d":
                lowest = s
            levels = np.linspace(lowest, H - s, 4) if H - s - lowest > 2 * h else [0.5 * (lowest + H - s)]
            for i, z in enumerate(levels):
                if H - s - lowest >= 0:
                    add(f"{tag}{i + 1}", [x, z], "bulk")
        add("dfloor", [s, h], "wall")
        add("dwall", [h, 0.5 * H], "wall")
        return out
    centre = [0.5 * L] if variant == "2d" else [0.5 * L, 0.5 * p["tank_width"]]
    for i, z in enumerate(np.linspace(s, H - s, 5)):
        add(f"c{i + 1}", centre + [z], "bulk")
    side = [s] if variant == "2d" else [s, 0.5 * p["tank_width"]]
    add("side_bulk", side + [0.5 * H], "bulk")
    add("floor", centre + [h], "wall")
    add("wall", ([h] if variant == "2d" else [h, 0.5 * p["tank_width"]]) + [0.5 * H], "wall")
    add("corner", ([h] if variant == "2d" else [h, 0.5 * p["tank_width"]]) + [h], "wall")
    return out


# ---- validation and report -----------------------------------------------------------------------------
def averaging_start(scene: Scene) -> float:
    t = scene.params["t_average"]
    return t if t > 0 else 2.0 * scene.params["t_end"] / 3.0


def global_filter_cap_depth(scene: Scene) -> float:
    """The depth below which the global density filter (mean +- 2 std of all fluid densities) caps the pressure
    of water at rest: densities follow the depths (linearised Tait), so the cap is the depth d_mean + 2 d_std of
    the fluid particles' depths under the still-water level (docs/physics.md)."""
    depths = scene.still_water_level - scene.fluid[:, -1]
    return float(depths.mean() + 2 * depths.std())


def hydrostatic_validation(scene: Scene, gauges: dict) -> dict:
    """Per probe: the pressure averaged over t >= t_average against rho0 g (H - z), and the largest error per
    band, all normalised by rho0 g H; the largest speed and the largest 99th percentile of the speeds over the
    window against sqrt(g H)."""
    p = scene.params
    H = p["depth"]
    scale = p["rho0"] * G * H
    t = np.asarray(gauges["t_s"])
    window = t >= averaging_start(scene) - 1e-12
    result = {"window_s": [float(t[window][0]), float(t[window][-1])] if window.any() else None, "probes": {}}
    worst = {"bulk": 0.0, "wall": 0.0}
    for name, probe in scene.probes.items():
        series = np.asarray(gauges[f"p_{name}_Pa"])[window]
        mean = float(np.nanmean(series)) if series.size else float("nan")
        exact = p["rho0"] * G * probe["depth"]
        err = (mean - exact) / scale
        result["probes"][name] = {
            "pos_m": [float(v) for v in probe["pos"]],
            "band": probe["band"],
            "p_Pa": mean,
            "p_exact_Pa": exact,
            "error": err,
        }
        worst[probe["band"]] = max(worst[probe["band"]], abs(err))
    result["max_error_bulk"] = worst["bulk"]
    result["max_error_wall"] = worst["wall"]
    # the same against the surface the water settled to (level_surface_m): how hydrostatic the field is below
    # the fluid's own surface, apart from where that surface is
    levels = np.asarray(gauges.get("level_surface_m", []))
    if levels.size and window.any():
        surface = float(np.nanmean(levels[window]))
        result["surface_m"] = surface
        result["surface_drop_over_dx"] = (H - surface) / scene.dx
        vs_surface = {"bulk": 0.0, "wall": 0.0}
        for name, probe in scene.probes.items():
            r = result["probes"][name]
            r["error_vs_surface"] = (r["p_Pa"] - p["rho0"] * G * (surface - probe["pos"][-1])) / scale
            vs_surface[probe["band"]] = max(vs_surface[probe["band"]], abs(r["error_vs_surface"]))
        result["max_error_bulk_vs_surface"] = vs_surface["bulk"]
    speeds = np.asarray(gauges["speed_max_m_s"])[window]
    result["speed_max_over_sqrt_gH"] = float(speeds.max() / math.sqrt(G * H)) if speeds.size else None
    p99 = np.asarray(gauges["speed_p99_m_s"])[window] if "speed_p99_m_s" in gauges else np.zeros(0)
    result["speed_p99_over_sqrt_gH"] = float(p99.max() / math.sqrt(G * H)) if p99.size else None
    result["escaped_max"] = int(np.max(gauges["escaped_n"]))
    result["global_filter_cap_depth_m"] = global_filter_cap_depth(scene)
    return result


def pressure_report(scene: Scene, run_dir, gauges: dict) -> list[str]:
    """pressure.png: each probe's pressure over time against the hydrostatic value, normalised by rho0 g H."""
    plt = pyplot()

    p = scene.params
    scale = p["rho0"] * G * p["depth"]
    t = np.asarray(gauges["t_s"])
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(6.5, 6.5), dpi=110, sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for i, (name, probe) in enumerate(scene.probes.items()):
        color = f"C{i % 10}"
        ax.plot(
            t, np.asarray(gauges[f"p_{name}_Pa"]) / scale, "-", color=color, lw=1, label=f"{name} ({probe['band']})"
        )
        ax.axhline(probe["depth"] / p["depth"], color=color, ls="--", lw=0.8)
    ax.axvline(averaging_start(scene), color="0.5", lw=0.8)
    ax.set_ylabel("p / (rho0 g H)  (dashed: rho0 g (H - z))")
    ax.set_title(f"{scene.case}, dx = {scene.dx * 1000:.3g} mm, density treatment: {scene.density_treatment}")
    ax.legend(fontsize=7, ncol=3)
    ax.grid(alpha=0.3)
    speed = np.asarray(gauges["speed_max_m_s"]) / math.sqrt(G * p["depth"])
    ax2.semilogy(t[1:], np.maximum(speed[1:], 1e-6))
    ax2.axhline(0.01, color="0.5", ls="--", lw=0.8)
    ax2.set_ylabel("max |v| / sqrt(g H)\n(dashed: 1 %)")
    ax2.set_xlabel("t (s)")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    save_png(fig, run_dir / "pressure.png")
    return ["pressure.png"]
