# SPDX-License-Identifier: BSD-3-Clause
"""The skip policy of CI (tests/README.md): with SPHCORE_STRICT_SKIPS=1 a skipped test that is not a GPU test
fails the session (a missing mpirun, a case that always skips), a skipped GPU test does not; without it the same
skips are listed and pass. Runs this suite's own conftest on a small test file in a pytest of its own."""

from __future__ import annotations

from pathlib import Path

pytest_plugins = ["pytester"]

FILE = """
import pytest

def test_runs():
    pass

@pytest.mark.cuda
def test_needs_a_gpu():
    pytest.skip("no CUDA backend or no visible GPU")

def test_gpu_by_reason():
    pytest.skip("no CUDA backend or no visible GPU")
"""
MPI_SKIP = """
def test_mpi():
    pytest.skip("no mpirun (Open MPI) on this machine")
"""


def run(pytester, monkeypatch, strict: bool, body: str):
    pytester.makeconftest((Path(__file__).parent / "conftest.py").read_text())
    pytester.makeini("[pytest]\nmarkers =\n    cuda: needs a GPU\n")
    pytester.makepyfile(test_sample=body)
    monkeypatch.setenv("SPHCORE_STRICT_SKIPS", "1" if strict else "0")
    return pytester.runpytest_subprocess("-p", "no:cacheprovider")


def test_gpu_skips_are_allowed(pytester, monkeypatch):
    result = run(pytester, monkeypatch, True, FILE)
    result.assert_outcomes(passed=1, skipped=2)
    assert result.ret == 0


def test_any_other_skip_fails_in_strict_mode(pytester, monkeypatch):
    result = run(pytester, monkeypatch, True, FILE + MPI_SKIP)
    result.assert_outcomes(passed=1, skipped=3)
    assert result.ret != 0
    result.stdout.fnmatch_lines(["*skips that are not GPU tests: FAILED*", "*test_mpi: Skipped: no mpirun*"])


def test_outside_ci_the_skip_is_listed_and_passes(pytester, monkeypatch):
    result = run(pytester, monkeypatch, False, FILE + MPI_SKIP)
    assert result.ret == 0
    result.stdout.fnmatch_lines(["*skips that are not GPU tests: allowed here; CI fails on them*"])
