# SPDX-License-Identifier: BSD-3-Clause
"""Issue 11 in 3D and the outlets: rectangle and circle inlets (layer geometry, exact emission, a jet that
delivers its Q), outlet planes (particles_out) against particles leaving the box elsewhere (particles_lost),
and the inputs they refuse."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphcore import Inlet, InputError, SceneBuilder, run_scene

DX = 0.01


def test_rectangle_layer_lies_on_the_inlet():
    inlet = Inlet(centre=[0.1, 0.2, 0.3], normal=[1.0, 0.0, 0.0], width=0.06, height=0.03, discharge=1e-3, dx=DX)
    pts = inlet.layer_points()
    assert len(pts) == 6 * 3
    t, b = inlet.axes()
    assert np.allclose(t, [0, 1, 0]) and np.allclose(b, [0, 0, 1])  # default width direction: horizontal
    rel = pts - inlet.centre
    assert np.allclose(rel @ inlet.normal, 0.0)
    assert np.max(np.abs(rel @ t)) == pytest.approx(0.025) and np.max(np.abs(rel @ b)) == pytest.approx(0.01)
    assert inlet.area == pytest.approx(0.06 * 0.03) and inlet.velocity(0.0) == pytest.approx(1e-3 / 0.0018)
    # a tilted inlet with its own width direction
    n = np.array([1.0, 0.0, 1.0]) / math.sqrt(2)
    tilted = Inlet(centre=[0, 0, 0], normal=n, width=0.04, height=0.02, tangent=[0, 1, 0], discharge=1e-3, dx=DX)
    t, b = tilted.axes()
    assert np.allclose(t, [0, 1, 0]) and abs(b @ n) < 1e-12
    assert np.allclose(tilted.layer_points() @ n, 0.0)


def test_circle_layer_covers_the_disc():
    inlet = Inlet(centre=[0.0, 0.0, 0.5], normal=[0.0, 0.0, -1.0], diameter=0.08, discharge=2e-3, dx=DX)
    assert inlet.shape == "circle"
    pts = inlet.layer_points()
    r = np.linalg.norm(pts[:, :2], axis=1)
    assert np.all(r <= 0.04 + 1e-12) and np.allclose(pts[:, 2], 0.5)
    assert abs(inlet.area - math.pi * 0.04**2) <= 0.5 * DX**2
    assert inlet.velocity(1.0) == pytest.approx(2e-3 / inlet.area)


def test_emission_follows_the_hydrograph_exactly():
    table = [(0.0, 1e-3), (0.2, 1e-3), (0.3, 2e-3), (1.0, 2e-3)]
    inlet = Inlet(centre=[0.0, 0.0, 0.0], normal=[1.0, 0.0, 0.0], width=0.04, height=0.02, discharge=table, dx=DX)
    n_layer = len(inlet.layer_points())
    total = 0
    for t in np.arange(0.0005, 0.6, 0.013):  # off the due times (a tie there is either side)
        pos, vel = inlet.emit(float(t))
        total += len(pos)
        # every layer carries n dx^3; the layers due by t are those whose volume V(t) has reached
        assert total == n_layer * math.floor(inlet.volume(float(t)) / inlet.layer_volume + 1e-9)
        if len(pos):
            assert np.allclose(vel[:, 1:], 0.0) and np.all(vel[:, 0] > 0)


def jet_scene(shape: str, t_end: float, **over):
    """A free jet from an inlet on the left, falling onto a floor, leaving through an outlet plane at x = 0.2."""
    b = SceneBuilder(
        3,
        DX,
        lo=(-0.04, -0.06, -0.04),
        hi=(0.24, 0.12, 0.12),
        case=f"jet-{shape}",
        t_end=t_end,
        gauge_interval=0.0013,
        output_interval=0.1,
        **over,
    )
    b.wall_plane((0.1, 0.03, 0.0), (0, 0, 1), (0.12, 0.22))  # floor: 0.22 m along x, 0.12 m along y
    if shape == "rectangle":
        inlet = b.inlet((0.01, 0.03, 0.08), (1, 0, 0), discharge=8e-4, width=0.04, height=0.02)
    else:
        inlet = b.inlet((0.01, 0.03, 0.08), (1, 0, 0), discharge=1e-3, diameter=0.04)
    b.outlet((0.2, 0.0, 0.0), (1, 0, 0), name="end")
    scene = b.build()
    x_s = 0.04  # a section through the free jet, upstream of where it lands (and splashes back)

    def section(state) -> dict:
        beyond = int(np.count_nonzero(state["fluid_pos"][:, 0] > x_s))
        return {"section_n": beyond + state["particles_out"] + state["particles_lost"]}

    scene.gauges.append(section)
    return scene, inlet


@pytest.mark.parametrize("shape", ["rectangle", "circle"])
def test_jet_delivers_q_and_leaves_through_the_outlet(tmp_path, shape):
    scene, inlet = jet_scene(shape, t_end=0.35)
    record = run_scene(scene, tmp_path / shape, progress=False)
    assert record["status"] == "ok"
    rows = np.genfromtxt(tmp_path / shape / "gauges.csv", delimiter=",", names=True)
    t, n = rows["t_s"], rows["section_n"]
    window = (t >= 0.12) & (t <= 0.35)  # the jet has crossed the section; a slope fit averages the layers out
    q = np.polyfit(t[window], n[window], 1)[0] * DX**3
    q0 = inlet.q(0.0)
    assert abs(q / q0 - 1) < 0.02, f"section Q {q:.4g} vs inlet {q0:.4g} m^3/s ({(q / q0 - 1) * 100:+.2f} %)"
    # whole layers only (the run's emitted layers are the run's: the scene's Inlet stays as given, layers 0)
    assert record["particles_in"] > 0 and record["particles_in"] % len(inlet.layer_points()) == 0
    assert inlet.layers == 0
    assert record["particles_out"] > 0 and record["particles_lost"] == 0
    assert 800 < record["density_min"] <= record["density_max"] < 1200  # the empty start is not counted as 0
    assert record["n_fluid_final"] == record["particles_in"] - record["particles_out"]
    assert np.all(np.diff(rows["out_n"]) >= 0) and rows["out_n"][-1] == record["particles_out"]


def test_outlet_counts_out_and_the_box_counts_lost(tmp_path):
    """Two blocks without gravity: one crosses the outlet plane (particles_out), the other leaves the domain
    box on the far side (particles_lost)."""
    b = SceneBuilder(
        2,
        DX,
        lo=(-0.3, -0.1),
        hi=(0.3, 0.1),
        case="two-blocks",
        t_end=0.12,
        gravity=(0.0, 0.0),
        gauge_interval=0.01,
        output_interval=0.0,
        monitor_lost_fraction=1.0,  # half the water leaves through the box on purpose
    )
    right = b.fluid_box((0.05, -0.03), (0.11, 0.03))
    left = b.fluid_box((-0.11, -0.03), (-0.05, 0.03))
    b.outlet((0.2, 0.0), (1.0, 0.0))
    scene = b.build()
    scene.speed_expected = 3.0
    scene.fluid_vel = np.where(scene.fluid[:, :1] > 0, [[3.0, 0.0]], [[-3.0, 0.0]])
    record = run_scene(scene, tmp_path / "blocks", progress=False)
    assert record["status"] == "ok"
    assert record["particles_out"] == len(right) and record["particles_lost"] == len(left)
    assert record["n_fluid_final"] == 0


@pytest.mark.parametrize(
    "change, words",
    [
        ({"outlet_point": (0.05, 0.03, 0.02)}, "start beyond it"),
        ({"outlet_point": (0.5, 0.0, 0.0)}, "outside the domain box"),
        ({"inlet_size": {"width": 0.005, "height": 0.02}}, "width 0.005 m must be at least dx"),
        ({"inlet_size": {"width": 0.04}}, "height 0 m must be at least dx"),
        ({"inlet_centre": (0.01, 0.03, 0.0), "inlet_size": {"width": 0.04, "height": 0.01}}, "overlaps a wall"),
    ],
)
def test_bad_inlets_and_outlets_are_clear_errors(change, words):
    b = SceneBuilder(3, DX, lo=(-0.04, -0.06, -0.04), hi=(0.24, 0.12, 0.12), case="bad", t_end=0.1)
    b.fluid_box((0.0, 0.0, 0.01), (0.1, 0.06, 0.03))
    b.wall_plane((0.1, 0.03, 0.0), (0, 0, 1), (0.12, 0.22))
    size = change.get("inlet_size", {"width": 0.04, "height": 0.02})
    b.inlet(change.get("inlet_centre", (0.01, 0.03, 0.06)), (1, 0, 0), discharge=8e-4, **size)
    b.outlet(change.get("outlet_point", (0.2, 0.0, 0.0)), (1, 0, 0))
    with pytest.raises(InputError, match=words):
        b.build()


def test_outlet_across_a_periodic_axis_is_refused():
    b = SceneBuilder(2, DX, lo=(0.0, 0.0), hi=(0.2, 0.1), periodic=(True, False), case="periodic", t_end=0.1)
    b.fluid_box((0.0, 0.0), (0.2, 0.05))
    b.outlet((0.1, 0.05), (1.0, 0.0))
    with pytest.raises(InputError, match="periodic"):
        b.build()
