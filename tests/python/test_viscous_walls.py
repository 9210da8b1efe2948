# SPDX-License-Identifier: BSD-3-Clause
"""Issue 5, viscous effects and walls: laminar viscosity against the Morris, Fox & Zhu (1997) series for the
periodic Poiseuille and Couette flows (validation README 6.1-6.2), the C_rough wall friction, and the
vorticity-dependent alpha. The float/double agreement of the dam break is test_effect_sets.py's.

Profile error (both channel flows): e = max_j |u_j - u_exact(z_j, t)| / u_ref, u_j the mean x velocity of
lattice row j (the profile binned by z, one bin per row), u_ref = u_max = F L^2 / (8 nu) for Poiseuille and V0
for Couette, at the solver's time t (whole steps past the target time).

Measured (omp, double, sphcore 0.1.0, Morris' parameters, dx = L/40, h = 1.5 dx, 3 wall rows per plate placed
where the discrete operator's no-slip plane falls on the plate, dt = 0.125 h^2/nu = 1.76e-4 s, 5689 steps to
t = 1 s, 480 fluid + 72 wall particles):
  poiseuille-2d  t = 0.0225 s: 0.58 %   0.045 s: 0.78 %   0.1125 s: 1.15 %   1 s (steady): 1.69 %
  couette-2d     t = 0.0225 s: 1.36 %   0.045 s: 0.95 %   0.1125 s: 0.59 %   1 s (steady): 0.34 %
With the fluid lattice simply continued through the plates (first wall row dx/2 beyond them) the walls act
0.33 dx further out and the steady Poiseuille error is 7.6 % at L/40 and 13.8 % at L/20 (first order in dx).
"""

from __future__ import annotations

import numpy as np
import pytest

from sphcore import Scene, _core, load_scene
from sphcore.cases import channel_2d
from sphcore.engine.solver import state_of
from sphcore.model import geometry
from sphcore.model.parameters import COMMON, resolve
from sphcore.model.scene import initial_arrays

G = 9.81


def solver_for(scene: Scene, wall: str | None = None):
    """A solver with every particle's initial velocity, walls included (Scene.wall_vel: Couette's plate)."""
    config = scene.solver_config("omp", "double")
    if wall is not None:
        config["wall"] = wall
    solver = _core.make_solver(config)
    solver.add_particles(*initial_arrays(scene))
    return solver


# ---- Poiseuille and Couette ------------------------------------------------------------------------------
BOUND = 0.02  # the target: profile error under 2 % at steady state and at the transient times


@pytest.fixture(scope="module", params=["poiseuille-2d", "couette-2d"])
def channel_run(request):
    scene = load_scene(request.param)
    solver = solver_for(scene)
    errors = {}
    for t in channel_2d.MORRIS_TIMES + (1.0,):
        solver.advance(t)
        u = channel_2d.state_profile(scene, state_of(solver, 2))
        errors[t] = (float(solver.time), channel_2d.profile_error(scene, solver.time, u), u)
    return request.param, scene, solver, errors


def test_channel_setup(channel_run):
    case, scene, solver, _ = channel_run
    p = scene.params
    assert p["channel_width"] == 1e-3 and p["nu"] == 1e-6 and p["rho0"] == 1000.0
    assert solver.kernel_name == "wendland-laminar-lj"
    assert scene.periodic[0] and not scene.periodic[1]
    if case == "poiseuille-2d":
        assert list(scene.gravity) == [2e-4, 0.0]
        assert scene.data["u_ref"] == pytest.approx(2.5e-5)
    else:
        assert scene.data["u_ref"] == 1.25e-5
        lid = scene.walls[:, 1] > p["channel_width"]
        assert np.all(scene.wall_vel[lid, 0] == 1.25e-5) and np.all(scene.wall_vel[~lid] == 0)
    # the walls cover a kernel support behind each plate
    layers = channel_2d.wall_layer_count(p)
    assert layers * scene.dx >= 2 * scene.h - 1e-12
    stats = solver.dt_stats()
    assert set(stats["limited_by"]) == {"maximum"}  # the viscous limit set every step
    assert stats["max_s"] == pytest.approx(0.125 * scene.h**2 / p["nu"])


@pytest.mark.parametrize("t", channel_2d.MORRIS_TIMES + (1.0,))
def test_channel_profile_against_morris(channel_run, t):
    case, scene, solver, errors = channel_run
    t_run, err, u = errors[t]
    print(f"\n{case} t = {t_run:.5f} s: profile error {err * 100:.2f} % of u_ref")
    assert t_run == pytest.approx(t, abs=2 * solver.dt_stats()["max_s"])
    assert err < BOUND
    assert np.all(np.isfinite(u))


def test_channel_steady_state(channel_run):
    case, scene, solver, errors = channel_run
    _, err, u = errors[1.0]
    steady = channel_2d.exact_velocity(case.split("-")[0], scene.data["row_z"], 1e9, scene.params)
    assert np.max(np.abs(u - steady)) / scene.data["u_ref"] < BOUND
    st = state_of(solver, 2)
    # a flow along x: rows stay rows, nothing moves across the channel, nothing compresses. Measured: |w| up to
    # 2.4e-4 u_ref (Poiseuille; the sheared lattice's continuity sums leave densities 1.2e-5 below rho0, and the
    # small tension draws the rows off the walls), density within 1.2e-5 of rho0.
    assert np.max(np.abs(st["fluid_vel"][:, 1])) < 1e-3 * scene.data["u_ref"]
    assert np.max(np.abs(st["fluid_rho"] / scene.params["rho0"] - 1)) < 1e-4
    assert solver.particles_lost == 0


def test_no_slip_plane_of_the_wall_rows():
    """The model of the discrete operator the channel cases use to place their wall rows: with the lattice
    continued through the plate (offset 0.5 dx) the Couette slope is 2.8 % low, i.e. the walls act 0.33 dx
    further out (measured in the solver: 7.6 % on Poiseuille's u_max at L/40); at the chosen offset it is exact."""
    w = channel_2d.no_slip_offset(1.5, "wendland", 3)
    assert w == pytest.approx(0.2176, abs=1e-3)
    assert channel_2d.couette_slope_model(w, 1.5, "wendland", 3) == pytest.approx(1.0, abs=1e-6)
    assert channel_2d.couette_slope_model(0.5, 1.5, "wendland", 3) == pytest.approx(0.9716, abs=1e-3)
    scene = load_scene("poiseuille-2d")
    assert scene.data["wall_offset"] == pytest.approx(w * scene.dx)
    assert np.min(scene.walls[:, 1]) == pytest.approx(-(w + 2) * scene.dx)


def test_series_solutions():
    L, nu = 1e-3, 1e-6
    z = np.linspace(0, L, 11)
    assert np.allclose(channel_2d.poiseuille_velocity(z, 0.0, 2e-4, nu, L), 0, atol=1e-3 * 2.5e-5)
    assert channel_2d.poiseuille_velocity(np.array([L / 2]), 50.0, 2e-4, nu, L)[0] == pytest.approx(2.5e-5)
    assert np.allclose(channel_2d.couette_velocity(z[1:-1], 0.0, 1.25e-5, nu, L), 0, atol=0.01 * 1.25e-5)
    assert np.allclose(channel_2d.couette_velocity(z, 50.0, 1.25e-5, nu, L), 1.25e-5 * z / L)


# ---- wall friction -----------------------------------------------------------------------------------------
def friction_channel(
    c_rough: float = 0.0,
    U: float = 1.0,
    depth: float = 0.05,
    length: float = 0.2,
    dx: float = 0.005,
    wall_dx_over_dx: float = 0.25,
    **extra,
) -> Scene:
    """A block of water, depth 0.05 m, sliding at U along a floor in a channel periodic along x (0.2 m), under
    gravity; the floor's wall particles are 0.25 dx apart so that the frictionless Lennard-Jones wall is smooth
    (at 0.5 dx the fluid's bottom row bumps over the wall particles and the block loses 6.5 % of its speed in
    0.3 s without any friction)."""
    params = resolve(
        COMMON,
        dict(dx=dx, c_rough=c_rough, wall_dx_over_dx=wall_dx_over_dx, deterministic=True, **extra),
        "friction-channel",
    )
    fluid = geometry.lattice_box([0.0, 0.0], [length, depth], dx)
    ws = params["wall_dx_over_dx"] * dx
    n = int(round(length / ws))
    walls = np.column_stack([np.arange(n) * ws, np.zeros(n)])
    scene = Scene(
        case="friction-channel",
        dim=2,
        params=params,
        lo=np.array([0.0, -4 * dx]),
        hi=np.array([length, 3 * depth]),
        fluid=fluid,
        walls=walls,
        gravity=np.array([0.0, -G]),
        depth_max=depth,
        speed_expected=U,
        periodic=(True, False, False),
    )
    scene.fluid_rho = geometry.hydrostatic_density(fluid[:, 1], depth, params["rho0"], scene.sound_speed, G)
    scene.fluid_vel = np.column_stack([np.full(len(fluid), U), np.zeros(len(fluid))])
    scene.validate()
    return scene


def test_zero_c_rough_is_exactly_the_frictionless_wall():
    """wendland-artificial-lj_friction with c_rough = 0 against wendland-artificial-lj: the same run, bit for bit
    (so a scene may run the friction set for a frictionless wall, as viscosity=vorticity does)."""
    scene = friction_channel(0.0, wall_dx_over_dx=0.5)  # the bumpy wall: many LJ pushes, tangential motion
    runs = {}
    for wall in ("lj", "lj_friction"):
        solver = solver_for(scene, wall)
        assert solver.kernel_name == f"wendland-artificial-{wall}"
        assert solver.advance(1.0, 400) == 400
        order = np.argsort(solver.field("id", 2))
        runs[wall] = [solver.field(f, 2)[order] for f in ("pos", "vel", "rho")] + [solver.time]
    for a, b in zip(runs["lj"], runs["lj_friction"]):
        assert np.array_equal(a, b)
    moved = np.abs(runs["lj"][1][:, 1]).max()
    assert moved > 1e-3  # the bottom row did bump over the wall particles: the friction branch was exercised


@pytest.mark.parametrize("wall_dx_over_dx, in_range", [(0.5, 1), (0.25, 3)])
def test_friction_applied_once_per_particle(wall_dx_over_dx, in_range):
    """METHOD.md eq. 6 as sphcore reads it: -C_rough |v_t| v_t / r0 once per fluid particle within r0 of the wall,
    however many wall particles are within r0 (1 or 3 here), v_t tangential to the mean direction of the LJ
    pushes (here the floor's normal). The bottom row starts at 0.4 dx, inside r0 = 0.5 dx."""
    C, U = 0.02, 1.0
    base = friction_channel(0.0, U=U, wall_dx_over_dx=wall_dx_over_dx, dt_fixed=1e-10)
    rough = friction_channel(C, U=U, wall_dx_over_dx=wall_dx_over_dx, dt_fixed=1e-10)
    for sc in (base, rough):
        sc.fluid[:, 1] -= 0.1 * sc.dx
    acc = {}
    for name, sc in (("base", base), ("rough", rough)):
        solver = solver_for(sc)
        solver.advance(1.0, 1)
        order = np.argsort(solver.field("id", 2))
        kind = solver.field("kind", 2)[order]
        acc[name] = solver.field("acc", 2)[order][kind == 0]
    bottom = base.fluid[:, 1] < base.dx
    r0 = base.params["lj_r0_over_dx"] * base.dx
    ws = wall_dx_over_dx * base.dx
    assert np.sum(np.hypot(np.arange(-3, 4) * ws, 0.4 * base.dx) < r0) == in_range
    diff = acc["rough"] - acc["base"]
    assert diff[bottom, 0] == pytest.approx(-C * U * U / r0, rel=1e-6)
    assert np.allclose(diff[bottom, 1], 0.0, atol=1e-6 * C * U * U / r0)
    assert np.all(np.abs(diff[~bottom]) < 1e-4 * C * U * U / r0)


#: Measured mean speed over U of the sliding block after 0.3 s (omp, double, deterministic, 1858 steps).
SLIDING = {0.0: 1.000, 0.01: 0.942, 0.1: 0.883}


def test_friction_slows_a_sliding_block():
    """The block keeps its speed on the frictionless (smooth) floor and is slowed by C_rough: by 5.8 % after
    0.3 s at C_rough = 0.01 and by 11.7 % at 0.1 (the bottom row is braked, the rest follows through the
    artificial viscosity, so the loss is far from linear in C_rough)."""
    speeds = {}
    for C in SLIDING:
        solver = solver_for(friction_channel(C))
        solver.advance(0.3)
        speeds[C] = float(state_of(solver, 2)["fluid_vel"][:, 0].mean())
    print("\nmean speed / U after 0.3 s: " + ", ".join(f"C_rough {c:g}: {v:.4f}" for c, v in speeds.items()))
    assert speeds[0.0] == pytest.approx(1.0, abs=2e-3)
    for C, expected in SLIDING.items():
        assert speeds[C] == pytest.approx(expected, abs=0.01)
    assert speeds[0.0] > speeds[0.01] > speeds[0.1]


# ---- vorticity-dependent alpha -----------------------------------------------------------------------------
def patch(velocity, dim: int = 2, n: int = 20, dx: float = 0.01, **extra) -> Scene:
    """A square (cube) patch of fluid, n particles a side, no walls, no gravity, with the given velocity field."""
    params = resolve(COMMON, dict(dx=dx, viscosity="vorticity", c_s=10.0, **extra), "patch")
    half = 0.5 * n * dx
    fluid = geometry.lattice_box([-half] * dim, [half] * dim, dx)
    scene = Scene(
        case="patch",
        dim=dim,
        params=params,
        lo=np.full(dim, -2 * half),
        hi=np.full(dim, 2 * half),
        fluid=fluid,
        walls=np.zeros((0, dim)),
        gravity=np.zeros(dim),
        depth_max=0.0,
        speed_expected=1.0,
    )
    scene.fluid_vel = velocity(fluid)
    scene.validate()
    return scene


def alpha_after(scene: Scene, steps: int = 2):
    solver = solver_for(scene)
    solver.advance(1.0, steps)
    kind = solver.field("kind", scene.dim)
    x = solver.field("pos", scene.dim)[kind == 0]
    half = 0.5 * np.ptp(scene.fluid[:, 0]) + 0.5 * scene.dx
    interior = np.all(np.abs(x) < half - 2 * scene.h, axis=1)  # a full kernel support inside the patch
    return solver, solver.field("alpha", scene.dim)[kind == 0], interior


def test_a_new_particle_starts_at_the_base_alpha():
    """A particle added where a removed one's slot was (inflow after outflow) starts at alpha0, not at the alpha
    the removed particle left in its slot."""
    scene = patch(rotation(10.0), 2, 20)
    solver, alpha, _ = alpha_after(scene)
    base = scene.params["alpha"]
    assert alpha.max() > 1.3 * base  # the rotation raised alpha in the slots (measured 1.54 alpha0)
    pos, vel = solver.field("pos", 2), solver.field("vel", 2)
    solver.clear_particles()
    solver.add_particles(pos, vel, solver_density(scene, len(pos)), np.zeros(len(pos), np.uint8))
    assert np.all(solver.field("alpha", 2) == np.float64(base))


def solver_density(scene, n):
    return np.full(n, float(scene.params["rho0"]))


def rotation(omega):
    return lambda x: np.column_stack([-omega * x[:, 1], omega * x[:, 0]] + [np.zeros(len(x))] * (x.shape[1] - 2))


def translation(x):
    return np.column_stack([np.ones(len(x))] + [np.zeros(len(x))] * (x.shape[1] - 1))


def strain(x):  # irrotational, velocity gradient 5 1/s
    return np.column_stack([5 * x[:, 0], -5 * x[:, 1]] + [np.zeros(len(x))] * (x.shape[1] - 2))


@pytest.mark.parametrize("dim, n", [(2, 20), (3, 12)])
def test_alpha_rises_with_vorticity(dim, n):
    """Rigid rotation at Omega = 10 rad/s, |omega| = 20 1/s: alpha = alpha0 + 2 (d + 2) C_vor^2 h |omega| / c0
    in the interior. Measured: 2D 0.015386 (law 0.015400), 3D 0.016754 (law 0.016750); the SPH curl of the
    lattice recovers 99.7 % (2D) / 100.1 % (3D) of the increment."""
    scene = patch(rotation(10.0), dim, n)
    solver, alpha, interior = alpha_after(scene)
    assert solver.kernel_name == "wendland-vorticity-lj"  # no friction named: the set without it
    law = 0.01 + 2 * (dim + 2) * 0.15**2 * scene.h * 20.0 / scene.sound_speed
    print(f"\n{dim}D rotation: interior alpha {alpha[interior].mean():.6f} (law {law:.6f})")
    assert interior.sum() >= 16
    assert np.all(alpha[interior] - 0.01 == pytest.approx(law - 0.01, rel=0.01))
    assert alpha.min() >= 0.01


@pytest.mark.parametrize("velocity", [translation, strain], ids=["translation", "strain"])
@pytest.mark.parametrize("dim, n", [(2, 20), (3, 12)])
def test_alpha_is_the_base_alpha_without_vorticity(velocity, dim, n):
    """Uniform translation: alpha = alpha0 exactly. A pure strain (velocity gradients, no vorticity): alpha0 to
    within 2e-6 in the interior (measured 1.7e-6 2D, 1.0e-6 3D), a rise of < 4e-4 at the patch's edges where the
    kernel is truncated."""
    solver, alpha, interior = alpha_after(patch(velocity, dim, n))
    if velocity is translation:
        assert np.all(alpha == 0.01)
    else:
        assert np.all(np.abs(alpha[interior] - 0.01) < 2e-6)
        assert alpha.max() < 0.0105


def rankine(omega, radius):
    """Rankine vortex: rigid rotation inside `radius` (vorticity 2 omega), irrotational u = omega R^2 / r outside."""

    def velocity(x):
        r2 = np.maximum((x[:, :2] ** 2).sum(axis=1), 1e-30)
        scale = np.where(r2 < radius**2, omega, omega * radius**2 / r2)
        return np.column_stack([-scale * x[:, 1], scale * x[:, 0]])

    return velocity


def test_alpha_rises_in_the_core_and_falls_back_outside():
    """One flow, both regimes: in a Rankine vortex alpha follows the law in the rotating core and is back at
    alpha0 in the irrotational flow around it (beyond 2h from the core's edge and from the patch's edges).
    Measured: core 0.015386 (law 0.015400); irrotational ring 3e-9 to 1.3e-6 above alpha0."""
    R = 0.08
    scene = patch(rankine(10.0, R), 2, 40)
    solver, alpha, interior = alpha_after(scene, steps=1)
    kind = solver.field("kind", 2)
    r = np.hypot(*solver.field("pos", 2)[kind == 0].T)
    core = r < R - 2 * scene.h
    outside = (r > R + 2 * scene.h) & interior
    law = 0.01 + 2 * 4 * 0.15**2 * scene.h * 20.0 / scene.sound_speed
    print(
        f"\nRankine vortex: core alpha {alpha[core].mean():.6f} (law {law:.6f}); irrotational ring "
        f"alpha - alpha0 in [{(alpha[outside] - 0.01).min():.2e}, {(alpha[outside] - 0.01).max():.2e}]"
    )
    assert core.sum() >= 50 and outside.sum() >= 200
    assert np.all(alpha[core] - 0.01 == pytest.approx(law - 0.01, rel=0.01))
    assert np.all(np.abs(alpha[outside] - 0.01) < 0.05 * (law - 0.01))


def test_alpha_is_capped():
    """alpha_max caps the law."""
    _, alpha, interior = alpha_after(patch(rotation(10.0), alpha_max=0.012))
    assert np.all(alpha[interior] == pytest.approx(0.012, abs=1e-12))
    assert alpha.max() == pytest.approx(0.012, abs=1e-12)
