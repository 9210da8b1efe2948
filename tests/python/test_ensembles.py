# SPDX-License-Identifier: BSD-3-Clause
"""Issue 30, ensembles on Dask distributed (sphcore.apps.engines, docs/ensembles.md), at toy size on the CPU.

- A local cluster of 2 workers runs a 6-member study (a list of runs, one of them made to fail: a dx that does
  not divide the channel); the failure is reported with its reason and the 5 others equal the same members run
  one at a time by the built-in runner bitwise (gauges.csv, the metric); every row names its worker.
- A worker killed (SIGKILL) while its member runs: the member dies with it (no orphan), the scheduler runs it
  again on the restarted worker or reports it; study.csv stays whole (every member once, no member twice); and
  `sphcore study --resume` completes the study, running only what did not finish.
- An unfinished member (a time-out) stays `.partial` with its checkpoint and `--resume` continues it from there.
- Bad engine options are refused before anything runs (exit 2).
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import run_cli

from sphcore.apps import study

pytest.importorskip("distributed")

RUNS = [
    {"dx": 0.0002, "h_over_dx": 1.5},
    {"dx": 0.0002, "h_over_dx": 2.0},
    {"dx": 0.0003, "h_over_dx": 1.5},  # does not divide the 1 mm channel: fails in its member
    {"dx": 0.0001, "h_over_dx": 1.5},
    {"dx": 0.0001, "h_over_dx": 2.0},
    {"dx": 0.0002, "h_over_dx": 1.3},
]


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def one_thread(monkeypatch):
    monkeypatch.setenv("OMP_NUM_THREADS", "1")


def test_a_local_cluster_gives_the_serial_results(tmp_path, one_thread):
    common = dict(overrides={"t_end": 0.06}, progress=False, metric="profile")
    dask_rows = study.run_study("poiseuille-2d", runs=RUNS, out=tmp_path / "dask", engine="dask", jobs=2, **common)
    serial = study.run_study("poiseuille-2d", runs=RUNS, out=tmp_path / "serial", engine="local", jobs=1, **common)
    assert [r["status"] for r in dask_rows] == ["ok", "ok", "failed", "ok", "ok", "ok"]
    assert "must divide the channel width" in dask_rows[2]["error"]
    assert {r["worker"] for r in dask_rows if r["status"] == "ok"} <= {"cpu-0", "cpu-1"}
    assert {r["worker"] for r in serial} == {"local-0"}
    for d, s in zip(dask_rows, serial):
        assert d["member"] == s["member"] and d["status"] == s["status"]
        if d["status"] == "ok":
            assert d["metric"] == s["metric"]  # bitwise: the same member wherever it ran
            assert digest(tmp_path / "dask" / d["run_dir"] / "gauges.csv") == digest(
                tmp_path / "serial" / s["run_dir"] / "gauges.csv"
            )
    csv = study.read_csv(tmp_path / "dask" / "study.csv")
    assert [r["member"] for r in csv] == [r["member"] for r in dask_rows]
    assert csv[0]["worker"] in ("cpu-0", "cpu-1") and csv[0]["host"]
    assert "a list of 6 runs" in (tmp_path / "dask" / "study.md").read_text()


def _member_processes(spec_dir: Path) -> list[int]:
    pids = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            cmd = (proc / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"sphcore.apps.study_member" in cmd and any(str(spec_dir).encode() in c for c in cmd):
            pids.append(int(proc.name))
    return pids


def _parent(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_killed_worker_loses_nothing_and_resume_completes(tmp_path, one_thread):
    out = tmp_path / "st"
    args = ["study", "poiseuille-2d", "--grid", "h_over_dx=1.3,1.4,1.5,2.0", "--set", "dx=0.00005"]
    args += ["--set", "t_end=0.8", "--metric", "profile", "--engine", "dask", "--jobs", "2", "--out", str(out)]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "sphcore", *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, text=True
    )
    victim = worker = None
    deadline = time.time() + 60
    while time.time() < deadline and victim is None:
        pids = _member_processes(out / "runs")
        if pids:
            victim = pids[0]
            time.sleep(1.0)  # into its run (its start-up takes about 1.5 s, its loop about as long)
            worker = _parent(victim)
            os.kill(worker, signal.SIGKILL)
        time.sleep(0.1)
    assert victim is not None, "no member process appeared"
    output, _ = proc.communicate(timeout=180)
    assert proc.returncode in (0, 1), output
    for _ in range(50):  # the member died with its worker (PR_SET_PDEATHSIG), not left running as an orphan
        if not Path(f"/proc/{victim}").exists() or "Z" in Path(f"/proc/{victim}/stat").read_text().split()[2]:
            break
        time.sleep(0.1)
    else:
        pytest.fail(f"member process {victim} outlived its killed worker {worker}")
    rows = study.read_csv(out / "study.csv")
    assert sorted(r["member"] for r in rows) == sorted({r["member"] for r in rows}) and len(rows) == 4
    for r in rows:
        folder = out / r["run_dir"]
        if r["status"] == "ok":
            assert (folder / "member.json").is_file() and not folder.name.endswith(".partial")
        else:
            assert r["error"], r
    assert not [p for p in (out / "runs").iterdir() if p.name.endswith(".partial") and (out / "runs" / p.stem).exists()]
    res = run_cli("study", "--resume", str(out), "--engine", "dask", "--jobs", "2", timeout=180)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "resuming:" in res.stdout
    again = study.read_csv(out / "study.csv")
    assert len(again) == 4 and all(r["status"] == "ok" for r in again), again
    for before, after in zip(sorted(rows, key=lambda r: r["member"]), sorted(again, key=lambda r: r["member"])):
        if before["status"] == "ok":  # a finished member is not run again
            assert before["member_time_s"] == after["member_time_s"]


def test_a_timed_out_member_resumes_from_its_checkpoint(tmp_path, one_thread):
    out = tmp_path / "st"
    common = dict(overrides={"dx": 0.00005, "t_end": 3.0, "checkpoint_wall_interval": 0.5}, progress=False)
    rows = study.run_study("poiseuille-2d", runs=[{"h_over_dx": 1.5}], out=out, engine="local", timeout=3.0, **common)
    assert rows[0]["status"] == "failed" and "timed out" in rows[0]["error"]
    partial = out / "runs" / "00_h_over_dx=1.5.partial"
    assert (partial / "checkpoint.h5").is_file(), "a member killed part-way keeps its checkpoint"
    assert "continues it from its checkpoint" in rows[0]["error"]
    rows = study.run_study(None, out=out, engine="local", resume=True, timeout=120, progress=False)
    assert rows[0]["status"] == "ok", rows[0]["error"]
    final = out / "runs" / "00_h_over_dx=1.5"
    assert final.is_dir() and not partial.exists()
    assert "resuming from checkpoint.h5" in (final / "member.log").read_text()
    record = json.loads((final / "run.json").read_text())
    assert record["resumed_at"] and record["t_end_s"] >= 3.0


@pytest.mark.parametrize(
    "args, words",
    [
        (["--engine", "spark"], "invalid choice"),
        (["--engine", "local", "--scheduler", "tcp://127.0.0.1:1"], "needs the Dask engine"),
        (["--workers-per-gpu", "0"], "at least 1"),
        (["--scheduler", "tcp://127.0.0.1:9"], "no Dask scheduler answered"),
    ],
)
def test_bad_engine_options(tmp_path, args, words):
    res = run_cli("study", "poiseuille-2d", "--grid", "dx=0.0002", "--out", str(tmp_path / "st"), *args, timeout=120)
    assert res.returncode == 2, res.stdout + res.stderr
    assert words in res.stderr
