# SPDX-License-Identifier: BSD-3-Clause
"""Accuracy metrics of a run folder, for the study runner (sphcore.apps.study, docs/accuracy-cost.md).

A metric is a function of a run folder (the folder `sphcore run --out` writes) returning one number, an
error: smaller is better, 0 is exact. It may return None (or raise) when the run has nothing to compare, and the
study reports that member as `metric_failed`. The built-in ones read run.json's "validation" (computed by the
case at the end of the run) or gauges.csv and the reference data of sphcore/data:

- front, front-unshifted (dam-break-2d, dam-break-2d-ko): surge-front RMS relative error against Martin & Moyce
  1952 Table 2 / Koshizuka & Oka 1996, T <= 2.5, after the best time shift |dT| <= 0.25 (Physics I; run.json
  validation.front.rms_rel_error), or without the shift;
- hydrostatic, hydrostatic-wall (still-tank-2d, still-tank-3d, wedge-tank-2d): largest error of the
  time-averaged bulk (near-wall) probe pressures against rho0 g (H - z), over rho0 g H (validation.max_error_bulk,
  max_error_wall);
- speed-p99 (the same tanks): the largest 99th percentile of the fluid's speeds over the run's second half, over
  sqrt(g H) (validation.speed_p99_over_sqrt_gH: still water's spurious currents);
- belanger (hydraulic-jump): |y2/y1 / Belanger(F1) - 1|, y1, y2 and F1 measured and time-averaged over the last
  half of the run (validation.belanger_error, cases/hydraulic_jump.py);
- profile, profile-final (poiseuille-2d, couette-2d): the profile error max_j |u_j - u_exact(z_j, t)| / u_ref
  against the Morris, Fox & Zhu 1997 series, the largest over the samples after t = 0 (validation.max_error) or
  at the last sample (validation.final_error);
- lobovsky-level (dam-break-3d): relative RMS error of the water levels H1-H4 against Lobovsky et al. 2014
  Fig. 16 (the series TNL-SPH compares with), pooled over the four probes at the experiment's times within the run;
  lobovsky-level-early the same up to t sqrt(g/H) = 5.5, before the wave the downstream wall reflects comes back
  (the overturning jet and its air, which SPH without air does not have, dominate the levels after it);
  lobovsky-level-fill the whole run's with the device's fill-fraction levels (level_fill_H1_m ...: the highest
  height half full, so the top of an overturning jet, as the experiment's probes see it; NaN while dry, read as 0);
- lobovsky-p2, lobovsky-p2-band (dam-break-3d): the sensor-2 pressure over t sqrt(g/H) in [2, 7.15] (the
  impact and after; both are zero before): relative RMS error against the median of the repetitions (Fig. 31),
  and the fraction of samples outside their 2.5-97.5 % band;
- lobovsky-impact (dam-break-3d): the first impact's time on sensor 1 (its pressure above 5 % of rho0 g H)
  against the experiment's t sqrt(g/H) = 2.4, relative error (cases/dam_break_3d.py first_impact).

"Relative RMS error" of a series y against a reference r: sqrt(sum (y - r)^2 / sum r^2) over the compared points.
Users' own metrics: any function `f(run_dir: pathlib.Path) -> float` (`--metric-file path.py:f`); an attribute
`f.metric_name` names it in the outputs.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..cases.dam_break_3d import first_impact
from ..model.errors import InputError
from ..model.validation import reference

G = 9.81


@dataclass(frozen=True)
class Metric:
    name: str
    function: Callable[[Path], float | None]
    description: str
    cases: tuple[str, ...] = ()  # built-in cases it applies to (empty: any)

    def __call__(self, run_dir) -> float | None:
        return self.function(Path(run_dir))


# ---- reading a run folder -------------------------------------------------------------------------------
def run_record(run_dir: Path) -> dict:
    return json.loads((Path(run_dir) / "run.json").read_text())


def validation(run_dir: Path) -> dict:
    record = run_record(run_dir)
    if "validation" not in record:
        raise ValueError(f"{run_dir}/run.json has no validation (status {record.get('status')!r})")
    return record["validation"]


def gauges(run_dir: Path) -> dict[str, np.ndarray]:
    """gauges.csv as a dict of columns."""
    with open(Path(run_dir) / "gauges.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array([[float(v) for v in r] for r in rows[1:]])
    return {h: values[:, i] for i, h in enumerate(header)}


# ---- the comparisons with experiments (reference series) -------------------------------------------------
def relative_rms(y: np.ndarray, ref: np.ndarray) -> float | None:
    """sqrt(sum (y - ref)^2 / sum ref^2), None when there are no points or the reference is all zero."""
    y, ref = np.asarray(y, dtype=float), np.asarray(ref, dtype=float)
    ok = np.isfinite(y) & np.isfinite(ref)
    den = float(np.sum(ref[ok] ** 2))
    if not ok.any() or den == 0:
        return None
    return math.sqrt(float(np.sum((y[ok] - ref[ok]) ** 2)) / den)


LEVEL_COLUMNS = ("h1_nondim_etsin01", "h2_nondim_etsin02", "h3_nondim_etsin02", "h4_nondim_etsin02")
LOBOVSKY_H = 0.3
P2_WINDOW = (2.0, 7.15)  # t sqrt(g/H): from before the first impact (2.4) to the end of the percentile record
#: t sqrt(g/H) before which no wave reflected from the downstream wall has come back to a level probe (the
#: experiment's H4 rises from about 5.7; a run's overturning jet passes over H4 from about 5.6)
LEVELS_BEFORE_RETURN = 5.5


def lobovsky_levels(run_dir: Path, until: float = math.inf, column: str = "level_H{}_m") -> dict:
    """Water levels H1-H4 against Fig. 16 at the experiment's times up to the run's last sample (and up to
    t sqrt(g/H) = until); `column` the gauges' (level_fill_H{}_m: the device's fill-fraction levels, NaN while
    dry, read as 0)."""
    g = gauges(run_dir)
    ref = reference("lobovsky2014_H300_water_levels_fig16.csv")
    T = g["t_s"] * math.sqrt(G / LOBOVSKY_H)
    keep = ref["t_nondim"] <= min(T[-1], until)
    sim, exp, per_probe = [], [], {}
    for i, col in enumerate(LEVEL_COLUMNS):
        y = np.interp(ref["t_nondim"][keep], T, np.nan_to_num(g[column.format(i + 1)], nan=0.0) / LOBOVSKY_H)
        sim.append(y)
        exp.append(ref[col][keep])
        per_probe[f"H{i + 1}"] = relative_rms(y, ref[col][keep])
    return {
        "relative_rms": relative_rms(np.concatenate(sim), np.concatenate(exp)),
        "probes": per_probe,
        "points": int(keep.sum()) * len(LEVEL_COLUMNS),
        "T_max": float(T[-1]),
    }


def lobovsky_sensor2(run_dir: Path, column: str = "p_sensor2_Pa") -> dict:
    """Sensor-2 pressure against the repetitions' median and 2.5-97.5 % band (Fig. 31), at the run's gauge
    samples with t sqrt(g/H) in P2_WINDOW (the reference is interpolated to them; it is sampled at 2 kHz).
    `column`: the wall pressure gauge (default) or p_probe2_Pa, the point probe 1.5 dx inside the fluid that the
    sensor was before issue 25."""
    g = gauges(run_dir)
    ref = reference("lobovsky2014_H300_sensor2_percentiles_fig31_every10.csv")
    rgh = run_record(run_dir)["parameters"]["rho0"] * G * LOBOVSKY_H
    T = g["t_s"] * math.sqrt(G / LOBOVSKY_H)
    lo, hi = P2_WINDOW
    window = (T >= lo) & (T <= min(hi, float(ref["t_nondim"][-1])))
    if not window.any():
        return {"relative_rms": None, "outside_band": None, "points": 0}
    Tw = T[window]
    p = g[column][window] / rgh
    median = np.interp(Tw, ref["t_nondim"], ref["p2_median_nondim"])
    band_lo = np.interp(Tw, ref["t_nondim"], ref["p2_pct2p5_nondim"])
    band_hi = np.interp(Tw, ref["t_nondim"], ref["p2_pct97p5_nondim"])
    outside = (p < band_lo) | (p > band_hi)
    return {
        "relative_rms": relative_rms(p, median),
        "outside_band": float(outside.mean()),
        "points": int(window.sum()),
        "window_T": [float(Tw[0]), float(Tw[-1])],
    }


def lobovsky_impact(run_dir: Path) -> dict:
    """The first impact on sensor 1 from the run's gauges (so older runs rescore too), as run.json's
    validation.impact has it."""
    g = gauges(run_dir)
    return first_impact(g["t_s"], g["p_sensor1_Pa"], run_record(run_dir)["parameters"]["rho0"])


# ---- the built-in metrics --------------------------------------------------------------------------------
def _front(key: str):
    def metric(run_dir: Path):
        return validation(run_dir)["front"][key]

    return metric


def _key(key: str):
    def metric(run_dir: Path):
        return validation(run_dir)[key]

    return metric


DAM_2D = ("dam-break-2d", "dam-break-2d-ko")
TANKS = ("still-tank-2d", "still-tank-3d", "wedge-tank-2d")
CHANNELS = ("poiseuille-2d", "couette-2d")

METRICS: dict[str, Metric] = {
    m.name: m
    for m in (
        Metric(
            "front",
            _front("rms_rel_error"),
            "surge-front RMS relative error vs Martin & Moyce 1952 / Koshizuka & "
            "Oka 1996 (T <= 2.5, best time shift |dT| <= 0.25)",
            DAM_2D,
        ),
        Metric(
            "front-unshifted",
            _front("rms_rel_error_unshifted"),
            "surge-front RMS relative error, no time shift",
            DAM_2D,
        ),
        Metric(
            "hydrostatic",
            _key("max_error_bulk"),
            "largest bulk-probe pressure error vs rho0 g (H - z), over rho0 g H",
            TANKS,
        ),
        Metric(
            "hydrostatic-wall", _key("max_error_wall"), "largest near-wall-probe pressure error, over rho0 g H", TANKS
        ),
        Metric(
            "speed-p99",
            _key("speed_p99_over_sqrt_gH"),
            "the largest 99th percentile of the fluid's speeds over the run's second half, over sqrt(g H)",
            TANKS,
        ),
        Metric(
            "belanger",
            lambda d: abs(validation(d)["belanger_error"]),
            "|y2/y1 / Belanger(F1) - 1| at the measured y1, y2 and F1 (time-averaged over the last half)",
            ("hydraulic-jump",),
        ),
        Metric(
            "profile",
            _key("max_error"),
            "largest profile error max|u - u_exact| / u_ref over time vs the Morris et al. 1997 series",
            CHANNELS,
        ),
        Metric(
            "profile-final", _key("final_error"), "profile error max|u - u_exact| / u_ref at the last sample", CHANNELS
        ),
        Metric(
            "lobovsky-level",
            lambda d: lobovsky_levels(d)["relative_rms"],
            "water levels H1-H4, relative RMS error vs Lobovsky et al. 2014 Fig. 16",
            ("dam-break-3d",),
        ),
        Metric(
            "lobovsky-level-early",
            lambda d: lobovsky_levels(d, LEVELS_BEFORE_RETURN)["relative_rms"],
            "water levels H1-H4 up to t sqrt(g/H) = 5.5, before the wave reflected from the downstream wall "
            "returns: relative RMS error vs Lobovsky et al. 2014 Fig. 16",
            ("dam-break-3d",),
        ),
        Metric(
            "lobovsky-level-fill",
            lambda d: lobovsky_levels(d, column="level_fill_H{}_m")["relative_rms"],
            "water levels H1-H4 by the device's fill fraction (the highest height half full: an overturning jet's "
            "top, as the probes see it): relative RMS error vs Lobovsky et al. 2014 Fig. 16",
            ("dam-break-3d",),
        ),
        Metric(
            "lobovsky-p2",
            lambda d: lobovsky_sensor2(d)["relative_rms"],
            "sensor-2 pressure, relative RMS error vs "
            "the median of the repetitions (Lobovsky et al. 2014 Fig. 31), t sqrt(g/H) in [2, 7.15]",
            ("dam-break-3d",),
        ),
        Metric(
            "lobovsky-impact",
            lambda d: lobovsky_impact(d)["relative_error"],
            "first impact on sensor 1 (above 5 % of rho0 g H), relative error of t sqrt(g/H) vs the experiment's 2.4",
            ("dam-break-3d",),
        ),
        Metric(
            "lobovsky-p2-band",
            lambda d: lobovsky_sensor2(d)["outside_band"],
            "fraction of sensor-2 samples outside the 2.5-97.5 % band of the repetitions, t sqrt(g/H) in [2, 7.15]",
            ("dam-break-3d",),
        ),
    )
}

#: The metric a study of a built-in case uses when none is given.
DEFAULT_METRIC = {
    **{c: "front" for c in DAM_2D},
    **{c: "hydrostatic" for c in TANKS},
    **{c: "profile" for c in CHANNELS},
    "dam-break-3d": "lobovsky-p2",
    "hydraulic-jump": "belanger",
}


def from_callable(function: Callable, name: str | None = None, description: str = "user metric") -> Metric:
    return Metric(
        name or getattr(function, "metric_name", None) or getattr(function, "__name__", "metric"), function, description
    )


def load_metric_file(spec: str) -> Metric:
    """`path.py:function` -> Metric (InputError when the file or the function is not there)."""
    import importlib.util

    path, sep, name = spec.rpartition(":")
    if not sep or not path.endswith(".py") or not name:
        raise InputError(f"--metric-file {spec!r}: write PATH.py:FUNCTION, e.g. my_metric.py:peak_error")
    if not Path(path).is_file():
        raise InputError(f"--metric-file {spec}: the file {path} does not exist")
    module_spec = importlib.util.spec_from_file_location("sphcore_user_metric", path)
    module = importlib.util.module_from_spec(module_spec)
    try:
        module_spec.loader.exec_module(module)
    except Exception as exc:  # the user's file: bad input
        raise InputError(f"--metric-file {spec}: {path} failed to load: {type(exc).__name__}: {exc}") from exc
    function = getattr(module, name, None)
    if not callable(function):
        raise InputError(f"--metric-file {spec}: {path} has no function {name}(run_dir) -> float")
    return from_callable(function, description=f"user metric {Path(path).name}:{name}")
