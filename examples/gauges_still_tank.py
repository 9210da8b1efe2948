# SPDX-License-Identifier: BSD-3-Clause
"""Every device gauge (issue 12, docs/gauges.md) on a still tank, against the exact hydrostatic values.

still-tank-2d (1 m long, H = 0.5 m, dx = 2 cm) for 2 s with: a level gauge, a level line of 5 points, two
pressure/velocity points and the force on the left wall; prints the means over the last quarter of the run
(1.5-2 s) against H, rho0 g (H - z) and rho0 g H^2 / 2, and where the columns are (gauges.csv, gauges.h5).
About 10 s on one core.

    python examples/gauges_still_tank.py [out_dir] [t_end]
"""

from __future__ import annotations

import sys
from pathlib import Path

import h5py
import numpy as np

from sphcore import ForceGauge, LevelGauge, LevelLineGauge, PointGauge, load_scene, run_scene

RHO0, G = 1000.0, 9.81

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/gauges_still_tank")
    t_end = float(sys.argv[2]) if len(sys.argv) > 2 else 2.0
    scene = load_scene("still-tank-2d", {"t_end": t_end, "output_interval": 0.0})
    H = scene.depth_max
    x_wall = float(scene.walls[:, 0].min())
    scene.device_gauges = [
        LevelGauge("H", (0.5,)),
        LevelLineGauge("surface", (0.1,), (0.9,), 5),
        PointGauge("deep", (0.5, 0.1)),
        PointGauge("mid", (0.5, 0.25)),
        ForceGauge("left", (x_wall - 0.1, -0.1), (x_wall + 1e-9, 0.75)),  # the left wall's particles
    ]
    run_scene(scene, out, progress=False)
    rows = np.genfromtxt(out / "gauges.csv", delimiter=",", names=True)
    late = rows["t_s"] >= 0.75 * t_end
    mean = {k: float(rows[k][late].mean()) for k in rows.dtype.names}
    print(f"level           {mean['level_H_m']:.4f} m      exact {H:.4f} m (dx/2 = {scene.dx / 2:g} m)")
    for name, z in (("deep", 0.1), ("mid", 0.25)):
        exact = RHO0 * G * (H - z)
        print(
            f"p at z = {z:<5}   {mean[f'p_{name}_Pa']:8.1f} Pa   exact {exact:8.1f} Pa "
            f"({(mean[f'p_{name}_Pa'] / exact - 1) * 100:+.2f} %)"
        )
    exact = 0.5 * RHO0 * G * H**2
    print(
        f"wall force      {-mean['fx_left_N_m']:8.1f} N/m  exact {exact:8.1f} N/m "
        f"({(-mean['fx_left_N_m'] / exact - 1) * 100:+.2f} %)"
    )
    with h5py.File(out / "gauges.h5", "r") as f:
        profile = f["surface/level_m"][-1]
        print("surface profile at t_end:", np.round(profile, 4).tolist(), "at x =", f["surface/positions_m"][:, 0])
