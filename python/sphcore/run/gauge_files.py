# SPDX-License-Identifier: BSD-3-Clause
"""A run's gauge files: gauges.csv (every gauge, host and device, one row per sample) and gauges.h5 (the device
gauges' time series, and each level line's profiles)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from ..engine.gauge_set import GaugeSet
from ..model.gauges import LevelLineGauge
from ..support.atomic import atomic_h5, write_text


def write_gauges_csv(path: Path, rows: list[dict]) -> None:
    if not rows:
        return
    columns = list(rows[0].keys())
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(columns)
    for r in rows:
        w.writerow([f"{r[c]:.9g}" if isinstance(r[c], float) else r[c] for c in columns])
    write_text(path, buf.getvalue())


def write_gauges_h5(path, rows: list[dict], gauge_set: GaugeSet) -> None:
    """gauges.h5 (atomically): one dataset per device-gauge column and t_s, each a time series; for each level
    line also `<name>/level_m` (samples x n) and `<name>/positions_m` (its horizontal positions)."""
    if not rows:
        return
    with atomic_h5(path) as f:
        f.create_dataset("t_s", data=np.array([r["t_s"] for r in rows], dtype=float))
        for column in gauge_set.columns:
            f.create_dataset(column, data=np.array([r.get(column, np.nan) for r in rows], dtype=float))
        for g in gauge_set.gauges:
            if isinstance(g, LevelLineGauge):
                group = f.create_group(g.name)
                names = g.columns(gauge_set.scene)
                group.create_dataset("level_m", data=np.array([[r.get(c, np.nan) for c in names] for r in rows]))
                group.create_dataset("positions_m", data=g.points(gauge_set.scene))
