# SPDX-License-Identifier: BSD-3-Clause
"""Issue 7: snapshots ParaView and meshio can open, atomic output, checkpoint and --resume.

- the XDMF file is read back by meshio's XDMF reader, and every dataset it references exists with the shape it
  states;
- a run to 2T, and a run to T then `--resume` to 2T, are bitwise equal (fields, counters, gauges.csv, every
  snapshot), for double and float, and with a per-particle effect field (alpha_vor);
- a run killed (SIGKILL) while writing a snapshot or a checkpoint leaves the earlier ones readable, and resuming
  it still gives the uninterrupted result bitwise;
- a missing, truncated, foreign, corrupt, other-version or other-case checkpoint, and a resume that changes a
  parameter, are refused with exit code 2 and a message that says what is wrong."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest
from conftest import assert_bad_input

from sphcore import load_scene, resume_run, run_scene
from sphcore.run.checkpoint import CheckpointError

# dam-break-2d at dx = 5 mm: 712 particles, about 270 steps per 0.05 s; snapshots every 0.02 s.
BASE = {"dx": 0.005, "output_interval": 0.02}
T1, T2 = 0.05, 0.1


def cli(*args, env=None, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "sphcore", *args], capture_output=True, text=True, env=env, cwd=cwd, timeout=300
    )


def run_direct(out, t_end, **extra):
    scene = load_scene("dam-break-2d", dict(BASE, t_end=t_end, **extra))
    return run_scene(scene, out, progress=False, precision=extra.get("_precision", "double"))


def checkpoint_fields(out: Path) -> dict:
    with h5py.File(out / "checkpoint.h5", "r") as f:
        fields = {k: v[()] for k, v in f["fields"].items()}
        fields["counters"] = f.attrs["counters"]
    return fields


def snapshot_data(out: Path) -> list[dict]:
    with h5py.File(out / "particles.h5", "r") as f:
        return [{k: f[g][k][()] for k in f[g]} | {"t": f[g].attrs["time_s"]} for g in sorted(f)]


def assert_same_run(a: Path, b: Path) -> None:
    fa, fb = checkpoint_fields(a), checkpoint_fields(b)
    assert fa.keys() == fb.keys()
    for k in fa:
        assert np.array_equal(fa[k], fb[k]), f"checkpoint field {k} differs"
    assert (a / "gauges.csv").read_bytes() == (b / "gauges.csv").read_bytes()
    sa, sb = snapshot_data(a), snapshot_data(b)
    assert len(sa) == len(sb) >= 4
    for x, y in zip(sa, sb):
        assert x.keys() == y.keys() and all(np.array_equal(x[k], y[k]) for k in x)
    ra, rb = (json.loads((d / "run.json").read_text()) for d in (a, b))
    for key in ("steps", "t_end_s", "force_passes", "dt", "volume_final_m3", "density_min", "density_max"):
        assert ra[key] == rb[key], key


def check_xdmf(out: Path) -> int:
    """Every HDF DataItem of particles.xdmf points at an existing dataset of the stated shape; returns the
    number of time steps."""
    root = ET.parse(out / "particles.xdmf").getroot()
    items = list(root.iter("DataItem"))
    assert items
    for item in items:
        assert item.get("Format") == "HDF"
        filename, path = item.text.strip().split(":")
        with h5py.File(out / filename, "r") as f:
            assert path in f, item.text
            assert list(f[path].shape) == [int(d) for d in item.get("Dimensions").split()], item.text
    return len([g for g in root.iter("Grid") if g.get("GridType") == "Uniform"])


# ---- snapshots -----------------------------------------------------------------------------------------
def test_xdmf_read_back_by_meshio(tmp_path):
    meshio = pytest.importorskip("meshio")
    out = tmp_path / "run"
    record = run_direct(out, T1, viscosity="vorticity", output_vtu=True)
    n = record["n_fluid"] + record["n_wall"]
    steps = check_xdmf(out)
    assert steps == 3  # t = 0, 0.02, 0.04
    with meshio.xdmf.TimeSeriesReader(out / "particles.xdmf") as reader:
        points, cells = reader.read_points_cells()
        assert points.shape == (n, 2) and cells[0].type == "vertex" and len(cells[0].data) == n
        assert reader.num_steps == steps
        times = []
        for k in range(steps):
            t, point_data, _ = reader.read_data(k)
            times.append(t)
            assert set(point_data) == {"vel", "rho", "pressure", "id", "kind", "alpha"}
            assert point_data["vel"].shape == (n, 2) and np.all(np.isfinite(point_data["rho"]))
            assert np.all(point_data["alpha"] >= 0.01 - 1e-12)  # alpha_vor >= the base alpha
    assert times[0] == 0.0 and np.all(np.diff(times) > 0)
    # the VTU copies (output_vtu) and their collection
    vtu = meshio.read(out / "particles" / "snapshot_00002.vtu")
    assert len(vtu.points) == n and "rho" in vtu.point_data
    pvd = ET.parse(out / "particles.pvd").getroot()
    assert [d.get("file") for d in pvd.iter("DataSet")] == [f"particles/snapshot_{k:05d}.vtu" for k in range(3)]


def test_float_snapshots_are_float32(tmp_path):
    scene = load_scene("dam-break-2d", dict(BASE, t_end=0.01))
    run_scene(scene, tmp_path / "f", progress=False, precision="float")
    with h5py.File(tmp_path / "f" / "particles.h5", "r") as f:
        assert f["snapshot_00000"]["pos"].dtype == np.float32 and f["snapshot_00000"]["id"].dtype == np.uint64
    assert 'Precision="4"' in (tmp_path / "f" / "particles.xdmf").read_text()


# ---- bitwise restart -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "precision,extra",
    [("double", {}), ("float", {}), ("double", {"viscosity": "vorticity"})],
    ids=["double", "float", "vorticity"],
)
def test_resume_is_bitwise_the_uninterrupted_run(tmp_path, precision, extra):
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    for out, t_end in ((whole, T2), (parts, T1)):
        scene = load_scene("dam-break-2d", dict(BASE, t_end=t_end, **extra))
        run_scene(scene, out, progress=False, precision=precision)
    first = json.loads((parts / "run.json").read_text())
    assert first["t_end_s"] >= T1 and first["steps"] > 100
    record = resume_run(parts, t_end=T2, progress=False)
    assert record["status"] == "ok" and record["resumed_at"] == [{"t_s": first["t_end_s"], "step": first["steps"]}]
    assert record["steps"] > 2 * first["steps"] - 20
    assert_same_run(whole, parts)


def test_resume_with_a_checkpoint_interval(tmp_path):
    """Checkpoints every 0.03 s without snapshots; the run is cut by a kill after its second checkpoint."""
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    args = [
        "--set",
        "dx=0.005",
        "--set",
        "t_end=0.1",
        "--set",
        "output_interval=0",
        "--set",
        "checkpoint_interval=0.03",
        "--quiet",
    ]
    assert cli("run", "dam-break-2d", "--out", str(whole), *args).returncode == 0
    env = dict(os.environ, SPHCORE_TEST_KILL_BEFORE_RENAME="checkpoint.h5:3")
    proc = cli("run", "dam-break-2d", "--out", str(cut), *args, env=env)
    assert proc.returncode == -signal.SIGKILL
    assert json.loads((cut / "run.json").read_text())["status"] == "running"
    t_cut = json.loads(h5py.File(cut / "checkpoint.h5", "r").attrs["counters"])["time"]
    assert 0.06 <= t_cut < 0.07  # the second checkpoint
    proc = cli("run", "--resume", str(cut), "--quiet")
    assert proc.returncode == 0, proc.stderr
    fa, fb = checkpoint_fields(whole), checkpoint_fields(cut)
    assert all(np.array_equal(fa[k], fb[k]) for k in fa)
    assert (whole / "gauges.csv").read_bytes() == (cut / "gauges.csv").read_bytes()


def test_wall_clock_checkpoints(tmp_path, uninterrupted):
    """checkpoint_wall_interval checkpoints by wall time (here: at every loop turn) without changing the run."""
    out = tmp_path / "wall"
    env = dict(os.environ, SPHCORE_TEST_KILL_BEFORE_RENAME="checkpoint.h5:40")
    proc = cli(
        "run",
        "dam-break-2d",
        "--out",
        str(out),
        "--set",
        "dx=0.005",
        "--set",
        f"t_end={T2}",
        "--quiet",
        "--set",
        "output_interval=0.02",
        "--set",
        "checkpoint_wall_interval=1e-9",
        env=env,
    )
    assert proc.returncode == -signal.SIGKILL
    t_cut = json.loads(h5py.File(out / "checkpoint.h5", "r").attrs["counters"])["time"]
    assert 0.03 < t_cut < 0.05  # the 39th checkpoint: one per gauge sample (every 1 ms)
    assert cli("run", "--resume", str(out), "--quiet").returncode == 0
    assert_same_run(uninterrupted, out)


# ---- killed runs ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("restart") / "whole"
    assert (
        cli(
            "run",
            "dam-break-2d",
            "--out",
            str(out),
            "--set",
            "dx=0.005",
            "--set",
            f"t_end={T2}",
            "--quiet",
            "--set",
            "output_interval=0.02",
        ).returncode
        == 0
    )
    return out


@pytest.mark.parametrize("victim", ["snapshot_00003.h5:1", "checkpoint.h5:3", "particles.xdmf:4"])
def test_killed_while_writing_leaves_readable_resumable_output(tmp_path, uninterrupted, victim):
    out = tmp_path / "killed"
    env = dict(os.environ, SPHCORE_TEST_KILL_BEFORE_RENAME=victim)
    proc = cli(
        "run",
        "dam-break-2d",
        "--out",
        str(out),
        "--set",
        "dx=0.005",
        "--set",
        f"t_end={T2}",
        "--quiet",
        "--set",
        "output_interval=0.02",
        env=env,
    )
    assert proc.returncode == -signal.SIGKILL
    assert list(out.glob(".*.tmp")) or list((out / "particles").glob(".*.tmp"))  # the interrupted write
    steps = check_xdmf(out)  # the previous index and every snapshot it names are intact
    assert steps >= 3
    with h5py.File(out / "particles.h5", "r") as f:
        # particles.h5 is written just before particles.xdmf, so it may name one snapshot more
        assert len(f) in (steps, steps + 1) and all(np.all(np.isfinite(f[g]["pos"][()])) for g in f)
    proc = cli("run", "--resume", str(out), "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert not list(out.glob(".*.tmp"))
    assert_same_run(uninterrupted, out)


def test_killed_from_outside_is_resumable(tmp_path, uninterrupted):
    """A SIGKILL at an arbitrary moment (shortly after the first checkpoint appears)."""
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sphcore",
            "run",
            "dam-break-2d",
            "--out",
            str(out),
            "--set",
            "dx=0.005",
            "--set",
            f"t_end={T2}",
            "--set",
            "output_interval=0.02",
            "--quiet",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 120
    while not (out / "checkpoint.h5").exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    status = json.loads((out / "run.json").read_text())["status"]
    if status == "ok":
        pytest.skip("the run finished before the kill")
    check_xdmf(out)
    assert cli("run", "--resume", str(out), "--quiet").returncode == 0
    assert_same_run(uninterrupted, out)


# ---- refused checkpoints -------------------------------------------------------------------------------
@pytest.fixture()
def finished(tmp_path, uninterrupted):
    import shutil

    out = tmp_path / "done"
    shutil.copytree(uninterrupted, out)
    return out


def test_truncated_checkpoint_is_refused(finished):
    path = finished / "checkpoint.h5"
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    assert_bad_input(
        cli("run", "--resume", str(finished), "--set", "t_end=0.2"), "checkpoint.h5", "truncated or corrupt"
    )


def test_foreign_checkpoint_is_refused(finished):
    with h5py.File(finished / "checkpoint.h5", "w") as f:
        f["data"] = np.arange(3)
    assert_bad_input(cli("run", "--resume", str(finished), "--set", "t_end=0.2"), "not a sphcore checkpoint")
    (finished / "checkpoint.h5").write_text("hello")
    assert_bad_input(cli("run", "--resume", str(finished), "--set", "t_end=0.2"), "cannot be read")


def test_corrupt_field_is_refused(finished):
    with h5py.File(finished / "checkpoint.h5", "a") as f:
        f["fields"]["rho"][5] += 1.0
    assert_bad_input(cli("run", "--resume", str(finished), "--set", "t_end=0.2"), "corrupt", "rho", "checksum")


def test_other_version_or_case_is_refused(finished):
    with h5py.File(finished / "checkpoint.h5", "a") as f:
        meta = json.loads(f.attrs["meta"])
        f.attrs["meta"] = json.dumps(dict(meta, sphcore_version="0.0.1"))
    assert_bad_input(cli("run", "--resume", str(finished), "--set", "t_end=0.2"), "written by sphcore 0.0.1")
    with h5py.File(finished / "checkpoint.h5", "a") as f:
        f.attrs["meta"] = json.dumps(meta)
    assert_bad_input(
        cli("run", "still-tank-2d", "--resume", str(finished), "--set", "t_end=0.2"),
        "dam-break-2d",
        "not still-tank-2d",
    )


def test_resume_refuses_changes_and_finished_runs(finished, tmp_path):
    assert_bad_input(cli("run", "--resume", str(finished), "--set", "dx=0.01"), "only t_end can change", "dx")
    assert_bad_input(cli("run", "--resume", str(finished)), "already reached", "t_end")
    assert_bad_input(cli("run", "--resume", str(finished), "--precision", "float", "--set", "t_end=0.2"), "precision")
    (tmp_path / "empty").mkdir()
    assert_bad_input(cli("run", "--resume", str(tmp_path / "empty")), "nothing to resume")
    assert_bad_input(cli("run", "--resume", str(tmp_path / "nowhere")), "no such run folder")
    # an existing folder with a checkpoint: the message offers --resume
    assert_bad_input(cli("run", "dam-break-2d", "--out", str(finished)), "--resume")


def test_resume_in_python_raises_checkpoint_error(tmp_path):
    with pytest.raises(CheckpointError, match="nothing to resume"):
        resume_run(tmp_path)
