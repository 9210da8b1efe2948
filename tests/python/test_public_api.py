# SPDX-License-Identifier: BSD-3-Clause
"""The public API (sphcore/__init__.py, `__all__`), the import paths of the last release (each works and warns with
its new name, for one release), examples and docs that use only the public API, and the committed type stub of
the compiled module (python/sphcore/_core.pyi) against the module it describes."""

from __future__ import annotations

import ast
import importlib
import re
import sys
import warnings
from pathlib import Path

import pytest

import sphcore
from sphcore import _compat, _core

ROOT = Path(__file__).resolve().parents[2]


def test_every_public_name_resolves():
    missing = [n for n in sphcore.__all__ if not hasattr(sphcore, n)]
    assert not missing, f"sphcore.__all__ lists names sphcore lacks: {missing}"
    assert len(set(sphcore.__all__)) == len(sphcore.__all__)


@pytest.mark.parametrize("old", sorted(_compat.MOVED))
def test_old_import_path_works_and_names_the_new_one(old):
    sys.modules.pop(f"sphcore.{old}", None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        module = importlib.import_module(f"sphcore.{old}")
    messages = [str(w.message) for w in caught if issubclass(w.category, DeprecationWarning)]
    assert messages and f"sphcore.{_compat.MOVED[old][0]}" in messages[0], messages
    # every name of the first new home is served under the old path
    new = importlib.import_module(f"sphcore.{_compat.MOVED[old][0]}")
    public = [n for n in dir(new) if not n.startswith("_")]
    assert public and all(getattr(module, n) is getattr(new, n) for n in public)
    sys.modules.pop(f"sphcore.{old}", None)


def test_old_paths_of_split_modules_serve_each_name_from_its_new_home():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from sphcore.gauge_set import GaugeSet, PointGauge, write_gauges_h5
        from sphcore.runner import check_backend, make_solver, run_scene
    from sphcore.engine.gauge_set import GaugeSet as G
    from sphcore.run.gauge_files import write_gauges_h5 as w

    assert GaugeSet is G and write_gauges_h5 is w and PointGauge is sphcore.PointGauge
    assert make_solver is sphcore.make_solver and run_scene is sphcore.run_scene
    assert check_backend is sphcore.check_backend


def sphcore_imports(source: str):
    """(module, names) of every `from sphcore... import` and `import sphcore...` in a Python text."""
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "sphcore":
            yield node.module, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "sphcore":
                    yield a.name, []


def private_uses(source: str) -> list[str]:
    # the built-in cases' modules are public too: their parameters and helpers (sphcore.cases.channel_inflow)
    return [
        f"{m}: {names}"
        for m, names in sphcore_imports(source)
        if not m.startswith("sphcore.cases.") and (m != "sphcore" or any(n not in sphcore.__all__ for n in names))
    ]


@pytest.mark.parametrize("path", sorted((ROOT / "examples").glob("*.py")), ids=lambda p: p.name)
def test_examples_use_only_the_public_api(path):
    bad = private_uses(path.read_text())
    assert not bad, f"{path.name} imports outside the public API (sphcore.__all__): {bad}"


def python_blocks(markdown: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", markdown, flags=re.S)


@pytest.mark.parametrize("path", sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"], ids=lambda p: p.name)
def test_docs_code_uses_only_the_public_api(path):
    bad = [b for block in python_blocks(path.read_text()) for b in private_uses(block)]
    assert not bad, f"{path.name}: a Python example imports outside the public API: {bad}"


def test_the_committed_stub_describes_the_module():
    """Every public name of _core is in _core.pyi and the stub names nothing the module lacks: regenerate it with
    scripts/make_stubs.sh after a change to the bindings."""
    stub = ast.parse((ROOT / "python" / "sphcore" / "_core.pyi").read_text())
    declared = set()
    for node in stub.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            declared.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            declared.add(node.target.id)
        elif isinstance(node, ast.ImportFrom) and node.module != "__future__":
            declared |= {a.asname or a.name for a in node.names}
        elif isinstance(node, ast.Assign):
            declared |= {t.id for t in node.targets if isinstance(t, ast.Name)}
    actual = {n for n in dir(_core) if not n.startswith("_")}
    assert actual - declared == set(), f"in _core but not in _core.pyi: {sorted(actual - declared)}"
    assert {n for n in declared - actual if not n.startswith("_")} == set(), (
        f"in _core.pyi but not in _core: {sorted(declared - actual)}"
    )


def test_a_scene_is_declared():
    """An attribute a Scene does not declare is refused with its fields (cases used to attach validate_run and
    probes, found later with hasattr); a case's own values go in data, its check of the results in validation."""
    scene = sphcore.load_scene("still-tank-2d", {})
    assert scene.validation is not None and scene.probes  # the built-in case declares both
    with pytest.raises(sphcore.InputError, match=r"Scene has no field 'validate_run'.*validation"):
        scene.validate_run = lambda gauges: {}
    scene.data["mine"] = 1.0  # declared


def test_a_scene_leaves_its_inlets_and_parameters_as_given():
    """Scene() takes the user's objects as they are: an inlet without a spacing gets the scene's in the scene's
    copy, the run's emitted layers are the run's; the parameters dict passed in is not changed."""
    base = sphcore.load_scene("channel-inflow", {})
    inlet = sphcore.Inlet(
        centre=base.inlets[0].centre,
        normal=base.inlets[0].normal,
        width=base.inlets[0].width,
        discharge=base.inlets[0].discharge,
    )
    params = dict(base.params, viscosity="artificial")
    before = dict(params)
    scene = sphcore.Scene(
        case="mine",
        dim=base.dim,
        params=params,
        lo=base.lo,
        hi=base.hi,
        fluid=base.fluid,
        walls=base.walls,
        gravity=base.gravity,
        depth_max=base.depth_max,
        inlets=[inlet],
        viscosity="vorticity",
    )
    assert inlet.dx == 0.0 and scene.inlets[0].dx == scene.dx and scene.inlets[0] is not inlet
    assert params == before and scene.params["viscosity"] == "vorticity"


def test_both_solvers_have_what_the_runner_drives():
    """engine.solver.Solver (a typing.Protocol) lists what the runner uses; the C++ solver and the domain solver
    both have every member (the runner used to find some with getattr defaults)."""
    from sphcore.engine.domain_solver import DomainSolver
    from sphcore.engine.solver import Solver

    members = [n for n in dir(Solver) if not n.startswith("_")] + list(Solver.__annotations__)
    scene = sphcore.load_scene("dam-break-2d", {"dx": 0.05715 / 10})
    for solver in (sphcore.make_solver(scene), sphcore.make_solver(scene, domains=2)):
        missing = [n for n in members if not hasattr(solver, n)]
        assert not missing, f"{type(solver).__name__} lacks {missing}"
    assert isinstance(sphcore.make_solver(scene, domains=2), DomainSolver)
