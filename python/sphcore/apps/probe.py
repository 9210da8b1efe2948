# SPDX-License-Identifier: BSD-3-Clause
"""Gauges on a finished run (`sphcore probe RUN_DIR`, issue 28; docs/gauges.md "Gauges on finished runs"): water
levels, velocities and pressures at points and along lines, discharges through sections and forces on wall
patches, computed from the run's saved snapshots after the run, with the device gauges' own definitions: each
snapshot is loaded into a solver of the run's scene and sampled through the same `Solver.sample_gauges()` as
during a run (cpp/sphcore/gauges.hpp), so a gauge read here and the same gauge read during the run agree to the
rounding of the sums' order.

Which gauges: those of a JSON file (`--gauges FILE`, a list of objects {"type": "point" | "wall_pressure" |
"level" | "level_line" | "discharge" | "force", "name": ..., and the fields of that gauge in model/gauges.py;
or "point_line" with "start", "end" and "n": n point gauges <name>_0 ... <name>_<n-1> evenly along the segment,
velocities and pressures along a line}), or, without one, the scene's own device gauges. Outputs in RUN_DIR/probe (or `--out`): probe.csv (t_s, step and
the gauges' columns, one row per snapshot), envelope.csv (per column the minimum and maximum over the snapshots
and when), probe.png (each gauge's columns against time) and, per level line, line_<name>.png (its mean,
highest and lowest level along the line)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np

from .. import _core
from ..cases.loader import load_scene
from ..engine.gauge_set import GaugeSet
from ..engine.solver import make_solver
from ..model import gauges as G
from ..model.errors import InputError
from ..run.gauge_files import write_gauges_csv

#: The gauge kinds a --gauges file may name, and the classes they make.
KINDS = {
    "point": G.PointGauge,
    "wall_pressure": G.WallPressureGauge,
    "level": G.LevelGauge,
    "level_line": G.LevelLineGauge,
    "discharge": G.DischargeGauge,
    "force": G.ForceGauge,
}


def read_gauges(path: Path) -> list:
    """The gauges of a --gauges JSON file, with a message naming the entry that is wrong."""
    try:
        entries = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"--gauges {path}: cannot read it as JSON ({exc})") from None
    if not isinstance(entries, list) or not entries:
        raise InputError(f'--gauges {path}: give a non-empty list of gauges, e.g. [{{"type": "level", ...}}]')
    out = []
    for i, e in enumerate(entries):
        kind = e.get("type") if isinstance(e, dict) else None
        if kind not in KINDS and kind != "point_line":
            names = ", ".join([*KINDS, "point_line"])
            raise InputError(f"--gauges {path}: entry {i}: type must be one of {names} (got {kind!r})")
        fields = {k: v for k, v in e.items() if k != "type"}
        try:
            out += _point_line(**fields) if kind == "point_line" else [KINDS[kind](**fields)]
        except (TypeError, ValueError) as exc:
            raise InputError(f"--gauges {path}: entry {i} ({kind}): {exc}") from None
    return out


def _point_line(name: str, start, end, n: int, dry: float = float("nan")) -> list:
    """n point gauges evenly from start to end (both included), named <name>_0 ... <name>_<n-1>."""
    if not (isinstance(n, int) and n >= 2):
        raise ValueError(f"n must be an integer >= 2 (got {n!r})")
    a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"start {list(start)} and end {list(end)} need the same number of coordinates")
    return [G.PointGauge(f"{name}_{k}", tuple(a + (b - a) * k / (n - 1)), dry) for k in range(n)]


def snapshots(run_dir: Path) -> list[tuple[float, int, Path]]:
    """(time, step, file) of every snapshot of the run, in time order."""
    folder = Path(run_dir) / "particles"
    found = []
    for f in sorted(folder.glob("snapshot_*.h5")):
        with h5py.File(f, "r") as h:
            found.append((float(h.attrs["time_s"]), int(h.attrs["step"]), f))
    return sorted(found)


def _fields(path: Path) -> dict:
    with h5py.File(path, "r") as h:
        return {k: h[k][()] for k in h.keys()}


def probe(
    run_dir: Path, gauges: list | None = None, out: Path | None = None, scene_file: str | None = None, plots=True
) -> dict:
    """Samples the gauges (default: the scene's device gauges) at every snapshot of the run in run_dir; writes
    probe.csv, envelope.csv and the plots into `out` (default run_dir/probe). Returns {"columns", "t_s", "step",
    "values" (snapshots x columns), "envelope", "out"}."""
    run_dir = Path(run_dir)
    record_path = run_dir / "run.json"
    if not record_path.is_file():
        raise InputError(f"{run_dir}: no run.json; give the folder of a run (sphcore run ... --out DIR)")
    record = json.loads(record_path.read_text())
    found = snapshots(run_dir)
    if not found:
        raise InputError(
            f"{run_dir}: the run saved no particle snapshots (output_interval = "
            f"{record['parameters'].get('output_interval')}): run it with --set output_interval=T > 0"
        )
    source = scene_file or record.get("source") or record["case"]
    try:
        scene = load_scene(source, dict(record["parameters"]))
    except InputError as exc:
        raise InputError(
            f"{run_dir}: cannot rebuild the run's scene {source!r} ({exc}); a run of a scene file needs --scene FILE"
        ) from None
    if gauges is not None:
        scene.device_gauges = list(gauges)
    if not scene.device_gauges:
        raise InputError(f"{run_dir}: the scene {scene.case} has no device gauges: give --gauges FILE.json")
    gauge_set = GaugeSet(scene)  # checks every gauge against the scene before anything runs
    backend, precision = record.get("backend", "omp"), record.get("precision", "double")
    if backend == "cuda" and "cuda" not in _core.build_info()["backends"]:
        backend = "omp"  # a GPU run probed on a machine without one: the same definitions on the host
    rows = []
    for t, step, path in found:
        solver = make_solver(scene, backend, precision, particles=_fields(path))
        gauge_set.attach(solver)
        sample = gauge_set.sample(solver)
        rows.append([sample[c] for c in gauge_set.columns])
    values = np.asarray(rows, dtype=float)
    times = np.array([f[0] for f in found])
    steps = [f[1] for f in found]
    envelope = {}
    for j, c in enumerate(gauge_set.columns):
        col = values[:, j]
        ok = np.isfinite(col)
        if ok.any():
            lo, hi = int(np.nanargmin(col)), int(np.nanargmax(col))
            envelope[c] = {"min": col[lo], "t_min_s": times[lo], "max": col[hi], "t_max_s": times[hi]}
        else:
            envelope[c] = {"min": math.nan, "t_min_s": math.nan, "max": math.nan, "t_max_s": math.nan}
    out = Path(out) if out is not None else run_dir / "probe"
    out.mkdir(parents=True, exist_ok=True)
    # written as the run's gauges.csv is (its 9 digits, atomically: a full disk is an OutputError, nothing half)
    write_gauges_csv(
        out / "probe.csv",
        [
            {"t_s": float(t), "step": s, **dict(zip(gauge_set.columns, map(float, row)))}
            for t, s, row in zip(times, steps, values)
        ],
    )
    write_gauges_csv(
        out / "envelope.csv", [{"column": c, **{k: float(v) for k, v in e.items()}} for c, e in envelope.items()]
    )
    result = {
        "columns": list(gauge_set.columns),
        "t_s": times,
        "step": steps,
        "values": values,
        "envelope": envelope,
        "out": out,
    }
    if plots:
        _plots(scene, gauge_set, result)
    return result


def _plots(scene, gauge_set: GaugeSet, result: dict) -> None:
    """probe.png: each gauge's columns against time; line_<name>.png: a level line's mean, highest and lowest."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    columns, values, t = result["columns"], result["values"], result["t_s"]
    groups = [(g, g.columns(scene)) for g in gauge_set.gauges]
    fig, axes = plt.subplots(len(groups), 1, figsize=(8, 2.2 * len(groups)), sharex=True, squeeze=False)
    for ax, (g, cols) in zip(axes[:, 0], groups):
        for c in cols[:12]:
            ax.plot(t, values[:, columns.index(c)], lw=1, label=c)
        ax.set_title(f"{type(g).__name__} {g.name}", fontsize=9)
        ax.legend(fontsize=6, loc="best")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(result["out"] / "probe.png", dpi=110)
    plt.close(fig)
    for g, cols in groups:
        if isinstance(g, G.LevelLineGauge):
            x = np.linspace(0.0, 1.0, g.n) * float(np.linalg.norm(np.subtract(g.end, g.start)))
            v = values[:, [columns.index(c) for c in cols]]
            fig, ax = plt.subplots(figsize=(8, 3))
            ax.plot(x, np.nanmean(v, axis=0), color="tab:blue", label="mean")
            ax.fill_between(x, np.nanmin(v, axis=0), np.nanmax(v, axis=0), color="tab:blue", alpha=0.25,
                            label="lowest ... highest")  # fmt: skip
            ax.set_xlabel(f"distance along {g.name} from {list(g.start)} (m)")
            ax.set_ylabel("level (m)")
            ax.legend(fontsize=8)
            ax.grid(alpha=0.3)
            fig.tight_layout()
            fig.savefig(result["out"] / f"line_{g.name}.png", dpi=110)
            plt.close(fig)
