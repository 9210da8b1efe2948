# SPDX-License-Identifier: BSD-3-Clause
"""Issue 10: scenes from real geometry (sphcore.model.builder, docs/scenes.md). Mesh round trips (STL, Gmsh) written
here with meshio, filling a closed mesh (volume within one layer of particles), refusals (open mesh, missing or
unreadable file, dx larger than the domain, fluid on the walls), the millimetre warning, tank normals checked
face by face on every wall particle, and two dam breaks built with the builder against the built-in cases:
2D (wall_box + fluid_box: the same arrays as dam-break-2d-ko, and the same front after a short run, within 1 %)
and 3D (an STL tank resampled against wall_box at the same dx: the same front within 1 % after 0.2 s)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

meshio = pytest.importorskip("meshio")

from sphcore import (  # noqa: E402
    InputError,  # noqa: E402
    SceneBuilder,
    load_mesh,
)
from sphcore.engine.host_gauges import surge_front  # noqa: E402


def box_mesh(lo, hi, top: bool = True):
    """A meshio mesh of the box [lo, hi]: 12 triangles wound outward (10 without the top: an open tank)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    corners = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)  # index x + 2y + 4z
    quads = [(0, 2, 3, 1), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)] + ([(4, 5, 7, 6)] if top else [])
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return meshio.Mesh(lo + corners * (hi - lo), [("triangle", np.array(tris))])


@pytest.mark.parametrize("ext", ["stl", "msh"])
def test_mesh_round_trip(tmp_path, ext):
    """A mesh written as STL or Gmsh reads back with its 8 nodes and 12 triangles, closed and wound outward, and
    wall_mesh(resample=None) puts one wall particle on each node."""
    path = tmp_path / f"cube.{ext}"
    meshio.write(path, box_mesh((0, 0, 0), (0.2, 0.1, 0.3)))
    m = load_mesh(path)
    assert len(m.points) == 8 and len(m.triangles) == 12
    assert m.open_edges() == 0 and m.inconsistent_edges() == 0
    assert m.signed_volume() == pytest.approx(0.2 * 0.1 * 0.3)
    b = SceneBuilder(3, 0.05, (-0.1, -0.1, -0.1), (0.4, 0.3, 0.5))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 8 nodes are far apart: the node-spacing warning
        walls, normals = b.wall_mesh(path, resample=None, fluid_side="outside")
    assert sorted(map(tuple, np.round(walls, 9))) == sorted(map(tuple, np.round(m.points, 9)))
    centre = np.array([0.1, 0.05, 0.15])
    assert np.all(np.einsum("ij,ij->i", normals, walls - centre) > 0)  # out of the obstacle, into the fluid


def test_fill_closed_mesh_volume(tmp_path):
    """Filling a closed mesh gives its volume within one layer of particles (area x dx): a 0.2 m cube at dx = 0.02
    (exactly 1000 particles) and a shifted, non-aligned box."""
    dx = 0.02
    path = tmp_path / "cube.stl"
    meshio.write(path, box_mesh((0, 0, 0), (0.2, 0.2, 0.2)))
    b = SceneBuilder(3, dx, (-0.1, -0.1, -0.1), (0.5, 0.5, 0.5))
    assert len(b.fluid_inside_mesh(path)) == 1000
    m = load_mesh(box_mesh((0.013, 0.007, 0.0), (0.25, 0.17, 0.19)))
    n = len(b.fluid_inside_mesh(m, origin=(0.0, 0.0, 0.0)))
    exact = m.signed_volume()
    assert abs(n * dx**3 - exact) <= m.area() * dx, (n * dx**3, exact)


def test_fill_inward_wound_mesh(tmp_path):
    """A closed mesh wound inward (negative signed volume) fills the same: the winding number is -1 inside."""
    m = box_mesh((0, 0, 0), (0.2, 0.2, 0.2))
    m.cells[0].data[:] = m.cells[0].data[:, ::-1]
    b = SceneBuilder(3, 0.02, (-0.1, -0.1, -0.1), (0.5, 0.5, 0.5))
    assert len(b.fluid_inside_mesh(m)) == 1000


def test_fill_open_mesh_is_an_error(tmp_path):
    path = tmp_path / "tank.stl"
    meshio.write(path, box_mesh((0, 0, 0), (0.2, 0.2, 0.2), top=False))
    b = SceneBuilder(3, 0.02, (-0.1, -0.1, -0.1), (0.5, 0.5, 0.5))
    with pytest.raises(InputError, match=r"tank.stl is not watertight: 4 open edge\(s\)"):
        b.fluid_inside_mesh(path)


def test_missing_and_unreadable_mesh_files(tmp_path):
    b = SceneBuilder(3, 0.02, (-0.1, -0.1, -0.1), (0.5, 0.5, 0.5))
    with pytest.raises(InputError, match=r"mesh file .*nowhere.stl does not exist.*STL \(.stl\).*Gmsh"):
        b.wall_mesh(tmp_path / "nowhere.stl")
    bad = tmp_path / "garbage.stl"
    bad.write_bytes(b"\x00\x01 not a mesh")
    with pytest.raises(InputError, match=r"cannot read mesh file .*garbage.stl.*Gmsh"):
        b.wall_mesh(bad)


def test_millimetre_mesh_warns_with_the_bounding_box(tmp_path):
    path = tmp_path / "tank.stl"
    meshio.write(path, box_mesh((0, 0, 0), (1200, 300, 500), top=False))
    b = SceneBuilder(3, 0.02, (-0.1, -0.1, -0.1), (1.3, 0.4, 0.6))
    with pytest.warns(
        UserWarning,
        match=r"tank.stl spans 1200 x 300 x 500 .*bounding box \[0.0, 0.0, 0.0\] to "
        r"\[1200.0, 300.0, 500.0\].*millimetres.*scale=0.001",
    ):
        with pytest.raises(InputError, match=r"would make about .* wall particles: is it in millimetres"):
            b.wall_mesh(path)  # resampled at dx/2: refused before it fills the memory
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        b.wall_mesh(path, scale=0.001)  # in metres: no warning


def test_mesh_tank_normals_point_into_the_fluid(tmp_path):
    """Every wall particle of an open STL tank (resampled, and also on the nodes): its normal has a positive
    component along the inward normal of every tank face it lies on, and is that normal inside a face."""
    lo, hi = np.array([0.0, 0.0, 0.0]), np.array([0.4, 0.2, 0.3])
    path = tmp_path / "tank.stl"
    meshio.write(path, box_mesh(lo, hi, top=False))
    faces = [(0, lo[0], 1), (0, hi[0], -1), (1, lo[1], 1), (1, hi[1], -1), (2, lo[2], 1)]  # axis, plane, inward
    for resample in (True, None):
        b = SceneBuilder(3, 0.02, lo - 0.1, hi + 0.1)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            walls, normals = b.wall_mesh(path, resample=resample, fluid_side="inside")
        on_any = np.zeros(len(walls), bool)
        count = np.zeros(len(walls), int)
        for axis, plane, inward in faces:
            on = np.abs(walls[:, axis] - plane) < 1e-9
            assert np.all(inward * normals[on, axis] > 0), (axis, plane)
            on_any |= on
            count += on
        assert on_any.all()
        interior = count == 1
        for axis, plane, inward in faces:
            sel = interior & (np.abs(walls[:, axis] - plane) < 1e-9)
            assert np.allclose(normals[sel, axis], inward)
        if resample:
            assert len(walls) > 1000
            gap = b.wall_spacing
            floor = walls[np.abs(walls[:, 2]) < 1e-9]
            assert len(floor) == (round(0.4 / gap) + 1) * (round(0.2 / gap) + 1)  # the wall_rectangle grid


def test_bad_scene_input_messages():
    with pytest.raises(InputError, match=r"dx = 0.5 m is larger than the domain"):
        SceneBuilder(2, 0.5, (0, 0), (0.3, 1.0))
    b = SceneBuilder(2, 0.02, (-0.1, -0.1), (0.5, 0.5))
    b.wall_box((0, 0), (0.4, 0.3))
    b.fluid_box((-0.01, -0.01), (0.2, 0.2))  # on the walls
    with pytest.raises(InputError, match="fluid overlaps the walls"):
        b.build()
    with pytest.raises(InputError, match="fluid_inside_mesh is 3D only"):
        b.fluid_inside_mesh(box_mesh((0, 0, 0), (1, 1, 1)))
    with pytest.raises(InputError, match="unknown parameter no_such_key"):
        SceneBuilder(2, 0.02, (0, 0), (1, 1), no_such_key=1)


def test_fluid_box_bcc_lattice():
    """fluid_box(lattice="bcc") keeps the cubic box's particle count (so its mass), dx/2 from the box's sides and
    floor; 2D and unknown lattices are refused."""
    b = SceneBuilder(3, 0.02, (-0.1, -0.1, -0.1), (0.5, 0.5, 0.5))
    cubic = b.fluid_box((0, 0, 0), (0.2, 0.1, 0.16))
    bcc = b.fluid_box((0.2, 0, 0), (0.4, 0.1, 0.16), lattice="bcc")
    assert len(bcc) == len(cubic) == 10 * 5 * 8
    assert bcc[:, 0].min() == pytest.approx(0.21) and bcc[:, 0].max() == pytest.approx(0.39)
    assert bcc[:, 1].min() == pytest.approx(0.01) and bcc[:, 2].min() == pytest.approx(0.01)
    assert len(np.unique(np.round(bcc, 9), axis=0)) == len(bcc)
    with pytest.raises(InputError, match="'cubic' or 'bcc'"):
        b.fluid_box((0, 0, 0), (0.2, 0.1, 0.1), lattice="fcc")
    with pytest.raises(InputError, match="3D only"):
        SceneBuilder(2, 0.02, (0, 0), (1, 1)).fluid_box((0, 0), (0.2, 0.2), lattice="bcc")


def _front(scene):
    dx, support = scene.dx, 2 * scene.h
    scene.gauges[:] = [lambda state: {"front_x_m": surge_front(state["fluid_pos"][:, 0], 0.0, dx, support)}]
    scene.reports[:] = []
    return scene


def _run_front(scene, tmp_path) -> float:
    import csv

    from sphcore import run_scene

    record = run_scene(scene, tmp_path, progress=False, snapshots=False, checkpoints=False)
    assert record["status"] == "ok"
    with open(tmp_path / "gauges.csv") as f:
        return float(list(csv.DictReader(f))[-1]["front_x_m"])


def test_2d_dam_break_from_the_builder_equals_the_builtin_case(tmp_path):
    """wall_box + fluid_box rebuild dam-break-2d-ko at dx = L/10: the same fluid, walls, densities and depth;
    after 0.15 s the front is the same within 1 % (bitwise the same start, so in practice equal)."""
    from sphcore.cases import dam_break_2d
    from sphcore.model.parameters import resolve

    spec = dam_break_2d.parameters("koshizuka-oka")
    L = dam_break_2d.L_KO
    over = {"dx": L / 10, "t_end": 0.15, "output_interval": 0.0, "gauge_interval": 0.01}
    ref = dam_break_2d.build(resolve(spec, over, "dam-break-2d-ko"), "koshizuka-oka")
    dx, length, height = L / 10, 4 * L, 2 * L
    b = SceneBuilder(
        2,
        dx,
        (-4 * dx, -4 * dx),
        (length + 4 * dx, 2 * height),
        case="dam-break-2d-ko",
        spec=spec,
        **{k: v for k, v in over.items() if k != "dx"},
    )
    b.wall_box((0, 0), (length, 1.5 * height))
    b.fluid_box((0, 0), (L, height))
    scene = b.build()
    np.testing.assert_array_equal(scene.fluid, ref.fluid)
    np.testing.assert_array_equal(scene.walls, ref.walls)
    np.testing.assert_allclose(scene.fluid_rho, ref.fluid_rho, rtol=1e-14)
    assert scene.depth_max == pytest.approx(ref.depth_max)
    assert scene.sound_speed == pytest.approx(ref.sound_speed)
    f_builder = _run_front(_front(scene), tmp_path / "builder")
    f_ref = _run_front(_front(ref), tmp_path / "builtin")
    print(f"front at 0.15 s: builder {f_builder:.5f} m, built-in {f_ref:.5f} m")
    assert f_builder > 1.5 * L  # it moved
    assert abs(f_builder - f_ref) <= 0.01 * f_ref


def test_3d_dam_break_stl_tank_vs_wall_box(tmp_path):
    """A 3D dam break (tank 0.6 x 0.1 x 0.3 m, column 0.2 x 0.1 x 0.2 m, dx = 0.02: 500 fluid particles) with the
    tank from an STL file resampled at the wall spacing, against the same tank from wall_box: the same wall
    particles up to rounding, and the same front within 1 % after 0.2 s."""
    dx = 0.02
    tank = np.array([0.6, 0.1, 0.3])
    path = tmp_path / "tank.stl"
    meshio.write(path, box_mesh((0, 0, 0), tank, top=False))
    scenes = []
    for from_mesh in (True, False):
        b = SceneBuilder(
            3,
            dx,
            -4 * dx * np.ones(3),
            tank + 4 * dx,
            t_end=0.2,
            output_interval=0.0,
            gauge_interval=0.01,
            wall_dx_over_dx=0.5,
        )
        if from_mesh:
            b.wall_mesh(path, resample=True, fluid_side="inside")
        else:
            b.wall_box((0, 0, 0), tank)
        b.fluid_box((0, 0, 0), (0.2, 0.1, 0.2))
        scenes.append(b.build())
    mesh_scene, box_scene = scenes
    assert len(mesh_scene.walls) == len(box_scene.walls)
    key = lambda w: np.lexsort(np.round(w, 9).T)  # noqa: E731
    np.testing.assert_allclose(
        mesh_scene.walls[key(mesh_scene.walls)], box_scene.walls[key(box_scene.walls)], atol=1e-12
    )
    f_mesh = _run_front(_front(mesh_scene), tmp_path / "mesh")
    f_box = _run_front(_front(box_scene), tmp_path / "box")
    print(f"front at 0.2 s: STL tank {f_mesh:.5f} m, wall_box tank {f_box:.5f} m")
    assert f_box > 0.35
    assert abs(f_mesh - f_box) <= 0.01 * f_box


def test_example_scene_builds(tmp_path, monkeypatch):
    """examples/tank_with_obstacle.py writes its STL files and builds a valid scene."""
    import importlib.util
    from pathlib import Path

    monkeypatch.chdir(tmp_path)
    path = Path(__file__).resolve().parents[2] / "examples" / "tank_with_obstacle.py"
    spec = importlib.util.spec_from_file_location("tank_with_obstacle", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    scene = module.build({"t_end": "0.01"})
    scene.validate()
    assert scene.dim == 3 and len(scene.fluid) > 100 and len(scene.walls) > len(scene.fluid)
    assert math.isclose(scene.params["t_end"], 0.01)


def test_cli_reports_a_missing_mesh(tmp_path):
    """`sphcore run scene.py` with a builder scene whose mesh file is missing: exit 2, one message naming it."""
    from conftest import run_cli

    scene = tmp_path / "scene.py"
    scene.write_text(
        "from sphcore import SceneBuilder\n\n\n"
        "def build(overrides):\n"
        "    b = SceneBuilder(3, 0.02, (-0.1, -0.1, -0.1), (0.5, 0.5, 0.5), overrides=overrides)\n"
        "    b.fluid_box((0, 0, 0), (0.1, 0.1, 0.1))\n"
        "    b.wall_mesh('nowhere/tank.stl')\n"
        "    return b.build()\n"
    )
    p = run_cli("run", str(scene), "--out", str(tmp_path / "out"), "--quiet", cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    assert "mesh file nowhere/tank.stl does not exist" in p.stderr and "Gmsh (.msh)" in p.stderr
    assert not (tmp_path / "out").exists()
