# SPDX-License-Identifier: BSD-3-Clause
"""A user metric for `sphcore study --metric-file` (docs/accuracy-cost.md): a dam break's surge front against
the front of the finest member of the same study that has the same values of the other factors, instead of
against the experiment. It measures how far a run is from the converged numerical answer (self-convergence),
which the experiment cannot show once the model's own error dominates. Score a finished study with it:

    sphcore study --rescore studies/db --metric-file examples/front_vs_reference_run.py:front_vs_finest

Error: sqrt(mean(((x - x_ref) / x_ref)^2)) of the front position x(t) over the reference run's gauge samples with
t sqrt(n^2 g / a) in (0, 2.5] (Martin & Moyce's Table 2 range), the run interpolated to those times. The
finest member itself scores 0 (left out of log plots and of the observed order).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np


def _front(run_dir: Path) -> tuple[np.ndarray, np.ndarray, dict]:
    with open(run_dir / "gauges.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["t_s"]) for r in rows])
    x = np.array([float(r["front_x_m"]) for r in rows])
    return t, x, json.loads((run_dir / "run.json").read_text())["parameters"]


def finest_sibling(run_dir: Path) -> Path:
    """The ok member with the smallest dx among those whose other factors equal this run's (study.json)."""
    study_dir = run_dir.parent.parent  # <study>/runs/<member>
    meta = json.loads((study_dir / "study.json").read_text())
    rows = {r["member"]: r for r in meta["rows"]}
    me = rows[run_dir.name]
    others = [f for f in meta["factors"] if f != "dx"]
    same = [r for r in rows.values() if r["status"] == "ok" and all(r[f] == me[f] for f in others)]
    return study_dir / min(same, key=lambda r: float(r["dx"]))["run_dir"]


def front_vs_finest(run_dir: Path) -> float:
    run_dir = Path(run_dir)
    t_ref, x_ref, p = _front(finest_sibling(run_dir))
    t, x, _ = _front(run_dir)
    T = t_ref * math.sqrt(p["column_aspect"] * 9.81 / p["column_width"])
    keep = (T > 0) & (T <= 2.5) & (t_ref <= t[-1])
    x_run = np.interp(t_ref[keep], t, x)
    return float(np.sqrt(np.mean(((x_run - x_ref[keep]) / x_ref[keep]) ** 2)))


front_vs_finest.metric_name = "front-vs-finest"
