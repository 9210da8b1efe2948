# SPDX-License-Identifier: BSD-3-Clause
"""The import paths of the last release (0.1.0: one flat package), kept for one release: `import sphcore.runner`
and the like still work and warn (DeprecationWarning) with the name to use now, the public `sphcore.<name>` where
there is one. An old module that was split serves each of its names from the module that holds it now."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import types
import warnings

#: old module -> the modules that hold its names now, searched in order
MOVED = {
    "atomic": ["support.atomic"],
    "plots": ["support.plots"],
    "errors": ["model.errors"],
    "parameters": ["model.parameters"],
    "geometry": ["model.geometry"],
    "scene": ["model.scene"],
    "builder": ["model.builder"],
    "validation": ["model.validation"],
    "outflow": ["model.outlets"],
    "inflow": ["engine.inflow", "model.inlets"],
    "gauge_set": ["engine.gauge_set", "model.gauges", "run.gauge_files"],
    "gauges": ["engine.host_gauges"],
    "layout": ["engine.layout"],
    "domains": ["engine.domains"],
    "domain_solver": ["engine.domain_solver"],
    "monitors": ["engine.monitors"],
    "cases_loader": ["cases.loader"],
    "runner": ["run.runner", "engine.solver", "engine.backends", "run.gauge_files"],
    "checkpoint": ["run.checkpoint"],
    "snapshots": ["run.snapshots"],
    "cli": ["apps.cli"],
    "study": ["apps.study"],
    "study_member": ["apps.study_member"],
    "metrics": ["apps.metrics"],
}


def _where(old: str) -> str:
    return " or ".join(f"sphcore.{m}" for m in MOVED[old])


class _Alias(types.ModuleType):
    def __init__(self, old: str):
        super().__init__(f"sphcore.{old}")
        self._old = old
        self.__doc__ = f"Deprecated alias of {_where(old)}."

    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        for target in MOVED[self._old]:
            module = importlib.import_module(f"sphcore.{target}")
            if hasattr(module, name):
                return getattr(module, name)
        raise AttributeError(f"module 'sphcore.{self._old}' (now {_where(self._old)}) has no attribute {name!r}")

    def __dir__(self):
        return sorted({n for t in MOVED[self._old] for n in dir(importlib.import_module(f"sphcore.{t}"))})


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path=None, target=None):
        parts = fullname.split(".")
        if len(parts) == 2 and parts[0] == "sphcore" and parts[1] in MOVED:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        old = spec.name.split(".")[1]
        warnings.warn(
            f"sphcore.{old} is deprecated: import from sphcore (the public API) or "
            f"{_where(old)}; the old path goes in the next release",
            DeprecationWarning,
            stacklevel=3,
        )
        return _Alias(old)

    def exec_module(self, module):
        pass


if not any(isinstance(f, _Finder) for f in sys.meta_path):
    sys.meta_path.append(_Finder())
