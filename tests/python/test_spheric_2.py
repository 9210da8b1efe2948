# SPDX-License-Identifier: BSD-3-Clause
"""The `spheric-2` case (issue 23; CONTRACT.md): SPHERIC Test 2's geometry as the issue gives it, walls every dx/2,
their normals into the water (given: estimated from the water at the start they point the wrong way on the box,
and a coarse run was stopped by the penetration monitor for a particle beside the box), and its device gauges.
At dx = 0.05 m (5,280 fluid particles) for CI; the performance runs are benchmarks/performance.py."""

from __future__ import annotations

import numpy as np
import pytest

from sphcore import load_scene, run_scene
from sphcore.cases.spheric_2 import BOX, TANK, WATER

DX = 0.05


@pytest.fixture(scope="module")
def scene():
    return load_scene("spheric-2", {"dx": DX, "t_end": 0.05, "output_interval": 0.0})


def test_geometry(scene):
    f = scene.fluid
    xa, xb, depth = WATER
    assert len(f) == int((xb - xa) / DX) * round(TANK[1] / DX) * round(depth / DX)
    assert f[:, 0].min() > xa and f[:, 0].max() < xb and f[:, 2].max() < depth
    assert scene.params["wall_dx_over_dx"] == 0.5
    (x0, y0, _), (x1, y1, z1) = BOX
    on_box = (scene.walls[:, 0] >= x0 - 1e-9) & (scene.walls[:, 0] <= x1 + 1e-9) & (scene.walls[:, 1] >= y0 - 1e-9)
    on_box &= (scene.walls[:, 1] <= y1 + 1e-9) & (scene.walls[:, 2] > 1e-9)
    assert on_box.sum() > 0 and scene.walls[on_box, 2].max() == pytest.approx(z1)


def test_wall_normals_point_into_the_water(scene):
    """The tank's inwards, the box's outwards: a step of dx along each normal leaves no wall particle inside the
    box or outside the tank."""
    p = scene.walls + DX * scene.wall_normals
    (x0, y0, z0), (x1, y1, z1) = BOX
    inside_box = (p[:, 0] > x0) & (p[:, 0] < x1) & (p[:, 1] > y0) & (p[:, 1] < y1) & (p[:, 2] < z1)
    outside_tank = np.any((p < 0) | (p > np.asarray(TANK)), axis=1)
    assert not inside_box.any() and not outside_tank.any()
    assert np.allclose(np.linalg.norm(scene.wall_normals, axis=1), 1.0)


def test_a_short_run_with_its_gauges(scene, tmp_path):
    record = run_scene(scene, tmp_path / "run", progress=False, checkpoints=False)
    assert record["status"] == "ok" and record["particles_lost"] == 0
    rows = np.genfromtxt(tmp_path / "run" / "gauges.csv", delimiter=",", names=True)
    names = rows.dtype.names
    assert all(f"p_P{k}_Pa" in names for k in range(1, 9)) and all(f"level_H{k}_m" in names for k in range(1, 5))
    assert rows["level_H4_m"][0] == pytest.approx(WATER[2], abs=DX / 2)  # in the water column at the start
    assert np.isnan(rows["level_H1_m"][0])  # dry at x = 0.496 m
    assert np.all(rows["p_P1_Pa"] == 0.0)  # the water has not reached the box by 0.05 s
