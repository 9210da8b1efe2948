# SPDX-License-Identifier: BSD-3-Clause
"""The cost of the device gauges (issue 12, docs/gauges.md): the time of one Solver.sample_gauges() call per
kind of gauge, against the time of one step, on still-tank-3d refined to about N particles.

Usage: python3 benchmarks/gauge_cost.py [--backend omp|cuda] [--precision double|float] [--particles 1e5 1e6]
Prints a markdown table: per gauge set, ms per sample and the sample's cost as a fraction of one step."""

from __future__ import annotations

import argparse
import platform
import time

from sphcore import DischargeGauge, ForceGauge, LevelGauge, LevelLineGauge, PointGauge, load_scene, make_solver
from sphcore.engine.gauge_set import GaugeSet


def gauge_sets(scene) -> dict[str, list]:
    L, W, H = scene.params["tank_length"], scene.params["tank_width"], scene.params["depth"]
    xw = float(scene.walls[:, 0].min())
    return {
        "10 points": [PointGauge(f"p{k}", (0.1 * L + 0.08 * L * k, 0.5 * W, 0.5 * H)) for k in range(10)],
        "1 level": [LevelGauge("level", (0.5 * L, 0.5 * W))],
        "level line, 20 points": [LevelLineGauge("line", (0.05 * L, 0.5 * W), (0.95 * L, 0.5 * W), 20)],
        "1 discharge section": [
            DischargeGauge("q", [(0.5 * L, 0, 0), (0.5 * L, W, 0), (0.5 * L, W, H), (0.5 * L, 0, H)], (1, 0, 0))
        ],
        "1 wall force": [ForceGauge("wall", (xw - 0.1, -0.1, -0.1), (xw + 1e-9, W + 0.1, H + 0.1))],
    }


def time_call(f, repeat: int) -> float:
    f()  # warm-up
    t = time.perf_counter()
    for _ in range(repeat):
        f()
    return (time.perf_counter() - t) / repeat


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", default="omp")
    ap.add_argument("--precision", default="double")
    ap.add_argument("--particles", nargs="+", type=float, default=[1e5])
    args = ap.parse_args()
    print(f"device gauges, {args.backend}/{args.precision}, {platform.node()}, {time.strftime('%Y-%m-%d')}")
    print("| particles | gauges | probes | ms per sample | ms per step | sample / step |")
    print("|---|---|---|---|---|---|")
    for n_target in args.particles:
        base = load_scene("still-tank-3d", {})
        volume = base.params["tank_length"] * base.params["tank_width"] * base.params["depth"]
        dx = 0.1 / round(0.1 / (volume / n_target) ** (1 / 3))  # divides the tank's 0.4, 0.2 and 0.3 m
        scene = load_scene("still-tank-3d", {"dx": dx})
        solver = make_solver(scene, args.backend, args.precision)
        solver.advance(1e30, 3)
        t0, s0 = time.perf_counter(), solver.steps
        solver.advance(1e30, 10)
        step = (time.perf_counter() - t0) / (solver.steps - s0)
        n = solver.size
        for label, gauges in gauge_sets(scene).items():
            scene.device_gauges = gauges
            gs = GaugeSet(scene)
            gs.attach(solver)
            t = time_call(lambda gs=gs, solver=solver: gs.sample(solver), 10)
            print(
                f"| {n:.3g} | {label} | {len(gs.probes)} | {1e3 * t:.3f} | {1e3 * step:.2f} | {t / step:.3f} |",
                flush=True,
            )
        del solver


if __name__ == "__main__":
    main()
