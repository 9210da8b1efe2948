# SPDX-License-Identifier: BSD-3-Clause
"""sphcore: weakly compressible SPH for hydraulic engineering, on CPUs and NVIDIA GPUs."""

import datetime as _datetime
import os as _os
from pathlib import Path as _Path

# OpenMP threads that wait at the end of a parallel region spin for a while before they sleep (libgomp: 300,000
# iterations). On a machine shared with other work the spinning threads take the cores the others need, and a
# step (about 15 regions) crawls: the main job ran 4.8x slower with two other CPU-bound processes on 2 cores, and
# 1.6-1.8x (a fair share is 2x) with a short spin (docs/performance.md, "A shared machine"). The runtime reads its
# settings when _core loads it, so they are set here, before; a user's own OMP_WAIT_POLICY, GOMP_SPINCOUNT or
# KMP_BLOCKTIME wins (OMP_WAIT_POLICY=active spins as before).
if "OMP_WAIT_POLICY" not in _os.environ:
    _os.environ.setdefault("GOMP_SPINCOUNT", "3000")  # libgomp (gcc builds): a few microseconds, then sleep
    _os.environ.setdefault("KMP_BLOCKTIME", "0")  # the LLVM and Intel runtimes: sleep at once

from ._core import build_info as _build_info  # noqa: E402

#: the version written once, in CMakeLists.txt's project(); the compiled module and the package metadata take it
__version__ = _build_info()["version"]

# The public API: what examples, docs and users import, from here (ARCHITECTURE.md lists the layers behind it).
from . import _compat  # noqa: E402, F401  (the import paths of the last release, for one release)
from .apps.calibrate import calibrate_friction, sweep_friction  # noqa: E402
from .apps.probe import probe  # noqa: E402
from .apps.study import run_study  # noqa: E402
from .cases import case_names  # noqa: E402
from .cases.loader import load_scene  # noqa: E402
from .engine.backends import check_backend  # noqa: E402
from .engine.host_gauges import column_height, surge_front  # noqa: E402
from .engine.solver import make_solver  # noqa: E402
from .model import geometry  # noqa: E402  (the lattices and walls scene files are made of)
from .model.builder import SceneBuilder, load_mesh  # noqa: E402
from .model.errors import (  # noqa: E402
    BackendNotAvailableError,
    CoreInputError,
    DivergedError,
    InputError,
    OutputError,
    SphcoreError,
)
from .model.gauges import (  # noqa: E402
    DischargeGauge,
    ForceGauge,
    HostGauge,
    LevelGauge,
    LevelLineGauge,
    PointGauge,
    WallPressureGauge,
)
from .model.inlets import Inlet, parse_hydrograph  # noqa: E402
from .model.outlets import Outlet  # noqa: E402
from .model.parameters import COMMON as COMMON_PARAMETERS  # noqa: E402
from .model.parameters import Parameter, in_range, parse_overrides  # noqa: E402
from .model.scene import Scene  # noqa: E402
from .model.steady import SteadyStop  # noqa: E402
from .run.runner import resume_run, run_scene  # noqa: E402
from .support.plots import pyplot, save_png  # noqa: E402


def build_info() -> dict:
    """What this build contains: backends, precisions, compiled effect sets, compilers, CUDA version, GPUs."""
    return _build_info()


def run(case, out=None, backend: str = "omp", precision: str = "double", progress: bool = True, **parameters) -> dict:
    """Runs a built-in case (by name), a scene file (path) or a Scene, like `sphcore run`, and returns what
    run.json holds. Parameters are the case's `--set` keys, e.g. run("dam-break-2d", dx=0.002, t_end=0.3).
    Raises InputError for bad input (nothing is written) and DivergedError when the run diverges."""
    scene = case if isinstance(case, Scene) else load_scene(str(case), parameters)
    check_backend(backend, precision)
    if out is None:
        stamp = _datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
        out = _Path("runs") / f"{scene.case}-{stamp}"
    return run_scene(scene, out, backend=backend, precision=precision, progress=progress)


__all__ = [
    "__version__",
    "build_info",
    "run",
    # scenes
    "Scene",
    "SceneBuilder",
    "load_mesh",
    "load_scene",
    "case_names",
    "parse_overrides",
    "Parameter",
    "in_range",
    "COMMON_PARAMETERS",
    "geometry",
    # what a scene declares
    "PointGauge",
    "WallPressureGauge",
    "LevelGauge",
    "LevelLineGauge",
    "DischargeGauge",
    "ForceGauge",
    "HostGauge",
    "Inlet",
    "Outlet",
    "parse_hydrograph",
    "SteadyStop",
    # what a scene's gauges and reports use (a Python gauge reads the particle arrays, a report draws figures)
    "surge_front",
    "column_height",
    "pyplot",
    "save_png",
    # running
    "run_scene",
    "resume_run",
    "make_solver",
    "check_backend",
    "run_study",
    "calibrate_friction",
    "sweep_friction",
    "probe",
    # errors
    "SphcoreError",
    "InputError",
    "CoreInputError",
    "BackendNotAvailableError",
    "DivergedError",
    "OutputError",
]
