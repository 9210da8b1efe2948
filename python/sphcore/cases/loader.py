# SPDX-License-Identifier: BSD-3-Clause
"""From a case name (or a scene file) and `--set` overrides to a validated Scene."""

from __future__ import annotations

import importlib.util
import traceback
from pathlib import Path

from ..model.errors import InputError
from ..model.parameters import Parameter, resolve
from ..model.scene import Scene
from . import lookup


def with_preset(module, variant: str, overrides: dict, case: str) -> tuple[dict, dict]:
    """A case's parameters and the overrides with its preset's: a case with PRESETS (name -> overrides) takes
    `preset` ("ci", its defaults, or one of those names); the preset's values go under the user's own --set."""
    spec = module.parameters(variant)
    presets = getattr(module, "PRESETS", None)
    if not presets:
        return spec, overrides
    spec["preset"] = Parameter(
        "ci",
        f"a set of parameters: ci (the defaults, sized for CI) or {', '.join(sorted(presets))} (see the case's docstring)",
        choices=("ci", *sorted(presets)),
    )
    chosen = overrides.get("preset", "ci")
    return spec, {**presets.get(chosen, {}), **overrides}


def load_scene(case: str, overrides: dict | None = None) -> Scene:
    overrides = dict(overrides or {})
    path = Path(case)
    if case.endswith(".py"):
        if not path.is_file():
            raise InputError(f"scene file {case} does not exist")
        spec = importlib.util.spec_from_file_location("sphcore_scene_file", path)
        module = importlib.util.module_from_spec(spec)
        try:
            spec.loader.exec_module(module)
        except Exception as exc:  # the user's file: report it as bad input
            raise InputError(f"scene file {case} failed to load: {type(exc).__name__}: {exc}") from exc
        if not hasattr(module, "build"):
            raise InputError(f"scene file {case} must define build(overrides: dict) -> sphcore.Scene")
        try:
            scene = module.build(overrides)
        except InputError:
            raise
        except Exception as exc:  # the user's code: say where it failed, without a traceback
            frames = [
                f
                for f in traceback.extract_tb(exc.__traceback__)
                if Path(f.filename) == path.resolve() or f.filename == str(path)
            ]
            where = f" (line {frames[-1].lineno}: {frames[-1].line})" if frames else ""
            raise InputError(f"scene file {case}: build() failed{where}: {type(exc).__name__}: {exc}") from exc
        if not isinstance(scene, Scene):
            raise InputError(f"scene file {case}: build() must return a sphcore.Scene, not {type(scene).__name__}")
    else:
        module, variant = lookup(case)
        spec, overrides = with_preset(module, variant, overrides, case)
        params = resolve(spec, overrides, case)
        scene = module.build(params, variant)
    scene.validate()
    return scene
