# SPDX-License-Identifier: BSD-3-Clause
"""A run that ends once it is steady (sphcore.SteadyStop, Scene.steady; issue 28): the runner checks the window
that ends at every gauge sample and stops there with status ok, run.json saying when; a finished run's gauges
give the same time by the same test; bad stops are refused before anything runs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sphcore import InputError, SteadyStop, load_scene, run_scene


def test_the_window_test_and_the_first_settled_window():
    t = np.arange(0.0, 10.01, 0.5)
    q = np.where(t < 4.0, 50.0, 100.0 * (1 + 0.01 * np.sin(t)))  # within 1 % of 100 from t = 4 s on
    stop = SteadyStop(("q",), 100.0, tolerance=0.02, window_s=2.0)
    assert not stop.within(t, [q], 3.0) and not stop.within(t, [q], 5.0)  # the window (3.0, 5.0] holds t = 3.5
    assert stop.within(t, [q], 5.5)  # (3.5, 5.5]: from t = 4 s on
    assert stop.settled_at(t, [q]) == pytest.approx(5.5)
    assert stop.settled_at(t, [q, 0.5 * q]) is None  # every series must hold
    assert not stop.within(t[:3], [q[:3]], 1.0)  # the samples do not span the window yet


@pytest.mark.parametrize(
    "kw",
    [dict(columns=()), dict(target=0.0), dict(target=float("nan")), dict(tolerance=2.0), dict(window_s=-1.0)],
)
def test_bad_stops_are_refused(kw):
    args = dict(columns=("q",), target=1.0, tolerance=0.02, window_s=1.0) | kw
    with pytest.raises(InputError, match="steady stop"):
        SteadyStop(**args)


def test_a_still_tank_ends_once_its_level_is_steady(tmp_path):
    scene = load_scene("still-tank-2d", {"t_end": 2.0, "output_interval": 0.0})
    column = "level_surface_m"
    scene.steady = SteadyStop((column,), 0.5, tolerance=0.05, window_s=0.2)  # the tank's 0.5 m, within 2.5 cm
    record = run_scene(scene, tmp_path, progress=False, snapshots=False)
    assert record["status"] == "ok"
    settled = record["steady"]["settled_at_s"]
    assert settled is not None and 0.2 <= settled < 0.5 and record["t_end_s"] == pytest.approx(settled, abs=0.011)
    on_disk = json.loads((tmp_path / "run.json").read_text())["steady"]
    assert on_disk == {"columns": [column], "target": 0.5, "tolerance": 0.05, "window_s": 0.2, "settled_at_s": settled}
    g = np.genfromtxt(tmp_path / "gauges.csv", delimiter=",", names=True)
    assert scene.steady.settled_at(g["t_s"], [g[column]]) == pytest.approx(settled)  # the same test afterwards


def test_a_stop_on_a_column_the_scene_lacks_is_an_input_error(tmp_path):
    scene = load_scene("still-tank-2d", {"t_end": 0.05})
    scene.steady = SteadyStop(("q_nowhere",), 1.0)
    with pytest.raises(InputError, match="no column 'q_nowhere'"):
        run_scene(scene, tmp_path, progress=False, snapshots=False)
    with pytest.raises(InputError, match="sphcore.SteadyStop"):
        scene.steady = {"columns": ["q"]}
        scene.validate()
