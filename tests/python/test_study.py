# SPDX-License-Identifier: BSD-3-Clause
"""Issue 9, the study runner (sphcore.apps.study, `sphcore study`, docs/accuracy-cost.md), at toy size.

- Two resolutions by two options on Poiseuille (dx = L/5, L/10; h_over_dx = 1.5, 2; t_end = 0.12 s, past Morris'
  last comparison time 0.1125 s; the metric `profile`, the largest profile error over time against the Morris
  et al. series): the observed order is positive and stated in study.md. Measured (omp, double): p = 1.15 for
  h = 1.5 dx (0.1285 -> 0.0581), p = 1.03 for h = 2 dx (0.2057 -> 0.1010).
- Every study.csv row is complete: no empty cell except the error of an ok member.
- A member made to fail (a dx that does not divide the channel; a scene file that kills its own process) is
  reported with its reason and the other members finish; the study exits 0.
- Bad input (unknown factor, unknown or unfitting metric, a bad value) exits 2 and writes nothing.
- `--rescore` scores the finished members with another metric without running them.
(poiseuille-2d: kernel=cubic has no compiled laminar effect set, so h_over_dx is the second option.)
"""

from __future__ import annotations

import json
import math
import textwrap

import numpy as np
import pytest
from conftest import run_cli

from sphcore.apps import metrics, study

T_END = "0.12"


def csv_rows(path):
    return study.read_csv(path)


def assert_complete(rows: list[dict]) -> None:
    for r in rows:
        for col, cell in r.items():
            if col == "error" and r["status"] == "ok":
                assert cell == "", f"{r['member']}: an ok member has an error: {cell}"
            else:
                assert cell != "", f"{r['member']}: empty cell {col}"
        params = json.loads(r["parameters"])
        assert params["backend"] == r["backend"] and params["precision"] == r["precision"]


def test_plans_count_runs():
    f = {"dx": [1, 2, 3], "kernel": ["a", "b"], "h_over_dx": [1.3, 1.5, 2.0]}
    assert len(study.configurations(f, "grid")) == 3 * 2 * 3
    oat = study.configurations(f, "oat")
    assert len(oat) == 1 + 2 + 1 + 2
    assert oat[0] == {"dx": 1, "kernel": "a", "h_over_dx": 1.3}
    assert all(sum(c[k] != oat[0][k] for k in f) == 1 for c in oat[1:])
    assert "3 x 2 x 3 = 18 runs" in study.describe_plan(f, "grid")
    assert "1 + (3 - 1) + (2 - 1) + (3 - 1) = 6 runs" in study.describe_plan(f, "oat")


def test_convergence_study_cli(tmp_path):
    out = tmp_path / "st"
    res = run_cli(
        "study",
        "poiseuille-2d",
        "--grid",
        "dx=0.0002,0.0001",
        "h_over_dx=1.5,2.0",
        "--set",
        f"t_end={T_END}",
        "--out",
        str(out),
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    assert "2 x 2 = 4 runs" in res.stdout.splitlines()[0]  # the plan comes first
    rows = csv_rows(out / "study.csv")
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)
    assert_complete(rows)
    for r in rows:
        assert json.loads(r["parameters"])["dx"] == float(r["dx"])
        assert float(r["wall_time_s"]) > 0 and float(r["particle_steps_per_s"]) > 0
        assert int(r["force_passes"]) == 3 * int(r["steps"])
        assert int(r["peak_host_memory_bytes"]) > 10 * 2**20
        assert int(r["memory_peak_bytes"]) > 0
        assert (out / r["run_dir"] / "run.json").is_file()
    assert any(r["pareto"] == "yes" for r in rows)
    md = (out / "study.md").read_text()
    for h in ("1.5", "2"):
        group = [r for r in rows if float(r["h_over_dx"]) == float(h)]
        dx = np.array([float(r["dx"]) for r in group])
        e = np.array([float(r["metric"]) for r in group])
        p = np.polyfit(np.log(dx), np.log(e), 1)[0]
        assert p > 0.5, f"h_over_dx={h}: observed order {p:.2f}"  # first order measured (docstring)
        assert f"h_over_dx={h}: **p = {p:.2f}**" in md
        assert f"observed order {p:.2f} (h_over_dx={h}" in res.stdout
    assert (out / "error_vs_time.png").stat().st_size > 1000
    assert (out / "error_vs_dx.png").stat().st_size > 1000
    # another metric on the same runs, nothing run again
    res = run_cli("study", "--rescore", str(out), "--metric", "profile-final")
    assert res.returncode == 0, res.stderr
    again = csv_rows(out / "study_profile-final.csv")
    assert [r["member"] for r in again] == [r["member"] for r in rows]
    assert all(r["metric_name"] == "profile-final" and r["status"] == "ok" for r in again)
    assert_complete(again)
    final = [json.loads((out / r["run_dir"] / "run.json").read_text())["validation"]["final_error"] for r in rows]
    assert [float(r["metric"]) for r in again] == pytest.approx(final, rel=1e-8)


def test_failed_member_is_reported(tmp_path):
    """dx = 0.0003 m does not divide the 1 mm channel: the scene refuses it in its member; the rest runs."""
    out = tmp_path / "st"
    rows = study.run_study(
        "poiseuille-2d",
        {"dx": ["0.0002", "0.0003"], "h_over_dx": [1.5, 2.0]},
        mode="oat",
        out=out,
        overrides={"t_end": T_END},
        progress=False,
    )
    status = {r["member"]: r["status"] for r in rows}
    assert list(status.values()) == ["ok", "failed", "ok"], status
    bad = rows[1]
    assert bad["dx"] == 0.0003 and "must divide the channel width" in bad["error"]
    assert math.isnan(bad["metric"])
    csv = csv_rows(out / "study.csv")
    assert_complete(csv)
    assert csv[1]["metric"] == "nan" and csv[1]["error"]
    md = (out / "study.md").read_text()
    assert "Members that did not finish ok" in md and "01_dx=0.0003" in md
    assert "none: fewer than two dx values" in md  # the only other dx failed: no order to state


def test_crashed_member_and_user_metric(tmp_path):
    """A scene file whose member kills its own process (SIGKILL) is reported from the exit status; a user metric
    from a file is used by name."""
    scene = tmp_path / "crashy.py"
    scene.write_text(
        textwrap.dedent("""
        import os, signal
        from sphcore import load_scene

        def build(overrides):
            o = dict(overrides)
            if o.pop("crash") == "yes":
                os.kill(os.getpid(), signal.SIGKILL)
            return load_scene("poiseuille-2d", o)
        """)
    )
    metric = tmp_path / "mine.py"
    metric.write_text(
        textwrap.dedent("""
        import json

        def centre_speed_error(run_dir):
            v = json.loads((run_dir / "run.json").read_text())["validation"]
            return v["final_error"]
        """)
    )
    out = tmp_path / "st"
    res = run_cli(
        "study",
        str(scene),
        "--oat",
        "crash=no,yes",
        "--set",
        "dx=0.0002",
        "--set",
        "t_end=0.05",
        "--metric-file",
        f"{metric}:centre_speed_error",
        "--out",
        str(out),
    )
    assert res.returncode == 0, res.stderr
    rows = csv_rows(out / "study.csv")
    assert [r["status"] for r in rows] == ["ok", "failed"]
    assert rows[0]["metric_name"] == "centre_speed_error" and float(rows[0]["metric"]) > 0
    assert "SIGKILL" in rows[1]["error"]
    assert_complete(rows)


@pytest.mark.parametrize(
    "args, words",
    [
        (["--grid", "dxx=0.001,0.002"], "unknown factor dxx"),
        (["--grid", "dx=0.0002,0.0002"], "lists a value twice"),
        (["--grid", "kernel=wendland,spline"], "kernel='spline' is not valid"),
        (["--grid", "dx=0.0002", "--metric", "front"], "metric front applies to"),
        (["--grid", "dx=0.0002", "--metric", "nope"], "unknown metric"),
        (["--grid", "dx=0.0002", "--metric-file", "missing.py:f"], "does not exist"),
        (["--grid", "dx=0.0002", "--set", "dx=0.0001"], "both a factor and a fixed"),
        (["--grid", "precision=half"], "not one of float, double"),
    ],
)
def test_bad_study_input(tmp_path, args, words):
    out = tmp_path / "st"
    res = run_cli("study", "poiseuille-2d", *args, "--out", str(out))
    assert res.returncode == 2, res.stderr
    assert words in res.stderr and "Traceback" not in res.stderr
    assert not out.exists()


def test_lobovsky_metrics_on_the_reference(tmp_path):
    """A run folder whose gauges are the experiment itself scores 0 on the Lobovsky metrics."""
    from sphcore.model.validation import reference

    lv = reference("lobovsky2014_H300_water_levels_fig16.csv")
    pct = reference("lobovsky2014_H300_sensor2_percentiles_fig31_every10.csv")
    t = np.arange(0, 1.3, 0.0025)
    T = t * math.sqrt(9.81 / 0.3)
    rgh = 1000 * 9.81 * 0.3
    cols = {"t_s": t, "p_sensor2_Pa": np.interp(T, pct["t_nondim"], pct["p2_median_nondim"]) * rgh}
    for i, c in enumerate(metrics.LEVEL_COLUMNS):
        cols[f"level_H{i + 1}_m"] = np.interp(T, lv["t_nondim"], lv[c]) * 0.3
        # the device's fill-fraction levels: NaN while dry (the metric reads it as 0)
        cols[f"level_fill_H{i + 1}_m"] = np.where(cols[f"level_H{i + 1}_m"] > 0, cols[f"level_H{i + 1}_m"], np.nan)
    lines = [",".join(cols)] + [",".join(f"{cols[k][j]:.12g}" for k in cols) for j in range(len(t))]
    (tmp_path / "gauges.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "run.json").write_text(json.dumps({"status": "ok", "parameters": {"rho0": 1000.0}}))
    assert metrics.METRICS["lobovsky-p2"](tmp_path) < 1e-6
    assert metrics.METRICS["lobovsky-p2-band"](tmp_path) == 0.0
    assert metrics.METRICS["lobovsky-level"](tmp_path) < 0.02  # the experiment's own samples, re-interpolated
    assert metrics.METRICS["lobovsky-level-early"](tmp_path) < 0.02
    assert metrics.METRICS["lobovsky-level-fill"](tmp_path) < 0.02
    # H2's level doubled after the wave's return only: the early metric does not see it, the whole one does
    late = T > metrics.LEVELS_BEFORE_RETURN
    cols["level_H2_m"] = np.where(late, 2 * cols["level_H2_m"], cols["level_H2_m"])
    cols["p_sensor2_Pa"] = cols["p_sensor2_Pa"] * 2
    # the first impact on sensor 1 (above 5 % of rho g H): at t sqrt(g/H) = 2.4 exactly, then 10 % late
    T_hit = 2.4
    cols["p_sensor1_Pa"] = np.where(T >= T_hit - 1e-9, 0.3 * rgh, 0.0)
    lines = [",".join(cols)] + [",".join(f"{cols[k][j]:.12g}" for k in cols) for j in range(len(t))]
    (tmp_path / "gauges.csv").write_text("\n".join(lines) + "\n")
    assert metrics.METRICS["lobovsky-p2"](tmp_path) == pytest.approx(1.0, rel=1e-6)
    assert metrics.METRICS["lobovsky-level-early"](tmp_path) < 0.02
    assert metrics.METRICS["lobovsky-level"](tmp_path) > 0.1  # H2 doubled over T = 5.5 ... 7.4: 0.18
    assert metrics.METRICS["lobovsky-level-fill"](tmp_path) < 0.02  # its own columns were left alone
    assert metrics.METRICS["lobovsky-p2-band"](tmp_path) > 0.5
    # the sample at or after the hit: within one gauge interval (0.0025 s, 0.0143 in t sqrt(g/H)) of 2.4
    assert metrics.METRICS["lobovsky-impact"](tmp_path) < 0.0143 / 2.4
    cols["p_sensor1_Pa"] = np.where(T >= 1.1 * T_hit, 0.3 * rgh, 0.0)
    lines = [",".join(cols)] + [",".join(f"{cols[k][j]:.12g}" for k in cols) for j in range(len(t))]
    (tmp_path / "gauges.csv").write_text("\n".join(lines) + "\n")
    assert metrics.METRICS["lobovsky-impact"](tmp_path) == pytest.approx(0.1, abs=0.0143 / 2.4)
    cols["p_sensor1_Pa"] = np.zeros_like(T)
    lines = [",".join(cols)] + [",".join(f"{cols[k][j]:.12g}" for k in cols) for j in range(len(t))]
    (tmp_path / "gauges.csv").write_text("\n".join(lines) + "\n")
    assert metrics.METRICS["lobovsky-impact"](tmp_path) is None  # never hit: the study reports metric_failed


def test_still_water_and_jump_metrics_read_the_validation(tmp_path):
    """speed-p99 reads the still tank's largest 99th-percentile speed; belanger the jump's |y2/y1 over Bélanger's
    - 1|, whichever side it errs on; a run without them fails its metric (the study reports metric_failed)."""
    run = tmp_path / "run"
    run.mkdir()
    (run / "run.json").write_text(json.dumps({"validation": {"speed_p99_over_sqrt_gH": 0.0124}}))
    assert metrics.METRICS["speed-p99"](run) == pytest.approx(0.0124)
    (run / "run.json").write_text(json.dumps({"validation": {"belanger_error": -0.07}}))
    assert metrics.METRICS["belanger"](run) == pytest.approx(0.07)
    (run / "run.json").write_text(json.dumps({"validation": {"belanger_error": 0.03}}))
    assert metrics.METRICS["belanger"](run) == pytest.approx(0.03)
    assert metrics.DEFAULT_METRIC["hydraulic-jump"] == "belanger"
    (run / "run.json").write_text(json.dumps({"validation": {"note": "the toe is too near the inlet"}}))
    with pytest.raises(KeyError):
        metrics.METRICS["belanger"](run)
