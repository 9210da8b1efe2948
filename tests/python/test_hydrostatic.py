# SPDX-License-Identifier: BSD-3-Clause
"""Issue 5, tanks at rest: the hydrostatic pressure p = rho0 g (H - z) (validation README 6.4) under each
density treatment (none, the global filter, the hydrostatic filter, delta-SPH), docs/physics.md.

Measure: the Shepard-interpolated pressure at each probe (sphcore.cases.still_tank.probes: "bulk" probes at
least 2h from every wall and from the surface, "wall" probes at h from a wall), averaged over the last third
of the run (t >= 2 t_end / 3, after the start-up transient has settled), minus rho0 g (H - z), over rho0 g H;
the largest speed over that window over sqrt(g H); fluid particles beyond a wall.

Measured (omp, double, sphcore 0.1.0; 2D: dx = H/25 = 0.02 m, 1250 fluid particles (wedge 744), t_end = 3 s,
window 2-3 s, alpha = 0.01; 3D: dx = H/12 = 0.025 m, 1536 fluid particles, t_end = 1.5 s, window 1-1.5 s,
alpha = 0.1). Bulk / near-wall band: largest |error|; speed: max |v| / sqrt(g H).
  still-tank-2d  none         bulk 0.84 %  wall 9.5 % (corner; floor 0.5 %, side 0.9 %)  speed 0.96 %
                 global       bulk 3.27 %  wall 12.3 %   speed 1.65 %   (every probe 2.4-3.3 % low)
                 hydrostatic  bulk 1.49 %  wall 10.2 %   speed 1.10 %   (corner; 2.94 % / 2.66 % / 2.43 % without
                              the wall band)
                 delta        bulk 0.50 %  wall 10.2 %   speed 2.08 %   (4.59 % / 11.9 % / 7.5 % without it)
  still-tank-3d  none         bulk 1.69 %  wall 14.4 %   speed 7.3 %    (bcc start lattice, the default; the
                              cubic lattice: 7.46 %, 11.9 %, 1.65 %, every probe 6.5-7.5 % low)
  wedge-tank-2d  none         bulk 1.55 %  wall 7.57 %   speed 1.55 %   (the points near the slope moved to dx/2
                              from it, not dropped: 744 particles for 743.75 dx^2 of water)
                 global       deep bulk probe 5.66 % low, deep floor 15.3 % low, the rest 1.8-2.3 % low
                 hydrostatic  bulk 0.91 %  wall 7.16 %   speed 1.09 %
                 delta        bulk 0.84 %  wall 7.22 %   speed 1.99 %   (5.50 % / 6.74 % / 5.68 % without the band)
The issue's bulk target, 2 %, is met by none, the hydrostatic filter and delta-SPH in the 2D tank and the wedge,
and by none in 3D from the body-centred start lattice (the cubic one settles 0.78 dx low: 7.46 %); the top-speed
target, 1 % of sqrt(g H), only by none in the 2D tank. The other numbers are asserted as measured. docs/physics.md says why: walls are not in the SPH sums, the near-wall density excess
that holds the fluid off them is part of the wall model, and the hydrostatic filter and delta-SPH leave that wall
band (fluid within 2 dx of a wall particle) alone (`wall_band`; without it they clip or diffuse the excess away).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphcore import load_scene, run_scene
from sphcore.cases import still_tank

G = 9.81
RUNS: dict = {}


def tank_run(tmp_path_factory, case: str, treatment: str, **overrides):
    """run.json of the case with one density treatment (each run once per session), and its scene."""
    key = (case, treatment, tuple(sorted(overrides.items())))
    if key not in RUNS:
        scene = load_scene(case, dict(overrides, density_treatment=treatment))
        out = tmp_path_factory.mktemp(f"{case}-{treatment}")
        record = run_scene(scene, out, progress=False, snapshots=False)
        assert record["status"] == "ok"
        RUNS[key] = (scene, record)
    return RUNS[key]


def summary(case, treatment, v) -> str:
    probes = ", ".join(f"{k} {p['error'] * 100:+.2f}" for k, p in v["probes"].items())
    return (
        f"\n{case} {treatment}: bulk {v['max_error_bulk'] * 100:.2f} %, wall band {v['max_error_wall'] * 100:.2f} "
        f"%, speed {v['speed_max_over_sqrt_gH'] * 100:.2f} % of sqrt(gH); probes (%): {probes}"
    )


def band_errors(v, band):
    return np.array([p["error"] for p in v["probes"].values() if p["band"] == band])


def check_common(scene, record):
    v = record["validation"]
    assert v["escaped_max"] == 0  # no fluid particle beyond a wall
    assert record["particles_out"] == 0 and record["particles_lost"] == 0
    assert v["window_s"][0] >= 2 * scene.params["t_end"] / 3 - 0.02
    H = scene.params["depth"]
    h = scene.h
    for name, probe in scene.probes.items():
        if probe["band"] == "bulk":  # at least 2h from the walls and the surface
            assert still_tank.wall_distance(probe["pos"][None, :], scene.params, variant_of(scene))[0] >= 2 * h - 1e-9
            assert H - probe["pos"][-1] >= 2 * h - 1e-9
    return v


def variant_of(scene):
    return {"still-tank-2d": "2d", "still-tank-3d": "3d", "wedge-tank-2d": "wedge"}[scene.case]


# ---- the rectangular 2D tank ---------------------------------------------------------------------------------
def test_still_tank_2d_hydrostatic_pressure(tmp_path_factory):
    """The treatment that meets the issue's bounds: none."""
    scene, record = tank_run(tmp_path_factory, "still-tank-2d", "none", t_end=3.0)
    v = check_common(scene, record)
    print(summary("still-tank-2d", "none", v))
    assert record["kernel"] == "wendland-artificial-lj"
    assert v["max_error_bulk"] < 0.02  # the bound (measured 0.84 %)
    assert v["max_error_wall"] < 0.12  # near-wall band, stated bound (measured 9.5 % at the corner probe)
    assert v["speed_max_over_sqrt_gH"] < 0.01  # the bound (measured 0.96 %)
    assert len(band_errors(v, "bulk")) >= 6


#: (largest bulk error, near-wall error, speed / sqrt(gH)) upper bounds over the measured values; the issue's
#: targets are 2 %, none stated, 1 %.
TREATMENTS_2D = {"global": (0.040, 0.14, 0.02), "hydrostatic": (0.02, 0.12, 0.015), "delta": (0.02, 0.12, 0.03)}


@pytest.mark.validate
@pytest.mark.parametrize("treatment", sorted(TREATMENTS_2D))
def test_still_tank_2d_other_treatments(tmp_path_factory, treatment):
    scene, record = tank_run(tmp_path_factory, "still-tank-2d", treatment, t_end=3.0)
    v = check_common(scene, record)
    print(summary("still-tank-2d", treatment, v))
    expected = {
        "global": "wendland-artificial-lj",
        "hydrostatic": "wendland-artificial-lj",
        "delta": "wendland-artificial-lj-delta",
    }[treatment]
    assert record["kernel"] == expected
    bulk, wall, speed = TREATMENTS_2D[treatment]
    assert v["max_error_bulk"] < bulk
    assert v["max_error_wall"] < wall
    assert v["speed_max_over_sqrt_gH"] < speed
    if treatment == "global":
        # the global filter clips the wall band too and lowers the whole pressure field (docs/physics.md)
        assert np.all(band_errors(v, "bulk") < -0.01)


@pytest.mark.validate
def test_still_tank_3d_hydrostatic_pressure(tmp_path_factory):
    """3D at the coarse default dx = H/12, the water started on a body-centred lattice (lattice=bcc, the
    default). The issue's targets are 2 % in the bulk and 1 % of sqrt(g H) for the top speed; measured: bulk
    1.69 % (every probe low), the surface 0.16 dx low, top speed 7.3 % (the bcc column starts about a dx taller,
    its side rows dx/2 from the walls, and spreads: the start-up sloshing is not damped by t = 1.5 s; 7.1 % at
    3 s). alpha = 0.1 damps the sloshing."""
    scene, record = tank_run(tmp_path_factory, "still-tank-3d", "none", t_end=1.5, alpha=0.1)
    v = check_common(scene, record)
    print(summary("still-tank-3d", "none", v))
    assert scene.dim == 3 and len(scene.fluid) == 16 * 8 * 12 and scene.params["lattice"] == "bcc"
    assert v["max_error_bulk"] < 0.02  # the bound: measured 0.0169
    assert v["surface_drop_over_dx"] < 0.3  # measured 0.160
    assert v["max_error_bulk_vs_surface"] < 0.01  # measured 0.0036
    assert v["max_error_wall"] < 0.17  # measured 0.144
    assert v["speed_max_over_sqrt_gH"] < 0.09  # target 0.01: measured 0.0732


@pytest.mark.validate
def test_still_tank_3d_cubic_lattice_settles_low(tmp_path_factory):
    """The simple cubic start lattice (lattice=cubic) is not a stable packing in 3D: next to the five walls it
    collapses into a denser, disordered one whose kernel sums match the lattice's (continuity and summation
    densities agree in the bulk to 0.05 %), so the same particles fill a shorter column: the surface settles
    0.78 dx low and every probe reads 6.5-7.5 % low (4.94 % at H/18, 3.56 % at H/24: the drop stays about
    0.8 dx)."""
    scene, record = tank_run(tmp_path_factory, "still-tank-3d", "none", t_end=1.5, alpha=0.1, lattice="cubic")
    v = check_common(scene, record)
    print(summary("still-tank-3d cubic", "none", v))
    assert v["max_error_bulk"] < 0.085  # measured 0.0746
    assert np.all(band_errors(v, "bulk") < 0)  # a uniform deficit, not noise
    assert 0.5 < v["surface_drop_over_dx"] < 1.0  # measured 0.781
    assert v["max_error_bulk_vs_surface"] < 0.02  # measured 0.0095
    assert v["speed_max_over_sqrt_gH"] < 0.02  # measured 0.0165


# ---- the wedge tank ------------------------------------------------------------------------------------------
#: Upper bounds over the measured values (bulk, near-wall, speed); the issue's target is 2 % in the bulk for
#: the hydrostatic filter and delta-SPH.
TREATMENTS_WEDGE = {"none": (0.02, 0.09, 0.02), "hydrostatic": (0.02, 0.085, 0.015), "delta": (0.02, 0.085, 0.025)}


@pytest.mark.validate
@pytest.mark.parametrize("treatment", sorted(TREATMENTS_WEDGE))
def test_wedge_tank(tmp_path_factory, treatment):
    scene, record = tank_run(tmp_path_factory, "wedge-tank-2d", treatment, t_end=3.0)
    v = check_common(scene, record)
    print(summary("wedge-tank-2d", treatment, v))
    bulk, wall, speed = TREATMENTS_WEDGE[treatment]
    assert v["max_error_bulk"] < bulk
    assert v["max_error_wall"] < wall
    assert v["speed_max_over_sqrt_gH"] < speed
    # the water's area is kept (744 particles for 743.75 dx^2), so the surface settles near the still-water
    # level (measured 0.20-0.22 dx low; 0.46 dx when the points near the slope were dropped instead of moved)
    assert len(scene.fluid) == round(still_tank_water_area(scene) / scene.dx**2)
    assert v["surface_drop_over_dx"] < 0.35
    assert {p["band"] for p in v["probes"].values()} == {"bulk", "wall"}


def still_tank_water_area(scene) -> float:
    """The wedge's water area under the still-water level: the tank's H L less the bed's triangle."""
    p = scene.params
    run = p["tank_length"] - p["bed_toe"]
    return p["depth"] * p["tank_length"] - 0.5 * run * run * p["bed_slope"]


@pytest.mark.validate
def test_wall_band_keeps_the_wall_pressure(tmp_path_factory):
    """delta-SPH over all the fluid diffuses the near-wall density excess that carries the wall's pressure into
    the bulk: the fluid settles onto the walls and keeps moving (wedge: bulk 5.50 %, top speed 5.68 % of sqrt(gH));
    leaving the wall band alone (the default) gives 0.84 % and 1.99 %."""
    _, banded = tank_run(tmp_path_factory, "wedge-tank-2d", "delta", t_end=3.0)
    scene, everywhere = tank_run(tmp_path_factory, "wedge-tank-2d", "delta", t_end=3.0, wall_band=False)
    assert scene.params["wall_band"] is False
    a, b = banded["validation"], everywhere["validation"]
    print(summary("wedge-tank-2d", "delta wall_band=false", b))
    assert b["max_error_bulk"] > 0.045 and b["speed_max_over_sqrt_gH"] > 0.04
    assert a["max_error_bulk"] < 0.25 * b["max_error_bulk"]
    assert a["speed_max_over_sqrt_gH"] < 0.5 * b["speed_max_over_sqrt_gH"]


@pytest.mark.validate
def test_wedge_global_filter_caps_the_deep_pressures(tmp_path_factory):
    """docs/physics.md: the global filter clips every fluid density to mean +- 2 std. In a tank at rest the
    densities follow the depths, so it caps the pressure at about rho0 g (d_mean + 2 d_std) of the fluid's depths
    (wedge-tank-2d: 0.434 m of H = 0.5 m, 0.868 rho0 g H) and lowers the rest by 1-1.5 % of rho0 g H. Measured:
    the deep probes (depths 0.44 m and 0.47 m) read 0.823 and 0.787 rho0 g H, 5.7 % and 15.3 % of rho0 g H below
    hydrostatic, 7.2 % and 22.8 % below the unfiltered run; the shallower probes 1.8-2.3 % low (unfiltered
    0.5-0.9 % low)."""
    scene, record = tank_run(tmp_path_factory, "wedge-tank-2d", "global", t_end=3.0)
    v = check_common(scene, record)
    print(summary("wedge-tank-2d", "global", v))
    H = scene.params["depth"]
    scale = scene.params["rho0"] * G * H
    depths = H - scene.fluid[:, -1]
    cap = (depths.mean() + 2 * depths.std()) / H
    assert cap == pytest.approx(0.868, abs=0.002)
    assert still_tank.global_filter_cap_depth(scene) / H == pytest.approx(cap)
    probes = v["probes"]
    _, plain = tank_run(tmp_path_factory, "wedge-tank-2d", "none", t_end=3.0)
    pp = plain["validation"]["probes"]
    for name in ("d1", "dfloor"):  # capped: below the cap, and far below the unfiltered run
        assert probes[name]["p_Pa"] / scale < cap
        assert probes[name]["error"] - pp[name]["error"] < -0.05  # measured -0.072 and -0.228
    shallow = [k for k, p in probes.items() if p["band"] == "bulk" and k != "d1"]
    lowered = np.array([probes[k]["error"] - pp[k]["error"] for k in shallow])
    assert np.all((lowered < 0) & (lowered > -0.03))  # measured -0.9 to -2.4 %
    assert np.all(np.array([probes[k]["error"] for k in shallow]) < -0.01)


def test_bcc_box():
    """geometry.bcc_box: exactly `count` points, none closer than `gap` to the sides and floor, two sublattices
    whose bulk number density is 1/dx^3 and whose nearest neighbours are sqrt(3)/2 a apart (a = 2^(1/3) dx)."""
    from sphcore.model import geometry

    dx, L, W = 0.025, 0.4, 0.2
    pts = geometry.bcc_box([0, 0, 0], [L, W, 0.3], dx, 1536, 0.5 * dx)
    assert pts.shape == (1536, 3)
    assert len(np.unique(np.round(pts / dx, 6), axis=0)) == 1536
    assert pts[:, 0].min() == pytest.approx(0.5 * dx) and pts[:, 0].max() == pytest.approx(L - 0.5 * dx)
    assert pts[:, 1].min() == pytest.approx(0.5 * dx) and pts[:, 1].max() == pytest.approx(W - 0.5 * dx)
    assert pts[:, 2].min() == pytest.approx(0.5 * dx)
    # bulk density: each sublattice's n_x n_y points per layer repeat every a_x, a_y, a_z
    xs, ys, zs = (np.unique(np.round(pts[:, d], 9)) for d in range(3))
    ax, ay, az = 2 * np.diff(xs).mean(), 2 * np.diff(ys).mean(), 2 * np.diff(zs[:10]).mean()
    per_layer = np.sum(np.isclose(pts[:, 2], zs[3]))
    assert per_layer == (len(xs) // 2) * (len(ys) // 2)
    assert 2 / (ax * ay * az) * dx**3 == pytest.approx(1.0, rel=1e-6)
    assert ax / dx == pytest.approx(2 ** (1 / 3), rel=0.05) and ay / dx == pytest.approx(2 ** (1 / 3), rel=0.05)
    # nearest neighbours (sample) at the body diagonal's half, sqrt(3)/2 a
    sample = pts[(pts[:, 2] > 3 * dx) & (pts[:, 2] < 6 * dx)][::7]
    nearest = np.array([np.sort(np.linalg.norm(pts - q, axis=1))[1] for q in sample])
    assert np.median(nearest) / dx == pytest.approx(np.sqrt(3) / 2 * 2 ** (1 / 3), rel=0.05)
    with pytest.raises(ValueError, match="narrower"):
        geometry.bcc_box([0, 0, 0], [dx, W, 0.3], dx, 10, 0.5 * dx)


def test_tank_geometry():
    """The cases' geometry and defaults (module docstring of sphcore.cases.still_tank)."""
    s2 = load_scene("still-tank-2d")
    assert s2.dx == pytest.approx(0.02) and s2.params["depth"] == 0.5 and s2.params["tank_length"] == 1.0
    assert len(s2.fluid) == 50 * 25 and s2.still_water_level == 0.5
    assert s2.sound_speed == pytest.approx(10 * math.sqrt(2 * G * 0.5))
    s3 = load_scene("still-tank-3d")
    assert (s3.params["tank_length"], s3.params["tank_width"], s3.params["depth"]) == (0.4, 0.2, 0.3)
    assert s3.dx == pytest.approx(0.025)
    w = load_scene("wedge-tank-2d")
    x, z = w.fluid.T
    bed = still_tank.bed_height(x, w.params, "wedge")
    assert np.all(z - bed >= 0.5 * w.dx - 1e-9)  # at least dx/2 above the bed
    assert still_tank.bed_height(np.array([0.05, 0.1, 1.0]), w.params, "wedge") == pytest.approx([0, 0, 0.45])
    # the sloping bed's wall particles lie on the bed
    walls = w.walls[(w.walls[:, 0] > 0.11) & (w.walls[:, 0] < 0.99)]
    assert np.allclose(walls[:, 1], 0.5 * (walls[:, 0] - 0.1), atol=1e-9)
