# SPDX-License-Identifier: BSD-3-Clause
"""The accuracy-cost tables' and figures' scripts (benchmarks/, docs/accuracy-cost.md, issue 29) on a small study."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.fixture(scope="module")
def scripts():
    """benchmarks/front_plateau.py and study_table.py as modules (their main() runs in this process)."""
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import front_plateau
        import study_table
    finally:
        sys.path.pop(0)
    return front_plateau, study_table


def test_the_front_plateau_table_and_figure(tmp_path, capsys, scripts):
    """benchmarks/front_plateau.py on a study of two coarse members: the fronts against Table 2 and the finest
    member, the experiments against each other (Martin & Moyce's Fig. 3 and Koshizuka & Oka against Table 2 under
    the same metric: 1.48 % and 4.00 %, data alone), and the figure; then study_table.py's CSV and figure of it."""
    from sphcore import run_study

    front_plateau, study_table = scripts
    study = tmp_path / "db2d"
    # a/10 and a/12, to t = 0.14 s (T = 2.59, past the metric's 2.5)
    run_study("dam-break-2d", {"dx": ["0.005715", "0.0047625"]}, overrides={"t_end": "0.14"}, out=study)
    capsys.readouterr()
    figure = tmp_path / "plateau.png"
    assert front_plateau.main([str(study), "--figure", str(figure)]) == 0
    out = capsys.readouterr().out
    assert "dx = a/10: against Table 2" in out and "dx = a/12" in out, out
    assert "against the finest member 0.00 %" in out, out
    assert "Martin & Moyce 1952, Fig. 3 against Table 2: 1.48 %" in out, out
    assert "Koshizuka & Oka 1996 against Table 2: 4.00 %" in out, out
    assert figure.stat().st_size > 10_000
    # the same study as docs/data/accuracy-cost/ keeps it
    table = tmp_path / "table.csv"
    args = [str(study), "--csv", str(table), "--metric", "front-unshifted", "--parameter", "t_end"]
    assert study_table.main(args + ["--card", "two cores", "--figure", str(tmp_path / "cost.png")]) == 0
    out = capsys.readouterr().out
    with open(table, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["dx"] for r in rows] == ["0.005715", "0.0047625"] and {r["card"] for r in rows} == {"two cores"}
    assert all(r["study"] == "db2d" and r["t_end"] == "0.14" and "parameters" not in r for r in rows)
    assert all(float(r["front-unshifted"]) > float(r["metric"]) > 0 for r in rows)  # the shift only helps
    assert "front: observed order" in out and "front-unshifted: observed order" in out, out
    assert (tmp_path / "cost.png").stat().st_size > 10_000


def test_the_pareto_front_and_the_observed_order(scripts):
    """study_table.py's rows for the study runner's Pareto front (the members no other beats in both time and error)
    and observed order (the spacing from a count per length with --x-inverse)."""
    from sphcore.apps.study import mark_pareto, observed_orders

    scored = scripts[1].scored
    points = [(1.0, 3.0), (2.0, 2.0), (3.0, 2.5), (4.0, 1.0), (2.0, 2.0)]
    rows = scored(
        [{"status": "ok", "member": str(i), "m": str(e), "wall_time_s": str(t)} for i, (t, e) in enumerate(points)], "m"
    )
    mark_pareto(rows)
    assert [i for i, r in enumerate(rows) if r["pareto"]] == [0, 1, 3, 4]
    rows = scored(
        [{"status": "ok", "m": "1.0", "wall_time_s": "1"}, {"status": "ok", "m": "2.0", "wall_time_s": "2"}], "m"
    )
    mark_pareto(rows)
    assert [r["pareto"] for r in rows] == [True, False]
    per_length = [
        {"status": "ok", "member": str(n), "m": str(e), "wall_time_s": "1", "n": str(n)}
        for n, e in ((1, 4.0), (2, 1.0), (4, 0.25))
    ]
    orders = observed_orders(scored(per_length, "m", "n", inverse=True), ["dx"])
    assert orders[0]["order"] == pytest.approx(2.0)  # error ~ (1 / n)^2
    assert observed_orders(scored(per_length[:1], "m", "n", inverse=True), ["dx"]) == []
    assert (
        scored(
            [{"status": "failed", "m": "", "wall_time_s": "nan"}, {"status": "ok", "m": "", "wall_time_s": "1"}], "m"
        )
        == []
    )
