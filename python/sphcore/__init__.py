# SPDX-License-Identifier: BSD-3-Clause
"""sphcore: weakly compressible SPH for hydraulic engineering, on CPUs and NVIDIA GPUs."""

from ._core import build_info as _build_info

__version__ = "0.1.0"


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
