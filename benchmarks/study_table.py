# SPDX-License-Identifier: BSD-3-Clause
"""A finished study's rows as one CSV for docs/data/accuracy-cost/ (issue 29): study.csv's columns (the
`parameters` JSON left out), then each extra metric's value per member, the card (or CPU) that ran it, the date
and the commit, from study.json. Several studies of one case go into one file, each row naming its study.

    python3 benchmarks/study_table.py STUDY_DIR [STUDY_DIR ...] --csv docs/data/accuracy-cost/CASE.csv \\
        [--metric NAME ...] [--parameter KEY ...] [--card "what ran it"]

--card names the machine when study.json's has no GPU (a CPU study: its processor is all it records).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

from sphcore.apps import metrics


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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("studies", nargs="+", type=Path)
    ap.add_argument("--csv", type=Path, required=True)
    ap.add_argument("--metric", action="append", default=[], help="an extra metric's column (repeatable)")
    ap.add_argument("--card", default=None, help="what ran a CPU study (study.json has only the processor)")
    ap.add_argument("--parameter", action="append", default=[], help="a member's parameter as a column (repeatable)")
    args = ap.parse_args(argv)
    unknown = [m for m in args.metric if m not in metrics.METRICS]
    if unknown:
        ap.error(f"unknown metric {unknown[0]}: sphcore study --list-metrics lists them")
    columns, rows = table(args.studies, args.metric, args.card, tuple(args.parameter))
    args.csv.parent.mkdir(parents=True, exist_ok=True)
    with open(args.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, lineterminator="\n", restval="")
        w.writeheader()
        w.writerows(rows)
    print(f"{len(rows)} rows: {args.csv}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
