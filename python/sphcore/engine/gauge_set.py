# SPDX-License-Identifier: BSD-3-Clause
"""The device gauges of a run (docs/gauges.md): a scene's gauges (model/gauges.py) handed to the solver once and
sampled into their named columns through one `Solver.sample_gauges()` call (cpp/sphcore/gauges.hpp)."""

from __future__ import annotations

import numpy as np

from ..model.gauges import DischargeGauge, ForceGauge, LevelGauge, LevelLineGauge, PointGauge, _Columns, check_gauges

__all__ = ["GaugeSet", "PointGauge", "LevelGauge", "LevelLineGauge", "DischargeGauge", "ForceGauge"]


class GaugeSet:
    """A scene's device gauges: checked once, handed to the solver, sampled into named columns."""

    def __init__(self, scene):
        self.scene = scene
        self.gauges = list(scene.device_gauges)
        self.columns = check_gauges(scene)
        probes, self.probe_slices = [], []
        self.sections, self.patches = [], []
        count = 0
        for g in self.gauges:
            if isinstance(g, (PointGauge, _Columns)):
                pts = g.probes(scene)
                probes.append(pts)
                self.probe_slices.append(slice(count, count + len(pts)))
                count += len(pts)
            elif isinstance(g, DischargeGauge):
                self.sections.append(g.spec(scene))
                self.probe_slices.append(None)
            else:
                self.patches.append(g.spec(scene))
                self.probe_slices.append(None)
        self.probes = np.concatenate(probes) if probes else np.zeros((0, scene.dim))

    def __bool__(self) -> bool:
        return bool(self.gauges)

    def attach(self, solver) -> None:
        solver.set_gauges(self.probes, self.sections, self.patches)

    def sample(self, solver) -> dict:
        """One sample of every gauge as {column: value}."""
        d = self.scene.dim
        raw = solver.sample_gauges()
        probes = raw["probes"].reshape(-1, d + 2)
        q, f = list(raw["discharge"]), list(raw["force"])
        values: list[float] = []
        for g, s in zip(self.gauges, self.probe_slices):
            if s is not None:
                values += g.values(self.scene, probes[s])
            elif isinstance(g, DischargeGauge):
                values.append(float(q.pop(0)))
            else:
                values += [float(x) for x in f[:d]]
                f = f[d:]
        return dict(zip(self.columns, values))
