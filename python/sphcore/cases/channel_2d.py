# SPDX-License-Identifier: BSD-3-Clause
"""Periodic 2D channel flows with laminar viscosity, against the series solutions of Morris, Fox & Zhu (1997)
(validation README 6.1-6.2).

poiseuille-2d: fluid between fixed plates z = 0 and z = L, at rest at t = 0, driven by a body force F along x
    (the gravity vector is (F, 0)). Morris' parameters: L = 1e-3 m, nu = 1e-6 m^2/s, rho = 1000 kg/m^3,
    F = 2e-4 m/s^2, so u_max = F L^2 / (8 nu) = 2.5e-5 m/s.
couette-2d: lower plate z = 0 fixed, upper plate z = L impulsively set moving at V0 = 1.25e-5 m/s along x.

Coordinates: x along the flow (periodic, length periodic_length_over_dx dx), z across the channel (Morris' y).
The fluid fills the lattice (i + 1/2) dx, j = 0 .. L/dx - 1 rows across; each wall is wall_layers rows of
particles on the same lattice (spacing dx) continuing beyond the plate, at least a kernel support 2h thick, so
the laminar viscous sum sees a full support of wall particles at the wall's velocity (no-slip). The plates lie
halfway between the last fluid row and the first wall row. `wall_dx_over_dx` does not apply (the walls are
lattice rows), so these cases do not take it.

Time step: the solver's criteria have no viscous limit, so the scene passes dt <= dt_viscous_coef h^2 / nu
(0.125, Morris et al.) as the solver's dt_max; with the automatic sound speed the acoustic limit is far larger
and the viscous one sets every step.

Sound speed (automatic): 10 x max(sqrt(2 F L), u_max) = 6.3e-3 m/s for Poiseuille (Mach 0.004),
10 x V0 = 1.25e-4 m/s for Couette (Mach 0.1). Neither flow compresses the fluid (every term of the continuity
sum cancels on the lattice for a flow along x), so the sound speed only enters the acoustic step limit.

Gauges: u_row<j>_m_s, the mean x velocity of fluid row j (the profile binned by z, one bin per lattice row),
u_centre_m_s, and lid_u_m_s (Couette: the upper plate's mean x velocity). The run's "validation" gives the
profile error max_j |u_j - u_exact(z_j, t)| / u_ref at every sample, u_ref = u_max (Poiseuille) or V0
(Couette). Report: profile.png.

Moving plate: the plate's velocity reaches the solver through Scene.wall_vel (sphcore.model.scene.initial_arrays);
a runner that sets wall particles at rest runs a Couette flow with both plates fixed, which lid_u_m_s shows.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from ..engine.host_gauges import binned_mean
from ..model.errors import InputError
from ..model.gauges import HostGauge
from ..model.parameters import COMMON, Parameter, in_range, intervals, positive
from ..model.scene import Scene
from ..support.plots import pyplot, save_png

L_MORRIS = 1e-3
NU_MORRIS = 1e-6
F_MORRIS = 2e-4
V0_MORRIS = 1.25e-5
#: Morris et al.'s comparison times (s) for the transient profiles.
MORRIS_TIMES = (0.0225, 0.045, 0.1125)


def parameters(variant: str) -> dict[str, Parameter]:
    p = dict(COMMON)
    p.pop("wall_dx_over_dx")
    p["viscosity"] = Parameter(
        "laminar",
        "viscosity model (laminar: Morris et al. 1997, the one these flows test)",
        choices=COMMON["viscosity"].choices,
    )
    p["channel_width"] = Parameter(L_MORRIS, "distance L between the plates (m)", positive)
    p["dx"] = Parameter(L_MORRIS / 40, "initial particle spacing (m); L/40 by default", positive)
    p["t_end"] = Parameter(
        1.0, "simulated time (s); L^2/nu = 1 s, the slowest mode has decayed to 5e-5 by then", positive
    )
    p["periodic_length_over_dx"] = Parameter(
        12, "periodic channel length over dx (at least 3 cells of 2h)", in_range(4, 10000)
    )
    p["wall_layers"] = Parameter(0, "rows of wall particles per plate (0: enough to cover 2h)", in_range(0, 100))
    p["wall_offset_over_dx"] = Parameter(
        0.0,
        "distance from a plate to its first wall row over dx (0: where the "
        "discrete viscous operator's no-slip plane falls on the plate; 0.5: "
        "the fluid lattice continued through the plate)",
        in_range(0.0, 1.0),
    )
    if variant == "poiseuille":
        p["body_force"] = Parameter(F_MORRIS, "body force per unit mass F along x (m/s^2)", positive)
    else:
        p["plate_speed"] = Parameter(V0_MORRIS, "speed V0 of the upper plate along x (m/s)", positive)
    p.update(intervals(0.0, 0.0025))
    return p


def wall_layer_count(params: dict) -> int:
    n = int(params["wall_layers"])
    return n if n > 0 else int(math.ceil(2 * params["h_over_dx"] - 1e-9))


# ---- where the wall rows go ----------------------------------------------------------------------------------
def _row_coupling(dz: np.ndarray, h_over_dx: float, kernel: str, eta2_over_h2: float = 0.01) -> np.ndarray:
    """The laminar operator's weight between a particle and a whole lattice row at vertical offsets dz (in dx):
    -2 sum_i V (r . grad W) / (r^2 + eta^2), dx = 1, summed over the row's particles (Morris et al. 1997, eq. 8)."""
    h = h_over_dx
    x = np.arange(-int(2 * h) - 2, int(2 * h) + 3, dtype=float)
    dz = np.asarray(dz, dtype=float)[..., None]
    r2 = x * x + dz * dz
    f = np.asarray(_core.kernel_grad_factor(kernel, 2, h, np.sqrt(r2))) * r2 / (r2 + eta2_over_h2 * h * h)
    return -2.0 * np.where(r2 > 0, f, 0.0).sum(axis=-1)


def couette_slope_model(offset: float, h_over_dx: float, kernel: str, layers: int, rows: int = 40) -> float:
    """The steady Couette profile of the discrete laminar operator on `rows` lattice rows between wall rows at
    fixed velocity (0 below, 1 above), the first wall row `offset` dx beyond each plate: returns the slope at the
    channel's centre times L (1 when the effective no-slip planes lie on the plates)."""
    zf = np.arange(rows) + 0.5
    zw = np.concatenate([-(offset + np.arange(layers)), rows + offset + np.arange(layers)])
    uw = np.concatenate([np.zeros(layers), np.ones(layers)])
    cf = _row_coupling(zf[:, None] - zf[None, :], h_over_dx, kernel)
    np.fill_diagonal(cf, 0.0)
    cw = _row_coupling(zf[:, None] - zw[None, :], h_over_dx, kernel)
    A = np.diag(cf.sum(axis=1) + cw.sum(axis=1)) - cf
    u = np.linalg.solve(A, cw @ uw)
    mid = rows // 2
    return float((u[mid] - u[mid - 1]) * rows)


def no_slip_offset(h_over_dx: float, kernel: str, layers: int) -> float:
    """Distance (in dx) between a plate and its first wall row that puts the effective no-slip plane of the
    discrete laminar operator on the plate. Wall particles enter the viscous sum with the wall's velocity, not
    with Morris et al.'s extrapolated velocities, so a lattice continued through the plate (first wall row dx/2
    beyond it) acts as a wall about 0.3 dx further out: at L/40 that alone puts 7.6 % on Poiseuille's u_max.
    Found by bisection on the model's Couette slope (wendland, h = 1.5 dx: 0.17)."""
    lo, hi = -0.4, 0.5
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if couette_slope_model(mid, h_over_dx, kernel, layers) > 1.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def build(params: dict, variant: str) -> Scene:
    dx = params["dx"]
    L = params["channel_width"]
    rows = int(round(L / dx))
    if rows < 4 or abs(rows * dx - L) > 1e-6 * L:
        raise InputError(
            f"{variant}-2d: dx = {dx:g} m must divide the channel width L = {L:g} m into at least 4 "
            f"rows (e.g. dx = L/20, L/40)"
        )
    nx = int(params["periodic_length_over_dx"])
    length = nx * dx
    layers = wall_layer_count(params)
    offset = params["wall_offset_over_dx"]
    if offset == 0:
        offset = no_slip_offset(params["h_over_dx"], params["kernel"], layers)
    x = (np.arange(nx) + 0.5) * dx
    z_fluid = (np.arange(rows) + 0.5) * dx
    z_low = -(np.arange(layers) + offset) * dx
    z_high = L + (np.arange(layers) + offset) * dx

    def grid(zs):
        X, Z = np.meshgrid(x, zs, indexing="ij")
        return np.column_stack([X.ravel(), Z.ravel()])

    fluid = grid(z_fluid)
    lower, upper = grid(z_low), grid(z_high)
    walls = np.concatenate([lower, upper])
    lo = np.array([0.0, -(layers + 2) * dx])
    hi = np.array([length, L + (layers + 2) * dx])
    nu = params["nu"]
    if variant == "poiseuille":
        F = params["body_force"]
        gravity = np.array([F, 0.0])
        u_ref = F * L * L / (8 * nu)
        wall_vel = None
        case = "poiseuille-2d"
    else:
        V0 = params["plate_speed"]
        gravity = np.array([0.0, 0.0])
        u_ref = V0
        wall_vel = np.zeros_like(walls)
        wall_vel[len(lower) :, 0] = V0
        case = "couette-2d"
    scene = Scene(
        case=case,
        dim=2,
        params=params,
        lo=lo,
        hi=hi,
        fluid=fluid,
        walls=walls,
        gravity=gravity,
        depth_max=L,
        speed_expected=u_ref,
        periodic=(True, False, False),
        wall_vel=wall_vel,
        coordinates="x along the flow (periodic), z across the channel from the lower plate",
    )
    scene.data["u_ref"] = u_ref
    scene.data["row_z"] = z_fluid
    scene.data["exact"] = lambda z, t: exact_velocity(variant, z, t, params)
    n_lower = len(lower)
    edges = np.arange(rows + 1) * dx

    def channel_gauges(state) -> dict:
        pos, vel = state["fluid_pos"], state["fluid_vel"]
        _, u = binned_mean(pos[:, 1], vel[:, 0], edges)
        row = {f"u_row{j:02d}_m_s": float(v) for j, v in enumerate(u)}
        row["u_centre_m_s"] = float(np.interp(0.5 * L, z_fluid, u))
        if variant == "couette":
            wall = state["kind"] != 0
            upper_wall = wall & (state["pos"][:, 1] > L)
            row["lid_u_m_s"] = float(state["vel"][upper_wall, 0].mean())
        return row

    scene.gauges.append(HostGauge(channel_gauges, fields=("pos", "vel")))
    scene.reports.append(lambda sc, run_dir, g: profile_report(sc, run_dir, g, variant))
    scene.validation = lambda g: profile_validation(scene, g, variant)
    scene.data["n_lower_wall"] = n_lower
    scene.data["wall_offset"] = offset * dx
    return scene


# ---- the series solutions (validation README 6.1, 6.2) -----------------------------------------------------
def poiseuille_velocity(z, t, F, nu, L, terms: int = 200):
    """Transient plane Poiseuille flow from rest (Morris et al. 1997, README 6.1)."""
    z = np.asarray(z, dtype=float)
    u = F / (2 * nu) * z * (L - z)
    for n in range(terms):
        k = 2 * n + 1
        u = u - 4 * F * L * L / (nu * math.pi**3 * k**3) * np.sin(k * math.pi * z / L) * math.exp(
            -k * k * math.pi**2 * nu * t / (L * L)
        )
    return u


def couette_velocity(z, t, V0, nu, L, terms: int = 400):
    """Transient Couette flow, upper plate set moving at t = 0 (Morris et al. 1997, README 6.2)."""
    z = np.asarray(z, dtype=float)
    u = V0 * z / L
    for n in range(1, terms + 1):
        u = u + 2 * V0 / (n * math.pi) * (-1) ** n * np.sin(n * math.pi * z / L) * math.exp(
            -nu * n * n * math.pi**2 * t / (L * L)
        )
    return u


def exact_velocity(variant: str, z, t: float, params: dict):
    L, nu = params["channel_width"], params["nu"]
    if variant == "poiseuille":
        return poiseuille_velocity(z, t, params["body_force"], nu, L)
    return couette_velocity(z, t, params["plate_speed"], nu, L)


def profile_error(scene: Scene, t: float, u_rows: np.ndarray) -> float:
    """max_j |u_j - u_exact(z_j, t)| / u_ref over the lattice rows j (one bin per row, at the row's z)."""
    exact = scene.data["exact"](scene.data["row_z"], t)
    return float(np.nanmax(np.abs(np.asarray(u_rows) - exact)) / scene.data["u_ref"])


def state_profile(scene: Scene, state: dict) -> np.ndarray:
    """The binned profile u_j (one bin per lattice row) of a state."""
    edges = np.arange(len(scene.data["row_z"]) + 1) * scene.dx
    pos, vel = state["fluid_pos"], state["fluid_vel"]
    return binned_mean(pos[:, 1], vel[:, 0], edges)[1]


def gauge_profiles(scene: Scene, gauges: dict) -> np.ndarray:
    return np.column_stack([np.asarray(gauges[f"u_row{j:02d}_m_s"]) for j in range(len(scene.data["row_z"]))])


def profile_validation(scene: Scene, gauges: dict, variant: str) -> dict:
    t = np.asarray(gauges["t_s"])
    u = gauge_profiles(scene, gauges)
    errors = np.array([profile_error(scene, ti, ui) for ti, ui in zip(t, u)])
    out = {
        "reference": "Morris, Fox & Zhu 1997 series (validation README 6.1-6.2)",
        "u_ref_m_s": scene.data["u_ref"],
        "final_error": float(errors[-1]),
        "final_t_s": float(t[-1]),
        "max_error": float(errors[1:].max()) if len(errors) > 1 else None,
        "at_morris_times": {},
    }
    if variant == "couette":
        lid = float(np.asarray(gauges["lid_u_m_s"])[-1])
        out["lid_u_m_s"] = lid
        if abs(lid - scene.params["plate_speed"]) > 1e-9 * scene.params["plate_speed"]:
            out["note"] = (
                f"the upper plate moved at {lid:g} m/s, not V0 = {scene.params['plate_speed']:g} m/s: the "
                f"runner did not give the wall particles Scene.wall_vel (sphcore.model.scene.initial_arrays)"
            )
    for tm in MORRIS_TIMES:
        if t[-1] >= tm:
            i = int(np.argmin(np.abs(t - tm)))
            out["at_morris_times"][f"{tm:g}"] = {"t_s": float(t[i]), "error": float(errors[i])}
    return out


def profile_report(scene: Scene, run_dir, gauges: dict, variant: str) -> list[str]:
    """profile.png: the binned velocity profile at Morris' times and at the end against the series."""
    plt = pyplot()

    t = np.asarray(gauges["t_s"])
    u = gauge_profiles(scene, gauges)
    L = scene.params["channel_width"]
    zz = np.linspace(0, L, 201)
    fig, ax = plt.subplots(figsize=(6, 4.5), dpi=110)
    picks = [tm for tm in MORRIS_TIMES if tm <= t[-1]] + [float(t[-1])]
    for k, tm in enumerate(picks):
        i = int(np.argmin(np.abs(t - tm)))
        ax.plot(scene.data["exact"](zz, t[i]) / scene.data["u_ref"], zz / L, "-", color=f"C{k}", lw=1)
        ax.plot(
            u[i] / scene.data["u_ref"],
            scene.data["row_z"] / L,
            "o",
            mfc="none",
            color=f"C{k}",
            ms=4,
            label=f"t = {t[i]:.4g} s",
        )
    ax.set_xlabel("u / u_ref" + (" (u_ref = F L^2 / 8 nu)" if variant == "poiseuille" else " (u_ref = V0)"))
    ax.set_ylabel("z / L")
    ax.set_title(f"{scene.case}, dx = L/{round(L / scene.dx)}: sphcore (circles) vs Morris et al. (lines)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, run_dir / "profile.png")
    return ["profile.png"]
