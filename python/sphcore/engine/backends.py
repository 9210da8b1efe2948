# SPDX-License-Identifier: BSD-3-Clause
"""Which backends and precisions this build has, and whether a scene's particles fit in the backend's free memory,
checked before anything is allocated."""

from __future__ import annotations

from .. import _core
from ..model.errors import BackendNotAvailableError, InputError
from ..model.resources import gib, host_available_bytes
from ..model.scene import Scene


def check_backend(backend: str, precision: str) -> None:
    info = _core.build_info()
    if backend not in info["backends"]:
        raise BackendNotAvailableError(
            f"backend {backend!r} is not in this build (built: {', '.join(info['backends'])}); for CUDA reinstall "
            f"with SPHCORE_ENABLE_CUDA=ON (README, 'Building with CUDA')"
        )
    if backend == "cuda" and not info["gpus"]:
        raise BackendNotAvailableError("backend 'cuda' is built but no GPU is visible: run with --backend omp")
    if precision not in info["precisions"]:
        raise InputError(f"precision must be one of {', '.join(info['precisions'])}, not {precision!r}")


def planned_particles(scene: Scene) -> tuple[int, int]:
    """(the most particles the run holds, those of them the inlets add by t_end)."""
    t_end = scene.params["t_end"]
    n_inflow = sum(len(i.layer_points()) * int(i.volume(t_end) / i.layer_volume) for i in scene.inlets)
    return len(scene.fluid) + len(scene.walls) + n_inflow, n_inflow


def planned_bytes(scene: Scene, backend: str, precision: str, n: int) -> int:
    """What the solver's buffers for n particles take (memory_plan: the sizes its allocations use)."""
    plan = _core.memory_plan(scene.solver_config(backend, precision), n, len(scene.walls))
    return sum(item["bytes"] for item in plan)


def check_memory(scene: Scene, backend: str, precision: str) -> None:
    """InputError (exit code 2) before allocating when the run's particles, with those its inlets add by t_end,
    would not fit in the backend's free memory: host RAM for omp, the GPU's for cuda."""
    n, n_inflow = planned_particles(scene)
    need = planned_bytes(scene, backend, precision, n)
    if backend == "cuda":
        info = _core.gpu_memory()
        free, where = (info[0] if info else None), "free on the GPU"
    else:
        free, where = host_available_bytes(), "available on this machine"
    if free is None or need <= free:
        return
    inflow = f", {n_inflow:,} of them from the inlets by t_end" if n_inflow else ""
    raise InputError(
        f"{n:,} particles ({len(scene.fluid):,} fluid, {len(scene.walls):,} wall{inflow}) need {gib(need)} in "
        f"{precision} ({need / max(n, 1):.0f} bytes each), but {gib(free)} is {where}: use a larger dx (the count "
        f"grows as 1/dx^{scene.dim}), float instead of double, or a machine with more memory"
    )
