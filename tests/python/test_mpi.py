# SPDX-License-Identifier: BSD-3-Clause
"""The decomposition over MPI (issue 13): tests/mpi/run_domains.py under `mpirun --oversubscribe` on 1, 2, 4 ranks
(and 3 with delta-SPH), `sphcore run --mpi` with one domain per rank, against the undivided run: bitwise equal ids,
kinds, positions, velocities, densities and clock; every fluid particle owned once; the ranks' counts within 10
of an even share. Then `sphcore run --mpi` itself: the channel (inlet, outlet, gauges) on 2 ranks and still-tank-3d
on 2 x 2 boxes over 4 ranks, bitwise the single-process runs. Needs Open MPI's mpirun and mpi4py (.ci/run installs
both); skipped where either is missing."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import checkpoint_particles

pytest.importorskip("mpi4py")
MPIRUN = shutil.which("mpirun")
pytestmark = pytest.mark.skipif(MPIRUN is None, reason="no mpirun (Open MPI) on this machine")
#: what the runs compare
FIELDS = ("pos", "vel", "rho", "id")
SCRIPT = Path(__file__).resolve().parents[1] / "mpi" / "run_domains.py"


def mpirun(n: int) -> list[str]:
    cmd = [MPIRUN, "--oversubscribe", "-n", str(n)]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-run-as-root")  # CI runs as root
    return cmd


#: the dam break at a/20 (800 fluid particles): the drivers' cost is mostly per step, and the collapse still carries
#: particles across every cut within the steps run
DX = 0.05715 / 20


def run_ranks(tmp_path, n: int, t_end: float, treatment: str = "none", output_interval: float = 0.0) -> dict:
    """tests/mpi/run_domains.py on n ranks: `sphcore run dam-break-2d --mpi` against the undivided run."""
    cmd = mpirun(n) + [
        sys.executable,
        str(SCRIPT),
        "--out",
        str(tmp_path),
        "--t-end",
        str(t_end),
        "--treatment",
        treatment,
        "--dx",
        str(DX),
        "--output-interval",
        str(output_interval),
    ]
    env = dict(os.environ, OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    assert lines, f"no result from {' '.join(cmd)}:\n{done.stdout}\n{done.stderr}"
    result = json.loads(lines[-1])
    result["returncode"] = done.returncode
    return result


# t_end 0.033 s is 300 steps of the undivided run at this dx, 0.065 s 600, 0.045 s about 400
@pytest.mark.parametrize(
    "ranks,t_end,treatment", [(1, 0.033, "none"), (2, 0.065, "none"), (4, 0.045, "none"), (3, 0.033, "delta")]
)
def test_ranks_match_the_undivided_run(tmp_path, ranks, t_end, treatment):
    r = run_ranks(tmp_path, ranks, t_end, treatment)
    print(f"\n{ranks} ranks, {treatment}: {r}")
    assert r["ranks"] == r["domains"] == ranks and r["steps"] > 250
    assert all(r["equal"].values()), r["equal"]
    assert r["returncode"] == 0
    assert sum(r["counts"]) == r["n_fluid"] and len(r["counts"]) == ranks
    assert max(r["counts"]) - min(r["counts"]) <= 10
    if ranks == 4:
        assert (
            r["migrated"] > 0
        )  # measured 109 at 400 steps (dx = a/20): the collapsing column carries particles across the cuts


def test_ranks_write_one_series_like_the_undivided_run(tmp_path):
    """2 ranks write one snapshot series (rank 0 gathers) equal to the single-solver run's, field by field."""
    import h5py
    import numpy as np

    r = run_ranks(tmp_path, 2, 0.02, output_interval=0.005)
    assert r["returncode"] == 0 and r["domains"] == 2
    with h5py.File(tmp_path / "one" / "particles.h5") as a, h5py.File(tmp_path / "ranks" / "particles.h5") as b:
        assert sorted(a) == sorted(b) and len(a) == 5
        for group in a:
            assert a[group].attrs["time_s"] == b[group].attrs["time_s"]
            order_a, order_b = np.argsort(a[group]["id"][()]), np.argsort(b[group]["id"][()])
            for name in ("pos", "vel", "rho", "pressure", "id"):
                assert np.array_equal(a[group][name][()][order_a], b[group][name][()][order_b]), (group, name)
    assert (tmp_path / "ranks" / "checkpoint.h5").is_file() and (tmp_path / "ranks" / "particles.xdmf").is_file()


def run_both(tmp_path, case: str, ranks: int, sets: list[str], options: tuple = ()):
    """`sphcore run CASE --mpi` over `ranks` ranks into tmp_path/ranks and in one process into tmp_path/one;
    returns the ranks' completed process."""
    env = dict(os.environ, OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    runs = {
        "ranks": mpirun(ranks) + [sys.executable, "-m", "sphcore", "run", case, "--mpi", *options],
        "one": [sys.executable, "-m", "sphcore", "run", case],
    }
    done = {}
    for name, argv in runs.items():
        done[name] = subprocess.run(
            argv + ["--quiet", "--out", str(tmp_path / name), *sets],
            capture_output=True,
            text=True,
            timeout=600,
            env=env,
        )
        assert done[name].returncode == 0, done[name].stderr
    return done["ranks"]


def assert_same_run(tmp_path, column: str) -> None:
    """gauges.csv (with this column) and the checkpoint's particles bitwise equal between the two runs."""
    import numpy as np

    a, b = ((tmp_path / d / "gauges.csv").read_text() for d in ("one", "ranks"))
    assert a == b and column in a
    one, ranks = checkpoint_particles(tmp_path / "one", FIELDS), checkpoint_particles(tmp_path / "ranks", FIELDS)
    for k in one:
        assert np.array_equal(one[k], ranks[k]), k


def test_sphcore_run_over_mpi_ranks_is_the_undivided_run(tmp_path):
    """`mpirun -n 2 python -m sphcore run channel-inflow --mpi`: the whole run folder (inlet, outlet, discharge
    and level gauges, checkpoint) from 2 ranks equals the single-process run's, gauges and particles bitwise;
    rank 0 alone prints the summary."""
    sets = ["--set", "t_end=0.3", "--set", "deterministic=true", "--set", "output_interval=0.1"]
    done = run_both(tmp_path, "channel-inflow", 2, sets)
    assert done.stdout.count("channel-inflow:") == 1  # one summary, from rank 0
    assert_same_run(tmp_path, "q_section_m2s")
    record = json.loads((tmp_path / "ranks" / "run.json").read_text())
    assert record["domains"] == 2 and record["status"] == "ok" and record["particles_in"] == 300


def test_boxes_over_four_ranks_in_3d(tmp_path):
    """`mpirun -n 4 python -m sphcore run still-tank-3d --mpi --boxes 2x2`: 3D on 2 x 2 boxes over 4 ranks, its
    level gauge and particles bitwise the single-process run's."""
    sets = ["--set", "t_end=0.05", "--set", "deterministic=true", "--set", "output_interval=0"]
    run_both(tmp_path, "still-tank-3d", 4, sets, ("--boxes", "2x2"))
    assert_same_run(tmp_path, "level_surface_m")
    assert json.loads((tmp_path / "ranks" / "run.json").read_text())["domains"] == 4


def test_python_gauges_over_mpi_ranks(tmp_path):
    """The dam break's Python gauges (front, column height) read the state only the first rank gathers: over 2
    ranks its gauges.csv and run.json's fluid count and volume are the single-process run's."""
    sets = ["--set", "t_end=0.02", "--set", "deterministic=true", "--set", "output_interval=0"]
    run_both(tmp_path, "dam-break-2d", 2, sets)
    assert_same_run(tmp_path, "front_x_m")
    one, ranks = (json.loads((tmp_path / d / "run.json").read_text()) for d in ("one", "ranks"))
    for k in ("n_fluid_final", "volume_final_m3", "steps"):
        assert one[k] == ranks[k], k
