# SPDX-License-Identifier: BSD-3-Clause
"""`sphcore run` against CONTRACT.md: the run folder (run.json keys, gauges.csv, particles.h5/.xdmf, front.png)
and the exit codes of bad input (2, one message, no traceback, nothing written)."""

from __future__ import annotations

import csv
import json
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_bad_input, run_cli

import sphcore

DX = "0.0028575"  # a / 20
SHORT = ["--set", f"dx={DX}", "--set", "t_end=0.05", "--set", "output_interval=0.025"]
RUN_JSON_KEYS = (
    "status",
    "case",
    "backend",
    "precision",
    "kernel",
    "effects",
    "parameters",
    "n_fluid",
    "n_wall",
    "steps",
    "t_end_s",
    "wall_time_s",
    "particle_steps_per_s",
    "force_passes",
    "dt",
    "volume_initial_m3",
    "volume_final_m3",
    "density_min",
    "density_max",
    "particles_in",
    "particles_out",
    "particles_lost",
    "monitors",
    "sphcore_version",
)


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """One short coarse dam break through the command line, in a process of its own; returns (process, folder)."""
    out = tmp_path_factory.mktemp("cli") / "run"
    p = run_cli("run", "dam-break-2d", "--out", str(out), "--quiet", *SHORT, process=True)
    return p, out


def test_run_exits_zero(short_run):
    p, out = short_run
    assert p.returncode == 0, f"stdout:\n{p.stdout}\nstderr:\n{p.stderr}"
    assert "Traceback" not in p.stderr
    assert str(out) in p.stdout  # the summary names the output folder


def test_run_folder_files(short_run):
    _, out = short_run
    for name in ("run.json", "gauges.csv", "particles.h5", "particles.xdmf", "front.png"):
        assert (out / name).is_file(), f"{name} missing from {sorted(os.listdir(out))}"
    assert (out / "front.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    leftovers = [n for n in os.listdir(out) if n.endswith(".tmp") or n.startswith(".")]
    assert not leftovers, f"temporary files left behind: {leftovers}"


def test_run_json_contract(short_run):
    _, out = short_run
    rec = json.loads((out / "run.json").read_text())
    missing = [k for k in RUN_JSON_KEYS if k not in rec]
    assert not missing, f"run.json lacks {missing}"
    assert rec["status"] == "ok"
    assert rec["case"] == "dam-break-2d" and rec["source"] == "dam-break-2d"
    assert rec["backend"] == "omp" and rec["precision"] == "double"
    assert rec["phase_times_synchronised"] is True  # the host's phases are what they took
    assert rec["kernel"] == "wendland-artificial-lj"
    assert isinstance(rec["effects"], list) and "kernel:wendland" in rec["effects"]
    params = rec["parameters"]
    for key in ("dx", "t_end", "h_over_dx", "kernel", "dt_preset"):
        assert key in params
    assert params["dx"] == float(DX) and params["t_end"] == 0.05 and params["output_interval"] == 0.025
    assert params["h_over_dx"] == 1.5 and params["kernel"] == "wendland" and params["dt_preset"] == "default"
    from sphcore.cases import dam_break_2d

    assert set(dam_break_2d.parameters("martin-moyce")) <= set(params), "defaults missing from parameters"
    assert rec["n_fluid"] == 20 * 40 and rec["n_wall"] > 0
    assert rec["steps"] > 0 and isinstance(rec["steps"], int)
    assert 0.05 <= rec["t_end_s"] < 0.05 + 2 * rec["dt"]["max_s"]
    assert rec["wall_time_s"] > 0 and rec["particle_steps_per_s"] > 0
    assert rec["force_passes"] >= rec["steps"]
    dt = rec["dt"]
    for key in ("min_s", "max_s", "mean_s", "limited_by"):
        assert key in dt
    assert 0 < dt["min_s"] <= dt["mean_s"] <= dt["max_s"]
    assert dt["mean_s"] == pytest.approx(rec["t_end_s"] / rec["steps"], rel=1e-6)
    assert isinstance(dt["limited_by"], dict) and sum(dt["limited_by"].values()) == rec["steps"]
    a = 0.05715
    assert rec["volume_initial_m3"] == pytest.approx(2 * a * a, rel=0.01)  # the column, per metre of width
    assert rec["volume_final_m3"] == pytest.approx(rec["volume_initial_m3"], rel=0.02)
    assert 900 < rec["density_min"] <= 1000 <= rec["density_max"] < 1100
    assert rec["particles_in"] == 0 and rec["particles_lost"] == 0 and rec["particles_out"] == 0
    assert isinstance(rec["monitors"], dict) and rec["monitors"]
    assert rec["sphcore_version"] == sphcore.__version__


def test_run_json_is_strict_json(short_run):
    _, out = short_run

    def refuse(token):
        raise ValueError(f"run.json contains {token}, which is not JSON")

    json.loads((out / "run.json").read_text(), parse_constant=refuse)


def test_gauges_csv(short_run):
    _, out = short_run
    with open(out / "gauges.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert header[0] == "t_s"
    assert "front_x_m" in header and "column_height_m" in header
    data = np.array(body, dtype=float)
    assert data.shape[1] == len(header)
    assert np.all(np.isfinite(data))
    t = data[:, 0]
    assert t[0] == 0.0 and np.all(np.diff(t) > 0) and t[-1] >= 0.05
    assert len(t) >= 0.05 / 0.001  # one row per gauge interval (1 ms)
    front = data[:, header.index("front_x_m")]
    height = data[:, header.index("column_height_m")]
    a = 0.05715
    assert front[0] == pytest.approx(a, rel=1e-6) and height[0] == pytest.approx(2 * a, rel=1e-6)
    assert front[-1] > a and height[-1] < 2 * a  # the column collapses


def test_particles_h5_and_xdmf(short_run):
    import h5py

    _, out = short_run
    rec = json.loads((out / "run.json").read_text())
    n = rec["n_fluid"] + rec["n_wall"]
    with h5py.File(out / "particles.h5", "r") as f:
        groups = sorted(f)
        assert len(groups) == 3  # t = 0, 0.025, 0.05
        times = [float(f[g].attrs["time_s"]) for g in groups]
        assert times[0] == 0.0 and np.all(np.diff(times) > 0)
        for g in groups:
            assert f[g]["pos"].shape == (n, 2)
            assert f[g]["rho"].shape == (n,)
            assert np.all(np.isfinite(f[g]["pos"][()]))
            assert int(np.sum(f[g]["kind"][()] == 0)) == rec["n_fluid"]
            assert sorted(f[g]["id"][()].tolist()) == list(range(n))
    root = ET.parse(out / "particles.xdmf").getroot()
    grids = [g for g in root.iter("Grid") if g.get("GridType") == "Uniform"]
    assert len(grids) == 3
    items = [d.text for d in root.iter("DataItem")]
    assert items and all(t.startswith("particles/") for t in items)  # one file per snapshot, see snapshots.py


# ---- exit codes -------------------------------------------------------------------------------------


def test_unknown_case(tmp_path):
    out = tmp_path / "out"
    p = run_cli("run", "no-such-case", "--out", str(out), "--quiet")
    assert_bad_input(p, "no-such-case", "dam-break-2d", "dam-break-2d-ko")
    assert not out.exists()


def test_unknown_set_key_lists_valid_keys(tmp_path):
    out = tmp_path / "out"
    p = run_cli("run", "dam-break-2d", "--out", str(out), "--quiet", "--set", "no_such_key=1")
    assert_bad_input(p, "no_such_key", "valid keys", "dx", "t_end", "h_over_dx", "kernel", "dt_preset")
    assert not out.exists()


@pytest.mark.parametrize(
    "setting", ["dx=-1", "dx=nan", "dx=0", "dx=inf", "t_end=-0.1", "kernel=quintic", "h_over_dx=0.5", "dx=abc", "dx"]
)
def test_bad_values_write_nothing(tmp_path, setting):
    out = tmp_path / "out"
    p = run_cli("run", "dam-break-2d", "--out", str(out), "--quiet", "--set", setting)
    assert_bad_input(p)
    assert p.stderr.strip(), "no message"
    assert not out.exists(), "the output folder was created before the input was validated"


def test_existing_non_empty_out_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    p = run_cli("run", "dam-break-2d", "--out", str(out), "--quiet", *SHORT)
    assert_bad_input(p, "--overwrite")
    assert sorted(os.listdir(out)) == ["keep.txt"]
    assert (out / "keep.txt").read_text() == "mine"


def test_bad_set_with_existing_out_leaves_it_alone(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    p = run_cli("run", "dam-break-2d", "--out", str(out), "--quiet", "--overwrite", "--set", "dx=-1")
    assert_bad_input(p, "dx")
    assert sorted(os.listdir(out)) == ["keep.txt"]


def test_out_is_a_file(tmp_path):
    out = tmp_path / "file"
    out.write_text("not a folder")
    p = run_cli("run", "dam-break-2d", "--out", str(out), "--quiet", *SHORT)
    assert_bad_input(p)
    assert out.read_text() == "not a folder"


def test_cuda_backend_without_cuda(tmp_path):
    info = sphcore.build_info()
    if "cuda" in info["backends"] and info["gpus"]:
        pytest.skip("this build has CUDA and a GPU")
    out = tmp_path / "out"
    p = run_cli("run", "dam-break-2d", "--out", str(out), "--quiet", "--backend", "cuda", *SHORT)
    assert_bad_input(p, "cuda")
    assert not out.exists()


def test_output_files_respect_umask(tmp_path):
    out = tmp_path / "run"
    p = run_cli(
        "run",
        "dam-break-2d",
        "--out",
        str(out),
        "--quiet",
        "--set",
        f"dx={DX}",
        "--set",
        "t_end=0.002",
        "--set",
        "output_interval=0.001",
        umask=0o022,
        process=True,
    )
    assert p.returncode == 0, p.stderr
    files = [f for f in out.rglob("*") if f.is_file()]
    modes = {str(f.relative_to(out)): f.stat().st_mode & 0o777 for f in files}
    assert len(modes) > 5 and all(m == 0o644 for m in modes.values()), modes
    assert (out / "particles").stat().st_mode & 0o777 == 0o755


def test_python_run_function_exists(tmp_path):
    import sphcore

    assert callable(sphcore.run)
    record = sphcore.run(
        "dam-break-2d", out=tmp_path / "py", progress=False, dx=0.0028575, t_end=0.01, output_interval=0.0
    )
    assert record["status"] == "ok" and record["case"] == "dam-break-2d" and record["steps"] > 0
    assert json.loads((tmp_path / "py" / "run.json").read_text())["steps"] == record["steps"]


def test_only_input_errors_are_exit_code_2(monkeypatch):
    """The C++ core's input errors are sphcore.CoreInputError (an InputError, hence a ValueError) and exit
    with code 2 like the Python checks; any other ValueError is a bug, not bad input: exit code 1 and its
    traceback (it used to be reported as bad input)."""
    from sphcore import _core
    from sphcore.apps import cli
    from sphcore.model import errors

    with pytest.raises(errors.CoreInputError, match="unknown solver setting"):
        _core.make_solver({"no_such_setting": 1})
    assert issubclass(errors.CoreInputError, errors.InputError) and issubclass(errors.CoreInputError, ValueError)

    def bug(args):
        raise ValueError("an internal bug")

    monkeypatch.setattr(cli, "_cmd_info", bug)
    p = run_cli("info")
    assert p.returncode == 1 and "ValueError: an internal bug" in p.stderr

    def core_refuses(args):
        _core.make_solver({"no_such_setting": 1})

    monkeypatch.setattr(cli, "_cmd_info", core_refuses)
    assert_bad_input(run_cli("info"), "unknown solver setting")


def test_summary_of_a_run_too_short_for_the_unshifted_front(capsys):
    """A short dam break has a shifted front error but no unshifted one (None in run.json): the summary says so
    (it raised a TypeError, a traceback after a run that had succeeded)."""
    from sphcore.apps.cli import _print_summary

    record = {
        "case": "dam-break-2d",
        "steps": 600,
        "t_end_s": 0.065,
        "wall_time_s": 1.0,
        "particle_steps_per_s": 1e6,
        "validation": {
            "front": {
                "reference": "Martin & Moyce",
                "rms_rel_error": 0.05,
                "shift_T": 0.1,
                "rms_rel_error_unshifted": None,
            }
        },
    }
    _print_summary(record, Path("runs/x"))
    out = capsys.readouterr().out
    assert "RMS error 5.0 %" in out and "unshifted: too few" in out
