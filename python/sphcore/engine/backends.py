# SPDX-License-Identifier: BSD-3-Clause
"""Which backends and precisions this build has, checked before anything is allocated."""

from __future__ import annotations

from .. import _core
from ..model.errors import BackendNotAvailableError, InputError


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
