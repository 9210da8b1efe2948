# SPDX-License-Identifier: BSD-3-Clause
"""The Nagore spillway's geometry (issue 28, item 1; examples/nagore/geometry.py): one watertight mesh of the
fluid's domain with its normals into the fluid, and the dimensions kept from METHOD.md measured on the mesh
itself: the crest's radius and net length (the radius and the cut's angle kept), the shaft's radius and its
tangency level, the gallery's section and slope, the bucket's lip level (within 1 % or 0.05 m)."""

from __future__ import annotations

import importlib.util
import math
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def geometry():
    spec = importlib.util.spec_from_file_location("nagore_geometry", ROOT / "examples" / "nagore" / "geometry.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def spillway(geometry):
    return geometry.build()


def solid_angle(points, triangles, x):
    """The solid angle the closed mesh subtends at x (Van Oosterom and Strackee): 4 pi inside for outward
    normals, -4 pi inside for inward ones, 0 outside."""
    a, b, c = (points[triangles[:, k]] - x for k in range(3))
    la, lb, lc = (np.linalg.norm(v, axis=1) for v in (a, b, c))
    num = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", a, c) * lb
    den += np.einsum("ij,ij->i", b, c) * la
    return float(2 * np.arctan2(num, den).sum())


def test_the_mesh_is_watertight_and_its_normals_point_into_the_fluid(geometry, spillway):
    P, T = spillway.points, spillway.triangles
    directed = Counter(map(tuple, np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])))
    undirected = Counter(tuple(sorted(e)) for e in directed.elements())
    assert all(n == 2 for n in undirected.values()), "an edge not shared by exactly two triangles"
    assert all(n == 1 for n in directed.values()), "two neighbouring triangles of opposite sense"
    area = np.linalg.norm(np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]]), axis=1) / 2
    assert area.min() > 1e-6
    assert geometry._signed_volume(P, T) < 0  # inward normals: the outward convention's volume is negative
    for inside in ([50.0, 0.0, 2.5], [0.0, 0.0, 15.0], [12.0, 0.0, 20.0]):  # gallery, shaft, reservoir
        assert solid_angle(P, T, np.array(inside)) == pytest.approx(-4 * math.pi, abs=1e-6)
    for outside in ([5.5, 0.0, 20.0], [-5.5, 0.0, 26.0], [50.0, 0.0, 8.0]):  # the crest's ring, the tower, rock
        assert solid_angle(P, T, np.array(outside)) == pytest.approx(0.0, abs=1e-6)


def test_the_crest_keeps_the_radius_and_the_cut(geometry, spillway):
    P, z_crest = spillway.points, geometry.CREST_M - geometry.DATUM_M
    apex = P[(np.abs(P[:, 2] - z_crest) < 1e-9) & (np.hypot(P[:, 0], P[:, 1]) < 10)]  # not the reservoir's wall
    r = np.hypot(apex[:, 0], apex[:, 1])
    assert np.all(np.abs(r - 6.98) < 0.05)
    angles = np.sort(np.arctan2(apex[:, 1], apex[:, 0]) % (2 * math.pi))
    gaps = np.diff(np.concatenate([angles, [angles[0] + 2 * math.pi]]))
    cut = gaps.max()
    assert math.degrees(cut) == pytest.approx(37.91, abs=1e-6)
    assert np.mean(angles[np.argmax(gaps)] + cut / 2) == pytest.approx(math.pi, abs=1e-6)  # upstream: -x
    assert 6.98 * (2 * math.pi - cut) == pytest.approx(39.24, abs=0.01)
    assert spillway.dims["crest_length_m"] == pytest.approx(39.24, abs=0.01)


def test_the_shaft_and_its_tangency(geometry, spillway):
    prof = spillway.crest
    zt, zb = geometry.SHAFT_TANGENT_M - geometry.DATUM_M, geometry.SHAFT_BOTTOM_M - geometry.DATUM_M
    assert prof[0] == pytest.approx([3.80, zt], abs=1e-9)
    # the profile leaves the wall vertically: r - 3.8 grows as (z - zt)^2 near it, and only outwards
    d = np.diff(prof[:4], axis=0)
    assert abs(d[0, 0] / d[0, 1]) < 0.05 and np.all(prof[:, 0] >= 3.80 - 1e-9)
    assert np.all(np.diff(prof[: np.argmax(prof[:, 1]) + 1, 1]) > 0)  # rises all the way to the apex
    P = spillway.points
    shaft = P[(P[:, 2] > zb + 1e-6) & (P[:, 2] < zt - 1e-6) & (np.hypot(P[:, 0], P[:, 1]) < 5)]
    assert len(shaft) > 0 and np.all(np.abs(np.hypot(shaft[:, 0], shaft[:, 1]) - 3.80) < 1e-9)


def test_the_gallery_section_slope_and_the_lip(geometry, spillway):
    P = spillway.points
    x0, x1 = spillway.dims["gallery_x_m"]
    assert x1 - x0 == pytest.approx(68.15, rel=1e-9)
    floors = []
    for x in (x0 + 5.0, x0 + 34.0, x1 - 5.0):
        s = P[np.abs(P[:, 0] - x) < 0.6]  # the section's ring nearest x (rings about 1 m apart)
        ring = s[np.abs(s[:, 0] - s[np.argmin(np.abs(s[:, 0] - x)), 0]) < 0.1]  # tilted 1 %: 0.03 m across
        assert np.ptp(ring[:, 1]) == pytest.approx(9.00, abs=0.05)
        assert np.ptp(ring[:, 2]) == pytest.approx(5.75, abs=0.05)
        floors.append((ring[0, 0], ring[:, 2].min()))
    (xa, za), (xb, zb) = floors[0], floors[-1]
    assert (za - zb) / (xb - xa) == pytest.approx(0.01, rel=0.01)
    # the gallery's floor at its entrance is the datum (563.77 m): z = 0 there
    assert floors[0][1] + 0.01 * (floors[0][0] - x0) == pytest.approx(0.0, abs=0.01)
    # the lip: the bucket's floor rises to it (its highest floor point), open above (the roof 10 m over the lip);
    # beyond it the pool's floor lies at the gallery's end level to the domain's end
    x_lip, x_tail = spillway.dims["tail_m"]
    z_lip = 569.50 - geometry.DATUM_M
    floor = P[(P[:, 0] > x1) & (P[:, 0] <= x_lip + 1e-6) & (np.abs(P[:, 1]) < 1.0) & (P[:, 2] < z_lip + 0.5)]
    assert floor[:, 2].max() + geometry.DATUM_M == pytest.approx(569.50, abs=0.05)
    assert floor[:, 2].min() < 0.0
    over_lip = P[(np.abs(P[:, 0] - x_lip) < 0.01) & (np.abs(P[:, 1]) < 1.0)]
    assert over_lip[:, 2].max() - z_lip == pytest.approx(10.0, abs=0.05)
    pool = P[(P[:, 0] > x_lip + 1.5) & (np.abs(P[:, 1]) < 1.0)]
    assert pool[:, 2].min() + geometry.DATUM_M == pytest.approx(563.77 - 0.01 * 68.15, abs=0.05)
    assert x_tail - x_lip == pytest.approx(40.0)


def test_the_mesh_round_trips_through_meshio(spillway, tmp_path):
    meshio = pytest.importorskip("meshio")
    spillway.write(tmp_path / "spillway.vtk")
    m = meshio.read(tmp_path / "spillway.vtk")
    assert len(m.points) == len(spillway.points) and len(m.cells_dict["triangle"]) == len(spillway.triangles)


def test_the_crest_profile_table_is_in_m_asl(geometry):
    table = geometry.crest_profile_table()
    assert table[0][2] == pytest.approx(581.83) and max(t[2] for t in table) == pytest.approx(588.0)


def run_coarse(out, t_end: float) -> dict:
    """The coarse preset of examples/nagore/scene.py to t_end, its run.json checked for the monitors and the
    balance of particles and volume."""
    import json
    import subprocess

    done = subprocess.run(
        [sys.executable, "-m", "sphcore", "run", str(ROOT / "examples" / "nagore" / "scene.py"), "--set",
         "preset=coarse", "--set", f"t_end={t_end}", "--set", "output_interval=0", "--out", str(out), "--quiet"],
        capture_output=True, text=True, timeout=3600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    rec = json.loads((out / "run.json").read_text())
    assert rec["status"] == "ok" and rec["monitors"]["nonfinite_max"] == 0
    assert rec["n_fluid_final"] == rec["n_fluid"] + rec["particles_in"] - rec["particles_out"] - rec["particles_lost"]
    dx = rec["parameters"]["dx"]
    expected = rec["volume_initial_m3"] + (rec["particles_in"] - rec["particles_out"]) * dx**3
    assert rec["volume_final_m3"] == pytest.approx(expected, rel=0.01)
    return rec


def test_the_coarse_preset_runs_half_a_second_with_its_mass_balanced(tmp_path):
    """examples/nagore/scene.py at its coarse preset (1.25 m particles: about 5,500 fluid and 50,000 wall
    particles, 2 CPU cores) for 0.5 s (about 100 particles fed): the monitors hold, every particle is accounted for
    (initial + in - out - lost), the fluid's volume grows by what the inlet brought within 1 %, the datum is in
    run.json, the gauges ran."""
    out = tmp_path / "nagore"
    rec = run_coarse(out, 0.5)
    assert rec["particles_in"] > 0 and rec["particles_lost"] == 0
    assert rec["parameters"]["datum_m"] == 563.77 and rec["parameters"]["discharge"] == 378.0
    header = (out / "gauges.csv").read_text().splitlines()[0].split(",")
    assert {"level_reservoir_m", "q_shaft_m3s", "q_gallery_m3s", "level_gallery_0_m"} <= set(header)


@pytest.mark.validate
def test_the_coarse_preset_for_ten_seconds(tmp_path):
    """The validate suite's longer version (about 6 minutes on 2 cores): 10 s of the coarse preset, the water
    over the crest and down the shaft; the monitors hold and the balance of particles and volume is kept."""
    import csv

    rec = run_coarse(tmp_path / "nagore", 10.0)
    with open(tmp_path / "nagore" / "gauges.csv") as f:
        rows = list(csv.DictReader(f))
    late = [r for r in rows if float(r["t_s"]) >= 5.0]
    q_shaft = np.mean([float(r["q_shaft_m3s"]) for r in late])
    level = np.mean([float(r["level_reservoir_m"]) for r in late]) + rec["parameters"]["datum_m"]
    print(f"nagore coarse 10 s: in {rec['particles_in']}, out {rec['particles_out']}, shaft Q {q_shaft:.1f} m^3/s "
          f"over 5-10 s, reservoir {level:.2f} m a.s.l., density {rec['density_min']:.0f}-{rec['density_max']:.0f}")  # fmt: skip
    assert q_shaft > 0  # water goes over the crest and down the shaft


def test_the_empty_conduit_start_fills_only_the_tail():
    """conduit=empty: no water in the shaft, the bend, the gallery or the bucket at the start (up to the lip),
    the tail beyond the lip filled to its held level, the reservoir as in the full start."""
    from sphcore import load_scene

    scene = load_scene(str(ROOT / "examples" / "nagore" / "scene.py"), {"preset": "coarse", "conduit": "empty"})
    d = scene.data["nagore"]["dims"]
    x, z = scene.fluid[:, 0], scene.fluid[:, 2]
    z_floor = d["guessed"]["reservoir_floor_m"] - d["datum_m"]
    below = z < z_floor - 1.0
    assert not np.any(below & (x < d["lip_x_m"]))  # the conduit up to the lip is dry
    tail = below & (x > d["lip_x_m"])
    assert np.count_nonzero(tail) > 20 and z[tail].max() < scene.params["tailwater_m"] - d["datum_m"]
    assert np.count_nonzero(z > z_floor) > 1000  # the reservoir


def test_the_capacity_curve_of_finished_runs(tmp_path):
    """examples/nagore/capacity.py on two synthetic runs: one whose discharges come within 2 % of the inflow from
    30 s on (settled at the end of its first 20 s window whose means are within the band, 49 s) and one that never
    does; the level
    over the last 20 s, the head over the crest and USBR's level for the same discharge, the gallery free (2.2 m deep)
    in one and full in the other; capacity.csv and the three plots."""
    import csv
    import json

    spec = importlib.util.spec_from_file_location("nagore_capacity", ROOT / "examples" / "nagore" / "capacity.py")
    cap = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cap)
    t = np.arange(0.0, 80.01, 0.5)
    datum = 563.77
    for name, q, rise in (("settled", 378.0, 30.0), ("rising", 466.0, 1e9)):
        run = tmp_path / name
        run.mkdir()
        ramp = np.where(t < rise, 0.5 * q * t / rise, q * (1 + 0.01 * np.sin(t)))  # within 1 % from `rise` on
        level = 27.5 + (0.0 if rise < 100 else 0.02 * t)  # local z; the second still rising
        cols = {"t_s": t, "level_reservoir_m": level + 0 * t, "q_shaft_m3s": ramp, "q_gallery_m3s": ramp,
                "outlet_tailwater_level_m": 9.0 + 0 * t}  # fmt: skip
        depth = 2.2 if rise < 100 else 5.8
        for k, x in enumerate(np.linspace(1.0, 67.15, 35)):  # scene.py's level line over the 1 % floor
            cols[f"level_gallery_{k}_m"] = depth - 0.01 * x + 0 * t
        np.savetxt(run / "gauges.csv", np.column_stack(list(cols.values())), delimiter=",", header=",".join(cols),
                   comments="")  # fmt: skip
        (run / "run.json").write_text(json.dumps({"parameters": {"discharge": q, "datum_m": datum}}))
    assert cap.main([str(tmp_path / "settled"), str(tmp_path / "rising"), "--out", str(tmp_path / "out")]) == 0
    with open(tmp_path / "out" / "capacity.csv") as f:
        first, second = list(csv.DictReader(f))
    # the window (29, 49] holds one ramp sample (29.5 s, 0.49 q) among 40: its mean 1.3 % low, within the 2 %
    assert first["status"] == "settled" and float(first["settled_at_s"]) == pytest.approx(49.0, abs=1e-9)
    assert float(first["level_m_asl"]) == pytest.approx(27.5 + datum, abs=1e-3)
    assert float(first["head_m"]) == pytest.approx(27.5 + datum - 588.0, abs=1e-3)
    assert float(first["usbr_level_m_asl"]) == pytest.approx(590.75, abs=0.01)  # scene.py's usbr_head at 378
    assert second["status"] == "not settled" and second["settled_at_s"] == ""
    assert float(second["level_m_asl"]) == pytest.approx(27.5 + 0.02 * 70.0 + datum, abs=0.01)  # the last 20 s
    assert first["gallery"] == "free" and float(first["gallery_depth_mid_m"]) == pytest.approx(2.2, abs=1e-6)
    assert second["gallery"] == "full"
    for png in ("capacity.png", "stabilisation.png", "gallery.png"):
        assert (tmp_path / "out" / png).stat().st_size > 10_000
    assert cap.main([str(tmp_path / "missing"), "--out", str(tmp_path / "out")]) == 2  # a clear error, no traceback
