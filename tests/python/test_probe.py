# SPDX-License-Identifier: BSD-3-Clause
"""`sphcore probe` (issue 28, item 4; apps/probe.py): gauges computed after a run from its snapshots read what the
same device gauges read during the run. A scene file adds one gauge of each kind to a coarse 2D dam break; the run
samples them at every snapshot; probing the finished run gives the same values at the same steps (to the gauges'
9 digits in gauges.csv), the envelopes are the extremes of those values, and bad input stops with a message."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

import sphcore

SCENE = """
import sphcore

def build(overrides):
    scene = sphcore.load_scene("dam-break-2d", dict({"dx": 0.00285, "t_end": 0.12, "output_interval": 0.02,
                                                      "gauge_interval": 0.02}, **overrides))
    a = 0.057
    scene.device_gauges = [
        sphcore.PointGauge("toe", (1.5 * a, 0.2 * a), dry=0.0),
        sphcore.WallPressureGauge("back", (0.0, 0.25 * a), normal=(1.0, 0.0)),
        sphcore.LevelGauge("column", (0.3 * a,)),
        sphcore.LevelLineGauge("surface", (0.1 * a,), (3.0 * a,), 5),
        sphcore.DischargeGauge("q", ((1.2 * a, 0.0), (1.2 * a, 2.0 * a)), (1.0, 0.0)),
        sphcore.ForceGauge("floor", (-0.01, -0.01), (0.5, 1e-9)),
    ]
    return scene
"""


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("probe")
    scene_file = tmp / "gauged_dam_break.py"
    scene_file.write_text(SCENE)
    out = tmp / "run"
    done = subprocess.run(
        [sys.executable, "-m", "sphcore", "run", str(scene_file), "--out", str(out), "--quiet"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return out


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_probe_reads_what_the_device_gauges_read_during_the_run(run_dir):
    result = sphcore.probe(run_dir, plots=False)
    during = {round(float(r["t_s"]), 9): r for r in rows(run_dir / "gauges.csv")}
    columns = result["columns"]
    assert {"vx_toe_m_s", "p_back_Pa", "level_column_m", "level_surface_4_m", "q_q_m2s", "fz_floor_N_m"} <= set(columns)
    matched = 0
    for t, values in zip(result["t_s"], result["values"]):
        row = during.get(round(float(t), 9))
        if row is None:
            continue
        matched += 1
        for c, v in zip(columns, values):
            ref = float(row[c])
            assert (np.isnan(v) and np.isnan(ref)) or abs(v - ref) <= 1e-7 * max(1.0, abs(ref)), (t, c, v, ref)
    assert matched == len(result["t_s"]) >= 6  # every snapshot has its gauge row
    # the dam break moves: the discharge and the toe's velocity are not all zero, the column falls
    q = result["values"][:, columns.index("q_q_m2s")]
    level = result["values"][:, columns.index("level_column_m")]
    assert np.nanmax(q) > 0 and level[-1] < level[0]
    env = {r["column"]: r for r in rows(result["out"] / "envelope.csv")}
    assert float(env["level_column_m"]["max"]) == pytest.approx(np.nanmax(level))
    assert float(env["level_column_m"]["t_min_s"]) == pytest.approx(result["t_s"][np.nanargmin(level)])


def test_probe_takes_gauges_from_a_file_and_writes_csv_and_plots(run_dir, tmp_path):
    gauges = [
        {"type": "level", "name": "mid", "point": [0.08]},
        {"type": "level_line", "name": "along", "start": [0.01], "end": [0.2], "n": 4},
        {"type": "point_line", "name": "u", "start": [0.01, 0.01], "end": [0.1, 0.01], "n": 3, "dry": 0.0},
    ]
    spec = tmp_path / "gauges.json"
    spec.write_text(json.dumps(gauges))
    out = tmp_path / "probed"
    done = subprocess.run(
        [sys.executable, "-m", "sphcore", "probe", str(run_dir), "--gauges", str(spec), "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "probe: 14 columns at" in done.stdout
    header = list(rows(out / "probe.csv")[0].keys())
    points = [f"{q}_u_{k}_{unit}" for k in range(3) for q, unit in (("vx", "m_s"), ("vz", "m_s"), ("p", "Pa"))]
    assert header == ["t_s", "step", "level_mid_m"] + [f"level_along_{k}_m" for k in range(4)] + points
    assert (out / "probe.png").is_file() and (out / "line_along.png").is_file()


@pytest.mark.parametrize(
    "gauges, message",
    [
        ('[{"type": "tide", "name": "x"}]', "type must be one of"),
        ('[{"type": "level", "name": "x"}]', "entry 0 (level)"),
        ('[{"type": "level", "name": "x", "point": [9.0]}]', "leaves the domain box"),
        ("{not json", "cannot read it as JSON"),
    ],
)
def test_bad_gauges_stop_with_a_message(run_dir, tmp_path, gauges, message):
    spec = tmp_path / "g.json"
    spec.write_text(gauges)
    done = subprocess.run(
        [sys.executable, "-m", "sphcore", "probe", str(run_dir), "--gauges", str(spec), "--no-plots"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr


def test_a_folder_without_snapshots_is_refused(tmp_path):
    (tmp_path / "run.json").write_text(json.dumps({"case": "dam-break-2d", "parameters": {"output_interval": 0}}))
    done = subprocess.run([sys.executable, "-m", "sphcore", "probe", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode == 2 and "saved no particle snapshots" in done.stderr
