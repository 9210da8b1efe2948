# SPDX-License-Identifier: BSD-3-Clause
"""Issue 12: gauges computed on the device. Against exact solutions (a still tank's level, pressure and wall
force; a steady inflow's discharge), against a host computation of the same sums, and the files and errors."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from sphcore import (
    DischargeGauge,
    ForceGauge,
    InputError,
    LevelGauge,
    LevelLineGauge,
    PointGauge,
    SceneBuilder,
    WallPressureGauge,
    _core,
    load_scene,
    make_solver,
    run_scene,
)
from sphcore.engine.gauge_set import GaugeSet
from sphcore.engine.host_gauges import shepard
from sphcore.engine.solver import state_of
from sphcore.model.gauges import check_gauges

RHO0, G = 1000.0, 9.81


def read_csv(path):
    rows = np.genfromtxt(path, delimiter=",", names=True)
    return {k: rows[k] for k in rows.dtype.names}


@pytest.fixture(scope="module")
def still_tank(tmp_path_factory):
    """still-tank-2d (H = 0.5 m, dx = 2 cm) for 2 s with a level, two pressure points, a level line and the
    force on the left wall; the last 0.5 s averaged (the tank has settled)."""
    out = tmp_path_factory.mktemp("still")
    scene = load_scene("still-tank-2d", {"t_end": 2.0, "output_interval": 0.0})
    x_wall = float(scene.walls[:, 0].min())
    scene.device_gauges = [
        LevelGauge("H", (0.5,)),
        PointGauge("deep", (0.5, 0.1)),
        PointGauge("mid", (0.5, 0.25)),
        ForceGauge("left", (x_wall - 0.1, -0.1), (x_wall + 1e-9, 0.75)),
        LevelLineGauge("surface", (0.1,), (0.9,), 5),
        # wall pressures (issue 25): on the floor and the left wall, read 1.5 h into the water (the default), and
        # 1 h, where the wall cuts the probe's support
        *[WallPressureGauge(f"floor{int(100 * x)}", (x, 0.0), normal=(0.0, 1.0)) for x in (0.3, 0.5, 0.7)],
        *[WallPressureGauge(f"left{int(100 * z)}", (x_wall, z), normal=(1.0, 0.0)) for z in (0.1, 0.25)],
        WallPressureGauge("floor30near", (0.3, 0.0), normal=(0.0, 1.0), offset_over_h=1.0),
    ]
    record = run_scene(scene, out, progress=False)
    g = read_csv(out / "gauges.csv")
    late = g["t_s"] >= 1.5
    return scene, record, out, {k: v[late] for k, v in g.items()}


def test_level_gauge_reads_the_still_water_depth(still_tank):
    scene, record, _, g = still_tank
    assert record["status"] == "ok"
    H = scene.depth_max
    level = g["level_H_m"].mean()
    assert abs(level - H) < 0.5 * scene.dx, f"level {level:.4f} m vs H = {H} m (dx/2 = {0.5 * scene.dx} m)"
    for k in range(5):
        assert abs(g[f"level_surface_{k}_m"].mean() - H) < 0.5 * scene.dx


@pytest.mark.parametrize("name, z", [("deep", 0.1), ("mid", 0.25)])
def test_pressure_gauge_reads_hydrostatic(still_tank, name, z):
    scene, _, _, g = still_tank
    exact = RHO0 * G * (scene.depth_max - z)
    p = g[f"p_{name}_Pa"].mean()
    assert abs(p / exact - 1) < 0.02, f"p at z = {z}: {p:.1f} Pa vs rho0 g (H - z) = {exact:.1f} Pa"
    assert np.all(np.abs(g[f"vz_{name}_m_s"]) < 0.05)


@pytest.mark.parametrize("name, z", [("floor30", 0.0), ("floor50", 0.0), ("floor70", 0.0), ("left10", 0.1),
                                     ("left25", 0.25)])  # fmt: skip
def test_wall_pressure_gauges_read_the_hydrostatic_pressure_at_the_wall(still_tank, name, z):
    """rho0 g (eta - z) at the wall within 2 %, eta the free surface the level gauge reads (issue 25)."""
    scene, _, _, g = still_tank
    exact = RHO0 * G * (g["level_H_m"].mean() - z)
    p = g[f"p_{name}_Pa"].mean()
    assert abs(p / exact - 1) < 0.02, f"{name}: {p:.1f} Pa vs rho0 g (eta - z) = {exact:.1f} Pa"


def test_wall_pressure_read_too_near_the_wall_reads_high(still_tank):
    """What the offset is for: 1 h from the floor the wall cuts the probe's support and the pressure reads high
    (measured: about +5 % at x = 0.3 m, against about 1 % at the default 1.5 h)."""
    _, _, _, g = still_tank
    exact = RHO0 * G * g["level_H_m"].mean()
    near, far = (g[f"p_{name}_Pa"].mean() / exact - 1 for name in ("floor30near", "floor30"))
    assert near > 0.03 and abs(far) < 0.02, (near, far)


def test_wall_pressure_gauge_refuses_a_bad_normal():
    scene = load_scene("still-tank-2d", {})
    for normal, words in [((0.0, 0.0), "not all zero"), ((0.0, -1.0), "outside the domain box")]:
        scene.device_gauges = [WallPressureGauge("p", (0.5, 0.0), normal=normal, offset_over_h=3.0)]
        with pytest.raises(InputError, match=words):
            check_gauges(scene)


def test_force_on_the_wall_is_the_hydrostatic_thrust(still_tank):
    scene, _, _, g = still_tank
    exact = 0.5 * RHO0 * G * scene.depth_max**2  # per metre of width
    fx = g["fx_left_N_m"].mean()
    assert fx < 0, "the water pushes the left wall towards -x"
    assert abs(-fx / exact - 1) < 0.03, f"force {-fx:.1f} N/m vs rho0 g H^2 / 2 = {exact:.1f} N/m"
    assert abs(g["fz_left_N_m"].mean()) < 0.03 * exact


def test_gauges_h5_holds_the_csv_columns(still_tank):
    _, _, out, _ = still_tank
    g = read_csv(out / "gauges.csv")
    with h5py.File(out / "gauges.h5", "r") as f:
        assert np.allclose(f["t_s"][()], g["t_s"])
        np.testing.assert_allclose(f["p_deep_Pa"][()], g["p_deep_Pa"], rtol=1e-8)
        assert f["surface/level_m"].shape == (len(g["t_s"]), 5)
        assert np.allclose(f["surface/positions_m"][()][:, 0], np.linspace(0.1, 0.9, 5))


@pytest.mark.parametrize("dim", [2, 3])
def test_device_sums_match_a_host_computation(dim):
    """Probe values, discharge and force of a disturbed scene against numpy sums over the same particles."""
    dx = 0.02
    hi = (0.4, 0.2) if dim == 2 else (0.3, 0.2, 0.2)
    b = SceneBuilder(dim, dx, lo=(-0.06,) * dim, hi=tuple(h + 0.06 for h in hi), case=f"sums-{dim}d", t_end=0.1)
    b.fluid_box((0.0,) * dim, tuple(h * 0.6 for h in hi))
    b.wall_box((0.0,) * dim, hi)
    scene = b.build()
    solver = make_solver(scene)
    solver.advance(0.03)  # some motion, densities off rho0
    state = state_of(solver, dim)
    probe = np.array([[0.07, 0.05], [0.15, 0.11]]) if dim == 2 else np.array([[0.07, 0.05, 0.04], [0.1, 0.1, 0.1]])
    x_sec = 0.09
    section = (
        [(x_sec, 0.0), (x_sec, 0.15)]
        if dim == 2
        else [(x_sec, 0.0, 0.0), (x_sec, 0.15, 0.0), (x_sec, 0.15, 0.15), (x_sec, 0.0, 0.15)]
    )
    scene.device_gauges = [
        PointGauge("a", tuple(probe[0])),
        PointGauge("b", tuple(probe[1])),
        DischargeGauge("s", section, (1.0,) + (0.0,) * (dim - 1), thickness=0.05),
        ForceGauge("floor", (-0.1,) * dim, tuple(h + 0.1 for h in hi[:-1]) + (1e-9,)),
    ]
    gauges = GaugeSet(scene)
    gauges.attach(solver)
    row = gauges.sample(solver)
    fp, fv, frho = state["fluid_pos"], state["fluid_vel"], state["fluid_rho"]
    volume = scene.fluid_mass / frho
    axes = "xz" if dim == 2 else "xyz"
    for name, x in zip("ab", probe):
        for d in range(dim):
            host = shepard(x, fp, fv[:, d], volume, scene.h)[0]
            assert row[f"v{axes[d]}_{name}_m_s"] == pytest.approx(host, rel=1e-9, abs=1e-12)
        p_host = shepard(x, fp, state["pressure"][state["kind"] == 0], volume, scene.h)[0]
        assert row[f"p_{name}_Pa"] == pytest.approx(p_host, rel=1e-9)
    # discharge: the slab |x - x_sec| < 0.025, inside the section's extent
    inside = np.abs(fp[:, 0] - x_sec) < 0.025
    for d in range(1, dim):
        inside &= (fp[:, d] >= 0.0) & (fp[:, d] < 0.15)
    q_host = np.sum(volume[inside] * fv[inside, 0]) / 0.05
    unit = "m2s" if dim == 2 else "m3s"
    assert row[f"q_s_{unit}"] == pytest.approx(q_host, rel=1e-9, abs=1e-15)
    # force on the floor: minus the Lennard-Jones pushes of the floor's wall particles on the fluid
    cfg = scene.solver_config("omp", "double")
    walls = state["pos"][state["kind"] == 1]
    floor = walls[walls[:, -1] <= 1e-9]
    r = fp[:, None, :] - floor[None, :, :]
    r2 = (r**2).sum(axis=2)
    s = np.sqrt(cfg["lj_r0"] ** 2 / np.where(r2 > 0, r2, np.inf))
    factor = np.where(r2 < cfg["lj_r0"] ** 2, cfg["lj_d0"] * (s ** cfg["lj_p1"] - s ** cfg["lj_p2"]) / r2, 0.0)
    f_host = -scene.fluid_mass * (factor[:, :, None] * r).sum(axis=(0, 1))
    unit = "N_m" if dim == 2 else "N"
    for d in range(dim):
        assert row[f"f{axes[d]}_floor_{unit}"] == pytest.approx(f_host[d], rel=1e-9, abs=1e-9 * abs(f_host).max())
    assert f_host[-1] < 0  # the water pushes the floor down


@pytest.mark.parametrize(
    "gauge, words",
    [
        (PointGauge("p", (2.0, 0.1)), "outside the domain box"),
        (PointGauge("bad name", (0.5, 0.1)), "letters, digits"),
        (LevelGauge("l", (0.5,), bottom=0.3, top=0.2), "top > bottom"),
        (DischargeGauge("q", [(0.5, 0.0), (0.5, 0.3)], (0.0, 1.0)), "lies in the section"),
        (DischargeGauge("q", [(0.5, 0.0)], (1.0, 0.0)), "segment of two distinct points"),
        (ForceGauge("f", (0.3, 0.3), (0.4, 0.4)), "no wall particle"),
    ],
)
def test_bad_gauges_are_clear_errors(gauge, words):
    scene = load_scene("still-tank-2d", {})
    scene.device_gauges = [gauge]
    with pytest.raises(InputError, match=words):
        scene.validate()


def test_two_gauges_with_one_name_are_refused():
    scene = load_scene("still-tank-2d", {})
    scene.device_gauges = [PointGauge("a", (0.5, 0.1)), PointGauge("a", (0.6, 0.1))]
    with pytest.raises(InputError, match="two gauges are named 'a'"):
        scene.validate()


def test_a_non_planar_section_is_refused():
    scene = load_scene("still-tank-3d", {})
    scene.device_gauges = [
        DischargeGauge("q", [(0.1, 0.0, 0.0), (0.1, 0.1, 0.0), (0.15, 0.1, 0.1), (0.1, 0.0, 0.1)], (1.0, 0.0, 0.0))
    ]
    with pytest.raises(InputError, match="not in one plane"):
        scene.validate()


def test_sample_gauges_without_gauges_is_empty():
    scene = load_scene("still-tank-2d", {})
    solver = _core.make_solver(scene.solver_config("omp", "double"))
    out = solver.sample_gauges()
    assert out["probes"].size == 0 and out["discharge"].size == 0 and out["force"].size == 0


def test_probe_across_a_periodic_boundary():
    """A probe on the periodic boundary of poiseuille-2d sums the particles on both sides (minimum image), as
    the host Shepard sum with periodic lengths does."""
    scene = load_scene("poiseuille-2d", {})
    solver = make_solver(scene)
    solver.advance(1e30, 5)
    state = state_of(solver, 2)
    x0 = float(scene.lo[0])
    mid = 0.5 * float(scene.lo[1] + scene.hi[1])
    scene.device_gauges = [PointGauge("edge", (x0, mid))]
    gauges = GaugeSet(scene)
    gauges.attach(solver)
    row = gauges.sample(solver)
    fp, fv = state["fluid_pos"], state["fluid_vel"]
    volume = scene.fluid_mass / state["fluid_rho"]
    lengths = [float(scene.hi[0] - scene.lo[0]), 0.0]
    host = shepard((x0, mid), fp, fv[:, 0], volume, scene.h, periodic_lengths=lengths)[0]
    assert row["vx_edge_m_s"] == pytest.approx(host, rel=1e-9, abs=1e-15)
    # the fill fraction there is that of the bulk (about 1), not of a half-space (1/2): both sides were summed
    fill = solver.sample_gauges()["probes"].reshape(-1, 4)[0, 3]
    assert 0.9 < fill < 1.1


def test_host_gauges_copy_only_the_fields_they_name(tmp_path):
    """A HostGauge gets the fields it names (and kinds, counters), not every field: the built-in dam break's front
    and column gauges read positions only; a bare callable among them still gets everything (the full copy)."""
    from sphcore import HostGauge, load_scene, run_scene

    def keys_seen(bare: bool) -> list:
        seen = []
        scene = load_scene("dam-break-2d", {"dx": 0.05715 / 10, "t_end": 0.02, "output_interval": 0.0})
        (builtin,) = scene.gauges
        assert isinstance(builtin, HostGauge) and builtin.fields == ("pos",)

        def record(state):
            seen.append(sorted(state))
            return {}

        scene.gauges.append(record if bare else HostGauge(record, fields=("pos",)))
        out = tmp_path / ("bare" if bare else "named")
        assert run_scene(scene, out, progress=False, checkpoints=False)["status"] == "ok"
        return seen[1:]  # the first sample (t = 0) shares the full copy the start takes

    named = keys_seen(bare=False)
    assert named and all("fluid_pos" in k and "kind" in k and "vel" not in k and "rho" not in k for k in named)
    bare = keys_seen(bare=True)
    assert bare and all("vel" in k and "pressure" in k for k in bare)


def test_a_host_gauge_asking_for_an_unknown_field_is_refused():
    from sphcore import HostGauge, InputError

    with pytest.raises(InputError, match="unknown field 'velocity'.*pos, vel"):
        HostGauge(lambda s: {}, fields=("velocity",))
