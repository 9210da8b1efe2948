# SPDX-License-Identifier: BSD-3-Clause
"""The baseline that refactors keep (tests/data/golden/): for each built-in case a short OpenMP run in double
precision and deterministic mode, 50 steps at a coarse dx (inlets inserting as the runner inserts them), and the
same for every effect a scene can switch on (VARIANTS), with a SHA-256 of its final state: ids, kinds, positions, velocities, densities (alpha where the case has it) in id
order as little-endian float64, with the clock and the step count. test_golden.py compares; a change that
alters results on purpose regenerates the files and says why in its commit:

    python3 tests/python/golden_states.py --write        # all cases
    python3 tests/python/golden_states.py                # compare only, print what differs
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

GOLDEN_DIR = Path(__file__).resolve().parents[1] / "data" / "golden"
STEPS = 50

#: The coarse settings of each built-in case (its defaults otherwise): a few thousand particles at most.
CASES: dict[str, dict] = {
    "dam-break-2d": {"dx": 0.05715 / 10},
    "dam-break-2d-ko": {"dx": 0.146 / 10},
    "dam-break-3d": {"dx": 0.03},
    "still-tank-2d": {"dx": 0.05},
    "still-tank-3d": {"dx": 0.05},
    "wedge-tank-2d": {"dx": 0.05},
    "poiseuille-2d": {},
    "couette-2d": {},
    "channel-inflow": {"dx": 0.01},
    "spheric-2": {"dx": 0.1},
    "friction-channel-2d": {"c_rough": 0.001},
    "friction-channel-3d": {"c_rough": 0.001, "width": 1.0, "unit_discharge": 0.5, "length_over_dx": 8},
    "hydraulic-jump": {},
    "chute": {},
    "plunging-jet": {},
}
#: Effect variants (name -> (case, settings)): every effect a scene can switch on, so a refactor of a term keeps
#: its bits too.
VARIANTS: dict[str, tuple[str, dict]] = {
    "dam-break-2d+cubic": ("dam-break-2d", {"dx": 0.05715 / 10, "kernel": "cubic"}),
    "dam-break-2d+vorticity": ("dam-break-2d", {"dx": 0.05715 / 10, "viscosity": "vorticity"}),
    "dam-break-2d+friction": ("dam-break-2d", {"dx": 0.05715 / 10, "c_rough": 0.01}),
    "dam-break-2d+vorticity+friction": (
        "dam-break-2d",
        {"dx": 0.05715 / 10, "viscosity": "vorticity", "c_rough": 0.01},
    ),
    "still-tank-2d+delta": ("still-tank-2d", {"dx": 0.05, "density_treatment": "delta"}),
    "still-tank-2d+global": ("still-tank-2d", {"dx": 0.05, "density_treatment": "global"}),
    "still-tank-2d+hydrostatic": ("still-tank-2d", {"dx": 0.05, "density_treatment": "hydrostatic"}),
    "dam-break-3d+float": ("dam-break-3d", {"dx": 0.03, "precision": "float"}),
    "dam-break-2d+shifting": ("dam-break-2d", {"dx": 0.05715 / 10, "shifting": "fickian"}),
}


def settings_of(name: str) -> tuple[str, dict]:
    """(case, settings) of a golden state: a built-in case at its coarse settings, or a variant."""
    if name in CASES:
        return name, dict(CASES[name])
    return VARIANTS[name][0], dict(VARIANTS[name][1])


def all_names() -> list[str]:
    return sorted(CASES) + sorted(VARIANTS)


def run_case(name: str) -> dict:
    """The final state of a golden run (a case or a variant) after STEPS steps, and its checksum."""
    from sphcore import load_scene, make_solver
    from sphcore.engine.inflow import Inflow

    case, settings = settings_of(name)
    precision = settings.pop("precision", "double")
    scene = load_scene(case, dict(settings, deterministic=True))
    solver = make_solver(scene, "omp", precision)
    inflow = Inflow(scene, solver)
    while solver.steps < STEPS and solver.divergence() is None:
        target = inflow.next_time() if inflow else 1e30
        solver.advance(target, STEPS - solver.steps)
        if inflow:
            inflow.insert()
    assert solver.divergence() is None, f"{name} diverged: {solver.divergence()}"
    dim = scene.dim
    ids = solver.field("id", dim)
    order = np.argsort(ids, kind="stable")
    fields = {"id": ids[order], "kind": solver.field("kind", dim)[order]}
    for name in ("pos", "vel", "rho"):
        fields[name] = solver.field(name, dim)[order]
    if scene.viscosity == "vorticity":
        fields["alpha"] = solver.field("alpha", dim)[order]
    digest = hashlib.sha256()
    for name, values in fields.items():
        digest.update(name.encode())
        digest.update(np.ascontiguousarray(values, dtype="<f8" if values.dtype.kind == "f" else values.dtype).tobytes())
    digest.update(np.array([solver.time], dtype="<f8").tobytes())
    digest.update(np.array([solver.steps], dtype="<i8").tobytes())
    fluid = fields["kind"] == 0
    return {
        "case": case,
        "name": name,
        "settings": dict(settings, deterministic=True),
        "backend": "omp",
        "precision": precision,
        "steps": int(solver.steps),
        "time_s": float(solver.time),
        "n_particles": int(len(ids)),
        "n_fluid": int(np.count_nonzero(fluid)),
        "sha256": digest.hexdigest(),
        # to say how far a changed state moved (the hash only says that it did)
        "fluid_mean_pos": fields["pos"][fluid].mean(axis=0).tolist(),
        "fluid_mean_speed": float(np.linalg.norm(fields["vel"][fluid], axis=1).mean()),
        "fluid_mean_rho": float(fields["rho"][fluid].mean()),
    }


def path_of(case: str) -> Path:
    return GOLDEN_DIR / f"{case}.json"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="regenerate the golden files")
    ap.add_argument("cases", nargs="*", help="default: every case")
    args = ap.parse_args(argv)
    differ = 0
    for case in args.cases or all_names():
        state = run_case(case)
        if args.write:
            GOLDEN_DIR.mkdir(parents=True, exist_ok=True)
            path_of(case).write_text(json.dumps(state, indent=2) + "\n")
            print(
                f"{case}: wrote {state['sha256'][:16]}... ({state['n_particles']} particles, t = {state['time_s']:.6g} s)"
            )
            continue
        golden = json.loads(path_of(case).read_text())
        same = golden["sha256"] == state["sha256"]
        differ += not same
        print(
            f"{case}: {'same' if same else 'DIFFERENT'}"
            + ("" if same else f" (mean fluid position {golden['fluid_mean_pos']} -> {state['fluid_mean_pos']})")
        )
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
