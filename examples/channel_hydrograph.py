# SPDX-License-Identifier: BSD-3-Clause
"""channel-inflow (issue 11, docs/inflow.md) fed by a two-plateau hydrograph: Q = 0.025 m^2/s until t = 1 s,
a ramp to 0.0375 m^2/s by t = 1.1 s, then constant. Prints the discharge measured at the section x = 0.2 m
(particles crossing it, independent of the inlet) against the inlet's on each plateau, and the fluid balance.
About 35 s on one core at the default dx = 5 mm.

    python examples/channel_hydrograph.py [out_dir]
    sphcore run channel-inflow --set t_end=2.6 --set hydrograph=0:0.025,1.0:0.025,1.1:0.0375,3:0.0375
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from sphcore import load_scene, run_scene
from sphcore.cases.channel_inflow import measured_discharge

HYDROGRAPH = "0:0.025,1.0:0.025,1.1:0.0375,3:0.0375"

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/channel_hydrograph")
    scene = load_scene("channel-inflow", {"t_end": 2.6, "hydrograph": HYDROGRAPH})
    record = run_scene(scene, out)
    rows = np.genfromtxt(out / "gauges.csv", delimiter=",", names=True)
    gauges = {k: rows[k] for k in rows.dtype.names}
    for name, window in (("plateau 1", (0.6, 1.0)), ("plateau 2", (1.8, 2.6))):
        q, q0 = measured_discharge(scene, gauges, *window)
        print(f"{name} {window}: section Q = {q:.5g} m^2/s, inlet Q = {q0:.5g} m^2/s ({(q / q0 - 1) * 100:+.2f} %)")
    print(
        f"balance: {len(scene.fluid)} initial + {record['particles_in']} in - {record['particles_out']} out - "
        f"{record['particles_lost']} lost = "
        f"{record['n_fluid_final']} fluid particles at t = {record['t_end_s']:.4g} s"
    )
