# SPDX-License-Identifier: BSD-3-Clause
"""Effect sets built on demand (issue 24; engine/effect_sets.py, cpp/plugin): a run that needs a set this build
did not compile builds its CPU pair loop into the user cache, says so, loads it and runs; a later run loads it
from the cache without building and gives the same state bit for bit; `sphcore info` lists it; with
SPHCORE_BUILD_ON_DEMAND=0 the run stops with the message it always gave. Every run is its own process, so no
test worker holds a loaded set (the other tests see the compiled sets only). The build takes about a minute on
2 cores (tests/README.md's budget)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import sphcore

SET = "cubic-laminar-lj"  # not among the default SPHCORE_EFFECT_SETS
OVERRIDES = {"kernel": "cubic", "viscosity": "laminar", "t_end": 0.01, "output_interval": 0.0}

RUN = """
import sys, json, numpy as np
from sphcore import load_scene, make_solver
scene = load_scene("still-tank-2d", json.loads(sys.argv[1]))
solver = make_solver(scene)
solver.advance(1e30, 40)
order = np.argsort(solver.field("id", 2))
np.save(sys.argv[2], np.concatenate([solver.field(k, 2)[order].reshape(len(order), -1) for k in ("pos", "vel", "rho")], axis=1))
print("kernel", solver.kernel_name)
"""


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    if SET in sphcore.build_info()["effect_sets"]:
        pytest.fail(f"{SET} is compiled in this build: choose a set the default build lacks for this test")
    return tmp_path_factory.mktemp("xdg-cache")


def run(cache, out, **env) -> subprocess.CompletedProcess:
    e = dict(os.environ, XDG_CACHE_HOME=str(cache), OMP_NUM_THREADS="2", SPHCORE_BUILD_ON_DEMAND="1")
    e.update(env)
    return subprocess.run([sys.executable, "-c", RUN, json.dumps(OVERRIDES), str(out)], capture_output=True,
                          text=True, env=e, timeout=900)  # fmt: skip


def test_a_missing_set_is_built_once_then_loaded_from_the_cache(cache, tmp_path):
    first = run(cache, tmp_path / "first.npy")
    assert first.returncode == 0, first.stderr
    assert f"building the effect set {SET} for the CPU" in first.stderr and f"built {SET} in" in first.stderr
    assert f"kernel {SET}" in first.stdout
    built = list(cache.glob(f"sphcore/*/{SET}.so"))
    assert len(built) == 1
    again = run(cache, tmp_path / "again.npy")
    assert again.returncode == 0, again.stderr
    assert "building" not in again.stderr  # loaded from the cache
    a, b = np.load(tmp_path / "first.npy"), np.load(tmp_path / "again.npy")
    assert np.all(np.isfinite(a)) and np.array_equal(a, b)
    info = subprocess.run([sys.executable, "-m", "sphcore", "info"], capture_output=True, text=True,
                          env=dict(os.environ, XDG_CACHE_HOME=str(cache), SPHCORE_BUILD_ON_DEMAND="1"))  # fmt: skip
    listing = json.loads(info.stdout)
    assert SET in listing["effect_sets_cached"]["sets"] and SET not in listing["effect_sets"]


def test_building_on_demand_can_be_turned_off(tmp_path):
    off = run(tmp_path / "empty-cache", tmp_path / "x.npy", SPHCORE_BUILD_ON_DEMAND="0")
    assert off.returncode != 0
    assert "SPHCORE_BUILD_ON_DEMAND=0" in off.stderr and "SPHCORE_EFFECT_SETS" in off.stderr
    assert not (tmp_path / "empty-cache").exists()


def test_cuda_sets_have_their_own_library_in_the_cache(tmp_path, monkeypatch):
    """A CUDA set built on demand is `<set>-cuda.so` (its host and CUDA passes): the host backend may load it, the
    CUDA backend only that one, never the host-only `<set>.so`."""
    from sphcore.model import effect_sets

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    folder = effect_sets.cache_dir()
    folder.mkdir(parents=True)
    for name in ("a-b-lj.so", "c-d-lj-cuda.so"):
        (folder / name).write_bytes(b"")
    assert effect_sets.cached_sets("omp") == ["a-b-lj", "c-d-lj"]
    assert effect_sets.cached_sets("cuda") == ["c-d-lj"]
    assert effect_sets.cached_path("c-d-lj", "cuda").name == "c-d-lj-cuda.so"
    assert effect_sets.cached_path("c-d-lj").name == "c-d-lj.so"


def test_a_cuda_set_is_refused_with_why_where_it_cannot_be_built(monkeypatch):
    """Without a CUDA backend, or without nvcc, a CUDA set cannot be built on demand, and the reason says so."""
    from sphcore.model import effect_sets

    monkeypatch.setenv("SPHCORE_BUILD_ON_DEMAND", "1")
    why = effect_sets.why_not_buildable("cuda")
    if "cuda" not in sphcore.build_info()["backends"]:
        assert why is not None and "no CUDA backend" in why and "SPHCORE_ENABLE_CUDA=ON" in why
    else:
        monkeypatch.setenv("PATH", "/nonexistent")
        monkeypatch.delenv("CUDACXX", raising=False)
        monkeypatch.setattr(effect_sets, "cuda_compiler", lambda: None)
        why = effect_sets.why_not_buildable("cuda")
        assert why is not None and ("nvcc" in why or "CMake" in why)
    assert effect_sets.why_not_buildable("omp") is None or "CUDA" not in effect_sets.why_not_buildable("omp")
