# SPDX-License-Identifier: BSD-3-Clause
"""A 3D inlet and an outlet (docs/inflow.md): a circular jet (D = 4 cm, Q = 1 l/s) falls onto a floor and leaves
through an outlet plane; a discharge gauge through the free jet reads the inlet's Q, and the fluid balance holds
exactly (in - out - lost = fluid now). About 2 s on one core.

    python examples/inflow_3d_jet.py [out_dir]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from sphcore import SceneBuilder, run_scene

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/inflow_3d_jet")
    dx = 0.01
    b = SceneBuilder(
        3,
        dx,
        lo=(-0.04, -0.06, -0.04),
        hi=(0.24, 0.12, 0.12),
        case="jet-3d",
        t_end=0.4,
        gauge_interval=0.002,
        output_interval=0.05,
    )
    b.wall_plane((0.1, 0.03, 0.0), (0, 0, 1), (0.12, 0.22))  # the floor (0.22 m along x, 0.12 m along y)
    inlet = b.inlet((0.01, 0.03, 0.08), (1, 0, 0), discharge=1e-3, diameter=0.04)
    b.outlet((0.2, 0.0, 0.0), (1, 0, 0), name="end")
    b.discharge_gauge(
        "jet",
        [(0.04, -0.02, 0.03), (0.04, 0.08, 0.03), (0.04, 0.08, 0.11), (0.04, -0.02, 0.11)],
        direction=(1, 0, 0),
        thickness=0.02,
    )
    record = run_scene(b.build(), out, progress=False)
    rows = np.genfromtxt(out / "gauges.csv", delimiter=",", names=True)
    steady = rows["t_s"] >= 0.12
    q = float(rows["q_jet_m3s"][steady].mean())
    print(
        f"inlet: {len(inlet.layer_points())} particles per layer, area {inlet.area:.4g} m^2 "
        f"(pi D^2/4 = {np.pi * 0.02**2:.4g}), U = {inlet.velocity(0):.3f} m/s"
    )
    print(
        f"discharge gauge through the jet: {q * 1e3:.4f} l/s against {inlet.q(0) * 1e3:g} l/s "
        f"({(q / inlet.q(0) - 1) * 100:+.1f} %)"
    )
    print(
        f"balance: {record['particles_in']} in - {record['particles_out']} out - {record['particles_lost']} lost "
        f"= {record['n_fluid_final']} fluid particles"
    )
