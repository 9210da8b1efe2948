# SPDX-License-Identifier: BSD-3-Clause
"""Issue 8, item 2 "Bad input": every invalid input of the list is refused by `sphcore run` with its own
one-paragraph message (what is wrong, how to fix it), exit code 2, no traceback, and nothing written (the --out
folder does not exist afterwards, or holds nothing new). A sound speed too low for the expected speed is a
warning that names both numbers, and the run goes on (exit 0). docs/stability.md lists these tests.

The scene-file defects (NaN arrays, fluid overlapping walls, particles outside the domain, an empty scene, an
unknown effect) are small 2D scene files written into tmp_path: 24 fluid particles in a 0.2 m tank. Other
refused checkpoints (truncated, foreign, other version or case) are in test_restart.py; other --out and --set
refusals in test_cli_contract.py."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_bad_input, run_cli

#: A valid scene (test_template_scene_is_valid); "# DEFECT" is replaced by one statement that breaks it.
SCENE = """
import numpy as np
from sphcore import geometry
from sphcore.model.parameters import COMMON, resolve
from sphcore import Scene


def build(overrides):
    params = resolve(COMMON, dict({"dx": 0.02, "t_end": 0.005, "output_interval": 0.0}, **overrides), "bad-scene")
    dx = params["dx"]
    fluid = geometry.lattice_box([0.02, 0.02], [0.14, 0.10], dx)  # 6 x 4 particles, 0.03 m from the walls
    walls = geometry.wall_polyline([(0.0, 0.2), (0.0, 0.0), (0.2, 0.0), (0.2, 0.2)], 0.5 * dx)
    lo, hi = np.array([-0.08, -0.08]), np.array([0.28, 0.3])
    extra = {}
    # DEFECT
    return Scene(case="bad-scene", dim=2, params=params, lo=lo, hi=hi, fluid=fluid, walls=walls,
                 gravity=np.array([0.0, -9.81]), depth_max=0.1, **extra)
"""
DEPTH, G = 0.1, 9.81


def scene_file(tmp_path: Path, defect: str = "pass") -> Path:
    folder = tmp_path / "scene"
    folder.mkdir(exist_ok=True)
    path = folder / "bad_scene.py"
    path.write_text(SCENE.replace("# DEFECT", defect))
    return path


def run(tmp_path: Path, case: str, *args: str, out: Path | None = None):
    """`sphcore run CASE --out OUT --quiet ARGS` in tmp_path; returns (process, out)."""
    out = tmp_path / "out" if out is None else out
    return run_cli("run", case, "--out", str(out), "--quiet", *args, cwd=tmp_path), out


def refused(p, out: Path, *words: str, before: list[str] | None = None) -> None:
    """Exit code 2, one `sphcore: error:` line holding every word, no traceback, nothing written under out
    (absent, or with the listing `before`)."""
    assert_bad_input(p, *words)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sphcore: error: "), f"not one error paragraph:\n{p.stderr}"
    for w in words:
        assert w in lines[0], f"{w!r} not in the message: {lines[0]}"
    if before is None:
        assert not out.exists(), f"{out} was created: {sorted(os.listdir(out)) if out.is_dir() else 'a file'}"
    else:
        assert sorted(os.listdir(out)) == before, f"{out} changed: {sorted(os.listdir(out))}"


def test_template_scene_is_valid(tmp_path):
    """The scene every defect below starts from passes validation (so each refusal is the defect's)."""
    p = run_cli("info", str(scene_file(tmp_path)), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["n_fluid"] == 24


# ---- dx and h ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "value, words",
    [
        ("0", ["dx=0.0", "must be a positive finite number"]),
        ("-1", ["dx=-1.0", "must be a positive finite number"]),
        ("nan", ["dx=nan", "is not a number (NaN)", "give a positive finite number"]),
    ],
    ids=["zero", "negative", "nan"],
)
def test_bad_dx(tmp_path, value, words):
    p, out = run(tmp_path, "dam-break-2d", "--set", f"dx={value}")
    refused(p, out, *words, "initial particle spacing")


def test_nan_dx_in_a_scene_file(tmp_path):
    """A scene file that sets params itself (no parameters.resolve) is checked too, before the C++ core."""
    p, out = run(tmp_path, str(scene_file(tmp_path, 'params["dx"] = float("nan")')))
    refused(p, out, "bad-scene", "dx=nan", "is not a number (NaN)", "give a positive finite number")


@pytest.mark.parametrize(
    "value, words",
    [
        ("0.5", ["h_over_dx=0.5", "h = 0.5 dx", "too small for dx", "[1.0, 3.0]"]),
        ("5", ["h_over_dx=5.0", "h = 5 dx", "too large for dx", "[1.0, 3.0]"]),
    ],
    ids=["too_small", "too_large"],
)
def test_bad_h_over_dx(tmp_path, value, words):
    p, out = run(tmp_path, "dam-break-2d", "--set", f"h_over_dx={value}")
    refused(p, out, *words)


def test_h_too_small_in_a_scene_file(tmp_path):
    p, out = run(tmp_path, str(scene_file(tmp_path, 'params["h_over_dx"] = 0.2')))
    refused(p, out, "bad-scene", "h_over_dx=0.2", "too small for dx", "[1.0, 3.0]")


# ---- sound speed: a warning, the run goes on -----------------------------------------------------------------
def test_low_sound_speed_warns_with_the_numbers(tmp_path):
    p, out = run(tmp_path, str(scene_file(tmp_path)), "--set", "c_s=2")
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr
    speed = math.sqrt(2 * G * DEPTH)
    warning = [line for line in p.stderr.splitlines() if line.startswith("sphcore: warning: ")]
    assert len(warning) == 1, p.stderr
    for w in ("c_s = 2.0 m/s", f"expected speed {speed:.3g} m/s", f"use c_s >= {10 * speed:.3g} m/s", "c_s = 0"):
        assert w in warning[0], f"{w!r} not in the warning: {warning[0]}"
    assert (out / "run.json").is_file()


# ---- the scene's particles -----------------------------------------------------------------------------------
def test_fluid_overlapping_walls(tmp_path):
    # the fluid block starts on the walls: its first particle sits on the corner wall particle (0, 0)
    p, out = run(tmp_path, str(scene_file(tmp_path, "fluid = geometry.lattice_box([-0.01, -0.01], [0.11, 0.07], dx)")))
    refused(p, out, "bad-scene", "fluid overlaps the walls", "fluid particle 0", "move the fluid region")


@pytest.mark.parametrize(
    "defect, words",
    [
        ("fluid[0] = [0.5, 0.05]", ["1 fluid particle(s) lie outside the domain", "[0.5  0.05]"]),
        ("walls = np.vstack([walls, [[0.1, 0.5], [0.1, 0.6]]])", ["2 wall particle(s) lie outside the domain"]),
    ],
    ids=["fluid", "wall"],
)
def test_particles_outside_the_domain(tmp_path, defect, words):
    p, out = run(tmp_path, str(scene_file(tmp_path, defect)))
    refused(p, out, "bad-scene", *words, "enlarge the domain")


def test_empty_scene(tmp_path):
    p, out = run(tmp_path, str(scene_file(tmp_path, "fluid = np.zeros((0, 2))")))
    refused(p, out, "bad-scene", "has no fluid particles", "a smaller dx")


@pytest.mark.parametrize(
    "defect, words",
    [
        ("fluid[3, 1] = np.nan", ["fluid position 3 is NaN or infinite", "fix the input arrays"]),
        ("walls[2, 0] = np.nan", ["walls position 2 is NaN or infinite", "fix the input arrays"]),
        (
            'extra["fluid_vel"] = np.zeros_like(fluid); extra["fluid_vel"][5, 0] = np.nan',
            ["fluid velocity 5 is NaN or infinite", "fix fluid_vel"],
        ),
        (
            'extra["wall_vel"] = np.zeros_like(walls); extra["wall_vel"][4, 1] = np.inf',
            ["wall velocity 4 is NaN or infinite", "fix wall_vel"],
        ),
        (
            'extra["fluid_rho"] = np.full(len(fluid), 1000.0); extra["fluid_rho"][7] = np.nan',
            ["fluid density 7 is nan", "not a positive finite number", "fix fluid_rho"],
        ),
    ],
    ids=["fluid_pos", "wall_pos", "fluid_vel", "wall_vel", "fluid_rho"],
)
def test_nan_in_input_arrays(tmp_path, defect, words):
    p, out = run(tmp_path, str(scene_file(tmp_path, defect)))
    refused(p, out, "bad-scene", *words)


# ---- unknown names -------------------------------------------------------------------------------------------
def test_unknown_case(tmp_path):
    p, out = run(tmp_path, "no-such-case")
    refused(p, out, "unknown case 'no-such-case'", "built-in cases are", "dam-break-2d", "scene file")


@pytest.mark.parametrize("builtin", [True, False], ids=["builtin", "scene_file"])
def test_unknown_parameter(tmp_path, builtin):
    case = "dam-break-2d" if builtin else str(scene_file(tmp_path))
    p, out = run(tmp_path, case, "--set", "no_such_key=1")
    refused(p, out, "unknown parameter no_such_key", "valid keys", "dx", "h_over_dx", "t_end")


@pytest.mark.parametrize(
    "setting, words",
    [
        ("viscosity=foo", ["viscosity='foo' is not valid", "choose one of artificial, vorticity, laminar"]),
        (
            "density_treatment=bar",
            ["density_treatment='bar' is not valid", "choose one of none, global, hydrostatic, delta"],
        ),
        ("kernel=quintic", ["kernel='quintic' is not valid", "choose one of wendland, cubic"]),
    ],
    ids=["viscosity", "density_treatment", "kernel"],
)
def test_unknown_effect_value(tmp_path, setting, words):
    p, out = run(tmp_path, "dam-break-2d", "--set", setting)
    refused(p, out, *words)


@pytest.mark.parametrize(
    "defect, words",
    [
        (
            'extra["viscosity"] = "foo"',
            ["unknown viscosity effect 'foo'", "choose one of artificial, vorticity, laminar"],
        ),
        ('extra["wall_model"] = "foo"', ["unknown wall effect 'foo'", "choose one of lj, lj_friction"]),
    ],
    ids=["viscosity", "wall"],
)
def test_unknown_effect_in_a_scene_file(tmp_path, defect, words):
    p, out = run(tmp_path, str(scene_file(tmp_path, defect)))
    refused(p, out, "bad-scene", *words)


# ---- output folder and checkpoint ----------------------------------------------------------------------------
@pytest.mark.parametrize("inside", [True, False], ids=["new_folder_inside", "the_folder_itself"])
def test_unwritable_output_directory(tmp_path, inside, monkeypatch):
    """A folder without write permission. Root ignores file permissions (CI runs as root), so there the
    operating system's refusal is injected instead: creating or writing anything in the folder raises the
    PermissionError a user without the permission gets."""
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    if os.geteuid() == 0:
        import errno
        import pathlib

        def refuse(method):
            def guarded(self, *args, **kwargs):
                if self == locked or locked in self.parents:
                    raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(self))
                return method(self, *args, **kwargs)

            return guarded

        for name in ("mkdir", "write_text", "write_bytes", "touch"):
            monkeypatch.setattr(pathlib.Path, name, refuse(getattr(pathlib.Path, name)))
    try:
        if inside:
            p, out = run(tmp_path, str(scene_file(tmp_path)), out=locked / "run")
        else:
            p, out = run(tmp_path, str(scene_file(tmp_path)), "--overwrite", out=locked)
    finally:
        locked.chmod(0o700)
    refused(
        p,
        out,
        "cannot write to the output folder",
        "Permission denied",
        "choose a writable --out",
        before=None if inside else [],
    )


def test_output_parent_is_a_file(tmp_path):
    """An --out that cannot be made (its parent is a file): the same refusal, and it runs as root too."""
    blocker = tmp_path / "blocker"
    blocker.write_text("a file")
    p, out = run(tmp_path, str(scene_file(tmp_path)), out=blocker / "run")
    refused(p, out, "cannot write to the output folder", "Not a directory", "choose a writable --out")
    assert blocker.read_text() == "a file"


def test_corrupt_checkpoint(tmp_path):
    """One corrupt checkpoint (a field fails its CRC-32); test_restart.py refuses truncated, foreign,
    other-version and other-case checkpoints of real runs."""
    import h5py

    from sphcore.run.checkpoint import NAME, write_checkpoint

    folder = tmp_path / "run"
    folder.mkdir()
    n = 4
    fields = {
        "pos": np.zeros((n, 2)),
        "vel": np.zeros((n, 2)),
        "rho": np.full(n, 1000.0),
        "kind": np.zeros(n, np.uint8),
        "id": np.arange(n),
    }
    write_checkpoint(folder / NAME, {"case": "bad-scene"}, {"time": 0.0}, {}, fields, [])
    with h5py.File(folder / NAME, "a") as f:
        f["fields"]["rho"][2] += 1.0
    before = sorted(os.listdir(folder))
    data = (folder / NAME).read_bytes()
    p = run_cli("run", "--resume", str(folder), "--set", "t_end=0.1", "--quiet", cwd=tmp_path)
    refused(p, folder, "checkpoint.h5 is corrupt", "field 'rho' fails its checksum", "without --resume", before=before)
    assert (folder / NAME).read_bytes() == data


def test_refusal_by_the_core_leaves_no_folder(tmp_path):
    """Input that only the C++ core refuses (here a domain box too large for its cell grid) comes after the output
    folder was made: the command removes the empty folders it made, so nothing is written either."""
    p, out = run(
        tmp_path,
        str(scene_file(tmp_path, "lo, hi = np.array([-1e4, -1e4]), np.array([1e4, 1e4])")),
        out=tmp_path / "a" / "b" / "run",
    )
    refused(p, out, "the cell grid would have", "shrink the domain box")
    assert not (tmp_path / "a").exists()


# ---- the user's own code -------------------------------------------------------------------------------------
def test_scene_file_whose_build_raises(tmp_path):
    """An exception in the scene file's build() is bad input: the message names the line, no traceback."""
    p, out = run(tmp_path, str(scene_file(tmp_path, "extra = {'x': 1 / 0}")))
    refused(p, out, "bad_scene.py", "build() failed", "line", "1 / 0", "ZeroDivisionError")


def test_scene_file_that_returns_no_scene(tmp_path):
    path = scene_file(tmp_path)
    path.write_text(path.read_text().replace("    return Scene(", "    return 42 or Scene("))
    p, out = run(tmp_path, str(path))
    refused(p, out, "build() must return a sphcore.Scene", "int")


def test_scene_with_lists_instead_of_arrays(tmp_path):
    """Plain lists are turned into arrays; a list of words is refused."""
    lists = "fluid, walls, lo, hi = fluid.tolist(), walls.tolist(), lo.tolist(), hi.tolist()"
    p = run_cli("info", str(scene_file(tmp_path, lists)), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["n_fluid"] == 24
    p, out = run(tmp_path, str(scene_file(tmp_path, "lo = ['a', 'b']")))
    refused(p, out, "lo must be an array of numbers")
