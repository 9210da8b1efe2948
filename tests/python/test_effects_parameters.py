# SPDX-License-Identifier: BSD-3-Clause
"""Effects a scene declares (issue 5): the parameters every case accepts, how they map to the solver's settings
and to run.json's "effects", and the combinations that are refused before anything runs (unknown effects,
contradictions, effect sets this build does not compile, named with the SPHCORE_EFFECT_SETS option)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run_cli

import sphcore
from sphcore import InputError, _core, load_scene, make_solver, run_scene
from sphcore.cases import CASES, lookup
from sphcore.engine.solver import state_of
from sphcore.model.parameters import COMMON

EFFECT_KEYS = ("viscosity", "nu", "alpha_max", "c_vorticity", "c_rough", "density_treatment", "delta")
CONTRACT_KEYS = ("dx", "t_end", "h_over_dx", "kernel", "dt_preset")
COMPILED = sphcore.build_info()["effect_sets"]


def test_common_has_the_effect_parameters():
    defaults = {k: COMMON[k].default for k in EFFECT_KEYS}
    assert defaults == {
        "viscosity": "artificial",
        "nu": 1e-6,
        "alpha_max": 1.0,
        "c_vorticity": 0.15,
        "c_rough": 0.0,
        "density_treatment": "none",
        "delta": 0.1,
    }
    assert COMMON["viscosity"].choices == ("artificial", "vorticity", "laminar")
    assert COMMON["density_treatment"].choices == ("none", "global", "hydrostatic", "delta")


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_case_accepts_the_contract_and_effect_keys(case):
    module, variant = lookup(case)
    spec = module.parameters(variant)
    for key in CONTRACT_KEYS + EFFECT_KEYS:
        assert key in spec, f"{case} lacks {key}"


@pytest.mark.parametrize("case", ["still-tank-2d", "still-tank-3d", "wedge-tank-2d", "poiseuille-2d", "couette-2d"])
def test_new_cases_build_and_validate(case):
    scene = load_scene(case)
    assert scene.case == case
    assert len(scene.fluid) > 100 and len(scene.walls) > 0
    assert scene.effect_set() in COMPILED
    # gauges are callables of a state; the first sample of the initial state is finite
    solver = make_solver(scene)
    row = {}
    for gauge in scene.gauges:
        row.update(gauge(state_of(solver, scene.dim)))
    assert row and all(np.isfinite(v) for v in row.values())


@pytest.mark.parametrize(
    "overrides, effects, effect_set",
    [
        ({}, ["kernel:wendland", "viscosity:artificial", "wall:lj"], "wendland-artificial-lj"),
        (
            {"density_treatment": "delta"},
            ["kernel:wendland", "viscosity:artificial", "wall:lj", "density:delta"],
            "wendland-artificial-lj-delta",
        ),
        (
            {"density_treatment": "global"},
            ["kernel:wendland", "viscosity:artificial", "wall:lj", "density:global"],
            "wendland-artificial-lj",
        ),
        (
            {"density_treatment": "hydrostatic"},
            ["kernel:wendland", "viscosity:artificial", "wall:lj", "density:hydrostatic"],
            "wendland-artificial-lj",
        ),
        (
            {"c_rough": 0.005},
            ["kernel:wendland", "viscosity:artificial", "wall:lj_friction"],
            "wendland-artificial-lj_friction",
        ),
        (
            {"viscosity": "vorticity", "c_rough": 0.005},
            ["kernel:wendland", "viscosity:vorticity", "wall:lj_friction"],
            "wendland-vorticity-lj_friction",
        ),
        # a frictionless wall with vorticity viscosity runs the set without friction
        ({"viscosity": "vorticity"}, ["kernel:wendland", "viscosity:vorticity", "wall:lj"], "wendland-vorticity-lj"),
        ({"viscosity": "laminar"}, ["kernel:wendland", "viscosity:laminar", "wall:lj"], "wendland-laminar-lj"),
        ({"kernel": "cubic"}, ["kernel:cubic", "viscosity:artificial", "wall:lj"], "cubic-artificial-lj"),
    ],
)
def test_effects_and_solver_config(overrides, effects, effect_set):
    scene = load_scene("still-tank-2d", dict(overrides, dx=0.05))
    assert scene.effects == effects
    assert scene.effect_set() == effect_set
    config = scene.solver_config("omp", "double")
    assert (
        "-".join([config["kernel"], config["viscosity"], config["wall"]])
        + ("-delta" if config["diffusion"] == "delta" else "")
        == effect_set
    )
    treatment = overrides.get("density_treatment", "none")
    assert config["diffusion"] == ("delta" if treatment == "delta" else "none")
    assert config["density_filter"] == (treatment if treatment in ("global", "hydrostatic") else "none")
    assert config["filter_level"] == pytest.approx(0.5)  # the tank's still-water level
    assert config["c_rough"] == overrides.get("c_rough", 0.0)
    assert config["nu"] == 1e-6 and config["alpha_max"] == 1.0 and config["c_vorticity"] == 0.15
    assert config["delta"] == 0.1
    # the solver accepts every key and runs the set the scene names
    assert make_solver(scene).kernel_name == effect_set


def test_laminar_gets_a_viscous_step_limit():
    scene = load_scene("poiseuille-2d")
    config = scene.solver_config("omp", "double")
    assert config["viscosity"] == "laminar"
    assert config["dt_max"] == pytest.approx(0.125 * scene.h**2 / 1e-6)
    assert scene.estimated_dt() == pytest.approx(config["dt_max"])
    # no viscous limit without the laminar viscosity: the dt cap stays C++'s default
    assert (
        load_scene("still-tank-2d", {"dx": 0.05}).solver_config("omp", "double")["dt_max"]
        == _core.SolverConfig().dt_max
    )


@pytest.mark.parametrize(
    "overrides, needs",
    [
        ({"viscosity": "laminar", "c_rough": 0.01}, "wendland-laminar-lj_friction"),
        ({"viscosity": "vorticity", "density_treatment": "delta"}, "wendland-vorticity-lj-delta"),
        ({"kernel": "cubic", "density_treatment": "delta"}, "cubic-artificial-lj-delta"),
        ({"c_rough": 0.01, "density_treatment": "delta"}, "wendland-artificial-lj_friction-delta"),
    ],
)
def test_effect_set_not_compiled_is_input_error(overrides, needs):
    if needs in COMPILED:
        pytest.skip(f"{needs} is compiled in this build")
    with pytest.raises(InputError) as info:
        load_scene("still-tank-2d", dict(overrides, dx=0.05))
    msg = str(info.value)
    assert needs in msg and "SPHCORE_EFFECT_SETS" in msg
    for key, value in overrides.items():  # names the parameters that asked for it
        assert f"{key}={value:g}" in msg if isinstance(value, float) else f"{key}={value}" in msg
    assert "wendland-artificial-lj" in msg  # and what was compiled


def test_hydrostatic_filter_needs_a_still_water_level():
    # a dam break has no still water: the scene sets no level
    with pytest.raises(InputError, match="still-water level"):
        load_scene("dam-break-2d", {"density_treatment": "hydrostatic"})
    # the channel flows have gravity along x: rho_h(z) means nothing there
    with pytest.raises(InputError, match="gravity along -z"):
        load_scene("poiseuille-2d", {"density_treatment": "hydrostatic"})
    load_scene("dam-break-2d", {"density_treatment": "global"})  # the others need no level
    load_scene("dam-break-2d", {"density_treatment": "delta"})


def test_unknown_effect_values_are_refused():
    with pytest.raises(InputError, match="choose one of artificial, vorticity, laminar"):
        load_scene("dam-break-2d", {"viscosity": "sps"})
    with pytest.raises(InputError, match="choose one of none, global, hydrostatic, delta"):
        load_scene("dam-break-2d", {"density_treatment": "shepard"})
    with pytest.raises(InputError, match="c_rough"):
        load_scene("dam-break-2d", {"c_rough": -1.0})
    with pytest.raises(InputError, match="alpha_max"):
        load_scene("dam-break-2d", {"viscosity": "vorticity", "c_rough": 0.01, "alpha": 0.5, "alpha_max": 0.1})


def test_scene_attribute_wins_and_is_recorded():
    scene = load_scene("still-tank-2d", {"dx": 0.05})
    from sphcore import Scene

    again = Scene(
        case="x",
        dim=2,
        params=scene.params,
        lo=scene.lo,
        hi=scene.hi,
        fluid=scene.fluid,
        walls=scene.walls,
        gravity=scene.gravity,
        depth_max=0.5,
        viscosity="laminar",
        density_treatment="delta",
        still_water_level=0.5,
    )
    assert again.params["viscosity"] == "laminar" and again.params["density_treatment"] == "delta"
    assert scene.params["viscosity"] == "artificial"  # the original dict is not changed
    with pytest.raises(InputError, match="wendland-laminar-lj-delta"):
        again.validate()


def test_cli_refuses_a_set_that_is_not_compiled(tmp_path):
    out = tmp_path / "run"
    proc = run_cli("run", "dam-break-2d", "--out", str(out), "--set", "viscosity=laminar", "--set", "c_rough=0.01")
    assert proc.returncode == 2, proc.stderr
    assert "SPHCORE_EFFECT_SETS" in proc.stderr and "wendland-laminar-lj_friction" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not out.exists()  # validated before the output folder is made


def test_run_json_records_the_declared_effects(tmp_path):
    scene = load_scene("still-tank-2d", {"dx": 0.05, "t_end": 0.01, "density_treatment": "delta"})
    rec = run_scene(scene, tmp_path, progress=False, snapshots=False)
    assert rec["status"] == "ok"
    assert rec["kernel"] == "wendland-artificial-lj-delta"
    assert rec["effects"] == ["kernel:wendland", "viscosity:artificial", "wall:lj", "density:delta"]
    stored = json.loads((tmp_path / "run.json").read_text())
    assert stored["effects"] == rec["effects"]
    assert stored["parameters"]["density_treatment"] == "delta" and stored["parameters"]["delta"] == 0.1
    assert (tmp_path / "pressure.png").is_file()


def test_estimated_dt_is_the_solvers_acoustic_dt():
    """The time-step estimate is C++'s formula (_core.acoustic_dt), the one the solver steps with: with the
    vorticity viscosity its alpha is alpha_max, the largest a particle can have (the Python copy used alpha, so
    it overestimated the step by up to (1 + 0.6 alpha_max) / (1 + 0.6 alpha) = 1.6x)."""
    vort = load_scene("dam-break-2d", {"viscosity": "vorticity", "alpha_max": 1.0})
    plain = load_scene("dam-break-2d", {})
    config = vort.solver_config("omp", "double")
    formula = config.dt_acoustic_coef * config.h / (config.c0 * (1 + 0.6 * 1.0) + vort.speed_scale)
    assert vort.estimated_dt() == pytest.approx(formula, rel=1e-14)
    assert vort.estimated_dt() < plain.estimated_dt() / 1.5
    # the solver's first step (the water at rest, the acoustic criterion) takes the same formula at v = 0
    from sphcore import make_solver

    solver = make_solver(vort, "omp", "double")
    solver.advance(1.0, 1)
    stats = solver.dt_stats()
    assert stats["last_criterion"] == "acoustic"
    assert stats["last_s"] == _core.acoustic_dt(config, 0.0)
