# SPDX-License-Identifier: BSD-3-Clause
"""The accuracy-cost tables' and figures' scripts (benchmarks/, docs/accuracy-cost.md, issue 29) on a small study."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def test_the_front_plateau_table_and_figure(tmp_path):
    """benchmarks/front_plateau.py on a study of two coarse members: the fronts against Table 2 and the finest
    member, the experiments against each other (Martin & Moyce's Fig. 3 and Koshizuka & Oka against Table 2 under
    the same metric: 1.48 % and 4.00 %, data alone), and the figure."""
    from sphcore import run_study

    study = tmp_path / "db2d"
    run_study("dam-break-2d", {"dx": ["0.005715", "0.0028575"]}, overrides={"t_end": "0.16"}, out=study)
    figure = tmp_path / "plateau.png"
    p = subprocess.run(
        [sys.executable, str(BENCHMARKS / "front_plateau.py"), str(study), "--figure", str(figure)],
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
        [sys.executable, str(BENCHMARKS / "study_table.py"), str(study), "--csv", str(table)]
        + ["--metric", "front-unshifted", "--parameter", "t_end", "--card", "two cores"]
        + ["--figure", str(tmp_path / "cost.png")],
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
    assert "front: observed order" in p.stdout and "front-unshifted: observed order" in p.stdout, p.stdout
    assert (tmp_path / "cost.png").stat().st_size > 10_000


def test_the_pareto_front_and_the_observed_order():
    """study_table.py's Pareto front (the members no other beats in both time and error) and observed order."""
    sys.path.insert(0, str(BENCHMARKS))
    try:
        from study_table import observed_order, pareto
    finally:
        sys.path.pop(0)
    assert pareto([(1.0, 3.0), (2.0, 2.0), (3.0, 2.5), (4.0, 1.0), (2.0, 2.0)]) == [0, 1, 3, 4]
    assert pareto([(1.0, 1.0), (2.0, 2.0)]) == [0]
    assert observed_order([1.0, 0.5, 0.25], [4.0, 1.0, 0.25]) == pytest.approx(2.0)  # error ~ dx^2
    assert observed_order([1.0], [1.0]) is None
