# SPDX-License-Identifier: BSD-3-Clause
"""Shared fixtures of the Python test suite: the backends this build can run, the reference data folder, and a
helper that runs the `sphcore` command line in a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

# Effect sets are not built on demand in the test workers: a test that asks for a set the build lacks expects the
# message that names SPHCORE_EFFECT_SETS, and a set loaded into a worker would be "compiled" for the tests after it.
# test_effect_sets_on_demand.py builds in processes of its own, into a cache of its own; nothing touches the
# user's cache.
os.environ["SPHCORE_BUILD_ON_DEMAND"] = "0"
os.environ["XDG_CACHE_HOME"] = tempfile.mkdtemp(prefix="sphcore-test-cache-")

import sphcore  # noqa: E402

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


@pytest.fixture(scope="session")
def channel_inflow_run(tmp_path_factory):
    """channel-inflow at its defaults (no snapshots), run once for every test that reads it (test_inflow's
    discharge and balance, test_gauges' discharge gauge): (scene, run.json record, gauges.csv columns, folder)."""
    import numpy as np

    from sphcore import load_scene, run_scene

    out = tmp_path_factory.mktemp("channel-inflow")
    scene = load_scene("channel-inflow", {"output_interval": 0.0})
    record = run_scene(scene, out, progress=False)
    rows = np.genfromtxt(out / "gauges.csv", delimiter=",", names=True)
    return scene, record, {k: rows[k] for k in rows.dtype.names}, out


def run_cli(
    *args: str, cwd: str | os.PathLike | None = None, timeout: float = 120, process: bool = False, **kwargs
) -> subprocess.CompletedProcess:
    """The `sphcore` command with ARGS, as a completed process (exit code, text stdout and stderr).

    In this interpreter by default (sphcore.apps.cli.main with the streams captured and cwd changed, as `python -m
    sphcore` would run it: a SystemExit gives its code, an exception escaping main exit code 1 and its traceback
    on stderr), which saves a new interpreter per call; `process=True` runs `python -m sphcore ARGS` in a new one
    (for what only a real process shows: signals, umask, the console script, a timeout)."""
    if process:
        env = dict(os.environ)
        env.setdefault("OMP_NUM_THREADS", "2")
        return subprocess.run(
            [sys.executable, "-m", "sphcore", *args],
            capture_output=True,
            text=True,
            cwd=cwd,
            env=env,
            timeout=timeout,
            **kwargs,
        )
    import contextlib
    import io
    import traceback
    import warnings

    from sphcore.apps import cli

    assert not kwargs, f"in-process runs take no {sorted(kwargs)}: pass process=True"
    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        # a new interpreter's warning filters, not pytest's "error": a warning prints, as it would for a user
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings():
            warnings.resetwarnings()
            try:
                code = cli.main(list(args))
            except SystemExit as exc:  # argparse's usage errors, or an explicit exit
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            except Exception:  # what would escape to the interpreter: a traceback and exit code 1
                traceback.print_exc()
                code = 1
    finally:
        os.chdir(here)
    return subprocess.CompletedProcess(
        ["sphcore", *args], code if code is not None else 0, out.getvalue(), err.getvalue()
    )


def assert_bad_input(proc: subprocess.CompletedProcess, *words: str) -> None:
    """The CLI refused its input: exit code 2, no traceback, and every word in the message."""
    assert proc.returncode == 2, f"exit {proc.returncode}\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    assert "Traceback" not in proc.stderr
    for w in words:
        assert w in proc.stderr, f"{w!r} not in the message: {proc.stderr}"


# ---- skips: where CI asks for it, only the GPU tests may skip ------------------------------------------------
#: SPHCORE_STRICT_SKIPS=1 (set by .ci/run): a skipped test that is not a GPU test fails the session, so a test
#: CI is meant to run (the MPI tests when mpirun is missing, a test that always skips) cannot vanish quietly.
STRICT_SKIPS = os.environ.get("SPHCORE_STRICT_SKIPS") == "1"
#: The skips allowed in strict mode: tests marked cuda, or skipped for want of a GPU.
ALLOWED_SKIP_REASON = "no CUDA backend or no visible GPU"
_unexpected_skips: list[str] = []


def pytest_runtest_logreport(report):
    if not report.skipped or getattr(report, "wasxfail", None):
        return
    reason = str(report.longrepr[2]) if isinstance(report.longrepr, tuple) else str(report.longrepr)
    if "cuda" in report.keywords or ALLOWED_SKIP_REASON in reason:
        return
    _unexpected_skips.append(f"{report.nodeid}: {reason}")


def pytest_terminal_summary(terminalreporter):
    if _unexpected_skips:
        word = "FAILED (SPHCORE_STRICT_SKIPS=1)" if STRICT_SKIPS else "allowed here; CI fails on them"
        terminalreporter.section(f"skips that are not GPU tests: {word}")
        for line in _unexpected_skips:
            terminalreporter.line(line)


def pytest_sessionfinish(session, exitstatus):
    if STRICT_SKIPS and _unexpected_skips and exitstatus == 0:
        session.exitstatus = 1


def pytest_generate_tests(metafunc):
    """A test that takes an argument `backend` runs once per available backend."""
    if "backend" in metafunc.fixturenames:
        metafunc.parametrize("backend", available_backends())


def checkpoint_particles(folder: Path, names=("id", "kind", "pos", "vel", "rho")) -> dict:
    """The particles of a run folder's checkpoint.h5, these fields, in id order (whatever the domains that wrote
    it), for comparing two runs bit for bit."""
    import h5py
    import numpy as np

    with h5py.File(Path(folder) / "checkpoint.h5") as f:
        order = np.argsort(f["fields"]["id"][()])
        return {k: f["fields"][k][()][order] for k in names}
