# SPDX-License-Identifier: BSD-3-Clause
"""Issue 25, item 1: faults that lose nothing.

- a full disk (a write failing with ENOSPC) or a read-only folder (EROFS) mid-run stops the run with exit code 1
  and one line naming the file, the cause and the last checkpoint with the resume command; no traceback, the last
  snapshot and checkpoint intact, and `--resume` then gives the uninterrupted run bitwise;
- a real file-size limit (RLIMIT_FSIZE) on the first snapshot: the same line, saying no checkpoint exists yet,
  and run.json (written at the start) says what the run was;
- a dx too small for the memory is refused before allocating, with the count and the memory it needs (exit 2):
  a lattice the host could not build, and a solver whose memory plan exceeds the free memory;
- the first checkpoint comes after a minute of wall time at most, whatever the intervals."""

from __future__ import annotations

import importlib
import json
import os
import re
import resource
import subprocess
import sys

import pytest
from test_restart import T2, assert_same_run

import sphcore.engine.backends as backends
import sphcore.model.resources as resources
from sphcore import InputError, geometry, load_scene, run_scene
from sphcore.apps.cli import main

runner = importlib.import_module("sphcore.run.runner")  # sphcore.run is also the function run()

ARGS = ["--set", "dx=0.005", "--set", f"t_end={T2}", "--set", "output_interval=0.02", "--quiet"]


def run(out, env=None, limit=None):
    def set_limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return subprocess.run(
        [sys.executable, "-m", "sphcore", "run", "dam-break-2d", "--out", str(out), *ARGS],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        preexec_fn=set_limit if limit else None,
    )


def one_line_error(proc) -> str:
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sphcore: error: cannot write "), proc.stderr
    return lines[0]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("faults") / "whole"
    assert run(out).returncode == 0
    return out


@pytest.mark.parametrize("victim, cause", [("snapshot_00003.h5:1", "No space left on device"),
                                           ("checkpoint.h5:3", "Read-only file system")])  # fmt: skip
def test_full_or_read_only_disk_mid_run(tmp_path, uninterrupted, victim, cause):
    out = tmp_path / "run"
    code = [] if "snapshot" in victim else [":EROFS"]
    proc = run(out, env=dict(os.environ, SPHCORE_TEST_FAIL_WRITE=victim + "".join(code)))
    line = one_line_error(proc)
    name = victim.split(":")[0]
    assert re.search(rf"{name}: {cause}; the last checkpoint \(t = 0\.040\d* s\) is in {out};", line), line
    assert line.endswith(f"free space and run sphcore run --resume {out}")
    assert not list(out.glob(".*.tmp")) and not list((out / "particles").glob(".*.tmp"))
    assert json.loads((out / "run.json").read_text())["status"] == "running"
    resumed = subprocess.run(
        [sys.executable, "-m", "sphcore", "run", "--resume", str(out), "--quiet"], capture_output=True, text=True
    )
    assert resumed.returncode == 0, resumed.stderr
    assert_same_run(uninterrupted, out)


def test_file_size_limit_at_the_first_snapshot(tmp_path):
    """A real file-size limit (the system's EFBIG; when HDF5 wrote to the disk itself, h5py raised while closing
    the file and the process later died with a segmentation fault): one line, and run.json from the start says
    what ran."""
    out = tmp_path / "run"
    line = one_line_error(run(out, limit=16 * 1024))
    assert "snapshot_00000.h5: File too large; no checkpoint was written yet" in line, line
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "running" and record["case"] == "dam-break-2d" and record["steps"] == 0
    assert not (out / "checkpoint.h5").exists() and not list((out / "particles").glob(".*.tmp"))


def test_a_lattice_the_host_cannot_build_is_refused(monkeypatch):
    monkeypatch.setattr(resources, "host_available_bytes", lambda: 10**6)
    with pytest.raises(InputError, match=r"would hold 1,000,000 particles, .* GiB to build, .* use a larger dx"):
        geometry.lattice_box((0, 0, 0), (1, 1, 1), 0.01)
    with pytest.raises(InputError, match="a wall at spacing"):
        geometry.wall_rectangle((0, 0, 0), (1, 0, 0), (0, 1, 0), 0.001)


def test_a_run_that_does_not_fit_is_refused_before_allocating(monkeypatch, tmp_path, capsys):
    scene = load_scene("dam-break-2d", {"dx": 0.005})
    n = len(scene.fluid) + len(scene.walls)
    need = backends.planned_bytes(scene, "omp", "double", n)
    monkeypatch.setattr(backends, "host_available_bytes", lambda: need - 1)
    out = tmp_path / "run"
    assert main(["run", "dam-break-2d", "--out", str(out), "--set", "dx=0.005", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{n:,} particles" in err and "GiB in double" in err and "use a larger dx" in err, err
    assert not out.exists()  # nothing written
    # domains in one process hold at least the undivided run: refused alike
    assert main(["run", "dam-break-2d", "--out", str(out), "--set", "dx=0.005", "--domains", "2", "--quiet"]) == 2
    assert f"{n:,} particles" in capsys.readouterr().err and not out.exists()
    monkeypatch.setattr(backends, "host_available_bytes", lambda: need)
    assert main(["run", "dam-break-2d", "--out", str(out), "--set", "dx=0.005", "--set", "t_end=0.002"]) == 0


def test_first_checkpoint_within_the_wall_time_limit(monkeypatch, tmp_path):
    """Snapshots off and no interval: the only checkpoint would be the last; the wall-time limit (here 0 s) brings
    the first one at the first step boundary the loop sees, and no other until the end."""
    times = []
    original = runner._Run.checkpoint

    def spy(self, state, wall_start):
        times.append(float(self.solver.time))
        original(self, state, wall_start)

    monkeypatch.setattr(runner, "FIRST_CHECKPOINT_WALL_S", 0.0)
    monkeypatch.setattr(runner._Run, "checkpoint", spy)
    scene = load_scene("dam-break-2d", {"dx": 0.005, "t_end": 0.02, "output_interval": 0.0})
    run_scene(scene, tmp_path / "run", progress=False)
    assert len(times) == 2 and times[0] < 0.02 <= times[1], times
