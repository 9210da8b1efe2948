# SPDX-License-Identifier: BSD-3-Clause
"""friction-channel-2d and friction-channel-3d: the channels that calibrate the wall friction C_rough against
Manning (issue 26, docs/friction.md, `sphcore calibrate-friction`).

A wide open channel (2D: per metre of width, hydraulic radius R = y) on a slope S0, periodic along the flow, its
floor a row of Lennard-Jones wall particles with the friction of METHOD.md eq. 6 (`c_rough`), 0.1 dx apart by
default (a coarser bed locks the first fluid row into its corrugation, and then the calibration does not hold:
docs/friction.md). It starts at
uniform flow as Manning's law gives it for the target n: the depth y of whole particle rows nearest the normal
depth of the unit discharge q, y_n = (n q / S0^(1/2))^(3/5), moving at Manning's velocity for that depth,
V = y^(2/3) S0^(1/2) / n, with hydrostatic densities under gravity g cos(theta) across the bed. Where the
friction balances gravity's pull g S0 along the bed, the mean velocity stays at V; too little friction
accelerates it, too much slows it.

Why periodic: the uniform flow Manning describes is what a periodic channel holds without an inlet's or an
outlet's disturbance, and it costs only the few bed lengths the kernel needs. A wide periodic channel is
roll-wave unstable above a Froude number of about 1.5 under a Manning-type law: the case refuses F > 1.5 unless
max_froude is raised in a channel at most 8 depths long (the paper's gallery flows at F = 2.4).

friction-channel-3d is the rectangular channel of width b (`width`) the 2D one stands for: the same bed, and a
side wall at y = 0 and y = b (the same friction) from the bed to 1.5 times the depth, the wall particles
wall_dx_over_dx dx apart along the flow and dx/2 across it (across, their corrugation does not hold the flow
back, and a 3D wall 0.1 dx apart both ways would be 100 particles per dx^2); the depth and velocity are
Manning's for the finite width (hydraulic radius R = b y / (b + 2 y)).

Coordinates: x along the bed (periodic), y across it (3D), z normal to it from the bed's wall particles (z = 0) up; gravity is
tilted by theta = atan(S0). Gauges: u_mean_m_s (mean fluid velocity along x), u_bed_m_s (the mean over the fluid
within 1.5 dx of the bed), depth_m (the fluid volume over the bed length). The run's "validation" gives the
mean acceleration along x over t >= accel_window_start (least squares of u_mean), over g S0: the calibration's
objective (0 where the friction balances gravity), and the mean depth and velocity over the same window against
Manning's for the run's n.
"""

from __future__ import annotations

import math

import numpy as np

from ..model import geometry
from ..model.errors import InputError
from ..model.gauges import HostGauge
from ..model.parameters import COMMON, Parameter, in_range, intervals, positive
from ..model.scene import Scene

G = 9.81
MAX_FROUDE = 1.5
SHORT_LENGTH_OVER_DEPTH = 8.0  # a periodic channel this short leaves roll waves no room


def manning_normal_depth(q: float, n: float, slope: float, width: float | None = None) -> float:
    """Manning's normal depth (validation README 5): wide channel (width None) y = (n q / S0^(1/2))^(3/5), q the
    unit discharge; rectangular channel of width b (q = Q / b): Q n / S0^(1/2) = (b y)^(5/3) / (b + 2y)^(2/3),
    solved by Newton from the wide channel's depth."""
    if not (q > 0 and n > 0 and slope > 0):
        raise InputError(f"Manning's depth needs q > 0, n > 0 and S0 > 0 (got q={q:g}, n={n:g}, S0={slope:g})")
    y = (n * q / math.sqrt(slope)) ** 0.6
    if width is None:
        return y
    b = float(width)
    target = q * b * n / math.sqrt(slope)
    for _ in range(100):
        f = (b * y) ** (5 / 3) / (b + 2 * y) ** (2 / 3) - target
        df = (5 / 3) * b * (b * y) ** (2 / 3) / (b + 2 * y) ** (2 / 3) - (4 / 3) * (b * y) ** (5 / 3) / (b + 2 * y) ** (
            5 / 3
        )
        step = f / df
        y -= step
        if abs(step) < 1e-13 * y:
            break
    return y


def manning_velocity(depth: float, n: float, slope: float, width: float | None = None) -> float:
    """V = R^(2/3) S0^(1/2) / n, R = y (wide) or b y / (b + 2 y)."""
    radius = depth if width is None else width * depth / (width + 2 * depth)
    return radius ** (2 / 3) * math.sqrt(slope) / n


def parameters(variant: str) -> dict[str, Parameter]:
    p = dict(COMMON)
    p["manning_n"] = Parameter(0.02, "target Manning n (s/m^(1/3))", in_range(0.005, 0.2))
    p["unit_discharge"] = Parameter(
        1.58, "unit discharge q (m^2/s): sets the normal depth (1 m at the defaults)", positive
    )
    p["slope"] = Parameter(0.001, "bed slope S0 = tan(theta)", in_range(1e-5, 2.0))
    p["dx"] = Parameter(0.1, "initial particle spacing (m): 10 rows over the default 1 m depth", positive)
    p["wall_dx_over_dx"] = Parameter(
        0.1,
        "bed particle spacing over dx (at 0.5 the first row locks into the bed particles' corrugation at once and "
        "C_rough no longer acts; at 0.2 it locks after about 30 s; at 0.1 it slides: docs/friction.md)",
        in_range(0.05, 1.0),
    )
    p["c_rough"] = Parameter(0.0, "wall friction C_rough (METHOD.md eq. 6) of the bed", in_range(0.0, 100.0))
    p["length_over_dx"] = Parameter(40, "periodic bed length over dx", in_range(8, 100000))
    p["max_froude"] = Parameter(
        MAX_FROUDE,
        "largest Froude number of the flow (above 1.5 only in a channel at most 8 depths long: roll waves)",
        in_range(0.01, 10.0),
    )
    if variant == "3d":
        p["width"] = Parameter(4.0, "channel width b between the side walls (m; a whole number of dx)", positive)
    p["t_end"] = Parameter(1.5, "simulated time (s)", positive)
    p["accel_window_start"] = Parameter(
        0.3, "start of the window the mean acceleration is fitted over (s; after the start-up)", in_range(0.0, 1e6)
    )
    p.update(intervals(0.0, 0.02))
    return p


def build(params: dict, variant: str) -> Scene:
    dx = params["dx"]
    n, q, S0 = params["manning_n"], params["unit_discharge"], params["slope"]
    name = f"friction-channel-{variant}"
    dim = 3 if variant == "3d" else 2
    width = None
    if dim == 3:
        ny = int(round(params["width"] / dx))
        if ny < 4 or abs(ny * dx - params["width"]) > 1e-6 * params["width"]:
            raise InputError(
                f"{name}: the width {params['width']:g} m must be a whole number of at least 4 dx (dx = {dx:g} m): "
                f"give width={max(4, ny) * dx:g} or a dx that divides it"
            )
        width = ny * dx
    y_n = manning_normal_depth(q, n, S0, width)
    rows = int(round(y_n / dx))
    if rows < 4:
        raise InputError(
            f"{name}: the normal depth {y_n:.4g} m is only {y_n / dx:.2f} dx deep: give dx <= "
            f"{y_n / 4:.3g} m (at least 4 rows of particles) or a larger unit_discharge"
        )
    depth = rows * dx
    speed = manning_velocity(depth, n, S0, width)
    froude = speed / math.sqrt(G * depth)
    nx = int(params["length_over_dx"])
    length = nx * dx
    short = length <= SHORT_LENGTH_OVER_DEPTH * depth
    if froude > params["max_froude"] or (froude > MAX_FROUDE and not short):
        raise InputError(
            f"{name}: Manning's flow is at Froude {froude:.2f} (V = {speed:.3g} m/s, y = {depth:.3g} m), "
            f"where a wide periodic channel grows roll waves: keep F <= {MAX_FROUDE} (a milder slope, a larger "
            f"manning_n or a larger unit_discharge), or raise max_froude in a channel at most "
            f"{SHORT_LENGTH_OVER_DEPTH:g} depths long (length_over_dx <= {SHORT_LENGTH_OVER_DEPTH * depth / dx:.0f}), "
            f"where they have no room"
        )
    theta = math.atan(S0)
    g_bed, g_normal = G * math.sin(theta), G * math.cos(theta)
    centres = [(np.arange(nx) + 0.5) * dx]
    if dim == 3:
        centres.append((np.arange(ny) + 0.5) * dx)
    centres.append((np.arange(rows) + 0.5) * dx)
    fluid = np.stack(np.meshgrid(*centres, indexing="ij"), axis=-1).reshape(-1, dim)
    wall_dx = params["wall_dx_over_dx"] * dx
    across_dx = max(wall_dx, 0.5 * dx)  # across the flow dx/2: there the corrugation does not hold the flow back

    def along(extent: float, spacing: float, closed: bool) -> np.ndarray:  # about `spacing` apart over [0, extent]
        k = max(1, round(extent / spacing))
        return np.arange(k + (1 if closed else 0)) * (extent / k)

    xs = along(length, wall_dx, closed=False)  # periodic: the last one would sit on the first
    if dim == 2:
        walls = np.column_stack([xs, np.zeros(len(xs))])
        normals = np.tile([0.0, 1.0], (len(walls), 1))
    else:  # the bed across the width (its edges on the side walls' lines), then each side wall above it
        ys, zs = along(width, across_dx, closed=True), along(1.5 * depth, across_dx, closed=True)[1:]
        bed = np.stack(np.meshgrid(xs, ys, [0.0], indexing="ij"), axis=-1).reshape(-1, 3)
        sides = [np.stack(np.meshgrid(xs, [y], zs, indexing="ij"), axis=-1).reshape(-1, 3) for y in (0.0, width)]
        walls = np.concatenate([bed, *sides])
        normals = np.concatenate(
            [np.tile([0.0, 0.0, 1.0], (len(bed), 1)), np.tile([0.0, 1.0, 0.0], (len(sides[0]), 1)),
             np.tile([0.0, -1.0, 0.0], (len(sides[1]), 1))]
        )  # fmt: skip
    surface = depth  # the first row dx/2 above the wall particles, where the Lennard-Jones push is zero
    lo = [0.0, -3 * dx] if dim == 2 else [0.0, -3 * dx, -3 * dx]
    hi = [length, 3 * depth + 4 * dx] if dim == 2 else [length, width + 3 * dx, 3 * depth + 4 * dx]
    gravity = [g_bed, -g_normal] if dim == 2 else [g_bed, 0.0, -g_normal]
    scene = Scene(
        case=name,
        dim=dim,
        params=params,
        lo=np.array(lo),
        hi=np.array(hi),
        fluid=fluid,
        walls=walls,
        gravity=np.array(gravity),
        depth_max=depth,
        speed_expected=speed,
        periodic=(True, False, False),
        coordinates="x along the bed (periodic), z normal to it from the bed"
        + (", y across it between the side walls" if dim == 3 else ""),
    )
    scene.wall_normals = normals
    scene.fluid_vel = np.zeros_like(fluid)
    scene.fluid_vel[:, 0] = speed
    scene.fluid_rho = geometry.hydrostatic_density(fluid[:, -1], surface, params["rho0"], scene.sound_speed, g_normal)
    scene.data.update(
        {"normal_depth_m": y_n, "depth_m": depth, "manning_velocity_m_s": speed, "froude": froude, "length_m": length}
    )
    if width is not None:
        scene.data["width_m"] = width
    cell = dx**dim  # the volume of one particle (per metre of width in 2D)
    bed_area = length * (width if width is not None else 1.0)

    def channel_gauges(state) -> dict:
        pos, vel = state["fluid_pos"], state["fluid_vel"]
        bed = pos[:, -1] < 1.5 * dx
        return {
            "u_mean_m_s": float(vel[:, 0].mean()),
            "u_bed_m_s": float(vel[bed, 0].mean()) if bed.any() else float("nan"),
            "depth_m": float(len(pos) * cell / bed_area),
        }

    scene.gauges.append(HostGauge(channel_gauges, fields=("pos", "vel")))
    scene.validation = lambda g: friction_validation(scene, g)
    return scene


def friction_validation(scene: Scene, gauges: dict) -> dict:
    """The mean acceleration along the bed over the window, over g S0 (least squares of u_mean), with the mean
    velocity and depth there against Manning's."""
    p = scene.params
    t = np.asarray(gauges["t_s"], dtype=float)
    u = np.asarray(gauges["u_mean_m_s"], dtype=float)
    window = t >= p["accel_window_start"] - 1e-12
    result = {
        "manning_n": p["manning_n"],
        "slope": p["slope"],
        "c_rough": p["c_rough"],
        "normal_depth_m": scene.data["normal_depth_m"],
        "start_depth_m": scene.data["depth_m"],
        "manning_velocity_m_s": scene.data["manning_velocity_m_s"],
        "froude": scene.data["froude"],
    }
    if window.sum() < 3 or not np.all(np.isfinite(u[window])):
        result["accel_over_gS0"] = None
        return result
    slope_fit = float(np.polyfit(t[window], u[window], 1)[0])
    g_s0 = G * math.sin(math.atan(p["slope"]))
    result["accel_m_s2"] = slope_fit
    result["accel_over_gS0"] = slope_fit / g_s0
    result["window_s"] = [float(t[window][0]), float(t[window][-1])]
    result["u_mean_m_s"] = float(u[window].mean())
    result["velocity_error"] = float(u[window].mean() / scene.data["manning_velocity_m_s"] - 1.0)
    return result
