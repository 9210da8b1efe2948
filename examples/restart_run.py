# SPDX-License-Identifier: BSD-3-Clause
"""Restart (docs/output.md): run channel-inflow (inflow, outflow and gauges active) to t = 0.3 s in one go,
and again to 0.15 s then resumed to 0.3 s from its checkpoint.h5, as `sphcore run ... --resume DIR` does; on the
CPU the two runs end bitwise equal (checked here on the particle fields and gauges.csv). About 10 s on one core.

    python examples/restart_run.py [out_dir]
    sphcore run channel-inflow --set t_end=0.15 --out runs/r && sphcore run --resume runs/r --set t_end=0.3
"""

from __future__ import annotations

import sys
from pathlib import Path

import h5py
import numpy as np

from sphcore import load_scene, resume_run, run_scene

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/restart_run")
    whole, split = out / "whole", out / "split"
    run_scene(load_scene("channel-inflow", {"t_end": 0.3}), whole, progress=False)
    run_scene(load_scene("channel-inflow", {"t_end": 0.15}), split, progress=False)
    record = resume_run(split, t_end=0.3, progress=False)
    print(f"resumed at {record['resumed_at']}, ended at t = {record['t_end_s']:.6g} s after {record['steps']} steps")
    with h5py.File(whole / "checkpoint.h5", "r") as a, h5py.File(split / "checkpoint.h5", "r") as b:
        same = all(np.array_equal(a["fields"][k][()], b["fields"][k][()]) for k in a["fields"])
    same_gauges = (whole / "gauges.csv").read_bytes() == (split / "gauges.csv").read_bytes()
    print(f"particle fields bitwise equal: {same}; gauges.csv byte for byte: {same_gauges}")
    sys.exit(0 if same and same_gauges else 1)
