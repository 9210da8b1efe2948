# SPDX-License-Identifier: BSD-3-Clause
"""Comparisons with experiments: reference data shipped in sphcore/data and the error measures the tests
and the study runner use."""

from __future__ import annotations

from importlib import resources

import numpy as np


def reference(name: str) -> dict[str, np.ndarray]:
    """A reference CSV of sphcore/data as a dict of columns."""
    text = resources.files("sphcore").joinpath("data", name).read_text()
    lines = [line for line in text.splitlines() if line.strip()]
    header = lines[0].split(",")
    values = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    return {h: values[:, i] for i, h in enumerate(header)}


def front_error(
    T_sim: np.ndarray,
    Z_sim: np.ndarray,
    T_ref: np.ndarray,
    Z_ref: np.ndarray,
    T_max: float = 2.5,
    max_shift: float = 0.25,
) -> dict:
    """RMS relative error of the simulated front Z(T) at the reference times T <= T_max, unshifted and after
    the one time shift |dT| <= max_shift that fits best (the experiments' release time is uncertain): the
    simulation is compared at T_ref - dT."""
    keep = T_ref <= T_max
    T_ref, Z_ref = T_ref[keep], Z_ref[keep]

    def rms(shift: float) -> float:
        T = T_ref - shift
        ok = (T >= T_sim[0]) & (T <= T_sim[-1])
        if ok.sum() < max(3, keep.sum() // 2):
            return float("inf")
        Z = np.interp(T[ok], T_sim, Z_sim)
        return float(np.sqrt(np.mean(((Z - Z_ref[ok]) / Z_ref[ok]) ** 2)))

    shifts = np.linspace(-max_shift, max_shift, 101)
    errors = np.array([rms(s) for s in shifts])
    best = int(np.argmin(errors))

    def finite(x: float) -> float | None:  # a run too short for the data has no error (None in run.json)
        return float(x) if np.isfinite(x) else None

    return {
        "rms_rel_error": finite(errors[best]),
        "shift_T": float(shifts[best]) if np.isfinite(errors[best]) else None,
        "rms_rel_error_unshifted": finite(rms(0.0)),
        "points": int(keep.sum()),
        "T_max": T_max,
    }
