# SPDX-License-Identifier: BSD-3-Clause
"""sphcore: weakly compressible SPH for hydraulic engineering, on CPUs and NVIDIA GPUs."""

import os as _os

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


def build_info() -> dict:
    """What this build contains: backends, precisions, compiled effect sets, compilers, CUDA version, GPUs."""
    return _build_info()


def run(case, out=None, backend: str = "omp", precision: str = "double", progress: bool = True, **parameters) -> dict:
    """Runs a built-in case (by name), a scene file (path) or a Scene, like `sphcore run`, and returns what
    run.json holds. Parameters are the case's `--set` keys, e.g. run("dam-break-2d", dx=0.002, t_end=0.3).
    Raises InputError for bad input (nothing is written) and DivergedError when the run diverges."""
    import datetime
    from pathlib import Path

    from .cases_loader import load_scene
    from .runner import check_backend, run_scene
    from .scene import Scene

    scene = case if isinstance(case, Scene) else load_scene(str(case), parameters)
    check_backend(backend, precision)
    if out is None:
        stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
        out = Path("runs") / f"{scene.case}-{stamp}"
    return run_scene(scene, out, backend=backend, precision=precision, progress=progress)


def __getattr__(name: str):
    """sphcore.study (the study runner: sphcore.study.run_study) and sphcore.metrics, imported on first use."""
    if name in ("study", "metrics"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'sphcore' has no attribute {name!r}")


__all__ = ["build_info", "run", "study", "metrics", "__version__"]
