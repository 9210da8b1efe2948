# SPDX-License-Identifier: BSD-3-Clause
"""Issue 11, first part (2D): inlets with a constant discharge or a piecewise-linear hydrograph, outflow where
particles leave the domain box, the fluid balance in particle counts, bitwise restart with inflow active, and bad
inlets refused.

The discharge is measured independently of the insertion code, at the section x = 0.2 m of channel-inflow: the
gauge section_n counts the fluid particles beyond the section plus those that have left the domain (they all
leave beyond it), so Q = d(section_n)/dt dx^2. Measured (dx = 5 mm, OMP_NUM_THREADS=1, this commit):
steady Q = 0.025 m^2/s over [0.6, 1.6] s: +0.7 %; hydrograph 0.025 -> 0.0375 m^2/s (ramp 1.0-1.1 s), plateau 1
over [0.6, 1.0] s: -1.0 %, plateau 2 over [1.6, 2.2] s: -1.9 % (close to the 2 % bound: the channel is still
filling to the deeper flow of the larger Q; over [1.8, 2.2] s it is -1.0 %). Runtime about 35 s on one core."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from sphcore import load_scene, resume_run, run_scene
from sphcore.cases.channel_inflow import measured_discharge


def run(out, **params):
    params.setdefault("output_interval", 0.0)
    scene = load_scene("channel-inflow", params)
    record = run_scene(scene, out, progress=False)
    rows = np.genfromtxt(Path(out) / "gauges.csv", delimiter=",", names=True)
    gauges = {k: rows[k] for k in rows.dtype.names}
    return scene, record, gauges


def assert_balance(record, gauges, n0):
    assert record["n_fluid_final"] == n0 + record["particles_in"] - record["particles_out"] - record["particles_lost"]
    assert record["particles_in"] > 0 and record["particles_out"] > 0
    # the water leaves through the outlet plane at the channel's end, not through the domain box
    assert record["particles_lost"] <= 0.01 * record["particles_out"]
    # every gauge row: in_n, out_n and lost_n are cumulative and the runner asserted the balance at each sample
    for key in ("in_n", "out_n", "lost_n"):
        assert np.all(np.diff(gauges[key]) >= 0)
    assert gauges["in_n"][-1] == record["particles_in"] and gauges["out_n"][-1] == record["particles_out"]
    assert gauges["lost_n"][-1] == record["particles_lost"]


def test_steady_inflow_delivers_q(channel_inflow_run):
    scene, record, gauges, _ = channel_inflow_run
    assert record["status"] == "ok"
    q, q0 = measured_discharge(scene, gauges, 0.6, 1.6)
    assert q0 == pytest.approx(0.025, rel=1e-12)
    assert abs(q / q0 - 1) < 0.02, f"section Q {q:.5g} vs inlet {q0:.5g} m^2/s ({(q / q0 - 1) * 100:+.2f} %)"
    assert record["validation"]["Q_error"] == pytest.approx(q / q0 - 1)
    # the inlet inserted exactly Q t / (width dx) layers of width/dx particles
    n_layers = int(np.floor(0.025 * record["t_end_s"] / (0.05 * 0.005) + 1e-9))
    assert record["particles_in"] == 10 * n_layers
    assert_balance(record, gauges, len(scene.fluid))


@pytest.mark.validate
def test_hydrograph_two_plateaus(tmp_path):
    scene, record, gauges = run(tmp_path / "hydro", t_end=2.6, hydrograph="0:0.025,1.0:0.025,1.1:0.0375,3:0.0375")
    assert record["status"] == "ok"
    q1, t1 = measured_discharge(scene, gauges, 0.6, 1.0)
    q2, t2 = measured_discharge(scene, gauges, 1.8, 2.6)
    assert t1 == pytest.approx(0.025, rel=1e-3) and t2 == pytest.approx(0.0375, rel=1e-3)
    msg = (
        f"plateau 1: {q1:.5g} vs {t1:.5g} ({(q1 / t1 - 1) * 100:+.2f} %), plateau 2: {q2:.5g} vs {t2:.5g} "
        f"({(q2 / t2 - 1) * 100:+.2f} %)"
    )
    print("\nhydrograph " + msg)
    assert abs(q1 / t1 - 1) < 0.02 and abs(q2 / t2 - 1) < 0.02, msg
    assert_balance(record, gauges, len(scene.fluid))


def fields(out):
    with h5py.File(out / "checkpoint.h5", "r") as f:
        data = {k: v[()] for k, v in f["fields"].items()}
        data["counters"] = f.attrs["counters"]
        data["loop_inflow"] = json.loads(f.attrs["loop"])["inflow"]
    return data


@pytest.mark.parametrize(
    "inlet",
    [
        {},
        {"inlet_height": 0.0, "initial_depth": 0.05, "buffer_over_dx": 4.0},
        {"inlet_height": 0.0, "initial_depth": 0.05, "buffer_over_dx": 4.0, "tailwater_level": 0.05},
    ],
    ids=["spout", "submerged-buffer", "tailgate"],
)
def test_restart_with_inflow_is_bitwise(tmp_path, inlet):
    a, b = tmp_path / "a", tmp_path / "b"
    base = dict(inlet, output_interval=0.05, dx=0.005)
    run_scene(load_scene("channel-inflow", dict(base, t_end=0.3)), a, progress=False)
    run_scene(load_scene("channel-inflow", dict(base, t_end=0.15)), b, progress=False)
    rb = resume_run(b, t_end=0.3, progress=False)
    ra = json.loads((a / "run.json").read_text())
    fa, fb = fields(a), fields(b)
    assert fa.keys() == fb.keys()
    for k in fa:
        if k == "loop_inflow":
            assert fa[k] == fb[k]
        else:
            assert np.array_equal(fa[k], fb[k]), f"checkpoint field {k} differs"
    assert (a / "gauges.csv").read_bytes() == (b / "gauges.csv").read_bytes()
    for key in (
        "steps",
        "t_end_s",
        "particles_in",
        "particles_out",
        "particles_lost",
        "n_fluid_final",
        "volume_final_m3",
    ):
        assert ra[key] == rb[key], key
    assert ra["particles_in"] > 150 and ra["particles_out"] > 0
    # the open system's energy budget goes on where it stopped (its terms are in the checkpoint)
    for key in ("energy_in_J", "energy_fed_J", "energy_removed_J", "energy_min_J", "energy_growth_max_J"):
        assert ra["monitors"][key] == rb["monitors"][key], key
    assert ra["monitors"]["energy_budget_checked"] and ra["monitors"]["energy_in_J"] > 0
    assert ra["monitors"]["energy_removed_J"] > 0
    with h5py.File(a / "particles.h5", "r") as f, h5py.File(b / "particles.h5", "r") as g:
        assert sorted(f) == sorted(g) and len(f) >= 6
        last = f[sorted(f)[-1]]
        assert last.attrs["particles_in"] == ra["particles_in"] and last.attrs["particles_out"] == ra["particles_out"]
        assert dict(last.attrs) == dict(g[sorted(g)[-1]].attrs)
        for s in f:
            for k in f[s]:
                assert np.array_equal(f[s][k][()], g[s][k][()]), (s, k)


@pytest.mark.parametrize(
    "setting, words", [("inlet_x_over_dx=-10", "outside the domain box"), ("inlet_x_over_dx=0", "overlaps a wall")]
)
def test_bad_inlet_is_a_clear_error(tmp_path, setting, words):
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphcore",
            "run",
            "channel-inflow",
            "--set",
            setting,
            "--set",
            "t_end=0.01",
            "--out",
            str(tmp_path / "bad"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2, p.stderr
    assert words in p.stderr and "inlet" in p.stderr, p.stderr
    assert "Traceback" not in p.stderr


SUBMERGED = {"inlet_height": 0.0, "initial_depth": 0.05, "output_interval": 0.0}


def test_submerged_inlet_needs_its_buffer_zone(tmp_path):
    """An inlet at the bottom of the channel, facing water under pressure: without a buffer zone its newest
    layers are pushed back onto each other and the run diverges within 0.5 s; with one 4 dx long (moved at U) the
    same 0.5 s run ends well (what it delivers over 3 s: the validate test below)."""
    from sphcore import DivergedError

    with pytest.raises(DivergedError):
        run_scene(load_scene("channel-inflow", dict(SUBMERGED, t_end=0.5)), tmp_path / "free", progress=False)
    _, record, _ = run(tmp_path / "buffered", **dict(SUBMERGED, t_end=0.5, buffer_over_dx=4.0))
    assert record["status"] == "ok" and record["particles_in"] > 0


@pytest.mark.validate
def test_submerged_inlet_with_its_buffer_zone_delivers_q(tmp_path):
    """With the buffer zone the submerged inlet delivers Q: the section count over the steady window [1.2, 3.0] s
    within 2 % (measured +1.43 %, the device gauge +0.21 %)."""
    scene, record, gauges = run(tmp_path / "buffered", **dict(SUBMERGED, t_end=3.0, buffer_over_dx=4.0))
    assert record["status"] == "ok"
    q, q0 = measured_discharge(scene, gauges, 1.2, 3.0)
    print(
        f"\nsubmerged inlet: section Q {(q / q0 - 1) * 100:+.2f} %, device gauge "
        f"{(gauges['q_section_m2s'][gauges['t_s'] >= 1.2].mean() / q0 - 1) * 100:+.2f} %"
    )
    assert abs(q / q0 - 1) < 0.02, f"section Q {q:.5g} vs inlet {q0:.5g} m^2/s ({(q / q0 - 1) * 100:+.2f} %)"
    steady = gauges["t_s"] >= 1.2
    assert abs(gauges["q_section_m2s"][steady].mean() / q0 - 1) < 0.02


def test_hydrograph_from_a_csv_file(tmp_path):
    from sphcore import InputError, parse_hydrograph

    f = tmp_path / "q.csv"
    f.write_text("t_s,Q_m2s\n# a two-plateau hydrograph\n0,0.025\n1.0,0.025\n1.1,0.0375\n")
    assert parse_hydrograph(str(f)) == [(0.0, 0.025), (1.0, 0.025), (1.1, 0.0375)]
    assert parse_hydrograph("0:0.025,1.0:0.025,1.1:0.0375") == parse_hydrograph(str(f))
    bad = tmp_path / "bad.csv"
    bad.write_text("0,0.02\n1,oops\n")
    with pytest.raises(InputError, match="line 2"):
        parse_hydrograph(str(bad))
    with pytest.raises(InputError, match="does not exist"):
        parse_hydrograph(str(tmp_path / "missing.csv"))
    backwards = tmp_path / "back.csv"
    backwards.write_text("1,0.02\n0,0.02\n")
    with pytest.raises(InputError, match="strictly increasing"):
        parse_hydrograph(str(backwards))


def test_discharge_gauge_agrees_with_the_inflow(channel_inflow_run):
    """channel-inflow's device discharge gauge q_section_m2s over the steady window against the inlet's Q (the
    run test_steady_inflow_delivers_q reads; docs/gauges.md)."""
    scene, record, g, _ = channel_inflow_run
    assert record["status"] == "ok"
    steady = g["t_s"] >= scene.params["steady_from"]
    q = g["q_section_m2s"][steady].mean()
    q0 = scene.inlets[0].q(0.0)
    assert abs(q / q0 - 1) < 0.02, f"discharge gauge {q:.5g} vs inlet {q0:.5g} m^2/s ({(q / q0 - 1) * 100:+.2f} %)"
    depth = g["level_section_m"][steady].mean()
    assert 0.3 * scene.params["inflow_depth"] < depth < 2 * scene.params["inflow_depth"]
