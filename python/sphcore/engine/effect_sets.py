# SPDX-License-Identifier: BSD-3-Clause
"""Effect sets built on demand (model/effect_sets.py says which exist and whether one can be built): the first run
that needs a set this build did not compile builds its CPU pair loop into the user cache (about a minute on 2
cores), or for a CUDA run its CPU and CUDA pair loops (with the nvcc that built the module), says so, and loads
it; later runs, study members included, load it from the cache. One build at a time per set (a lock file), so
members started together build it once."""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .. import _core
from ..model.effect_sets import cached_path, cuda_compiler, sources, why_not_buildable
from ..model.errors import InputError
from ..model.scene import compiled_effect_sets


def ensure(name: str, spec: str, backend: str) -> None:
    """Makes the effect set `name` (`spec`: kernel:viscosity:wall[:diffusion], as SPHCORE_EFFECT_SETS takes it)
    available to the backend: compiled, loaded from the cache, or built into it now. InputError when it cannot."""
    if name in compiled_effect_sets(backend):  # compiled, or loaded already (loaded sets are listed too)
        return
    path = cached_path(name, backend)
    if not path.is_file():
        why = why_not_buildable(backend)
        if why is not None:
            where = " for CUDA" if backend == "cuda" else ""
            raise InputError(
                f'the effect set {name} is not compiled{where} in this build and {why}: add "{spec}" to the '
                f"CMake option SPHCORE_EFFECT_SETS and reinstall (README, 'Compiled effect sets')"
                + (", or run on --backend omp" if backend == "cuda" else "")
            )
        build(name, spec, path, cuda=backend == "cuda")
    _core.load_effect_set(str(path))


def build(name: str, spec: str, path: Path, cuda: bool = False) -> None:
    """Builds one set into `path` (atomically: a killed build leaves no half library), under a lock; with `cuda`
    its CUDA passes too, with the module's nvcc and architectures."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.parent / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if path.is_file():  # another process built it while this one waited
            return
        info = _core.build_info()
        b = info["effect_set_builds"]
        jobs = max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
        what, how_long = ("the CPU and the GPU", "one to a few minutes") if cuda else ("the CPU", "seconds to a minute")
        print(
            f"sphcore: building the effect set {name} for {what} into {path.parent} (once, {how_long}; "
            f"later runs load it)",
            file=sys.stderr,
            flush=True,
        )
        start = time.perf_counter()
        root = sources()
        with tempfile.TemporaryDirectory(prefix=f"sphcore-{name}-", dir=path.parent) as tmp:
            out = Path(tmp) / f"{name}.so"
            configure = [
                "cmake", "-S", str(root / "cpp" / "plugin"), "-B", str(Path(tmp) / "build"),
                f"-DSPHCORE_ROOT={root}", f"-DSPHCORE_EFFECT_SETS={spec}", f"-DSPHCORE_VERSION={info['version']}",
                f"-DSPHCORE_PLUGIN_OUTPUT={out}", f"-DCMAKE_CXX_COMPILER={b['cxx_compiler_path']}",
                f"-DCMAKE_BUILD_TYPE={b['build_type'] or 'Release'}",
            ]  # fmt: skip
            if cuda:
                configure += [
                    "-DSPHCORE_PLUGIN_CUDA=ON", f"-DCMAKE_CUDA_COMPILER={cuda_compiler()}",
                    f"-DCMAKE_CUDA_ARCHITECTURES={info['cuda_architectures'] or '90'}",
                    f"-DSPHCORE_CUDA_PASS_OPTIONS={';'.join(b.get('cuda_pass_options', '').split())}",
                ]  # fmt: skip
            for argv in (configure, ["cmake", "--build", str(Path(tmp) / "build"), "-j", str(jobs)]):
                done = subprocess.run(argv, capture_output=True, text=True)
                if done.returncode != 0:
                    log = path.parent / f"{name}.build.log"
                    log.write_text(done.stdout + done.stderr)
                    raise InputError(
                        f'building the effect set {name} failed (the log: {log}); add "{spec}" to the CMake '
                        f"option SPHCORE_EFFECT_SETS and reinstall instead (README, 'Compiled effect sets')"
                    )
            os.replace(out, path)
        print(f"sphcore: built {name} in {time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)
