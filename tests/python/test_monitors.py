# SPDX-License-Identifier: BSD-3-Clause
"""Issue 8, run monitors (sphcore.engine.monitors, docs/stability.md): the values Solver.monitor() reduces on the backend
against numpy recomputations, each monitor tripped on purpose (exit code 3, status "stopped", a diagnosis naming
it; earlier output intact), and run.json["monitors"] recording the extremes of every run."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
from conftest import run_cli

from sphcore import DivergedError, _core, load_scene, make_solver, run_scene
from sphcore.model.geometry import estimate_wall_normals

DX = 0.005  # dam-break-2d: 712 particles


def tait_internal_energy(rho, rho0, c0):
    B = rho0 * c0**2 / 7
    x = rho / rho0
    return B / rho0 * ((x**6 - 1) / 6 + 1 / x - 1)


def lj_potential(r, d0, r0, p1, p2):
    s = r0 / r
    return np.where(r < r0, d0 * ((s**p1 - 1) / p1 - (s**p2 - 1) / p2), 0.0)


def test_monitor_values_match_numpy():
    """Energies, volume, density extremes and the signed wall distance of a dam break after 300 steps, against
    brute-force numpy (every fluid-wall pair)."""
    scene = load_scene("dam-break-2d", {"dx": DX})
    solver = make_solver(scene)
    solver.advance(1.0, 300)
    m = solver.monitor()
    cfg = scene.solver_config("omp", "double")
    kind = solver.field("kind", 2)
    pos, vel, rho, ids = (solver.field(k, 2) for k in ("pos", "vel", "rho", "id"))
    f, w = kind == 0, kind == 1
    mass = scene.fluid_mass
    g = np.asarray(scene.gravity)[:2]
    assert m["kinetic_J"] == pytest.approx(0.5 * mass * np.sum(vel[f] ** 2), rel=1e-12)
    assert m["potential_J"] == pytest.approx(-mass * np.sum(pos[f] @ g), rel=1e-12)
    assert m["internal_J"] == pytest.approx(
        mass * np.sum(tait_internal_energy(rho[f], cfg["rho0"], cfg["c0"])), rel=1e-9
    )
    assert m["volume_m3"] == pytest.approx(np.sum(mass / rho[f]), rel=1e-12)
    assert m["density_min"] == rho[f].min() and m["density_max"] == rho[f].max()
    assert m["density_min_id"] == ids[f][np.argmin(rho[f])]
    r = np.linalg.norm(pos[f][:, None, :] - pos[w][None, :, :], axis=2)
    wall = mass * np.sum(lj_potential(r, cfg["lj_d0"], cfg["lj_r0"], cfg["lj_p1"], cfg["lj_p2"]))
    assert wall > 0  # the column presses on the floor
    assert m["wall_J"] == pytest.approx(wall, rel=1e-9)
    assert m["energy_J"] == pytest.approx(m["kinetic_J"] + m["potential_J"] + m["internal_J"] + m["wall_J"])
    # signed distance along the nearest wall particle's normal (within one grid cell, of side h)
    normals = scene.wall_normals_or_estimate()
    wall_ids = ids[w] - len(scene.fluid)
    nearest = np.argmin(r, axis=1)
    has = r[np.arange(len(r)), nearest] < scene.h
    signed = np.einsum("ij,ij->i", pos[f] - pos[w][nearest], normals[wall_ids[nearest]])[has]
    assert m["near_wall"] == int(has.sum())
    assert m["wall_distance_min_m"] == pytest.approx(signed.min(), rel=1e-9)
    assert 0 < m["wall_distance_min_m"] < scene.dx  # held off the wall by the Lennard-Jones force


def test_estimated_wall_normals():
    scene = load_scene("dam-break-2d", {"dx": DX})
    n = estimate_wall_normals(scene.walls, scene.fluid, 0.5 * DX)
    x, z = scene.walls.T
    floor = (z == 0) & (x > 2 * DX)
    back = (x == 0) & (z > 2 * DX)
    assert np.allclose(n[floor], [0, 1], atol=1e-9) and np.allclose(n[back], [1, 0], atol=1e-9)
    wedge = load_scene("wedge-tank-2d")
    slope = (wedge.walls[:, 0] > 0.2) & (wedge.walls[:, 0] < 0.9)
    nw = wedge.wall_normals_or_estimate()[slope]
    assert np.allclose(nw, np.array([-1, 2]) / np.sqrt(5), atol=1e-6)  # the bed rises 1 in 2
    tank = load_scene("still-tank-3d")
    n3 = tank.wall_normals_or_estimate()
    inner = (tank.walls[:, 2] < -1e-9) if False else (np.abs(tank.walls[:, 2]) < 1e-9)  # the floor
    centre = inner & (np.abs(tank.walls[:, 0] - 0.2) < 0.15) & (np.abs(tank.walls[:, 1] - 0.1) < 0.05)
    assert np.allclose(n3[centre], [0, 0, 1], atol=1e-9)


def test_every_run_records_its_monitors(tmp_path):
    scene = load_scene("dam-break-2d", {"dx": DX, "t_end": 0.2, "output_interval": 0.0})
    record = run_scene(scene, tmp_path / "ok", progress=False)
    m = record["monitors"]
    for key in (
        "energy_initial_J",
        "energy_min_J",
        "energy_growth_max_over_scale",
        "volume_change_min",
        "volume_change_max",
        "density_min",
        "density_max",
        "wall_distance_min_over_dx",
        "nonfinite_max",
        "speed_max_m_s",
        "thresholds",
        "energy_budget_checked",
    ):
        assert key in m, key
    assert m["samples"] == 201 and m["energy_budget_checked"]
    assert m["energy_min_J"] < 0.9 * m["energy_initial_J"]  # viscosity and impacts dissipate
    assert 0 <= m["energy_growth_max_over_scale"] < 0.005  # it never grows (measured: 0)
    assert abs(m["volume_change_min"]) < 0.01 and abs(m["volume_change_max"]) < 0.01
    assert 0.1 < m["wall_distance_min_over_dx"] < 1  # never past the wall
    assert m["nonfinite_max"] == 0 and record["dt"]["min_s"] > 0


def test_couette_has_no_energy_budget(tmp_path):
    scene = load_scene("couette-2d", {"t_end": 0.01})
    assert not scene.energy_budget  # the moving plate feeds energy in
    record = run_scene(scene, tmp_path / "c", progress=False, snapshots=False)
    assert record["status"] == "ok" and record["monitors"]["energy_budget_checked"] is False


def _stopped(proc, out, monitor):
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr and f"the {monitor} monitor stopped the run" in proc.stderr
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "stopped" and record["diagnosis"]["monitor"] == monitor
    for key in ("step", "time_s", "field", "value", "threshold", "particle_id", "position_m"):
        assert key in record["diagnosis"]
    with h5py.File(out / "particles.h5", "r") as f:  # the snapshots before the stop are intact
        assert len(f) >= 1 and all(np.all(np.isfinite(f[g]["pos"][()])) for g in f)
    return record["diagnosis"]


def test_energy_monitor_trips(tmp_path):
    """A fixed dt ten times the acoustic limit pumps energy in at the first step."""
    out = tmp_path / "e"
    proc = run_cli(
        "run",
        "dam-break-2d",
        "--out",
        str(out),
        "--quiet",
        "--set",
        f"dx={DX}",
        "--set",
        "t_end=0.1",
        "--set",
        "dt_fixed=0.004",
        "--set",
        "monitor_volume_change=10",
    )
    d = _stopped(proc, out, "energy growth")
    assert d["step"] == 1 and d["value"] > 0.05 and d["threshold"] == 0.05
    # the value with its unit and scale; no checkpoint exists at step 1, so none is named (issue 25)
    assert " J above its lowest value" in proc.stderr and "x the energy scale" in proc.stderr
    assert "no checkpoint was written before it" in proc.stderr and "(t = " not in proc.stderr


def test_wall_penetration_monitor_trips(tmp_path):
    """A Lennard-Jones wall a million times too weak lets the column sink through the floor."""
    out = tmp_path / "w"
    proc = run_cli(
        "run",
        "dam-break-2d",
        "--out",
        str(out),
        "--quiet",
        "--set",
        f"dx={DX}",
        "--set",
        "t_end=0.5",
        "--set",
        "lj_d0_over_gH=1e-6",
        "--set",
        "output_interval=0.01",
    )
    d = _stopped(proc, out, "wall penetration")
    assert d["value"] < -0.25 * DX and d["particle_id"] is not None and d["position_m"][1] < 0.01
    assert " m (" in proc.stderr and f"dx = {DX:g} m" in proc.stderr
    # snapshots every 0.01 s checkpoint with them: the last one is named with its time
    assert "the last checkpoint in" in proc.stderr and "(t = " in proc.stderr


def test_volume_monitor_trips(tmp_path):
    out = tmp_path / "v"
    proc = run_cli(
        "run",
        "dam-break-2d",
        "--out",
        str(out),
        "--quiet",
        "--set",
        f"dx={DX}",
        "--set",
        "t_end=0.1",
        "--set",
        "monitor_volume_change=1e-5",
    )
    d = _stopped(proc, out, "fluid volume")
    assert abs(d["value"]) > 1e-5 and d["threshold"] == 1e-5
    assert "% of its initial value" in proc.stderr


def test_dt_floor_stops_the_solver():
    """The solver's per-step check: a variable dt under dt_floor stops the step as diverged, naming the particle
    with the largest acceleration."""
    scene = load_scene("dam-break-2d", {"dx": DX})
    config = scene.solver_config("omp", "double")
    assert config["dt_floor"] == pytest.approx(0.01 * scene.estimated_dt())
    config["dt_floor"] = 10 * scene.estimated_dt()
    solver = _core.make_solver(config)
    from sphcore.model.scene import initial_arrays

    solver.add_particles(*initial_arrays(scene))
    solver.advance(1.0)
    d = solver.divergence()
    assert d is not None and d["field"] == "time step" and d["value"] < config["dt_floor"]
    assert solver.steps == 0 and solver.dt_stats()["last_s"] == d["value"]


def test_density_band_stops_the_solver():
    """The solver's per-step density check: a fluid density outside rho0 (1 +- density_band) stops the step as
    diverged, naming the particle and the field. The column starts hydrostatic, up to 0.5 % above rho0."""
    from sphcore.model.scene import initial_arrays

    scene = load_scene("dam-break-2d", {"dx": DX})
    config = scene.solver_config("omp", "double")
    config["density_band"] = 0.001
    solver = _core.make_solver(config)
    solver.add_particles(*initial_arrays(scene))
    solver.advance(1.0)
    d = solver.divergence()
    assert d is not None and d["field"] == "density" and abs(d["value"] / 1000 - 1) > 0.001
    assert solver.steps == 0


def test_speed_monitor_catches_a_driven_flow_blowing_up(tmp_path):
    """A driven periodic flow has no energy budget; a fixed dt far past the viscous limit blows it up, and the
    speed monitor (speed > monitor_mach c0) stops it. The fixed dt is warned about first."""
    out = tmp_path / "p"
    proc = run_cli(
        "run", "poiseuille-2d", "--out", str(out), "--quiet", "--set", "dt_fixed=0.05", "--set", "output_interval=0.01"
    )
    assert "dt_fixed = 0.05 s is" in proc.stderr and "viscous limit" in proc.stderr
    d = _stopped(proc, out, "speed")
    assert d["value"] > 1.0 and d["threshold"] == 1.0 and d["particle_id"] is not None
    assert " m/s, " in proc.stderr and "x the sound speed" in proc.stderr


@pytest.mark.parametrize(
    "x, depth, through",
    [
        (0.05, 0.4, True),
        (0.1 + 0.6 * DX, 0.4, False),
        (0.1 + 0.07 * DX, 0.84, False),
        (0.1 - 0.015 * DX, 0.66, False),  # a coarse channel-inflow member's, creeping round the end
        (0.1 - 0.8 * DX, 1.36, True),  # another's, wrapped under the thin floor: the wrong side
        (0.1 - 0.15 * DX, 0.84, True),
    ],
)
def test_wall_penetration_needs_the_wall_behind(x, depth, through):
    """A fluid particle under a floor counts as through it, also under the floor's last span; one as deep but past
    the floor's open end (water falling off an edge, creeping round it: 0.07 dx past the last wall particle and
    0.84 dx down, as a coarse channel-inflow member was stopped) is beside the last wall particle, not through it."""
    scene = load_scene("dam-break-2d", {"dx": DX})
    config = scene.solver_config("omp", "double")
    solver = _core.make_solver(config)
    ws = config["wall_spacing"]
    floor = np.column_stack([np.arange(0.0, 0.1 + 1e-9, ws), np.zeros(int(round(0.1 / ws)) + 1)])
    fluid = np.array([[x, -depth * DX], [0.05, 0.5 * DX]])
    pos = np.concatenate([fluid, floor])
    kind = np.concatenate([np.zeros(len(fluid)), np.ones(len(floor))]).astype(np.uint8)
    solver.add_particles(pos, None, None, kind)
    solver.set_wall_normals(len(fluid), np.tile([0.0, 1.0], (len(floor), 1)))
    measured = solver.monitor()["wall_distance_min_m"]
    if through:
        assert measured == pytest.approx(-depth * DX)
    else:
        assert measured == pytest.approx(0.5 * DX)  # only the particle above the floor is measured


@pytest.mark.parametrize(
    "offset, through",
    [
        ((0.05, 0.05, -0.4), True),  # under the middle of a floor
        ((0.0537, 0.0461, -0.4), True),  # off its lattice
        ((0.1 - 0.15 * DX, 0.05, -0.84), True),  # under its last span
        ((0.1 - 0.15 * DX, 0.1 - 0.15 * DX, -0.5), True),  # under its corner's last span
        ((0.1 + 0.07 * DX, 0.05, -0.84), False),  # past its edge
        ((0.1 + 0.07 * DX, 0.1 + 0.05 * DX, -0.8), False),  # past its corner
    ],
)
def test_wall_penetration_in_3d_needs_the_wall_around(offset, through):
    """The same in 3D, on a square floor 0.1 m wide: the wall particles beside a particle behind it must centre on
    it (WallSumsOf::enclosed) for it to count as through."""
    scene = load_scene("dam-break-3d", {"dx": DX})
    config = scene.solver_config("omp", "double")
    solver = _core.make_solver(config)
    g = np.arange(0.0, 0.1 + 1e-9, config["wall_spacing"])
    X, Y = np.meshgrid(g, g, indexing="ij")
    origin = np.array([0.2, 0.02, 0.2])
    floor = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)]) + origin
    x, y, depth = offset
    fluid = np.array([[x, y, depth * DX], [0.05, 0.05, 0.5 * DX]]) + origin
    kind = np.concatenate([np.zeros(len(fluid)), np.ones(len(floor))]).astype(np.uint8)
    solver.add_particles(np.concatenate([fluid, floor]), None, None, kind)
    solver.set_wall_normals(len(fluid), np.tile([0.0, 0.0, 1.0], (len(floor), 1)))
    measured = solver.monitor()["wall_distance_min_m"]
    assert measured == pytest.approx(depth * DX if through else 0.5 * DX)


def test_lost_particles_monitor_trips(tmp_path):
    """A domain box cut just above the tank's walls: the run-up at the far wall throws water over the wall's top
    and out of the box, where no outlet is; the monitor stops the run with the count and the share (issue 25)."""
    scene = load_scene("dam-break-2d", {"dx": DX, "t_end": 1.0, "output_interval": 0.0, "monitor_lost_fraction": 1e-3})
    scene.hi = np.array([scene.hi[0], scene.walls[:, 1].max() + DX])
    with pytest.raises(DivergedError, match=r"the lost particles monitor stopped the run .* left through the domain's"):
        run_scene(scene, tmp_path / "lost", progress=False)
    record = json.loads((tmp_path / "lost" / "run.json").read_text())
    d = record["diagnosis"]
    assert record["status"] == "stopped" and d["monitor"] == "lost particles"
    assert d["value"] > 1e-3 and record["particles_lost"] >= 1 and record["particles_out"] == 0


def test_fluid_energy_is_what_the_monitor_sums():
    """Solver.fluid_energy (what an inlet's layer brings in) is the monitor's kinetic + gravitational + internal
    energy of the same particles."""
    scene = load_scene("dam-break-2d", {"dx": DX})
    solver = make_solver(scene, "omp", "double")
    solver.advance(1.0, 20)
    m = solver.monitor()
    fluid = solver.field("kind", 2) == 0
    e = solver.fluid_energy(solver.field("pos", 2)[fluid], solver.field("vel", 2)[fluid], solver.field("rho", 2)[fluid])
    assert e == pytest.approx(m["kinetic_J"] + m["potential_J"] + m["internal_J"], rel=1e-12)
    with pytest.raises(ValueError, match="positions must be an"):
        solver.fluid_energy(np.zeros((2, 3)), np.zeros((2, 3)), np.ones(2))


def test_binning_counts_the_energy_of_the_fluid_it_drops():
    """A particle beyond an outlet is dropped at the next binning, and the budget's E_out is its energy."""
    scene = load_scene("channel-inflow", {"dx": 0.005})
    solver = make_solver(scene, "omp", "double")
    (point, normal) = (np.asarray(scene.outlets[0].point), np.asarray(scene.outlets[0].normal))
    x = point + 0.5 * scene.dx * normal + np.array([0.0, 0.03])
    v, rho = np.array([[0.7, -0.2]]), np.array([1001.0])
    solver.add_particles(x[None, :], v, rho, np.zeros(1, np.uint8))
    expected = solver.fluid_energy(x[None, :], v, rho)
    assert solver.energy_removed == 0.0
    solver.advance(1.0, 1)
    assert solver.particles_out == 1 and solver.energy_removed == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("count_inflow", [True, False], ids=["counted", "inflow-uncounted"])
def test_open_system_energy_budget(tmp_path, monkeypatch, count_inflow):
    """channel-inflow (a spout, an outlet): the budget E - E_in - W_buffers + E_out only falls (the jet's impact
    dissipates); the energy the inlet brings in, left out of the budget, is growth the monitor stops."""
    from sphcore.engine import inflow

    if not count_inflow:
        insert = inflow.Inflow.insert

        def insert_uncounted(self):
            added = insert(self)
            self.energy_in = 0.0
            return added

        monkeypatch.setattr(inflow.Inflow, "insert", insert_uncounted)
    scene = load_scene("channel-inflow", {"dx": 0.005, "t_end": 0.4, "output_interval": 0.0})
    assert scene.energy_budget
    if count_inflow:
        record = run_scene(scene, tmp_path / "c", progress=False, snapshots=False)
        m = record["monitors"]
        assert record["status"] == "ok" and m["energy_budget_checked"]
        assert m["energy_in_J"] > 0 and m["energy_fed_J"] == 0.0  # a spout has no buffer zone
        assert m["energy_growth_max_over_scale"] < 0.01
    else:
        with pytest.raises(DivergedError, match=r"energy budget \(E - in - buffer work \+ out\) grew by"):
            run_scene(scene, tmp_path / "u", progress=False, snapshots=False)
