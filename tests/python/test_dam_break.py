# SPDX-License-Identifier: BSD-3-Clause
"""2D dam breaks against the experiments, run in-process at coarse resolution (dx = a/20 and L/20).

Martin & Moyce (1952), n^2 = 2, a = 0.05715 m: front Z = x/a vs T = t sqrt(2g/a), Table 2.
Koshizuka & Oka (1996), L = 0.146 m: front Z = x/L vs T = t sqrt(2g/L).
Acceptance: RMS relative error over T <= 2.5 at most 10 % after one fitted time shift |dT| <= 0.25 (the
experiments' release time is uncertain). Reference data are read from tests/data, not from the package.

Measured on the omp backend, double precision, 2 threads, sphcore 0.1.0 (t_end = 2.6 / sqrt(2 g / a)):
  dam-break-2d,    dx = a/20 = 2.8575 mm, 800 fluid particles, 1328 steps to t = 0.1403 s:
      RMS 3.67 % after dT = +0.135 (7.67 % unshifted); V_final/V_initial - 1 = 1.74e-3;
      density 950.5 .. 1051.9 kg/m^3; 1.5 s.
  dam-break-2d-ko, dx = L/20 = 7.3 mm,    800 fluid particles, 1326 steps to t = 0.2243 s:
      RMS 3.10 % after dT = +0.085 (4.74 % unshifted); V_final/V_initial - 1 = 1.86e-3;
      density 941.3 .. 1050.7 kg/m^3; 1.0 s.
Both pass at the coarse resolution, so the tests run only that. For reference (not run here):
  dam-break-2d    a/10: 2.48 % (dT +0.070, 4.41 % unshifted); a/40: 2.86 % (dT +0.215, 11.93 % unshifted), 9.6 s.
  dam-break-2d-ko L/10: 2.85 % (dT 0, 2.85 % unshifted);     L/40: 3.80 % (dT +0.145, 7.60 % unshifted), 8.0 s.
The fitted shift grows with resolution (the simulated front runs ahead of the experiment early on).
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from conftest import data_path

from sphcore import load_scene, run_scene
from sphcore.model.validation import front_error

G = 9.81
RHO0 = 1000.0
CASES = {
    # case: (length scale a or L (m), dx, reference file)
    "dam-break-2d": (0.05715, 0.05715 / 20, "mm1952_front_n2_2_a2.25in_table2.csv"),
    "dam-break-2d-ko": (0.146, 0.146 / 20, "ko1996_front_experiment_pysph.csv"),
}
T_END = 2.6  # nondimensional time to reach (the acceptance window ends at T = 2.5)


def read_reference(name: str) -> tuple[np.ndarray, np.ndarray]:
    with open(data_path(name), newline="") as f:
        rows = list(csv.DictReader(f))
    return np.array([float(r["T_nondim"]) for r in rows]), np.array([float(r["Z_nondim"]) for r in rows])


@pytest.fixture(scope="module", params=sorted(CASES))
def dam_run(request, tmp_path_factory):
    case = request.param
    a, dx, ref = CASES[case]
    t_end = T_END / math.sqrt(2 * G / a)
    scene = load_scene(case, {"dx": dx, "t_end": t_end})
    out = tmp_path_factory.mktemp(case)
    record = run_scene(scene, out, progress=False, snapshots=False)
    with open(out / "gauges.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    gauges = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    return case, a, dx, ref, record, gauges


def test_front_against_experiment(dam_run):
    case, a, dx, ref, record, gauges = dam_run
    T = gauges["t_s"] * math.sqrt(2 * G / a)
    Z = gauges["front_x_m"] / a
    assert T[-1] >= T_END * 0.999
    T_ref, Z_ref = read_reference(ref)
    err = front_error(T, Z, T_ref, Z_ref, T_max=2.5, max_shift=0.25)
    print(
        f"\n{case} dx = {dx * 1000:.4g} mm: RMS {err['rms_rel_error'] * 100:.2f} % after dT = {err['shift_T']:+.3f}, "
        f"{err['rms_rel_error_unshifted'] * 100:.2f} % unshifted ({err['points']} reference points)"
    )
    assert err["points"] >= 5
    assert abs(err["shift_T"]) <= 0.25
    assert err["rms_rel_error"] <= 0.10
    assert np.isfinite(err["rms_rel_error_unshifted"])
    # an independent look at the same numbers: the front moves downstream, starting at the column's width
    assert Z[0] == pytest.approx(1.0, abs=0.5 * dx / a + 1e-9)
    assert Z[-1] > 2.0


#: V_final / V_initial - 1 measured at dx = a/20 and L/20 (2026-12-17); the bound is twice that
VOLUME_DRIFT = {"dam-break-2d": 1.734e-3, "dam-break-2d-ko": 1.868e-3}


def test_volume_conserved(dam_run):
    case, _, _, _, record, _ = dam_run
    drift = record["volume_final_m3"] / record["volume_initial_m3"] - 1
    print(f"\n{case}: V_final / V_initial - 1 = {drift:.3e}")
    assert abs(drift) < 2 * VOLUME_DRIFT[case]  # it was 0.02, 11x the measured drift, and could not fail


def test_volume_bound_catches_a_softer_fluid(tmp_path):
    """The bound can fail: a sound speed 40 % below the default (c_s_factor 6 for 10, what a wrong default would
    give) lets the water compress more, and the drift (measured 4.33e-3) exceeds it. (At c_s_factor 7 the drift,
    3.61e-3 before the neighbour search's fix of 2026-12-22 and 3.33e-3 after, sits within 4 % of the bound.)"""
    a = CASES["dam-break-2d"][0]
    scene = load_scene("dam-break-2d", {"dx": a / 20, "t_end": 2.6 / math.sqrt(2 * G / a), "c_s_factor": 6.0})
    record = run_scene(scene, tmp_path, progress=False, snapshots=False, checkpoints=False)
    assert record["volume_final_m3"] / record["volume_initial_m3"] - 1 > 2 * VOLUME_DRIFT["dam-break-2d"]


def test_density_bounds_and_status(dam_run):
    case, _, _, _, record, gauges = dam_run
    assert record["status"] == "ok"
    assert "diagnosis" not in record
    # measured 950.5 .. 1051.9 (dam-break-2d), 941.3 .. 1050.7 (dam-break-2d-ko) kg/m^3
    assert record["density_min"] > 0.9 * RHO0
    assert record["density_max"] < 1.1 * RHO0
    assert record["particles_lost"] == 0


def test_no_nan(dam_run):
    _, _, _, _, record, gauges = dam_run
    for name, values in gauges.items():
        assert np.all(np.isfinite(values)), f"gauge {name} has NaN or inf"
    numbers = [
        record[k]
        for k in ("t_end_s", "wall_time_s", "volume_initial_m3", "volume_final_m3", "density_min", "density_max")
    ]
    numbers += [record["dt"][k] for k in ("min_s", "max_s", "mean_s")]
    numbers += [v for v in record["monitors"].values() if isinstance(v, float)]
    assert all(math.isfinite(x) for x in numbers)
