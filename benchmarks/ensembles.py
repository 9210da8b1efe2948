# SPDX-License-Identifier: BSD-3-Clause
"""Members per hour of an ensemble of identical members (issues 30 and 31, docs/ensembles.md): the same
member (--case, --set) M times on the study runner's Dask engine, for each count of members sharing one GPU
(--workers-per-gpu 1,2,4,8) and each count of GPUs (--gpus 1,2,4: the first N that CUDA_VISIBLE_DEVICES or the
build sees, one local worker per GPU per share). Appends one row per configuration to
benchmarks/results/ensembles.csv:

  date, commit, card, backend, case, n_particles, steps, n_gpus, workers_per_gpu, at_once (members at once),
  threads (OpenMP threads per member), members, wall_s,
  members_per_hour, efficiency (members_per_hour over n_gpus x the first row's per GPU), identical (every member's
  gauges.csv bitwise that of the first member of the first configuration: deterministic runs agree wherever and
  however many at once they ran), gpus_used (the GPUs the study's own rows name)

  python3 benchmarks/ensembles.py --case dam-break-3d --set dx=0.02 --set t_end=0.6 --members 8 \
      --workers-per-gpu 1,2,4,8 --backend cuda --precision float

wall_s is the study's whole time: the members' start-up (a Python process each, the scene built) counts, as it
does for a user. A member's folder is runs/<member>/ of each configuration's study under --out."""

from __future__ import annotations

import argparse
import datetime
import hashlib
import time
from pathlib import Path

from performance import append_rows

from sphcore import parse_overrides
from sphcore.apps import study

ROOT = Path(__file__).resolve().parents[1]
CSV = ROOT / "benchmarks" / "results" / "ensembles.csv"
COLUMNS = [
    "date", "commit", "card", "backend", "case", "n_particles", "steps", "n_gpus", "workers_per_gpu", "at_once",
    "threads", "members",
    "wall_s", "members_per_hour", "efficiency", "identical", "gpus_used",
]  # fmt: skip


def _ints(text: str) -> list[int]:
    return [int(v) for v in text.split(",") if v.strip()]


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else "missing"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", default="dam-break-3d")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--members", type=int, default=8)
    ap.add_argument("--workers-per-gpu", default="1", help="comma-separated counts of members sharing a GPU")
    ap.add_argument("--gpus", default="1", help="comma-separated counts of GPUs (cuda)")
    ap.add_argument("--backend", default="cuda", choices=("omp", "cuda"))
    ap.add_argument("--precision", default="float", choices=("float", "double"))
    ap.add_argument("--jobs", default="1,2", help="omp: comma-separated counts of members at once")
    ap.add_argument("--out", type=Path, default=Path("ensembles-bench"))
    ap.add_argument("--csv", type=Path, default=CSV)
    args = ap.parse_args()

    overrides = dict(parse_overrides(args.set))
    overrides.setdefault("deterministic", True)
    runs = [dict(overrides) for _ in range(args.members)]
    visible = study.visible_gpus() if args.backend == "cuda" else []
    card = study.machine()["gpus"][0] if visible else study.machine()["processor"]
    if visible:
        configs = [(n, k) for n in _ints(args.gpus) for k in _ints(args.workers_per_gpu)]
    else:
        configs = [(0, j) for j in _ints(args.jobs)]  # the CPU: j workers of cores // j threads
    rows, reference, per_gpu = [], None, None
    for n_gpus, k in configs:
        if visible and n_gpus > len(visible):
            print(f"skipped: {n_gpus} GPUs asked for, {len(visible)} visible")
            continue
        out = args.out / (f"gpus{n_gpus}_share{k}" if visible else f"cpu_jobs{k}")
        start = time.perf_counter()
        result = study.run_study(
            args.case,
            runs=runs,
            metric=lambda run_dir: 0.0,
            out=out,
            backend=args.backend,
            precision=args.precision,
            jobs=None if visible else k,
            engine="dask",
            workers_per_gpu=k,
            gpus=visible[:n_gpus] if visible else None,
            overwrite=True,
        )
        wall = time.perf_counter() - start
        digests = [_digest(out / r["run_dir"] / "gauges.csv") for r in result]
        reference = reference or digests[0]
        rate = len([r for r in result if r["status"] == "ok"]) * 3600.0 / wall
        per_gpu = per_gpu or rate / max(1, n_gpus)
        row = {
            "date": datetime.date.today().isoformat(),
            "commit": study.git_commit() or "unknown",
            "card": card,
            "backend": args.backend,
            "case": args.case,
            "n_particles": int(result[0]["n_particles"]) if result else 0,
            "steps": int(result[0]["steps"]) if result else 0,
            "n_gpus": n_gpus,
            "workers_per_gpu": k if visible else 0,
            "at_once": n_gpus * k if visible else k,
            "threads": int(result[0]["threads"]) if result else 0,
            "members": len(result),
            "wall_s": round(wall, 2),
            "members_per_hour": round(rate, 1),
            "efficiency": round(rate / (max(1, n_gpus) * per_gpu), 3),
            "identical": "yes" if all(d == reference for d in digests) else "no",
            "gpus_used": " ".join(sorted({str(r["gpu"]) for r in result})),
        }
        rows.append(row)
        print(", ".join(f"{c} {row[c]}" for c in COLUMNS), flush=True)
    append_rows(args.csv, COLUMNS, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
