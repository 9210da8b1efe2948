# SPDX-License-Identifier: BSD-3-Clause
"""The particles of a Nagore run near where its wall-penetration monitor stopped it (issue 28): every particle
within RADIUS of the stop point (read from the run's log line or given), in each of the last K snapshots, saved as
one npz (t, pos, vel, rho, pressure, id, kind per snapshot) for a look on another machine.

    python3 scripts/nagore_diag.py RUN_DIR OUT.npz [--point x y z] [--radius 3] [--last 8]
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import h5py
import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--point", type=float, nargs=3)
    ap.add_argument("--log", type=Path)
    ap.add_argument("--radius", type=float, default=3.0)
    ap.add_argument("--last", type=int, default=8)
    a = ap.parse_args()
    point = a.point
    if point is None and a.log and a.log.is_file():
        m = re.search(r"at \[([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+)\]", a.log.read_text())
        point = [float(m.group(i)) for i in (1, 2, 3)] if m else None
    if point is None:
        raise SystemExit("no stop point: give --point or --log")
    point = np.asarray(point)
    with h5py.File(a.run_dir / "particles.h5", "r") as f:
        names = sorted(f.keys())[-a.last :]
        out = {"point": point, "snapshots": np.array(names)}
        for k, name in enumerate(names):
            g = f[name]
            pos = g["pos"][...]
            near = np.linalg.norm(pos - point, axis=1) < a.radius
            out[f"t{k}"] = np.array(g.attrs.get("time_s", np.nan))
            for field in ("pos", "vel", "rho", "pressure", "id", "kind"):
                out[f"{field}{k}"] = g[field][...][near]
    record = json.loads((a.run_dir / "run.json").read_text())
    out["n_fluid0"] = np.array(record["n_fluid"])
    out["n_wall"] = np.array(record["n_wall"])
    np.savez_compressed(a.out, **out)
    print(f"{a.out}: {len(names)} snapshots near {point.tolist()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
