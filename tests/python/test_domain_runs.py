# SPDX-License-Identifier: BSD-3-Clause
"""Whole runs over domains (issue 13): `run_scene(..., domains=N)`, what `sphcore run --domains N` calls, runs the
runner's loop over the slab decomposition (domain_solver.py). Against the undivided run of the same case:
- the channel with an inlet (300 particles in), an outlet (about 250 out), a discharge section and a level gauge
  on 3 domains: gauges.csv and the final particles (checkpoint.h5) bitwise equal, the fluid balance the same;
- resumed from a 2-domain checkpoint on 3 domains: bitwise the uninterrupted undivided run;
- the still tank with probes and force patches across the cuts: probes bitwise, forces to 1e-12 (a sum over
  domains runs in another order), and the global density filter (moments summed over domains) within 1e-7 of
  rho0 after 0.3 s;
- the monitors of several domains combine into the undivided sample's values."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from sphcore import ForceGauge, InputError, LevelGauge, PointGauge, load_scene, make_solver, resume_run, run_scene
from sphcore.engine.domain_solver import combine_monitors


def particles(out) -> dict:
    with h5py.File(out / "checkpoint.h5") as f:
        g = f["fields"]
        order = np.argsort(g["id"][:])
        return {k: g[k][:][order] for k in ("pos", "vel", "rho", "id", "kind")}


def gauges(out) -> np.ndarray:
    return np.genfromtxt(out / "gauges.csv", delimiter=",", names=True)


def channel(t_end: float = 0.3):
    return load_scene("channel-inflow", {"t_end": t_end, "deterministic": True, "output_interval": 0.0})


@pytest.fixture(scope="module")
def undivided_channel(tmp_path_factory):
    out = tmp_path_factory.mktemp("channel-1")
    return out, run_scene(channel(), out, progress=False)


def test_channel_with_inlet_and_outlet_on_three_domains(undivided_channel, tmp_path):
    out1, whole = undivided_channel
    record = run_scene(channel(), tmp_path, progress=False, domains=3)
    assert record["domains"] == 3 and whole["domains"] == 1
    assert whole["particles_in"] == 300 and whole["particles_out"] > 200  # the test exercises both ends
    for k in ("steps", "t_end_s", "particles_in", "particles_out", "particles_lost", "n_fluid_final", "dt"):
        assert record[k] == whole[k], k
    a, b = gauges(out1), gauges(tmp_path)
    assert a.dtype.names == b.dtype.names and "q_section_m2s" in a.dtype.names
    for name in a.dtype.names:
        assert np.array_equal(a[name], b[name], equal_nan=True), name
    pa, pb = particles(out1), particles(tmp_path)
    for k in pa:
        assert np.array_equal(pa[k], pb[k]), k


def test_a_domain_checkpoint_resumes_on_another_count(undivided_channel, tmp_path):
    out1, _ = undivided_channel
    run_scene(channel(t_end=0.15), tmp_path, progress=False, domains=2)
    record = resume_run(tmp_path, t_end=0.3, progress=False, domains=3)
    assert record["domains"] == 3 and record["resumed_at"]
    pa, pb = particles(out1), particles(tmp_path)
    for k in pa:
        assert np.array_equal(pa[k], pb[k]), k


def still_tank(**overrides):
    scene = load_scene(
        "still-tank-2d", dict({"t_end": 0.3, "deterministic": True, "output_interval": 0.0}, **overrides)
    )
    x_lo, x_hi = float(scene.walls[:, 0].min()), float(scene.walls[:, 0].max())
    scene.device_gauges = [
        LevelGauge("H", (0.5,)),
        *(PointGauge(f"p{i}", (x, 0.1)) for i, x in enumerate(np.linspace(0.05, 0.95, 19))),
        ForceGauge("left", (x_lo - 0.1, -0.1), (x_lo + 1e-9, 0.75)),
        ForceGauge("right", (x_hi - 1e-9, -0.1), (x_hi + 0.1, 0.75)),
        ForceGauge("floor", (x_lo - 0.1, -0.1), (x_hi + 0.1, 1e-9)),
    ]
    return scene


def test_probes_and_forces_across_the_cuts(tmp_path_factory):
    runs = {}
    for n in (1, 3):
        out = tmp_path_factory.mktemp(f"still-{n}")
        run_scene(still_tank(), out, progress=False, domains=n)
        runs[n] = gauges(out)
    a, b = runs[1], runs[3]
    for name in a.dtype.names:
        if name.startswith("f"):  # summed over the domains' own fluid
            assert np.allclose(a[name], b[name], rtol=1e-12, atol=1e-12), name
        else:  # read by the domain whose slab holds the probe
            assert np.array_equal(a[name], b[name], equal_nan=True), name
    assert np.all(a["fz_floor_N_m"][1:] < 0)  # the water presses on the floor (the test reads a real force)


def test_global_density_filter_over_domains(tmp_path_factory):
    states = {}
    for n in (1, 3):
        out = tmp_path_factory.mktemp(f"filter-{n}")
        run_scene(still_tank(density_treatment="global"), out, progress=False, domains=n)
        states[n] = particles(out)
    a, b = states[1], states[3]
    assert np.array_equal(a["id"], b["id"])
    assert np.abs(a["rho"] - b["rho"]).max() < 1e-7 * 1000.0  # measured 2.4e-5 kg/m^3 (2.4e-8 rho0)
    assert np.abs(a["pos"] - b["pos"]).max() < 1e-7  # measured 3.9e-9 m
    filtered = make_solver(still_tank(density_treatment="global"), domains=3)
    assert (
        filtered.n_domains == 3 and sum(np.asarray(s.density_filter_moments())[0] > 0 for s in filtered.d.solvers) == 3
    )  # every domain filters


def test_monitors_of_several_domains_combine_into_the_whole():
    scene = still_tank()
    whole = make_solver(scene)
    split = make_solver(still_tank(), domains=3)
    m1, m3 = whole.monitor(), split.monitor()
    for k in (
        "fluid_count",
        "nonfinite",
        "near_wall",
        "density_min",
        "density_max",
        "density_min_id",
        "density_max_id",
        "wall_distance_min_m",
        "speed_max_m_s",
    ):
        assert m1[k] == m3[k], k
    for k in ("kinetic_J", "potential_J", "internal_J", "wall_J", "volume_m3"):
        assert m3[k] == pytest.approx(m1[k], rel=1e-12, abs=1e-12), k
    a = dict(m1, fluid_count=3, density_max=1.0, density_max_id=7)
    b = dict(m1, fluid_count=0, density_max=99.0, density_max_id=8)  # a domain without fluid is not an extreme
    assert combine_monitors([a, b])["density_max_id"] == 7


def test_moving_walls_through_the_domain_solver():
    """The runner's solver over domains takes couette-2d's moving lid (every domain holds it): 200 steps on 2
    domains give the undivided run's fields, the walls among them."""
    whole = make_solver(load_scene("couette-2d", {"deterministic": True}))
    split = make_solver(load_scene("couette-2d", {"deterministic": True}), domains=2)
    whole.advance(1e30, 200)
    split.advance(1e30, 200)
    a, b = np.argsort(whole.field("id", 2)), np.argsort(split.field("id", 2))
    for k in ("id", "kind", "pos", "vel", "rho"):
        assert np.array_equal(whole.field(k, 2)[a], split.field(k, 2)[b]), k


def test_domains_refuse_what_they_cannot_run():
    split = make_solver(still_tank(), domains=2)
    with pytest.raises(InputError, match="only fluid"):
        split.add_particles(np.zeros((1, 2)), np.zeros((1, 2)), np.ones(1) * 1000, np.ones(1, np.uint8))
