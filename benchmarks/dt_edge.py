# SPDX-License-Identifier: BSD-3-Clause
"""The time-step edge (issue 8, docs/stability.md): scale a dt preset's coefficients by s = 1, 1.25, 1.5, ...
until a run breaks (the solver's divergence check or a monitor, exit code 3); report the smallest breaking s
and the largest stable one, for both coefficients together, the acoustic one alone and the force one alone.

Usage: python3 benchmarks/dt_edge.py [--cases still-tank-2d dam-break-2d] [--backend omp] [--precision double]
    [--presets default paper] [--modes both acoustic force]
Prints a markdown table. The default preset must stay at most half of the edge (s_stable >= 2)."""

from __future__ import annotations

import argparse
import platform
import tempfile
import time

from sphcore import DivergedError, load_scene, run_scene
from sphcore.model.parameters import DT_PRESETS

MODES = ("both", "acoustic", "force")  # which coefficients are scaled
SCALES = (1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0)
#: Short but demanding windows: the still tank through its start-up, the dam break through the surge.
CASES = {
    "still-tank-2d": {"t_end": 1.0},
    "dam-break-2d": {"dx": 0.005, "t_end": 0.6},
    "hydraulic-jump": {"t_end": 1.0},
    "chute": {"t_end": 0.5},
    "plunging-jet": {"t_end": 1.0},
}


def breaks(case: str, overrides: dict, backend: str, precision: str) -> tuple[bool, str, int]:
    scene = load_scene(case, dict(CASES[case], output_interval=0.0, **overrides))
    with tempfile.TemporaryDirectory() as out:
        try:
            record = run_scene(scene, out, backend=backend, precision=precision, progress=False, checkpoints=False)
        except DivergedError as exc:
            d = exc.diagnosis
            return True, d.get("monitor") or d.get("field"), int(d["step"])
    return False, "", int(record["steps"])


def edge(case: str, preset: str, mode: str, backend: str, precision: str) -> dict:
    acoustic, force = DT_PRESETS[preset]
    stable, broke, why, steps_at_edge = None, None, "", 0
    for s in SCALES:
        overrides = {"dt_preset": preset}
        if mode in ("both", "acoustic"):
            overrides["dt_acoustic_coef"] = s * acoustic
        if mode in ("both", "force"):
            overrides["dt_force_coef"] = s * force
        bad, reason, steps = breaks(case, overrides, backend, precision)
        if bad:
            broke, why = s, reason
            break
        stable, steps_at_edge = s, steps
    return {"stable": stable, "broke": broke, "why": why, "steps": steps_at_edge}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=list(CASES))
    ap.add_argument("--backend", default="omp")
    ap.add_argument("--precision", default="double")
    ap.add_argument("--presets", nargs="+", default=list(DT_PRESETS), choices=list(DT_PRESETS))
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    args = ap.parse_args()
    print(f"time-step edge, {args.backend}/{args.precision}, {platform.node()}, {time.strftime('%Y-%m-%d')}")
    print(
        "| case | preset (acoustic, force) | scaled | largest stable s | breaks at s | broken by | steps at stable s |"
    )
    print("|---|---|---|---|---|---|---|")
    for case in args.cases:
        for preset in args.presets:
            for mode in args.modes:
                r = edge(case, preset, mode, args.backend, args.precision)
                broke = r["broke"] if r["broke"] is not None else f"> {SCALES[-1]}"
                print(
                    f"| {case} | {preset} {DT_PRESETS[preset]} | {mode} | {r['stable']} | {broke} | {r['why']} | "
                    f"{r['steps']} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
