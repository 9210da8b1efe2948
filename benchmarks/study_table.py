# SPDX-License-Identifier: BSD-3-Clause
"""A finished study's rows as one CSV for docs/data/accuracy-cost/ (issue 29): study.csv's columns (the
`parameters` JSON left out), then each extra metric's value per member, the card (or CPU) that ran it, the date
and the commit, from study.json. Several studies of one case go into one file, each row naming its study.

    python3 benchmarks/study_table.py STUDY_DIR [STUDY_DIR ...] --csv docs/data/accuracy-cost/CASE.csv \\
        [--metric NAME ...] [--parameter KEY ...] [--card "what ran it"]

--card names the machine when study.json's has no GPU (a CPU study: its processor is all it records).
--figure PATH also draws each metric (the study's and the extra ones) against the wall time, log-log, with the
Pareto front marked, and against the resolution with the observed order p (the least-squares slope of log error
on log spacing): the spacing is --x KEY (default dx), or 1 / KEY with --x-inverse for a count of particles per
length (the jump's inflow_depth_over_dx). The title names the cards, dates and commits.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

from sphcore.apps import metrics
from sphcore.apps.study import mark_pareto, observed_orders
from sphcore.support.plots import pyplot, save_png


def table(
    studies: list[Path], extra: list[str], card: str | None, parameters: tuple[str, ...] = ()
) -> tuple[list[str], list[dict]]:
    """The rows (dicts of strings) and their columns; `parameters`: members' parameters to keep as columns."""
    rows, columns = [], ["study"]
    for study in studies:
        meta = json.loads((study / "study.json").read_text())
        gpus = meta["machine"].get("gpus") or []
        ran_on = "; ".join(gpus) if gpus and meta["backend"] == "cuda" else (card or meta["machine"]["processor"])
        with open(study / "study.csv", newline="") as f:
            for r in csv.DictReader(f):
                kept = json.loads(r.pop("parameters", None) or "{}")
                row = {"study": study.name, **r, **{k: str(kept.get(k, "")) for k in parameters}}
                for name in extra:
                    value = None
                    if r["status"] == "ok":
                        try:
                            value = metrics.METRICS[name](study / r["run_dir"])
                        except (OSError, KeyError, ValueError, TypeError):
                            value = None
                    ok = value is not None and math.isfinite(value)
                    row[name] = f"{value:.6g}" if ok else ""
                row.update(card=ran_on, date=meta["started"][:10], commit=meta["git_commit"][:7])
                rows.append(row)
                columns += [k for k in row if k not in columns]
    return columns, rows


def write_csv(path: Path, columns: list[str], rows: list[dict], number: str = ".6g") -> None:
    """The rows as CSV, floats written with `number` and None as an empty cell."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, lineterminator="\n", restval="")
        w.writeheader()
        for r in rows:
            cells = {k: r.get(k) for k in columns}
            w.writerow(
                {k: "" if v is None else (format(v, number) if isinstance(v, float) else v) for k, v in cells.items()}
            )


def scored(rows: list[dict], column: str, x: str | None = None, inverse: bool = False) -> list[dict]:
    """The ok rows with a value in `column` as the study runner's rows (metric and wall_time_s as floats; dx the
    spacing from `x`, 1 / it with `inverse`), for sphcore.apps.study's mark_pareto and observed_orders."""
    out = []
    for r in rows:
        value = r[column]
        if r["status"] != "ok" or value in ("", None, "nan"):
            continue
        row = {**r, "metric": float(value), "wall_time_s": float(r["wall_time_s"])}
        if x is not None:
            row["dx"] = 1.0 / float(r[x]) if inverse else float(r[x])
        out.append(row)
    return out


def figure(rows: list[dict], names: list[str], path: Path, x: str, inverse: bool, title: str) -> list[str]:
    """Each metric against the wall time (Pareto front marked) and against the spacing (observed order), by the
    study runner's own mark_pareto and observed_orders; returns the orders' lines."""
    plt = pyplot()
    ok = [r for r in rows if r["status"] == "ok"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.6), dpi=110)
    lines = []
    for k, name in enumerate(names):
        pts = scored(ok, "metric" if k == 0 else name, x, inverse)
        if not pts:
            continue
        mark_pareto(pts)
        colour = f"C{k}"
        a.plot([r["wall_time_s"] for r in pts], [r["metric"] for r in pts], "o", color=colour, mfc="none", label=name)
        front = [r for r in pts if r["pareto"]]
        a.plot([r["wall_time_s"] for r in front], [r["metric"] for r in front], "o", color=colour)
        orders = observed_orders(pts, ["dx"])
        order = orders[0]["order"] if orders else None
        label = f"{name}, p = {order:.2f}" if order is not None else name
        pairs = sorted((r["dx"], r["metric"]) for r in pts)
        b.plot(*zip(*pairs), "o-", color=colour, label=label)
        lines.append(f"{name}: observed order {order:.2f}" if order is not None else f"{name}: no order")
    times = sorted({float(r["wall_time_s"]) for r in ok})
    spacings = sorted({1.0 / float(r[x]) if inverse else float(r[x]) for r in ok})
    for ax, ticks in ((a, times), (b, spacings)):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(ticks, [f"{v:.3g}" for v in ticks])
        ax.tick_params(axis="x", which="minor", labelbottom=False)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    a.set_xlabel("wall time of the solver loop (s)")
    a.set_ylabel("error")
    a.set_title("error against cost (filled: the Pareto front)")
    b.set_xlabel(f"1 / {x}" if inverse else x)
    b.set_title("error against the resolution, observed order p")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    save_png(fig, path)
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("studies", nargs="+", type=Path)
    ap.add_argument("--csv", type=Path, required=True)
    ap.add_argument("--metric", action="append", default=[], help="an extra metric's column (repeatable)")
    ap.add_argument("--card", default=None, help="what ran a CPU study (study.json has only the processor)")
    ap.add_argument("--parameter", action="append", default=[], help="a member's parameter as a column (repeatable)")
    ap.add_argument("--figure", type=Path, default=None, help="also draw error against cost and resolution")
    ap.add_argument("--x", default="dx", help="the resolution's column for --figure (default dx)")
    ap.add_argument("--x-inverse", action="store_true", help="--x counts particles per length: spacing = 1 / it")
    args = ap.parse_args(argv)
    unknown = [m for m in args.metric if m not in metrics.METRICS]
    if unknown:
        ap.error(f"unknown metric {unknown[0]}: sphcore study --list-metrics lists them")
    columns, rows = table(args.studies, args.metric, args.card, tuple(sorted({*args.parameter, args.x} - {"dx"})))
    write_csv(args.csv, columns, rows)
    print(f"{len(rows)} rows: {args.csv}")
    if args.figure is not None:
        ok = [r for r in rows if r["status"] == "ok"]
        names = [ok[0]["metric_name"] if ok else "metric", *args.metric]
        cards = sorted({r["card"] for r in ok})
        title = (
            f"{json.loads((args.studies[0] / 'study.json').read_text())['case']}: {'; '.join(cards)}; "
            f"{', '.join(sorted({r['date'] for r in ok}))}, commits {', '.join(sorted({r['commit'] for r in ok}))}"
        )
        for line in figure(rows, names, args.figure, args.x, args.x_inverse, title):
            print(line)
        print(f"figure: {args.figure}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
