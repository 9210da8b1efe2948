# SPDX-License-Identifier: BSD-3-Clause
"""Issue 8, perturbed and tight starts (property-based, hypothesis): a 2D tank of water at rest built from a
randomly perturbed lattice, with random dx, h/dx in the valid range, the fluid started anywhere from 0.6 r0
to r0 from the walls (closer than the Lennard-Jones equilibrium; Scene.MIN_WALL_CLEARANCE r0 is
the closest a scene may start: at 0.5 r0 the wall fires particles out at 3.2 sqrt(g H)), either kernel and either
precision. Over 150 steps no monitor may break: no non-finite value, the density inside its band, the energy
not growing above its running minimum by more than the monitor's bound, the volume within 3 %, no particle
past the wall surface. The examples are derandomised, so CI runs the same ones every time."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sphcore import Scene, make_solver
from sphcore.model import geometry
from sphcore.model.parameters import COMMON, resolve

G = 9.81
WIDTH, DEPTH = 0.2, 0.1


def tank(dx: float, h_over_dx: float, clearance: float, jitter: float, seed: int, kernel: str) -> Scene:
    """Water WIDTH x DEPTH at rest in a tank; fluid `clearance` x r0 from the walls, lattice jittered by
    `jitter` x dx (uniform in each direction)."""
    params = resolve(COMMON, {"dx": dx, "h_over_dx": h_over_dx, "kernel": kernel, "output_interval": 0.0}, "tank")
    r0 = params["lj_r0_over_dx"] * dx
    gap = clearance * r0
    # particles at gap + i dx: the first and last columns and the bottom row are `gap` from the walls
    nx = int(np.floor((WIDTH - 2 * gap) / dx + 1e-9)) + 1
    nz = int(round(DEPTH / dx))
    start = gap - 0.5 * dx
    fluid = geometry.lattice_box([start, start], [start + nx * dx, start + nz * dx], dx)
    fluid[:, 0] += 0.5 * (WIDTH - 2 * gap - (nx - 1) * dx)  # centred: equal gaps left and right
    rng = np.random.default_rng(seed)
    fluid += rng.uniform(-jitter * dx, jitter * dx, fluid.shape)
    fluid = np.clip(fluid, [gap, gap], [WIDTH - gap, np.inf])  # the clearance holds after the jitter
    wall_top = 2 * DEPTH
    walls = geometry.wall_polyline(
        [(0.0, wall_top), (0.0, 0.0), (WIDTH, 0.0), (WIDTH, wall_top)], params["wall_dx_over_dx"] * dx
    )
    lo, hi = np.array([-4 * dx, -4 * dx]), np.array([WIDTH + 4 * dx, 3 * DEPTH])
    surface = fluid[:, 1].max() + 0.5 * dx
    scene = Scene(
        case="perturbed-tank",
        dim=2,
        params=params,
        lo=lo,
        hi=hi,
        fluid=fluid,
        walls=walls,
        gravity=np.array([0.0, -G]),
        depth_max=surface,
    )
    scene.fluid_rho = geometry.hydrostatic_density(fluid[:, 1], surface, params["rho0"], scene.sound_speed, G)
    scene.validate()
    return scene


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(
    dx=st.sampled_from([0.005, 0.00625, 0.008, 0.01]),
    h_over_dx=st.floats(1.2, 2.5),
    clearance=st.floats(Scene.MIN_WALL_CLEARANCE, 1.0),
    jitter=st.floats(0.0, 0.2),
    seed=st.integers(0, 2**31),
    kernel=st.sampled_from(["wendland", "cubic"]),
    precision=st.sampled_from(["double", "float"]),
)
def test_perturbed_tank_keeps_every_monitor(dx, h_over_dx, clearance, jitter, seed, kernel, precision):
    from sphcore.engine.monitors import RunMonitors

    scene = tank(dx, h_over_dx, clearance, jitter, seed, kernel)
    solver = make_solver(scene, "omp", precision)
    monitors = RunMonitors(scene)
    monitors.first(solver.monitor())
    for _ in range(15):
        solver.advance(1e9, 10)
        assert solver.divergence() is None, solver.divergence()
        diagnosis = monitors.update(solver.monitor(), None, solver.steps, solver.time)
        assert diagnosis is None, diagnosis
    s = monitors.state
    assert solver.steps == 150 and s["nonfinite_max"] == 0
    assert s["wall_distance_min_over_dx"] > 0  # on the fluid side of every wall
    assert s["energy_growth_max_over_scale"] < 0.05
    assert abs(s["volume_change_min"]) < 0.03 and abs(s["volume_change_max"]) < 0.03
    # the solver's density band held (it would have stopped the run); record how far from rho0 it went
    rho0, band = scene.params["rho0"], 0.5
    assert (1 - band) * rho0 < s["density_min"] and s["density_max"] < (1 + band) * rho0
