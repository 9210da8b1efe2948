# SPDX-License-Identifier: BSD-3-Clause
"""sphcore.build_info() and `sphcore info` (CONTRACT.md: Python, Command line)."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import run_cli

import sphcore
from sphcore import load_scene

CONTRACT_KEYS = ("backends", "precisions", "effect_sets", "cuda_version", "gpus")


def test_build_info_has_contract_keys():
    info = sphcore.build_info()
    assert isinstance(info, dict)
    missing = [k for k in CONTRACT_KEYS if k not in info]
    assert not missing, f"build_info() lacks {missing}"
    assert isinstance(info["backends"], list) and all(isinstance(b, str) for b in info["backends"])
    assert isinstance(info["precisions"], list)
    assert isinstance(info["effect_sets"], list) and info["effect_sets"], "no compiled effect set"
    assert info["cuda_version"] is None or isinstance(info["cuda_version"], str)
    assert isinstance(info["gpus"], list)


def test_build_info_backends_and_precisions():
    info = sphcore.build_info()
    assert "omp" in info["backends"]
    assert set(info["backends"]) <= {"omp", "cuda"}
    assert "float" in info["precisions"] and "double" in info["precisions"]
    # The default effect set every case uses without options (CMakeLists.txt's default list).
    assert "wendland-artificial-lj" in info["effect_sets"]
    if "cuda" not in info["backends"]:
        assert info["cuda_version"] is None and info["gpus"] == []


def test_build_info_returns_a_fresh_dict():
    a = sphcore.build_info()
    a["backends"].append("bogus")
    assert "bogus" not in sphcore.build_info()["backends"]


def _leading_json(text: str) -> dict:
    """The JSON object at the start of `text` (info prints a line of case names after it)."""
    obj, _ = json.JSONDecoder().raw_decode(text.lstrip())
    return obj


def test_cli_info_prints_build_json():
    p = run_cli("info", timeout=60)
    assert p.returncode == 0, p.stderr
    info = _leading_json(p.stdout)
    assert "backends" in info
    assert info["backends"] == sphcore.build_info()["backends"]
    for key in CONTRACT_KEYS:
        assert key in info
    assert "dam-break-2d" in p.stdout and "dam-break-2d-ko" in p.stdout  # the built-in case list


def _check_case_info(stdout: str) -> None:
    out = json.loads(stdout)
    a = 0.05715
    dx = a / 40  # the case's default spacing
    assert out["n_fluid"] == round(a / dx) * round(2 * a / dx)  # 40 x 80 lattice
    assert out["n_wall"] > 0
    # automatic sound speed: 10 x sqrt(2 g H), H = 2a
    assert out["sound_speed_m_s"] == pytest.approx(10 * math.sqrt(2 * 9.81 * 2 * a), rel=1e-9)
    assert 0 < out["estimated_dt_s"] < 1e-3
    # acoustic criterion of the default preset: 0.4 h / (c (1 + 0.6 alpha) + U), h = 1.5 dx
    u = math.sqrt(2 * 9.81 * 2 * a)
    assert out["estimated_dt_s"] == pytest.approx(0.4 * 1.5 * dx / (10 * u * (1 + 0.006) + u), rel=1e-9)


def test_cli_info_case_module():
    p = run_cli("info", "dam-break-2d", timeout=60)
    assert p.returncode == 0, p.stderr
    for key in ("n_fluid", "sound_speed_m_s", "estimated_dt_s"):
        assert f'"{key}"' in p.stdout
    _check_case_info(p.stdout)


def test_cli_info_counts_the_inflow():
    """channel-inflow's inlet brings Q t_end / dx^2 particles in by t_end (10 per layer, 1600 at the defaults):
    the memory and time estimates count them."""
    p = run_cli("info", "channel-inflow", timeout=60)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["n_inflow_by_t_end"] == 1600
    n = out["n_fluid"] + out["n_wall"] + out["n_inflow_by_t_end"]
    scene = load_scene("channel-inflow", {})
    plan = sphcore._core.memory_plan(scene.solver_config("omp", "double"), n, out["n_wall"])
    assert out["estimated_memory_MiB"]["double"] == pytest.approx(sum(p["bytes"] for p in plan) / 2**20, abs=1e-3)
    assert out["estimated_bytes_per_particle"]["float"] < out["estimated_bytes_per_particle"]["double"]


def _console_script() -> str | None:
    beside = Path(sys.executable).parent / "sphcore"
    if beside.is_file():
        return str(beside)
    return shutil.which("sphcore")


def test_console_script_info_case():
    exe = _console_script()
    if exe is None:
        pytest.skip("the sphcore console script is not installed beside this interpreter")
    p = subprocess.run([exe, "info", "dam-break-2d"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    _check_case_info(p.stdout)


def test_cli_info_unknown_case_is_bad_input():
    p = run_cli("info", "no-such-case", timeout=60)
    assert p.returncode == 2
    assert "dam-break-2d" in p.stderr
    assert "Traceback" not in p.stderr


def test_cli_info_case_measures_a_rate():
    """`sphcore info CASE --measure omp` times a few steps and turns the rate into a run-time estimate."""
    import json

    p = run_cli("info", "dam-break-2d", "--set", "dx=0.005", "--measure", "omp", timeout=60)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    m = out["measured"]
    assert m["backend"] == "omp" and m["steps_timed"] == 5 and m["particle_steps_per_s"] > 0
    n = out["n_fluid"] + out["n_wall"]
    assert m["estimated_run_time_s"] == pytest.approx(n * out["estimated_steps"] / m["particle_steps_per_s"], rel=0.01)


def test_openmp_threads_sleep_instead_of_spinning():
    """Importing sphcore sets a short OpenMP spin before waiting threads sleep (on a shared machine spinning
    threads took the cores the others needed: 4.8x slower under a load of 4 on 2 cores, 1.6-1.8x with it), before
    the OpenMP runtime reads its settings; a user's own setting wins. libgomp (gcc builds) shows what it read."""
    code = "import sphcore; sphcore._core.build_info()"
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "KMP_BLOCKTIME")}

    def shown(**extra) -> str:
        done = subprocess.run(
            [sys.executable, "-c", code],
            env=dict(env, OMP_DISPLAY_ENV="verbose", **extra),
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert done.returncode == 0, done.stderr
        return done.stderr

    if "GNU" not in sphcore.build_info()["cxx_compiler"]:
        pytest.fail("this test reads libgomp's OMP_DISPLAY_ENV output; add the runtime of this compiler")
    assert "GOMP_SPINCOUNT = '3000'" in shown()
    assert "GOMP_SPINCOUNT = '12345'" in shown(GOMP_SPINCOUNT="12345")
    assert "OMP_WAIT_POLICY = 'ACTIVE'" in shown(OMP_WAIT_POLICY="active")
