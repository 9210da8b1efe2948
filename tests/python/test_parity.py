# SPDX-License-Identifier: BSD-3-Clause
"""CPU vs GPU parity: the same case for 100 steps on OpenMP and on CUDA, the GPU in deterministic mode
(each cell ordered by id, so every neighbour sum runs in the same order as on the CPU), agree within a
tolerance set by the precision. Skipped where no GPU is visible.

Why these tolerances: with the same summation order, the two backends differ only in rounding (fused
multiply-adds on the GPU, the time-step reduction's order, library sqrt/pow), a few ulps per operation.
Over 100 steps of a free-surface flow that grows like the number of steps times the ulp, far below what
matters physically: we ask 1e-9 dx in double and 1e-3 dx in float for positions, and the same relative to
the velocity scale sqrt(2 g H) for velocities."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sphcore
from sphcore import load_scene, make_solver

HAVE_GPU = "cuda" in sphcore.build_info()["backends"] and bool(sphcore.build_info()["gpus"])
pytestmark = [pytest.mark.cuda, pytest.mark.skipif(not HAVE_GPU, reason="no CUDA backend or no visible GPU")]

TOLERANCE = {"double": 1e-9, "float": 1e-3}


def state_after(case: str, backend: str, precision: str, steps: int, overrides: dict):
    scene = load_scene(case, dict(overrides, deterministic=True))
    solver = make_solver(scene, backend, precision)
    solver.advance(1e30, steps)
    ids = solver.field("id", scene.dim)
    order = np.argsort(ids)
    return scene, solver, {k: solver.field(k, scene.dim)[order] for k in ("pos", "vel", "rho")}, ids[order]


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize(
    "case,overrides",
    [
        ("dam-break-2d", {"dx": 0.0028575}),
        # the wall band (physics/wall_band.hpp): its marking, delta-SPH without it and the filter's selection
        ("wedge-tank-2d", {"density_treatment": "delta"}),
        ("wedge-tank-2d", {"density_treatment": "hydrostatic"}),
    ],
)
def test_cpu_gpu_parity(case, overrides, precision):
    scene, cpu, a, ids_a = state_after(case, "omp", precision, 100, overrides)
    _, gpu, b, ids_b = state_after(case, "cuda", precision, 100, overrides)
    assert cpu.steps == gpu.steps == 100
    assert np.array_equal(ids_a, ids_b)
    tol = TOLERANCE[precision]
    dx = scene.dx
    v_scale = math.sqrt(2 * 9.81 * scene.depth_max)
    dpos = np.abs(a["pos"] - b["pos"]).max() / dx
    dvel = np.abs(a["vel"] - b["vel"]).max() / v_scale
    drho = np.abs(a["rho"] - b["rho"]).max() / scene.params["rho0"]
    print(
        f"{case} {precision}: max |dx|/dx = {dpos:.3g}, max |dv|/v = {dvel:.3g}, max |drho|/rho0 = {drho:.3g}, "
        f"t_cpu = {cpu.time:.9g}, t_gpu = {gpu.time:.9g}"
    )
    assert dpos < tol and dvel < tol and drho < tol
    assert abs(cpu.time - gpu.time) < tol * cpu.time


@pytest.mark.parametrize("precision", ["double", "float"])
def test_cpu_gpu_parity_3d(precision):
    """A 3D block in a box, through the solver directly (the built-in 3D cases come with a later issue)."""
    dx = 0.02
    g = np.mgrid[0:10, 0:5, 0:10].reshape(3, -1).T
    fluid = (g + 0.5) * dx
    ws = dx / 2
    walls = []
    for i in range(int(0.4 / ws) + 1):
        for j in range(int(0.1 / ws) + 1):
            walls.append((i * ws, j * ws, 0.0))
    walls = np.array(walls)
    config = {
        "dim": 3,
        "precision": precision,
        "backend": "omp",
        "lo": [-0.1, -0.1, -0.1],
        "hi": [0.5, 0.2, 0.4],
        "h": 1.5 * dx,
        "dx": dx,
        "c0": 20.0,
        "fluid_mass": 1000 * dx**3,
        "gravity": [0.0, 0.0, -9.81],
        "lj_d0": 5 * 9.81 * 0.2,
        "lj_r0": 0.5 * dx,
        "deterministic": True,
    }
    pos = np.concatenate([fluid, walls])
    kind = np.concatenate([np.zeros(len(fluid), np.uint8), np.ones(len(walls), np.uint8)])
    out = {}
    for backend in ("omp", "cuda"):
        s = sphcore._core.make_solver(dict(config, backend=backend))
        s.add_particles(pos, None, None, kind)
        s.advance(1e30, 100)
        order = np.argsort(s.field("id", 3))
        out[backend] = s.field("pos", 3)[order]
    d = np.abs(out["omp"] - out["cuda"]).max() / dx
    print(f"3D {precision}: max |dx|/dx = {d:.3g}")
    assert d < TOLERANCE[precision]


@pytest.mark.parametrize("precision", ["double", "float"])
def test_gauges_cpu_gpu_parity(precision):
    """Every kind of device gauge on both backends after 50 deterministic steps of the 2D dam break."""
    from sphcore import DischargeGauge, ForceGauge, LevelGauge, LevelLineGauge, PointGauge
    from sphcore.engine.gauge_set import GaugeSet

    rows = []
    for backend in ("omp", "cuda"):
        scene, solver, _, _ = state_after("dam-break-2d", backend, precision, 50, {"dx": 0.0028575})
        scene.device_gauges = [
            PointGauge("p", (0.1, 0.05)),
            LevelGauge("l", (0.2,)),
            LevelLineGauge("line", (0.05,), (0.5,), 4),
            DischargeGauge("q", [(0.3, 0.0), (0.3, 0.2)], (1.0, 0.0)),
            ForceGauge("floor", (-0.1, -0.1), (2.0, 1e-9)),
        ]
        gauges = GaugeSet(scene)
        gauges.attach(solver)
        rows.append(gauges.sample(solver))
    tol = 100 * TOLERANCE[precision]
    for key in rows[0]:
        a, b = rows[0][key], rows[1][key]
        assert (math.isnan(a) and math.isnan(b)) or abs(a - b) <= tol * max(1.0, abs(a)), (key, a, b)
