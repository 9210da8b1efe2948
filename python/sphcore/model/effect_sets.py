# SPDX-License-Identifier: BSD-3-Clause
"""Effect sets this build has or can have: the compiled ones (sphcore.build_info()["effect_sets"]), the ones built
on demand into the user cache for this build (engine/effect_sets.py builds and loads them), and whether a missing
one can be built here. A set built on demand is the CPU pair loop of one set (2D and 3D, float and double), made
from the installed sources with this build's compiler and build type (cpp/plugin); for a CUDA run (a build with
CUDA, its nvcc still there) the same with the set's CUDA pair loops beside (`<set>-cuda.so`).
`SPHCORE_BUILD_ON_DEMAND=0` turns building off (a machine without compilers), and a run that needs a missing set
then stops as before."""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

from .. import _core

PACKAGE = Path(__file__).resolve().parents[1]


def cache_root() -> Path:
    """$XDG_CACHE_HOME/sphcore, or ~/.cache/sphcore."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "sphcore"


def cache_dir() -> Path:
    """This build's folder in the cache: a set built for another build (version, compiler, layout) is not used."""
    info = _core.build_info()
    abi = info["effect_set_builds"]["abi"]
    return cache_root() / f"{info['version']}-{hashlib.sha256(abi.encode()).hexdigest()[:12]}"


def cached_path(name: str, backend: str = "omp") -> Path:
    """The set's library in the cache: `<set>.so` (host passes), `<set>-cuda.so` (host and CUDA passes)."""
    return cache_dir() / (f"{name}-cuda.so" if backend == "cuda" else f"{name}.so")


def cached_sets(backend: str = "omp") -> list[str]:
    """The sets built on demand for this build, in the cache, that the backend can load (a CUDA set's library
    holds its host passes too)."""
    folder = cache_dir()
    if not folder.is_dir():
        return []
    cuda = sorted(p.name[: -len("-cuda.so")] for p in folder.glob("*-cuda.so"))
    if backend == "cuda":
        return cuda
    return sorted(set(cuda) | {p.stem for p in folder.glob("*.so") if not p.name.endswith("-cuda.so")})


def cache_listing() -> dict:
    """What `sphcore info` shows of the cache: its folder, the sets built there for this build, and whether a
    missing set is built on demand here ("on", or why not)."""
    out = {"folder": str(cache_dir()), "sets": cached_sets(), "on_demand": why_not_buildable() or "on"}
    if "cuda" in _core.build_info()["backends"]:
        out["cuda_sets"] = cached_sets("cuda")
        out["cuda_on_demand"] = why_not_buildable("cuda") or "on"
    return out


def sources() -> Path | None:
    """The sources a set is built from: the installed copy (sphcore/_cxx, in a wheel) or those this build was made
    from (an editable install or a source tree); None when neither is there."""
    built_from = _core.build_info()["effect_set_builds"]["source_dir"]
    for root in [PACKAGE / "_cxx"] + ([Path(built_from)] if built_from else []):
        plugin, vocabulary = root / "cpp" / "plugin" / "CMakeLists.txt", root / "cpp" / "sphcore" / "effects.json"
        if plugin.is_file() and vocabulary.is_file():
            return root
    return None


def cuda_compiler() -> str | None:
    """The nvcc that built this build's CUDA backend when it is still there, else nvcc on the PATH (or CUDACXX)."""
    built_with = _core.build_info()["effect_set_builds"].get("cuda_compiler_path") or ""
    found = (shutil.which(c) for c in (built_with, os.environ.get("CUDACXX", ""), "nvcc") if c)
    return next((f for f in found if f), None)


def why_not_buildable(backend: str = "omp") -> str | None:
    """None when a missing set can be built here for the backend, else why not (for the message that stops the
    run)."""
    if os.environ.get("SPHCORE_BUILD_ON_DEMAND", "1").strip() in ("0", "off", "no", "false"):
        return "building effect sets on demand is off (SPHCORE_BUILD_ON_DEMAND=0)"
    if shutil.which("cmake") is None:
        return "building it on demand needs CMake, which is not on the PATH (pip install cmake)"
    compiler = _core.build_info()["effect_set_builds"]["cxx_compiler_path"]
    if not compiler or shutil.which(compiler) is None:
        return f"building it on demand needs the compiler that built sphcore ({compiler or 'unknown'}), not found here"
    if sources() is None:
        return "building it on demand needs sphcore's C++ sources, which this installation lacks"
    if backend == "cuda":
        if "cuda" not in _core.build_info()["backends"]:
            return "this build has no CUDA backend (reinstall with SPHCORE_ENABLE_CUDA=ON)"
        if cuda_compiler() is None:
            return "building its CUDA passes needs nvcc, which is not on the PATH (or set CUDACXX)"
        if not (sources() / "cuda" / "backend_cuda.cuh").is_file():
            return "building its CUDA passes needs sphcore's CUDA headers, which this installation lacks"
    return None
