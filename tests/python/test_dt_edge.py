# SPDX-License-Identifier: BSD-3-Clause
"""Issue 8, the time-step edge (docs/stability.md; benchmarks/dt_edge.py measures it): the default preset keeps
at least a factor 2 to the edge, and the paper preset sits where the docs say.

Measured (2 CPU cores, omp, double; both coefficients scaled by s): still-tank-2d (t = 1 s) stable to s = 3,
broken at s = 4 (energy growth) for the default preset; dam-break-2d (dx = 5 mm, t = 0.6 s) likewise 3 and 4.
The paper preset: still-tank-2d stable at s = 1, broken at 1.25; dam-break-2d broken at s = 1 already."""

from __future__ import annotations

import warnings

import pytest

from sphcore import DivergedError, load_scene, run_scene

CASES = {"still-tank-2d": {"t_end": 1.0}, "dam-break-2d": {"dx": 0.005, "t_end": 0.6}}


def run(tmp_path, case, **overrides):
    scene = load_scene(case, dict(CASES[case], output_interval=0.0, **overrides))
    return run_scene(scene, tmp_path / case, progress=False, checkpoints=False)


@pytest.mark.parametrize("case", sorted(CASES))
def test_default_preset_is_at_most_half_the_edge(tmp_path, case):
    """Twice the default step (acoustic 0.8, force 0.5) breaks no monitor."""
    record = run(tmp_path, case, dt_acoustic_coef=0.8, dt_force_coef=0.5)
    m = record["monitors"]
    assert record["status"] == "ok"
    assert m["energy_growth_max_over_scale"] < 0.05 and abs(m["volume_change_max"]) < 0.03
    assert record["dt"]["limited_by"].get("acoustic", 0) > 0


def test_paper_preset_breaks_the_energy_monitor_on_the_dam_break(tmp_path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = load_scene("dam-break-2d", dict(CASES["dam-break-2d"], output_interval=0.0, dt_preset="paper"))
    assert any("stability edge" in str(w.message) for w in caught)  # the user is told
    with pytest.raises(DivergedError) as info:
        run_scene(scene, tmp_path / "paper", progress=False, checkpoints=False)
    assert info.value.diagnosis["monitor"] == "energy growth"
