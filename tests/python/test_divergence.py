# SPDX-License-Identifier: BSD-3-Clause
"""A run made to diverge (a fixed time step far above the acoustic limit) stops at once with exit code 3,
status "diverged" and a diagnosis naming the step, time, particle and field; what was written before stays
readable."""

from __future__ import annotations

import json

import h5py
from conftest import run_cli


def test_forced_divergence_is_diagnosed(tmp_path):
    out = tmp_path / "div"
    proc = run_cli(
        "run",
        "dam-break-2d",
        "--out",
        str(out),
        "--quiet",
        "--set",
        "dx=0.0057",
        "--set",
        "t_end=0.2",
        "--set",
        "dt_fixed=0.004",
        "--set",
        "output_interval=0.001",
        # the monitors would stop it first (test_monitors.py); here the solver's own check must
        "--set",
        "monitor_energy_growth=100",
        "--set",
        "monitor_volume_change=10",
        "--set",
        "monitor_wall_depth_over_dx=100",
    )
    assert proc.returncode == 3, proc.stderr
    assert "diverged" in proc.stderr and "Traceback" not in proc.stderr
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "diverged"
    d = record["diagnosis"]
    for key in ("step", "time_s", "particle_id", "position_m", "field", "value", "dt_criterion"):
        assert key in d
    assert d["dt_criterion"] == "fixed"
    assert d["field"] and isinstance(d["particle_id"], int)
    assert str(d["particle_id"]) in proc.stderr and d["field"] in proc.stderr
    assert record["t_end_s"] < 0.2
    # The snapshots written before the divergence are intact and readable.
    with h5py.File(out / "particles.h5", "r") as f:
        assert len(f.keys()) >= 1
        first = f[sorted(f.keys())[0]]
        assert first["pos"].shape[0] == record["n_fluid"] + record["n_wall"]
    assert (out / "particles.xdmf").read_text().count('<Grid Name="snapshot_') == len(
        h5py.File(out / "particles.h5", "r").keys()
    )
    assert (out / "gauges.csv").read_text().startswith("t_s,")
