# SPDX-License-Identifier: BSD-3-Clause
"""Compiled effect sets: the name run.json records, defaults named or not give the same run, a set that is not
compiled is refused with a message naming SPHCORE_EFFECT_SETS, and float vs double agree."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import sphcore
from sphcore import _core, load_scene, run_scene

A = 0.05715
DX = A / 20


def short_scene(**overrides):
    return load_scene("dam-break-2d", {"dx": DX, "t_end": 0.01, **overrides})


def read_gauges(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


@pytest.mark.parametrize("kernel", ["wendland", "cubic"])
def test_kernel_name_recorded(tmp_path, kernel):
    rec = run_scene(short_scene(kernel=kernel), tmp_path, progress=False, snapshots=False)
    assert rec["status"] == "ok"
    assert rec["kernel"] == f"{kernel}-artificial-lj"
    assert rec["effects"] == [f"kernel:{kernel}", "viscosity:artificial", "wall:lj"]
    assert rec["parameters"]["kernel"] == kernel


def test_cubic_and_wendland_differ(tmp_path):
    a = run_scene(short_scene(kernel="wendland"), tmp_path / "w", progress=False, snapshots=False)
    b = run_scene(short_scene(kernel="cubic"), tmp_path / "c", progress=False, snapshots=False)
    # the kernel choice reaches the solver: the two runs are not the same run
    assert (a["density_min"], a["density_max"]) != (b["density_min"], b["density_max"])


def test_naming_the_default_kernel_changes_nothing(tmp_path):
    run_scene(short_scene(), tmp_path / "default", progress=False, snapshots=False)
    run_scene(short_scene(kernel="wendland"), tmp_path / "named", progress=False, snapshots=False)
    a = (tmp_path / "default" / "gauges.csv").read_bytes()
    b = (tmp_path / "named" / "gauges.csv").read_bytes()
    assert a == b
    assert len(a.splitlines()) > 5


def test_solver_config_without_effect_names_is_the_default_set():
    scene = short_scene()
    named = scene.solver_config("omp", "double")
    # the same settings without the effect names: SolverConfig's defaults (C++'s) name the default set
    bare = _core.SolverConfig(**{k: v for k, v in named.to_dict().items() if k not in ("kernel", "viscosity", "wall")})
    results = []
    for config in (named, bare):
        solver = _core.make_solver(config)
        n_f, n_w = len(scene.fluid), len(scene.walls)
        pos = np.concatenate([scene.fluid, scene.walls])
        rho = np.concatenate([scene.fluid_rho, np.full(n_w, 1000.0)])
        kind = np.concatenate([np.zeros(n_f, np.uint8), np.ones(n_w, np.uint8)])
        solver.add_particles(pos, np.zeros_like(pos), rho, kind)
        assert solver.advance(1.0, 30) == 30
        order = np.argsort(solver.field("id", 2))
        results.append((solver.kernel_name, solver.field("pos", 2)[order], solver.field("rho", 2)[order]))
    assert results[0][0] == results[1][0] == "wendland-artificial-lj"
    assert np.array_equal(results[0][1], results[1][1])
    assert np.array_equal(results[0][2], results[1][2])


#: sets of the vocabulary that the default build does not compile (laminar is compiled by default; cubic with
#: laminar viscosity, or vorticity with delta-SPH, are not), so none skips in CI
@pytest.mark.parametrize(
    "change", [{"kernel": "cubic", "viscosity": "laminar"}, {"viscosity": "vorticity", "diffusion": "delta"}]
)
def test_effect_set_not_compiled(change):
    """The C++ core refuses a set it has not compiled (nor loaded: engine/effect_sets.py builds sets on demand
    before it asks, test_effect_sets_on_demand.py), naming the set and what was compiled."""
    config = short_scene().solver_config("omp", "double").replace(**change)
    name = "-".join((config["kernel"], config["viscosity"], config["wall"])) + (
        "-" + config["diffusion"] if config["diffusion"] != "none" else ""
    )
    if name in sphcore.build_info()["effect_sets"]:
        pytest.skip(f"{name} is compiled in this build (SPHCORE_EFFECT_SETS)")
    with pytest.raises(ValueError, match="SPHCORE_EFFECT_SETS") as info:
        _core.make_solver(config)
    msg = str(info.value)
    assert name in msg  # names the missing set
    assert "wendland-artificial-lj" in msg  # and what was compiled


@pytest.mark.parametrize(
    "change, words",
    [
        ({"kernel": "quintic"}, "unknown kernel 'quintic': choose wendland or cubic"),
        ({"wall": "dynamic"}, "unknown wall 'dynamic': choose lj or lj_friction"),
    ],
)
def test_an_effect_outside_the_vocabulary_is_refused(change, words):
    """The effect axes are the vocabulary of cpp/sphcore/effects.json: a choice outside it is refused by name."""
    with pytest.raises(ValueError, match=words):
        _core.make_solver(short_scene().solver_config("omp", "double").replace(**change))


def test_float_and_double_agree(tmp_path):
    """Measured (omp, 2 threads, dx = a/20, to t = 0.1 s, T = 1.85): the float and double front positions
    differ by at most 4.0 mm = 1.42 dx (RMS 1.0 mm = 0.35 dx) over the run; they agree to < 0.1 dx up to
    t = 0.08 s and drift apart as the thin tip of the surge breaks into single particles. Tolerance: max 3 dx,
    RMS 1 dx, final front within 5 % (measured 0.1285 m vs 0.1326 m, 3.2 %)."""
    runs = {}
    for precision in ("double", "float"):
        rec = run_scene(
            short_scene(t_end=0.1), tmp_path / precision, precision=precision, progress=False, snapshots=False
        )
        assert rec["status"] == "ok" and rec["precision"] == precision
        assert rec["kernel"] == "wendland-artificial-lj"
        runs[precision] = read_gauges(tmp_path / precision / "gauges.csv")
    d, f = runs["double"], runs["float"]
    front_f = np.interp(d["t_s"], f["t_s"], f["front_x_m"])
    diff = front_f - d["front_x_m"]
    max_dx = float(np.abs(diff).max() / DX)
    rms_dx = float(np.sqrt(np.mean(diff**2)) / DX)
    print(
        f"\nfloat - double front: max {max_dx:.3f} dx, RMS {rms_dx:.3f} dx, final {d['front_x_m'][-1]:.5f} m "
        f"vs {f['front_x_m'][-1]:.5f} m"
    )
    assert max_dx <= 3.0
    assert rms_dx <= 1.0
    assert f["front_x_m"][-1] == pytest.approx(d["front_x_m"][-1], rel=0.05)
    assert not np.array_equal(d["front_x_m"], f["front_x_m"][: len(d["front_x_m"])])  # float really ran in float


def test_fields_are_declared_once_and_the_solver_lists_them():
    """cpp/sphcore/fields.hpp: the built-in fields, then what the effect set adds (the vorticity viscosity's
    alpha: checkpointed, carried by the domain exchange, new particles at the base alpha); the runner writes and
    restores, and the exchange packs, exactly what this lists."""
    from sphcore import make_solver
    from sphcore.engine.solver import effect_fields

    plain = make_solver(short_scene())
    vorticity = make_solver(short_scene(viscosity="vorticity", alpha=0.02))
    names = [f["name"] for f in plain.fields()]
    assert names[:5] == ["pos", "vel", "rho", "id", "kind"] and "alpha" not in names
    assert effect_fields(plain) == () and effect_fields(vorticity) == ("alpha",)
    alpha = next(f for f in vorticity.fields() if f["name"] == "alpha")
    assert alpha["effect"] and alpha["checkpointed"] and alpha["exchanged"] and alpha["shape"] == "scalar"
    assert alpha["initial"] == pytest.approx(0.02)
    assert [name for name, _ in vorticity.packed_fields] == ["pos", "vel", "rho", "alpha"]
    assert vorticity.packed_width == 6 and plain.packed_width == 5
    assert np.all(vorticity.field("alpha", 2) == pytest.approx(0.02))
