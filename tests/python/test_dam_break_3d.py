# SPDX-License-Identifier: BSD-3-Clause
"""dam-break-3d (Lobovsky et al. 2014, H = 300 mm) at a coarse dx, to just after the first wall impact: the
sensor-1 pressure rises at the experiment's impact time t sqrt(g/H) = 2.4 within 10 %, the front passes the
level gauges in order, nothing is NaN and no fluid particle is beyond a wall."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphcore import run_scene
from sphcore.cases import dam_break_3d
from sphcore.model.parameters import resolve

G, H = 9.81, 0.3


@pytest.mark.validate
def test_first_impact_time(tmp_path):
    params = resolve(
        dam_break_3d.parameters("lobovsky"), {"dx": 0.025, "t_end": 0.5, "output_interval": 0.0}, "dam-break-3d"
    )
    scene = dam_break_3d.build(params)
    scene.validate()
    record = run_scene(scene, tmp_path, progress=False, snapshots=False)
    assert record["status"] == "ok"
    impact = record["validation"]["impact"]
    print(f"first impact at t sqrt(g/H) = {impact['t_nondim']} (experiment 2.4), error {impact['relative_error']}")
    assert impact["t_nondim"] is not None
    assert impact["relative_error"] < 0.10
    # Level gauges see the front in order H2 < H3 < H4.
    import csv

    with open(tmp_path / "gauges.csv") as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["t_s"]) for r in rows]) * math.sqrt(G / H)

    def arrival(col):
        wet = np.nonzero(np.array([float(r[col]) for r in rows]) > 0.01)[0]
        return t[wet[0]] if wet.size else np.inf

    a2, a3, a4 = arrival("level_H2_m"), arrival("level_H3_m"), arrival("level_H4_m")
    print(f"front at H2, H3, H4: t* = {a2:.3f}, {a3:.3f}, {a4:.3f} (experiment about 1.01, 1.66, 2.15)")
    assert a2 < a3 < a4 < impact["t_nondim"]
    assert abs(a4 - 2.15) / 2.15 < 0.10
    assert 0.9 * 1000 < record["density_min"] and record["density_max"] < 1.5 * 1000
    assert math.isfinite(record["volume_final_m3"])
    assert abs(record["volume_final_m3"] / record["volume_initial_m3"] - 1) < 0.03
    assert record["particles_out"] == 0 and record["particles_lost"] == 0  # nothing left the tank
