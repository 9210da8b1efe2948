# SPDX-License-Identifier: BSD-3-Clause
"""The short examples run as a user would run them and print what their docstrings promise (the longer ones,
channel_hydrograph.py, study_resolution.py and tutorial_chute.py, repeat what test_inflow.py, test_study.py and
test_gauges.py check)."""

from __future__ import annotations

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
