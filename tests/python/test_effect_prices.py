# SPDX-License-Identifier: BSD-3-Clause
"""benchmarks/effect_prices.py (issue 29, item 2): each variant's own effect set, filter and shifting, its price
against the first variant, a variant the scene refuses skipped with its reason, the rows appended to a CSV."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_effect_prices_in_turns(tmp_path, capsys, monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    sys.modules.pop("effect_prices", None)
    import effect_prices

    out = tmp_path / "prices.csv"
    args = ["--case", "still-tank-2d", "--set", "dx=0.1", "--at", "0.01", "--advance", "0.005", "--rounds", "2"]
    variants = ["baseline", "density_treatment=delta", "shifting=fickian", "c_rough=-1"]
    assert effect_prices.main(args + [x for v in variants for x in ("--variant", v)] + ["--csv", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "c_rough=-1: skipped (" in printed  # refused by the scene's validation, with its message
    with open(out) as f:
        rows = list(csv.DictReader(f))
    assert [r["variant"] for r in rows] == variants[:3]
    assert [r["effect_set"] for r in rows] == ["wendland-artificial-lj", "wendland-artificial-lj-delta"] + [
        "wendland-artificial-lj"
    ]
    assert rows[2]["shifting"] == "fickian" and rows[0]["shifting"] == "none"
    assert float(rows[0]["ratio"]) == 1.0 and all(float(r["wall_s_per_sim_s"]) > 0 for r in rows)
    assert all(float(r["steps_per_sim_s"]) > 0 and int(r["n_fluid"]) > 0 for r in rows)
    assert effect_prices.main(args + ["--variant", "c_rough=-1"]) == 2  # nothing could run: a clear exit
