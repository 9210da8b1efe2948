# SPDX-License-Identifier: BSD-3-Clause
"""Issue 26: the wall friction C_rough calibrated against Manning (`sphcore calibrate-friction`,
docs/friction.md). Manning's normal depth with the finite width solved exactly; the search converging on the
small 2D channel (friction-channel-2d, 400 particles) to an implied depth error under 5 % in a few members; a
member made to fail reported and the search stopped with a message; a target the frictionless wall cannot reach
said so; the calibrated value used by a scene through `friction_calibration`, with its provenance in run.json."""

from __future__ import annotations

import csv
import json
import math

import pytest

from sphcore import calibrate_friction, load_scene, run_scene
from sphcore.apps.calibrate import implied_depth_error
from sphcore.apps.cli import main
from sphcore.cases.friction_channel import manning_normal_depth, manning_velocity
from sphcore.model.errors import InputError


def test_manning_normal_depth_finite_width_and_wide():
    # the Nagore gallery (issue 26): 9 m wide, S0 = 1 %, 378 m^3/s, n = 0.016: 4.06 m with the finite width
    y = manning_normal_depth(378.0 / 9.0, 0.016, 0.01, width=9.0)
    assert y == pytest.approx(4.06, abs=0.005)
    b = 9.0
    assert 378.0 * 0.016 / math.sqrt(0.01) == pytest.approx((b * y) ** (5 / 3) / (b + 2 * y) ** (2 / 3), rel=1e-10)
    assert manning_velocity(y, 0.016, 0.01, width=9.0) * b * y == pytest.approx(378.0, rel=1e-10)
    wide = manning_normal_depth(1.0, 0.02, 0.001)
    assert wide == pytest.approx((0.02 * 1.0 / math.sqrt(0.001)) ** 0.6, rel=1e-12)
    assert manning_normal_depth(1.0, 0.02, 0.001, width=1e6) == pytest.approx(wide, rel=1e-5)  # wide limit
    with pytest.raises(InputError):
        manning_normal_depth(-1.0, 0.02, 0.001)


def test_the_3d_channel_has_side_walls_and_the_finite_width_depth(tmp_path):
    """friction-channel-3d: Manning's depth and velocity for the finite width, the bed and two side walls with
    their normals into the fluid, the channel gauges per unit bed area; its first member's objective (C_rough = 0)
    is positive (the frictionless walls do not hold Manning's flow back) and the search's first guess uses the
    hydraulic radius."""
    over = {"width": 1.0, "unit_discharge": 0.5, "dx": 0.1, "length_over_dx": 8, "t_end": 0.3}
    over["accel_window_start"] = 0.1
    scene = load_scene("friction-channel-3d", over)
    depth, b = scene.data["depth_m"], scene.data["width_m"]
    assert b == 1.0 and scene.data["normal_depth_m"] == pytest.approx(manning_normal_depth(0.5, 0.02, 0.001, 1.0))
    assert scene.data["manning_velocity_m_s"] == pytest.approx(manning_velocity(depth, 0.02, 0.001, 1.0))
    assert scene.fluid[:, 1].min() == pytest.approx(0.05) and scene.fluid[:, 1].max() == pytest.approx(b - 0.05)
    n = scene.wall_normals
    for y, normal in ((0.0, [0.0, 1.0, 0.0]), (b, [0.0, -1.0, 0.0])):
        side = (abs(scene.walls[:, 1] - y) < 1e-9) & (scene.walls[:, 2] > 0)
        assert side.sum() > 0 and (n[side] == normal).all() and scene.walls[side, 2].max() >= 1.5 * depth - 0.1
    assert (n[scene.walls[:, 2] == 0] == [0.0, 0.0, 1.0]).all()
    record = run_scene(scene, tmp_path / "run", progress=False, snapshots=False, checkpoints=False)
    assert record["status"] == "ok" and record["validation"]["accel_over_gS0"] > 0
    from sphcore.apps.calibrate import first_guess

    cond = {"dx": 0.1, "depth_m": depth, "width_m": b, "manning_velocity_m_s": 0.5, "lj_r0_over_dx": 0.5}
    wide = dict(cond, width_m=None)
    assert first_guess(dict(cond, slope=0.001)) == pytest.approx(
        first_guess(dict(wide, slope=0.001)) * b / (b + 2 * depth)
    )


def test_the_calibration_converges_and_a_scene_uses_it(tmp_path):
    out = tmp_path / "cal"
    result = calibrate_friction(0.02, 1.58, 0.001, out=out, max_members=8)
    assert result["converged"], result["message"]
    assert result["c_rough"] > 0
    assert len(result["members"]) <= 6
    assert abs(result["residual"]) <= 0.05
    assert abs(result["depth_error_implied"]) < 0.05
    assert abs(implied_depth_error(result["residual"])) < 0.02
    cond = result["conditions"]
    assert cond["effect_set"] == "wendland-artificial-lj_friction" and cond["dx"] == 0.1
    assert cond["wall_dx_over_dx"] == 0.1 and cond["h_over_dx"] == 1.5
    saved = json.loads((out / "calibration.json").read_text())
    assert saved["c_rough"] == result["c_rough"]
    with (out / "members.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(result["members"]) and float(rows[0]["c_rough"]) == 0.0
    assert (out / "objective.png").stat().st_size > 0
    # a scene takes it through friction_calibration, and run.json says where it came from
    scene = load_scene("friction-channel-2d", {"friction_calibration": str(out / "calibration.json"), "t_end": 0.05})
    assert scene.c_rough == result["c_rough"] and scene.wall_model == "lj_friction"
    record = run_scene(scene, tmp_path / "run", progress=False, snapshots=False, checkpoints=False)
    assert record["friction_calibration"]["c_rough"] == result["c_rough"]
    assert record["friction_calibration"]["conditions"]["manning_n"] == 0.02
    with pytest.warns(UserWarning, match="calibrated for other conditions"):
        load_scene("friction-channel-2d", {"friction_calibration": str(out / "calibration.json"), "dx": 0.05})
    with pytest.raises(InputError, match="give one"):
        load_scene("friction-channel-2d", {"friction_calibration": str(out / "calibration.json"), "c_rough": 0.5})


def test_a_failed_member_is_reported_and_the_search_stops(tmp_path, capsys):
    """A member killed by the time-out (0.01 s: before its run starts) fails; the search stops saying which,
    the calibration.json says so too, and the command exits 1 with the message."""
    rc = main(
        [
            "calibrate-friction",
            "--n",
            "0.02",
            "--q",
            "1.58",
            "--slope",
            "0.001",
            "--timeout",
            "0.01",
            "--out",
            str(tmp_path / "c"),
        ]
    )
    err = capsys.readouterr().out
    assert rc == 1
    assert "member 0 (C_rough = 0) failed" in err and "the search stops" in err
    saved = json.loads((tmp_path / "c" / "calibration.json").read_text())
    assert saved["c_rough"] is None and saved["members"][0]["status"] == "failed"


def test_a_target_the_walls_cannot_reach_is_said(tmp_path):
    """With the bed particles 0.5 dx apart the first row locks into their corrugation: even without friction
    the channel is rougher than n = 0.02, and the calibration says so after one member."""
    result = calibrate_friction(0.02, 1.58, 0.001, out=tmp_path / "c", overrides={"wall_dx_over_dx": 0.5})
    assert result["c_rough"] is None and len(result["members"]) == 1
    assert "no C_rough reaches n = 0.02" in result["message"]


def test_bad_input_is_refused_before_running(tmp_path, capsys):
    assert main(["calibrate-friction", "--n", "0.02", "--slope", "0.001"]) == 2
    assert "--q" in capsys.readouterr().err
    assert main(["calibrate-friction", "--n", "0.02", "--q", "1.58", "--slope", "0.001", "--set", "c_rough=1"]) == 2
    # Froude 1.5 and above grows roll waves in a wide periodic channel
    assert (
        main(["calibrate-friction", "--n", "0.01", "--q", "10", "--slope", "0.01", "--out", str(tmp_path / "x")]) == 2
    )
    assert "Froude" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
