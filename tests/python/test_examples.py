# SPDX-License-Identifier: BSD-3-Clause
"""The short examples run as a user would run them and print what their docstrings promise (the longer ones,
channel_hydrograph.py, study_resolution.py and tutorial_chute.py, repeat what test_inflow.py, test_study.py and
test_gauges.py check)."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize(
    "script, args, expect",
    [
        ("inflow_3d_jet.py", [], "discharge gauge through the jet"),
        ("restart_run.py", [], "particle fields bitwise equal: True; gauges.csv byte for byte: True"),
        ("gauges_still_tank.py", ["0.4"], "wall force"),  # 0.4 s of the 2 s it runs by default (test_gauges: 2 s)
    ],
)
def test_example_runs(tmp_path, script, args, expect):
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / script), str(tmp_path / "out"), *args],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    assert expect in p.stdout, p.stdout


def test_the_ensemble_example_draws_its_band(tmp_path):
    """examples/ensemble_hydrograph.py with 2 of its 100 members (on a local Dask cluster): band.csv and band.png."""
    pytest.importorskip("distributed")
    out = tmp_path / "ens"
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / "ensemble_hydrograph.py"), "--members", "2", "--out", str(out)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    assert "2 of 2 members ok" in p.stdout, p.stdout
    assert (out / "band.png").stat().st_size > 1000
    rows = (out / "band.csv").read_text().splitlines()
    assert rows[0].startswith("t_s,level_section_m_mean") and len(rows) > 100


def test_the_front_plateau_example(tmp_path):
    """examples/front_plateau.py on a study of two coarse members: the fronts against Table 2 and the finest
    member, the experiments against each other (Martin & Moyce's Fig. 3 and Koshizuka & Oka against Table 2 under
    the same metric: 1.48 % and 4.00 %, data alone), and the figure."""
    from sphcore import run_study

    study = tmp_path / "db2d"
    run_study("dam-break-2d", {"dx": ["0.005715", "0.0028575"]}, overrides={"t_end": "0.16"}, out=study)
    figure = tmp_path / "plateau.png"
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / "front_plateau.py"), str(study), "--figure", str(figure)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    assert "dx = a/10: against Table 2" in p.stdout and "against the finest member 0.00 %" in p.stdout, p.stdout
    assert "Martin & Moyce 1952, Fig. 3 against Table 2: 1.48 %" in p.stdout, p.stdout
    assert "Koshizuka & Oka 1996 against Table 2: 4.00 %" in p.stdout, p.stdout
    assert figure.stat().st_size > 10_000
    # the same study as docs/data/accuracy-cost/ keeps it: benchmarks/study_table.py
    table = tmp_path / "table.csv"
    p = subprocess.run(
        [sys.executable, str(EXAMPLES.parent / "benchmarks" / "study_table.py"), str(study), "--csv", str(table)]
        + ["--metric", "front-unshifted", "--parameter", "t_end", "--card", "two cores"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    with open(table, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["dx"] for r in rows] == ["0.005715", "0.0028575"] and {r["card"] for r in rows} == {"two cores"}
    assert all(r["study"] == "db2d" and r["t_end"] == "0.16" and "parameters" not in r for r in rows)
    assert all(float(r["front-unshifted"]) > float(r["metric"]) > 0 for r in rows)  # the shift only helps


def test_the_pareto_front_of_the_3d_sweep():
    """benchmarks/accuracy_cost_3d.py's Pareto front: the members no other beats in both time and error."""
    sys.path.insert(0, str(EXAMPLES.parent / "benchmarks"))
    try:
        from accuracy_cost_3d import pareto
    finally:
        sys.path.pop(0)
    assert pareto([(1.0, 3.0), (2.0, 2.0), (3.0, 2.5), (4.0, 1.0), (2.0, 2.0)]) == [0, 1, 3, 4]
    assert pareto([(1.0, 1.0), (2.0, 2.0)]) == [0]
