# SPDX-License-Identifier: BSD-3-Clause
"""Issue 8, long still water: still-tank-3d for 2 s of simulated time (20 s is the H100's run,
docs/stability.md): the kinetic energy of the start-up decays, the energy never grows, nothing goes through a
wall, the volume holds, and the pressure profile stops drifting.

Measured (omp, double, 2 CPU cores, 39 s wall; the default body-centred start lattice, which starts a dx
taller than the still depth and spreads, docs/physics.md): mean kinetic energy 1.15 J over 0-0.25 s, 0.087 J over
1-1.5 s, 0.025 J over 1.5-2 s; energy growth 0; volume within -0.48 %/+0.30 %; closest approach 0.145 dx; probe
pressures between the windows 1-1.5 s and 1.5-2 s change by at most 3.1 % of rho0 g H (the shallowest probe: the
last of the start-up sloshing). From the cubic lattice: 0.63, 0.036, 0.010 J, -0.19 %/+0.14 %, 0.27 dx, 1.4 %."""

from __future__ import annotations

import numpy as np
import pytest

from sphcore import load_scene, run_scene

G = 9.81


@pytest.mark.validate
def test_still_tank_3d_two_seconds(tmp_path):
    scene = load_scene("still-tank-3d", {"t_end": 2.0, "output_interval": 0.0})
    record = run_scene(scene, tmp_path / "still", progress=False, snapshots=False, checkpoints=False)
    assert record["status"] == "ok" and record["particles_out"] == 0 and record["particles_lost"] == 0
    m = record["monitors"]
    assert m["energy_growth_max_over_scale"] == 0.0
    assert m["wall_distance_min_over_dx"] > 0.1  # on the fluid side of every wall (measured 0.145)
    assert abs(m["volume_change_min"]) < 0.0075 and abs(m["volume_change_max"]) < 0.0075  # -0.48 %, +0.30 %
    data = np.genfromtxt(tmp_path / "still" / "gauges.csv", delimiter=",", names=True)
    t, ke = data["t_s"], data["ke_J"]

    def mean(values, a, b):
        return values[(t >= a) & (t < b)].mean()

    assert mean(ke, 1.5, 2.0) < 0.05 * mean(ke, 0.0, 0.25)  # measured 0.022
    assert mean(ke, 1.5, 2.0) < 0.5 * mean(ke, 1.0, 1.5)  # still decaying at the end (measured 0.29)
    assert np.all(data["escaped_n"] == 0)
    scale = scene.params["rho0"] * G * scene.params["depth"]
    probes = [n for n in data.dtype.names if n.startswith("p_")]
    drift = [abs(mean(data[n], 1.5, 2.0) - mean(data[n], 1.0, 1.5)) / scale for n in probes]
    print(
        f"\nstill-tank-3d 2 s: kinetic energy {mean(ke, 0.0, 0.25):.3g} J (0-0.25 s), {mean(ke, 1.0, 1.5):.3g} J "
        f"(1-1.5 s), {mean(ke, 1.5, 2.0):.3g} J (1.5-2 s); volume {m['volume_change_min'] * 100:+.2f} / "
        f"{m['volume_change_max'] * 100:+.2f} %; closest approach {m['wall_distance_min_over_dx']:.3f} dx; probe "
        f"drift at most {max(drift) * 100:.1f} % of rho0 g H"
    )
    # measured 0.031 from the body-centred start lattice (the default since it settles at the right depth; it
    # starts a dx taller and spreads, docs/physics.md), 0.014 from the cubic one
    assert max(drift) < 0.04, dict(zip(probes, drift))
