# SPDX-License-Identifier: BSD-3-Clause
"""Issue 25, item 2: an outlet held at a level (a tailgate; model/outlets.py, cpp/sphcore/outlets.hpp,
docs/inflow.md), in channel-inflow with `tailwater_level`: at steady discharge the level just upstream of it settles
to the imposed one within dx/2, in still water it does not drift, a level table is followed, and bad levels are
refused. The 10 s still-water and 6 s steady versions at dx = 5 mm are in the validate suite's figures
(docs/inflow.md)."""

from __future__ import annotations

import numpy as np
import pytest

from sphcore import InputError, Outlet, load_scene, make_solver, run_scene

TAILGATE = {"tailwater_level": 0.05, "initial_depth": 0.05, "inlet_height": 0.0, "buffer_over_dx": 4.0}


def run(tmp_path, **params):
    scene = load_scene("channel-inflow", dict(TAILGATE, output_interval=0.0, gauge_interval=0.01, **params))
    record = run_scene(scene, tmp_path / "run", progress=False, snapshots=False)
    assert record["status"] == "ok" and record["particles_lost"] == 0
    return scene, record


def gauge_rows(tmp_path):
    rows = np.genfromtxt(tmp_path / "run" / "gauges.csv", delimiter=",", names=True)
    return {k: rows[k] for k in rows.dtype.names}


def test_steady_discharge_settles_at_the_imposed_level(tmp_path):
    """Q = 0.0125 m^2/s through a submerged inlet, the tailgate at 0.05 m (10 dx): over [1.5, 3] s the level just
    upstream of the gate (a level gauge, independent of the control) within dx/2 of 0.05 m, the discharge through
    the channel's section the inlet's, the energy budget falls."""
    scene, record = run(tmp_path, dx=0.005, inflow_velocity=0.25, t_end=3.0, steady_from=1.5)
    v = record["validation"]
    assert abs(v["level_upstream_error_over_dx"]) < 0.5, v
    assert abs(v["level_gate_error_over_dx"]) < 0.25, v
    assert abs(v["Q_error"]) < 0.02, v
    assert record["particles_out"] > 0.8 * record["particles_in"]
    assert record["monitors"]["energy_budget_checked"] and record["monitors"]["energy_growth_max_over_scale"] < 0.01
    g = gauge_rows(tmp_path)
    gate = g["outlet_tailgate_gate_m_s"][g["t_s"] >= 1.5]
    assert 0.2 < gate.mean() < 0.3  # it lets through what comes: Q / depth = 0.25 m/s


def test_still_water_keeps_its_level(tmp_path):
    """No inflow, the tailgate at the water's level: over 10 s the level neither drifts nor drains (dx = 1 cm)."""
    scene, record = run(tmp_path, dx=0.01, inflow_velocity=0.0, t_end=10.0, steady_from=5.0)
    assert not scene.inlets and record["particles_out"] == 0
    g = gauge_rows(tmp_path)
    t, level = g["t_s"], g["level_tailgate_m"]
    early, late = level[(t >= 1) & (t <= 2)].mean(), level[t >= 9].mean()
    assert abs(late - early) < 0.05 * scene.dx
    assert abs(record["validation"]["level_upstream_error_over_dx"]) < 0.5
    gate = g["outlet_tailgate_gate_m_s"][t >= 1]
    assert gate.max() < 0.005 and gate.mean() < 1e-4  # held back: the gate stays shut (sqrt(g d) = 0.7 m/s)


def test_a_level_table_is_followed(tmp_path):
    """The tailgate's level from a table (0.05 m until 0.2 s, 0.04 m from 0.6 s): the control's target follows it,
    and the water drains to the lower level."""
    scene = load_scene("channel-inflow", dict(TAILGATE, dx=0.01, inflow_velocity=0.0, t_end=2.0, output_interval=0.0))
    scene.outlets = [Outlet(scene.outlets[0].point, [1.0, 0.0], name="tailgate", level=[(0.2, 0.05), (0.6, 0.04)])]
    record = run_scene(scene, tmp_path / "run", progress=False, snapshots=False)
    assert record["status"] == "ok" and record["particles_out"] > 0
    g = gauge_rows(tmp_path)
    t = g["t_s"]
    assert np.allclose(g["outlet_tailgate_target_m"][t <= 0.2], 0.05)
    assert g["outlet_tailgate_target_m"][np.argmin(abs(t - 0.4))] == pytest.approx(0.045, abs=1e-4)
    assert abs(g["outlet_tailgate_level_m"][t >= 1.5].mean() - 0.04) < 0.5 * scene.dx


@pytest.mark.parametrize(
    "outlet, words",
    [
        ({"level": 0.0}, "not above the section's bed"),
        ({"level": [(1.0, 0.05), (0.5, 0.04)]}, "times must increase"),
        ({"level": 0.05, "normal": [0.6, 0.8]}, "must be horizontal"),
        ({"level": 0.05, "zone": 1.0}, "outside the domain box"),
        ({"level": 0.05, "gain": -1.0}, "gain must be >= 0"),
        ({"level": "high"}, "level must be a number or a list"),
    ],
)
def test_bad_level_outlet_is_a_clear_error(outlet, words):
    scene = load_scene("channel-inflow", dict(TAILGATE, dx=0.01))
    base = {"point": scene.outlets[0].point, "normal": [1.0, 0.0], "name": "tailgate"}
    scene.outlets = [Outlet(**dict(base, **outlet))]
    with pytest.raises(InputError, match=words):
        scene.validate()


def test_level_outlets_refuse_domains():
    scene = load_scene("channel-inflow", dict(TAILGATE, dx=0.01))
    with pytest.raises(InputError, match="one domain only"):
        make_solver(scene, "omp", "double", domains=2)


def test_a_3d_channel_keeps_its_level(tmp_path):
    """3D (the section's width and bed from the initial fluid): still water in a closed channel, 1 dx wide walls
    around it, a tailgate near its end at the water's level: the control's level within dx/2 of it, nothing out."""
    from sphcore import SceneBuilder

    dx = 0.01
    b = SceneBuilder(3, dx, lo=(-0.04, -0.04, -0.04), hi=(0.34, 0.1, 0.14), case="channel-3d", t_end=0.6)
    b.wall_box((0.0, 0.0, 0.0), (0.3, 0.06, 0.1))
    b.fluid_box((0.0, 0.0, 0.0), (0.29, 0.06, 0.05))  # a gap of dx before the end wall, where the zone ends
    zone = 2 * 1.5 * dx + dx  # the default: 2h + dx
    b.outlet((0.295 - zone, 0.03, 0.0), (1, 0, 0), name="tailgate", level=0.05)
    scene = b.build()
    bed, width = scene.outlets[0].section(scene)
    assert bed == pytest.approx(0.0) and width == pytest.approx(0.06)
    record = run_scene(scene, tmp_path / "run", progress=False, snapshots=False)
    assert record["status"] == "ok" and record["particles_out"] == 0 and record["particles_lost"] == 0
    g = gauge_rows(tmp_path)
    level = g["outlet_tailgate_level_m"][g["t_s"] >= 0.3]
    assert abs(level.mean() - 0.05) < 0.5 * dx


def test_a_supercritical_stream_passes_the_gate(tmp_path):
    """Issue 28: a stream at U = 1.5 m/s, 2 cm deep (F = 3.4) reaching a tailgate held at its own depth. The gate
    must carry what arrives, 1.5 m/s, above twice the long-wave speed 2 sqrt(g d) = 0.89 m/s that capped it before
    (the water piled up at the gate until particles were lost): the level at the gate within dx/2 of 2 cm, the
    discharge through the section the inlet's, nothing lost."""
    scene, record = run(
        tmp_path,
        dx=0.004,
        inflow_depth=0.02,
        initial_depth=0.02,
        inflow_velocity=1.5,
        tailwater_level=0.02,
        t_end=0.6,
        steady_from=0.3,
    )
    v = record["validation"]
    assert abs(v["level_gate_error_over_dx"]) < 0.5, v
    assert abs(v["Q_error"]) < 0.03, v
    g = gauge_rows(tmp_path)
    gate = g["outlet_tailgate_gate_m_s"][g["t_s"] >= 0.3]
    assert gate.mean() > 1.5 * 2.0 * np.sqrt(9.81 * 0.02)  # what arrives, well above the old cap of 0.89 m/s
    assert 1.2 < gate.mean() < 1.8
