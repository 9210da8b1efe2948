# SPDX-License-Identifier: BSD-3-Clause
"""Shared fixtures of the Python test suite: the backends this build can run, the reference data folder, and a
helper that runs the `sphcore` command line in a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import sphcore

#: tests/data: reference data copied from the validation collection (never the package's own copy).
DATA_DIR = Path(__file__).resolve().parent.parent / "data"


def data_path(name: str) -> Path:
    """Path of a file in tests/data; fails the test (not skips it) when the file is missing."""
    path = DATA_DIR / name
    assert path.is_file(), f"reference data {path} is missing"
    return path


def available_backends() -> list[str]:
    info = sphcore.build_info()
    out = ["omp"]
    if "cuda" in info["backends"] and info["gpus"]:
        out.append("cuda")
    return out


@pytest.fixture(scope="session")
def backends() -> list[str]:
    """["omp"], plus "cuda" when this build has the CUDA backend and a GPU is visible."""
    return available_backends()


@pytest.fixture(scope="session")
def data_dir() -> Path:
    assert DATA_DIR.is_dir(), f"{DATA_DIR} is missing"
    return DATA_DIR


def run_cli(*args: str, cwd: str | os.PathLike | None = None, timeout: float = 120,
            **kwargs) -> subprocess.CompletedProcess:
    """Runs `python -m sphcore ARGS` with this interpreter and returns the completed process (text output)."""
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "2")
    return subprocess.run([sys.executable, "-m", "sphcore", *args], capture_output=True, text=True, cwd=cwd,
                          env=env, timeout=timeout, **kwargs)


def assert_bad_input(proc: subprocess.CompletedProcess, *words: str) -> None:
    """The CLI refused its input: exit code 2, no traceback, and every word in the message."""
    assert proc.returncode == 2, f"exit {proc.returncode}\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    assert "Traceback" not in proc.stderr
    for w in words:
        assert w in proc.stderr, f"{w!r} not in the message: {proc.stderr}"


def pytest_generate_tests(metafunc):
    """A test that takes an argument `backend` runs once per available backend."""
    if "backend" in metafunc.fixturenames:
        metafunc.parametrize("backend", available_backends())
