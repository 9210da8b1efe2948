# SPDX-License-Identifier: BSD-3-Clause
"""Issue 29's 3D dam break on the GPU (docs/accuracy-cost.md): the studies' folders (`sphcore study dam-break-3d
... --backend cuda`, as `scripts/device_run.sh ladder` runs them) scored by every Lobovsky metric, written as one
CSV (the study's columns with the study's name, t_end, each metric, the card, the date and the commit) and one
figure: the resolution ladder's errors against dx, and each member's error against its wall time per simulated
second with the Pareto front of the one-at-a-time members.

    python3 benchmarks/accuracy_cost_3d.py STUDY_DIR [STUDY_DIR ...] \\
        [--csv docs/data/accuracy-cost/dam-break-3d.csv] [--figure docs/figures/accuracy_cost_dam_break_3d.png]

A study whose plan varies dx alone is the ladder; the others are one factor at a time around the default.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from study_table import scored, table, write_csv

from sphcore.apps.study import mark_pareto
from sphcore.support.plots import pyplot, save_png

SCORES = {
    "p2": "lobovsky-p2",
    "p2_outside_band": "lobovsky-p2-band",
    "levels": "lobovsky-level",
    "levels_early": "lobovsky-level-early",
    "impact_time": "lobovsky-impact",
}
FACTORS = ("dx", "kernel", "h_over_dx", "precision", "density_treatment", "viscosity", "shifting", "dt_preset")


def rows_of(studies: list[Path]) -> tuple[list[str], list[dict]]:
    """study_table's rows with the factors and t_end as columns, each metric under its short name, and the wall
    time per simulated second; numbers as floats (None where a member has none)."""
    columns, rows = table(studies, list(SCORES.values()), None, (*FACTORS, "t_end"))
    short = {m: k for k, m in SCORES.items()}
    for r in rows:
        for m, k in short.items():
            r[k] = float(r.pop(m)) if r[m] else None
        ok = r["status"] == "ok"
        r["wall_time_s"] = float(r["wall_time_s"]) if ok else math.nan
        r["wall_s_per_sim_s"] = r["wall_time_s"] / float(r["t_end"]) if ok else math.nan
    return [short.get(c, c) for c in columns] + ["wall_s_per_sim_s"], rows


def figure(rows: list[dict], path: Path) -> None:
    plt = pyplot()
    ok = [r for r in rows if r["status"] == "ok"]
    ladder = sorted((r for r in ok if r["study"] == "ladder"), key=lambda r: float(r["dx"]))
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.8), dpi=110)
    labels = {
        "p2": "sensor-2 pressure (relative RMS)",
        "p2_outside_band": "sensor 2 outside the 2.5-97.5 % band",
        "levels": "levels H1-H4, to 2 s",
        "levels_early": "levels H1-H4, t sqrt(g/H) <= 5.5",
        "impact_time": "first impact's time",
    }
    dx_mm = [1000 * float(r["dx"]) for r in ladder]
    for key, label in labels.items():
        a.plot(dx_mm, [r[key] for r in ladder], "o-", label=label)
    a.set_xscale("log")
    a.set_yscale("log")
    a.set_xticks(dx_mm, [f"{d:g}" for d in dx_mm])
    a.tick_params(axis="x", which="minor", labelbottom=False)
    a.set_xlabel("dx (mm)")
    a.set_ylabel("error against Lobovsky et al. 2014")
    a.set_title("the default configuration, to t = 2 s")
    a.grid(alpha=0.3, which="both")
    a.legend(fontsize=8)
    # the Pareto front by wall time per simulated second (the members' t_end differ between ladder and the rest)
    oat = [{**r, "wall_time_s": r["wall_s_per_sim_s"]} for r in scored([r for r in ok if r["study"] != "ladder"], "p2")]
    mark_pareto(oat)
    for r in oat:
        point = (r["wall_time_s"], r["metric"])
        b.plot(*point, "o", color="tab:red" if r["pareto"] else "tab:blue")
        b.annotate(r["member"].split("_", 1)[1], point, fontsize=7, xytext=(4, 3), textcoords="offset points")
    b.set_xlabel("wall s per simulated s")
    b.set_ylabel("sensor-2 pressure error (relative RMS)")
    b.set_title("one at a time around the default, dx = 5 mm, to t = 1.3 s (red: Pareto front)")
    b.grid(alpha=0.3)
    cards = sorted({r["card"] for r in ok})
    commits = sorted({r["commit"] for r in ok})
    dates = sorted({r["date"] for r in ok})
    fig.suptitle(
        f"dam-break-3d on the GPU: {', '.join(cards)}, float; {', '.join(dates)}, commits {', '.join(commits)}",
        fontsize=9,
    )
    fig.tight_layout()
    save_png(fig, path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("studies", nargs="+", type=Path)
    ap.add_argument("--csv", type=Path, default=Path("docs/data/accuracy-cost/dam-break-3d.csv"))
    ap.add_argument("--figure", type=Path, default=Path("docs/figures/accuracy_cost_dam_break_3d.png"))
    args = ap.parse_args(argv)
    columns, rows = rows_of(args.studies)
    write_csv(args.csv, columns, rows, ".4g")
    figure(rows, args.figure)
    for r in rows:
        print(
            f"{r['study']:6s} {r['member']:34s} {r['status']:7s} "
            + " ".join(f"{k} {r[k]:.3f}" if r[k] is not None else f"{k} -" for k in SCORES)
            + f" wall {r['wall_time_s']:.1f} s"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
