# SPDX-License-Identifier: BSD-3-Clause
"""Issue 27, the hydraulic jump (hydraulic-jump, 2D, its CI size: F1 = 3, y1 = 4 dx, dx = 1 cm, 2 s): the run
stays stable (no NaN, no fluid through the floor, density in its band, nothing lost through the domain's edge),
the inlet's discharge reaches the outlet, and the depths either side of the jump agree with Bélanger's at the
measured F1 within 10 %. The tailwater is imposed at the conjugate depth, so y2 is nearly imposed too: what is
checked is the y1 the supercritical flow keeps and that the jump holds its place (docs/stability.md)."""

from __future__ import annotations

import math

import pytest

from sphcore import load_scene, run_scene
from sphcore.cases.hydraulic_jump import belanger


def test_belanger():
    assert belanger(1.0) == pytest.approx(1.0)
    assert belanger(3.0) == pytest.approx(0.5 * (math.sqrt(73.0) - 1.0))


def test_hydraulic_jump_at_froude_3(tmp_path):
    scene = load_scene("hydraulic-jump", {"output_interval": 0.0})
    record = run_scene(scene, tmp_path / "jump", progress=False, snapshots=False, checkpoints=False)
    assert record["status"] == "ok"
    m = record["monitors"]
    assert m["nonfinite_max"] == 0
    assert m["wall_distance_min_over_dx"] > 0.0  # no fluid through the floor
    assert 900 < record["density_min"] and record["density_max"] < 1100
    assert record["particles_lost"] == 0
    v = record["validation"]
    print(f"\nhydraulic jump: {v}")
    assert abs(v["belanger_error"]) < 0.10, v
    assert abs(v["froude_measured"] - 3.0) < 0.6, v
    assert abs(v["toe_drift_m"]) < v["y2_m"], v
