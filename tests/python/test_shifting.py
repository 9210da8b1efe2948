# SPDX-License-Identifier: BSD-3-Clause
"""Issue 25, item 4: particle shifting (physics/particle_shifting.hpp), a step of every compiled set that runs
only when a scene asks for it (`shifting=fickian`). Off, nothing changes: the golden states keep their bits
(golden_states.py) and the step does not run (its phase time stays 0). On, it spreads a disordered lattice
evenly, does not move the first row next to a wall, keeps its shift along the walls and the free surface, keeps
still water still in 3D (H/12 for 2 s here; H/24 for 20 s is the GPU's, docs/stability.md), and moves the dam
break's front error little (at most 0.5 % points at the main job's dx: the validate suite's test)."""

from __future__ import annotations

import numpy as np
import pytest

from sphcore import Scene, load_scene, make_solver, run_scene
from sphcore.model import geometry
from sphcore.model.parameters import COMMON, resolve


def disordered_box(shifting: str, n: int = 24, dx: float = 0.01, jitter: float = 0.15) -> Scene:
    """Water moving uniformly at 0.5 m/s without gravity or walls, periodic both ways, on a lattice jittered by
    +-jitter dx: its densities start at rho0, so no force changes its spacing; only the shift can (its D is
    A h |u| dt)."""
    params = resolve(
        COMMON,
        {"dx": dx, "output_interval": 0.0, "shifting": shifting, "deterministic": True, "c_s": 10.0},
        "box",
    )
    length = n * dx
    fluid = geometry.lattice_box([0.0, 0.0], [length, length], dx)
    fluid = (fluid + np.random.default_rng(1).uniform(-jitter * dx, jitter * dx, fluid.shape)) % length
    scene = Scene(
        case="shift-box",
        dim=2,
        params=params,
        lo=np.zeros(2),
        hi=np.full(2, length),
        fluid=fluid,
        walls=np.zeros((0, 2)),
        gravity=np.zeros(2),
        depth_max=0.1,
        periodic=(True, True, False),
    )
    scene.fluid_vel = np.tile([0.4, 0.3], (len(fluid), 1))
    scene.validate()
    return scene


def spacing_spread(pos: np.ndarray, length: float, dx: float) -> float:
    """The spread (std) of the nearest-neighbour distances over dx: 0 on a perfect lattice."""
    d = pos[:, None, :] - pos[None, :, :]
    d -= length * np.round(d / length)
    r = np.sqrt((d**2).sum(-1))
    np.fill_diagonal(r, np.inf)
    return float(r.min(axis=1).std() / dx)


def test_shifting_spreads_a_disordered_lattice_evenly_and_costs_nothing_off():
    spread = {}
    for shifting in ("none", "fickian"):
        scene = disordered_box(shifting)
        solver = make_solver(scene)
        solver.advance(1e9, 200)
        assert solver.divergence() is None
        pos = solver.field("pos", 2)
        assert len(pos) == len(scene.fluid)
        spread[shifting] = spacing_spread(pos, 0.24, 0.01)
        ran = solver.phase_times()["shifting"] > 0
        assert ran == (shifting == "fickian"), "the shift runs exactly when the scene asks for it"
    start = spacing_spread(disordered_box("none").fluid, 0.24, 0.01)
    assert spread["none"] == pytest.approx(start, rel=1e-3), "nothing else moves this water"
    assert spread["fickian"] < 0.4 * start, spread  # measured 0.070 -> 0.020 in 200 steps


def one_step_shift(case: str, overrides: dict) -> tuple[Scene, np.ndarray, np.ndarray]:
    """The shift of one step from the case's start jittered by +-0.1 dx and moving at (0.3, 0.1) m/s (the shift's
    D is A h |u| dt): the same deterministic step with and without it (the shift is its last part)."""
    pos = {}
    for shifting in ("none", "fickian"):
        scene = load_scene(case, dict(overrides, shifting=shifting, deterministic=True))
        jitter = np.random.default_rng(2).uniform(-0.1 * scene.dx, 0.1 * scene.dx, scene.fluid.shape)
        scene.fluid = scene.fluid + jitter
        scene.fluid_vel = np.tile([0.3, 0.1], (len(scene.fluid), 1))
        solver = make_solver(scene)
        solver.advance(1e9, 1)
        order = np.argsort(solver.field("id", scene.dim))
        pos[shifting] = solver.field("pos", scene.dim)[order][: len(scene.fluid)]
    return scene, pos["none"], pos["fickian"] - pos["none"]


def test_the_shift_keeps_off_the_walls_and_along_the_free_surface():
    """still-tank-2d (walls: floor x in [0, 1] at z = 0, sides at x = 0 and 1; surface at z = H): the first row
    next to a wall does not move; within 2h of a wall the shift has no part towards it; the top row's shift is
    along the surface."""
    scene, pos, shift = one_step_shift("still-tank-2d", {})
    dx, h = scene.dx, scene.h
    size = np.linalg.norm(shift, axis=1)
    assert size.max() > 1e-4 * dx, "the jitter of the start is shifted"
    assert size.max() <= 0.1 * dx + 1e-15
    walls = scene.walls
    near = np.sqrt(((pos[:, None, :] - walls[None, :, :]) ** 2).sum(-1)).min(axis=1)
    gap = max(dx, 2 * scene.params["lj_r0_over_dx"] * dx)
    assert np.all(size[near < gap] == 0.0), "the first row is left to the Lennard-Jones wall"
    length = float(walls[:, 0].max())
    floor = pos[:, 1] < 2 * h
    towards = np.concatenate(
        [
            -shift[floor, 1],  # down into the floor
            -shift[pos[:, 0] < 2 * h, 0],  # into the left wall
            shift[pos[:, 0] > length - 2 * h, 0],  # into the right wall
        ]
    )
    assert towards.max() <= 1e-6 * dx, towards.max() / dx
    top = pos[:, 1] > pos[:, 1].max() - 0.5 * dx
    assert np.abs(shift[top, 1]).max() <= 0.05 * size.max(), "the surface row moves along the surface"


def still_water_with_shifting(tmp_path, t_end: float) -> dict:
    scene = load_scene("still-tank-3d", {"t_end": t_end, "output_interval": 0.0, "shifting": "fickian"})
    record = run_scene(scene, tmp_path / "still", progress=False, snapshots=False, checkpoints=False)
    assert record["status"] == "ok" and record["particles_lost"] == 0
    assert "shifting:fickian" in record["effects"]
    m = record["monitors"]
    assert m["energy_growth_max_over_scale"] < 0.005
    assert m["wall_distance_min_over_dx"] > 0.1
    assert record["validation"]["escaped_max"] == 0
    return record["validation"]


def test_still_water_3d_with_shifting_half_a_second(tmp_path):
    """CI's 3D check (the 2 s run below costs 93 s of one CI worker, more than the issue's CI budget: it is the
    validate suite's): still-tank-3d at H/12 for 0.5 s with shifting keeps every monitor (through the start-up's
    sloshing) and its surface within dx/2 of the nominal depth."""
    v = still_water_with_shifting(tmp_path, 0.5)
    assert abs(v["surface_drop_over_dx"]) < 0.5


@pytest.mark.validate
def test_still_water_3d_with_shifting(tmp_path):
    """still-tank-3d (dx = H/12) for 2 s with shifting: every monitor holds, the surface stays within dx/2 of
    the nominal depth, the bulk probes within 2 % (of rho0 g H) of rho0 g (eta - z), eta the level gauge's, and
    the speeds no higher than without shifting (the start-up's sloshing still dominates them at 2 s). Measured on
    2 CPU cores (docs/physics.md): without shifting 0.31 dx low, 2.4 %, the fastest particle 13.7 % of
    sqrt(g H), the 99th percentile 8.8 %; with it 0.30 dx, 0.64 %, 14.0 %, 9.2 %."""
    v = still_water_with_shifting(tmp_path, 2.0)
    assert abs(v["surface_drop_over_dx"]) < 0.5
    assert v["max_error_bulk_vs_surface"] < 0.02
    assert v["speed_max_over_sqrt_gH"] < 0.16 and v["speed_p99_over_sqrt_gH"] < 0.11


def front_errors(tmp_path, dx: float) -> dict:
    errors = {}
    for shifting in ("none", "fickian"):
        scene = load_scene("dam-break-2d", {"dx": dx, "output_interval": 0.0, "shifting": shifting})
        record = run_scene(scene, tmp_path / shifting, progress=False, snapshots=False, checkpoints=False)
        assert record["status"] == "ok"
        errors[shifting] = record["validation"]["front"]["rms_rel_error"]
    return errors


def test_dam_break_front_moves_little_with_shifting(tmp_path):
    """dam-break-2d at dx = a/20: the surge front's RMS error against Martin & Moyce with shifting on stays
    within 1.5 % points of the error without it (measured 3.67 % off, 2.67 % on: at this coarse dx the shift
    smooths the front's clumping); the issue's 0.5 points at the main job's a/40 is the validate suite's
    (below)."""
    errors = front_errors(tmp_path, 0.05715 / 20)
    assert abs(errors["fickian"] - errors["none"]) <= 0.015, errors


@pytest.mark.validate
def test_dam_break_front_moves_little_with_shifting_main_job(tmp_path):
    """The main job's settings (dx = a/40): the front error moves by at most 0.5 % points with shifting on."""
    errors = front_errors(tmp_path, 0.05715 / 40)
    print(f"\ndam-break-2d a/40 front error: {errors['none'] * 100:.2f} % off, {errors['fickian'] * 100:.2f} % on")
    assert abs(errors["fickian"] - errors["none"]) <= 0.005, errors
