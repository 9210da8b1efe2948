# SPDX-License-Identifier: BSD-3-Clause
"""An uncertainty band from an ensemble (issue 30, docs/ensembles.md): 100 members of `channel-inflow` whose
discharge and wall friction are drawn from stated distributions, run on Dask distributed (a local cluster of
one worker per group of cores, or a running scheduler), and the band of a gauge against time: the water level at
the channel's section, its mean and its 5-95 % range over the members.

    python examples/ensemble_hydrograph.py [--members 100] [--out studies/ensemble-hydrograph]
        [--scheduler tcp://host:8786] [--jobs 2] [--dx 0.01]

Distributions (numpy's default generator, seed 2026, so the same members every time):
- the inflow velocity U ~ normal(0.5 m/s, sd 0.05 m/s) truncated to [0.35, 0.65] m/s: with the inflow depth
  d = 0.05 m, a unit discharge q = U d of 0.025 m^2/s +- 10 %;
- the wall friction C_rough ~ uniform(0, 4e-3) (the calibrated values of docs/friction.md are 1e-3 to 2.5e-3).
The channel ends in an outlet held at 0.04 m (a tailgate), so the level at the section carries the backwater of
both the discharge and the friction. (With the case's free overfall instead, a third of the members at this dx
were stopped by the wall-penetration monitor: with friction the slow bottom layer wraps round the thin floor's
open end and under it, the wrong side of the wall.)
At dx = 0.01 m (twice the case's default spacing: 2D, 5 rows of fluid) each member runs 1.6 s of flow in about
4 s on one core: 100 members in about 3 minutes on 2 CPU cores (2 workers). Writes, in --out: the study
(study.csv with every member's parameters, runs/<member>/gauges.csv), band.csv (t, mean, p05, p95 of
level_section_m) and band.png. `sphcore study --resume OUT` finishes an ensemble that was stopped.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from sphcore import run_study

GAUGE = "level_section_m"


def draw(members: int, seed: int = 2026) -> list[dict]:
    rng = np.random.default_rng(seed)
    u = np.clip(rng.normal(0.5, 0.05, members), 0.35, 0.65)
    c = rng.uniform(0.0, 4e-3, members)
    return [{"inflow_velocity": round(float(a), 5), "c_rough": round(float(b), 7)} for a, b in zip(u, c)]


def final_level(run_dir: Path) -> float:
    """The study's metric of a member (a number per member in study.csv): its mean level over the last 0.4 s."""
    with open(Path(run_dir) / "gauges.csv", newline="") as f:
        data = [(float(d["t_s"]), float(d[GAUGE])) for d in csv.DictReader(f)]
    t_end = data[-1][0]
    return float(np.mean([v for t, v in data if t >= t_end - 0.4]))


def band(study_dir: Path, rows: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """The gauge of every ok member on the first member's sample times: (t, values[member, t])."""
    series = []
    for r in rows:
        if r["status"] != "ok":
            continue
        with open(study_dir / r["run_dir"] / "gauges.csv", newline="") as f:
            data = list(csv.DictReader(f))
        series.append((np.array([float(d["t_s"]) for d in data]), np.array([float(d[GAUGE]) for d in data])))
    if not series:
        raise SystemExit("no member finished: see study.md")
    t = series[0][0]
    return t, np.array([np.interp(t, ts, v) for ts, v in series])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--members", type=int, default=100)
    ap.add_argument("--out", type=Path, default=Path("studies/ensemble-hydrograph"))
    ap.add_argument("--scheduler", help="a running Dask scheduler (default: a local cluster)")
    ap.add_argument("--jobs", type=int, default=2, help="workers of a local cluster (default 2)")
    ap.add_argument("--dx", type=float, default=0.01)
    args = ap.parse_args()
    rows = run_study(
        "channel-inflow",
        runs=draw(args.members),
        overrides={"dx": args.dx, "tailwater_level": 0.04},
        metric=final_level,
        out=args.out,
        jobs=args.jobs,
        engine="dask",
        scheduler=args.scheduler,
        overwrite=True,
    )
    t, values = band(args.out, rows)
    mean, p05, p95 = values.mean(axis=0), np.percentile(values, 5, axis=0), np.percentile(values, 95, axis=0)
    with open(args.out / "band.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", f"{GAUGE}_mean", f"{GAUGE}_p05", f"{GAUGE}_p95", "members"])
        for row in zip(t, mean, p05, p95):
            w.writerow([f"{x:.6g}" for x in row] + [len(values)])
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.fill_between(t, p05, p95, alpha=0.3, label="5-95 % of the members")
    ax.plot(t, mean, label="mean")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("water level at the section (m)")
    ax.set_title(f"channel-inflow: {len(values)} members, U ~ N(0.5, 0.05) m/s, C_rough ~ U(0, 4e-3)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out / "band.png", dpi=120)
    i = len(t) - 1
    print(
        f"{len(values)} of {len(rows)} members ok; at t = {t[i]:.3g} s the level is {mean[i]:.4g} m "
        f"(5-95 %: {p05[i]:.4g} - {p95[i]:.4g} m); {args.out / 'band.png'}, {args.out / 'band.csv'}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
