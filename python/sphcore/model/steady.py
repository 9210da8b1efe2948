# SPDX-License-Identifier: BSD-3-Clause
"""A run that ends once it is steady: the means of some gauge columns over a window of simulated time all within a
tolerance of a target (the Nagore spillway's discharges down the shaft and along the gallery within 2 % of the
inflow for 20 s, issue 28). The runner checks the window that ends at every gauge sample; `settled_at` finds the
first such window in a finished run's gauges.csv by the same test."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InputError


@dataclass(frozen=True)
class SteadyStop:
    columns: tuple  #: gauge columns (gauges.csv names) whose window means must come within the tolerance
    target: float  #: what their means must approach (e.g. the inflow's discharge, m^3/s)
    tolerance: float = 0.02  #: relative to |target|
    window_s: float = 20.0  #: simulated seconds the means are taken over

    def __post_init__(self) -> None:
        object.__setattr__(self, "columns", tuple(str(c) for c in self.columns))
        if not self.columns:
            raise InputError("steady stop: name at least one gauge column")
        if not (math.isfinite(self.target) and self.target != 0):
            raise InputError(f"steady stop: the target must be a finite nonzero number, not {self.target!r}")
        if not 0 < self.tolerance < 1:
            raise InputError(
                f"steady stop: the tolerance is relative, between 0 and 1 (0.02 for 2 %), not {self.tolerance!r}"
            )
        if not (math.isfinite(self.window_s) and self.window_s > 0):
            raise InputError(f"steady stop: the window must be a positive number of seconds, not {self.window_s!r}")

    def within(self, t: np.ndarray, series: list[np.ndarray], t1: float) -> bool:
        """Whether every series' mean over the window (t1 - window_s, t1] is within the tolerance of the target;
        False when the samples do not yet span the window."""
        t = np.asarray(t, dtype=float)
        if len(t) == 0 or t1 - t[0] < self.window_s - 1e-9:
            return False
        w = (t > t1 - self.window_s + 1e-9) & (t <= t1 + 1e-9)
        if not w.any():
            return False
        bound = self.tolerance * abs(self.target)
        return all(abs(float(np.mean(np.asarray(s, dtype=float)[w])) - self.target) <= bound for s in series)

    def settled_at(self, t: np.ndarray, series: list[np.ndarray]) -> float | None:
        """The end of the first window (at a sample time) over which every series' mean is within the tolerance of
        the target, or None."""
        for t1 in np.asarray(t, dtype=float):
            if self.within(t, series, float(t1)):
                return float(t1)
        return None
