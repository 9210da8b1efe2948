# SPDX-License-Identifier: BSD-3-Clause
"""The package's layers (ARCHITECTURE.md): each folder is a layer and imports only from the layers below it, the
module graph has no cycle, and imports sit at the top of a module, except those of optional or heavy
dependencies. Read from the sources (ast), so a test fails on the line that breaks a rule."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "python" / "sphcore"
#: bottom to top; a module may import from its own layer and those before it
LAYERS = ["model", "support", "engine", "cases", "run", "apps"]
#: what a module may import inside a function: optional or heavy dependencies only
#: optional dependencies (mpi4py; Dask's distributed and dask, bokeh for its dashboard) and the slow ones (meshio: a
#: tenth of a second at every start)
DEFERRED_OK = {"matplotlib", "mpi4py", "meshio", "importlib", "distributed", "dask", "bokeh"}
#: what the layers may take from the package's root (the public facade imports them, not the other way)
ROOT_OK = {"_core", "__version__"}


def modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(["sphcore", *parts])] = path
    return out


def imports(name: str, path: Path):
    """(target module, imported names, line, inside a function) for each sphcore import of a module."""
    tree = ast.parse(path.read_text())
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    functions = {
        id(n)
        for f in ast.walk(tree)
        if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
        for n in ast.walk(f)
        if n is not f
    }
    for node in ast.walk(tree):
        local = id(node) in functions
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            yield target, [a.name for a in node.names], node.lineno, local
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, [], node.lineno, local


def layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else None


MODULES = modules()


def test_every_module_is_in_a_layer():
    loose = [m for m in MODULES if layer(m) is None and m not in ("sphcore", "sphcore.__main__", "sphcore._compat")]
    assert not loose, f"modules outside the layers {LAYERS}: {loose}"


@pytest.mark.parametrize("name", [m for m in MODULES if layer(m) is not None])
def test_imports_go_down(name):
    mine = layer(name)
    bad = []
    for target, names, line, _ in imports(name, MODULES[name]):
        if not target.startswith("sphcore"):
            continue
        if target == "sphcore":
            bad += [f"line {line}: from the package root: {n}" for n in names if n not in ROOT_OK | set(LAYERS)]
            # `from .. import geometry`-style imports of a layer's module
            targets = [f"sphcore.{n}" for n in names if n in LAYERS]
        else:
            targets = [target]
        for t in targets:
            theirs = layer(t)
            if theirs is not None and theirs > mine:
                bad.append(f"line {line}: {t} is in layer {LAYERS[theirs]}, above {LAYERS[mine]}")
    assert not bad, f"{name} imports upward:\n" + "\n".join(bad)


@pytest.mark.parametrize("name", list(MODULES))
def test_no_deferred_imports(name):
    bad = [
        f"line {line}: {target}"
        for target, _, line, local in imports(name, MODULES[name])
        if local and target.split(".")[0] not in DEFERRED_OK
    ]
    assert not bad, f"{name} imports inside functions (move them to the top):\n" + "\n".join(bad)


def test_no_import_cycle():
    graph = {}
    for name, path in MODULES.items():
        deps = set()
        for target, names, _, local in imports(name, path):
            if local or not target.startswith("sphcore"):
                continue
            deps |= {f"{target}.{n}" if f"{target}.{n}" in MODULES else target for n in names or [""]}
        graph[name] = {d for d in deps if d in MODULES and d != name and d != "sphcore"}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in graph[m]:
            if state.get(d) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(d) :] + [d]))
            if d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m)
