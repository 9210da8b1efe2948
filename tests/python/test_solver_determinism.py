# SPDX-License-Identifier: BSD-3-Clause
"""Two identical CPU runs are bitwise identical (positions, velocities, densities sorted by id), with the
default binning and with deterministic=True (cells ordered by id)."""

from __future__ import annotations

import numpy as np
import pytest

from sphcore import load_scene, make_solver

DX = 0.05715 / 20
STEPS = 50


def run_steps(deterministic: bool, precision: str = "double"):
    scene = load_scene("dam-break-2d", {"dx": DX, "deterministic": deterministic})
    solver = make_solver(scene, "omp", precision)
    assert solver.advance(1.0, STEPS) == STEPS
    assert solver.steps == STEPS and solver.divergence() is None
    ids = solver.field("id", 2)
    order = np.argsort(ids)
    return {
        "time": solver.time,
        "id": ids[order],
        "pos": solver.field("pos", 2)[order],
        "vel": solver.field("vel", 2)[order],
        "rho": solver.field("rho", 2)[order],
        "n": len(scene.fluid) + len(scene.walls),
    }


def assert_bitwise_equal(a, b):
    assert a["time"] == b["time"]
    np.testing.assert_array_equal(a["id"], b["id"])
    for name in ("pos", "vel", "rho"):
        assert a[name].tobytes() == b[name].tobytes(), f"{name} differs between identical runs"


@pytest.mark.parametrize("deterministic", [False, True], ids=["default", "deterministic"])
@pytest.mark.parametrize("precision", ["double", "float"])
def test_identical_runs_are_bitwise_identical(deterministic, precision):
    a = run_steps(deterministic, precision)
    b = run_steps(deterministic, precision)
    assert len(a["id"]) == a["n"]
    np.testing.assert_array_equal(a["id"], np.arange(a["n"]))
    assert np.all(np.isfinite(a["pos"]))
    assert np.abs(a["vel"]).max() > 0  # something moved in 50 steps
    assert_bitwise_equal(a, b)


def test_deterministic_mode_matches_itself_and_moves_like_default():
    det = run_steps(True)
    plain = run_steps(False)
    # the binning order may change rounding but not the physics over 50 steps
    assert det["time"] == pytest.approx(plain["time"], rel=1e-9)
    np.testing.assert_allclose(det["pos"], plain["pos"], rtol=0, atol=1e-9)


SCRIPT = """
import hashlib, numpy as np
from sphcore import load_scene
from sphcore import make_solver
scene = load_scene("dam-break-2d", {"dx": %r, "deterministic": True})
solver = make_solver(scene, "omp", "double")
solver.advance(1.0, %d)
order = np.argsort(solver.field("id", 2))
h = hashlib.sha256()
for name in ("pos", "vel", "rho"):
    h.update(solver.field(name, 2)[order].tobytes())
print(h.hexdigest(), repr(solver.time))
"""


def test_deterministic_mode_independent_of_thread_count():
    import os
    import subprocess
    import sys

    digests = []
    for threads in ("1", "2"):
        env = dict(os.environ, OMP_NUM_THREADS=threads)
        p = subprocess.run(
            [sys.executable, "-c", SCRIPT % (DX, STEPS)], capture_output=True, text=True, env=env, timeout=120
        )
        assert p.returncode == 0, p.stderr
        digests.append(p.stdout.strip())
    assert digests[0] == digests[1], f"1 thread: {digests[0]}, 2 threads: {digests[1]}"
    assert len(digests[0].split()[0]) == 64


@pytest.mark.parametrize(
    "case,over,dim",
    [
        ("dam-break-2d", {"dx": DX, "shifting": "fickian", "cells_per_support": 3}, 2),
        ("friction-channel-2d", {}, 2),  # periodic along the flow
    ],
    ids=["dam-break-2d-shifting", "friction-channel-2d-periodic"],
)
def test_rows_clipped_to_the_support_keep_every_bit(case, over, dim):
    """The grid skips the rows of cells beyond the support plus the farthest any particle moved since the
    binning (GridView::clip): the runs equal those that visit the whole block of cells, to the bit, through the
    stages and the particle shifting that move particles away from the binning's cells."""
    states = []
    for clip in (True, False):
        scene = load_scene(case, dict(over, clip_rows=clip, deterministic=True, output_interval=0.0))
        solver = make_solver(scene, "omp", "double")
        assert solver.advance(1e9, 30) == 30 and solver.divergence() is None
        ids = solver.field("id", dim)
        order = np.argsort(ids)
        states.append({name: solver.field(name, dim)[order] for name in ("pos", "vel", "rho")})
        assert np.abs(states[-1]["vel"]).max() > 0
    for name in ("pos", "vel", "rho"):
        assert states[0][name].tobytes() == states[1][name].tobytes(), f"{name} differs with the rows clipped"
