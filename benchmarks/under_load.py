# SPDX-License-Identifier: BSD-3-Clause
"""The main job on a shared machine: its wall time quiet and with other CPU-bound processes running.

    python3 benchmarks/under_load.py [--busy 2] [--repeats 2] [--case dam-break-2d] [--set KEY=VALUE ...]
        [--env NAME=VALUE ...]

Each repeat times `sphcore run CASE` (the README's main job by default) quiet, then with `--busy` other
single-threaded CPU-bound processes (busy loops in Python, one core each) started a second before it and stopped
after it. On 2 cores, 2 busy processes and sphcore's 2 threads make a load of 4: a fair share of the machine is
half of it, so a fair slowdown is 2x. Prints a Markdown row per run (quiet and loaded wall time, their ratio) and
the median ratio. `--env` sets variables for sphcore's process only (e.g. OMP_WAIT_POLICY=active to compare with
sphcore's default, passive)."""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

BUSY = "import time\nend = time.time() + 3600\nx = 0\nwhile time.time() < end:\n    x += 1\n"


def timed_run(case: str, sets: list[str], env: dict, out: str) -> float:
    cmd = [sys.executable, "-m", "sphcore", "run", case, "--out", out, "--overwrite", "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    start = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"sphcore run failed ({done.returncode}):\n{done.stderr}")
    return wall


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="dam-break-2d")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--busy", type=int, default=2, help="other CPU-bound processes (default 2)")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--env", action="append", default=[], metavar="NAME=VALUE", help="for sphcore's process")
    args = ap.parse_args()
    env = dict(os.environ)
    for item in args.env:
        name, _, value = item.partition("=")
        env[name] = value
    print(
        f"{args.case} {' '.join(args.set)}; {os.cpu_count()} cores; OMP_NUM_THREADS={env.get('OMP_NUM_THREADS')}; "
        f"extra env: {' '.join(args.env) or 'none'}; {args.busy} busy processes"
    )
    print("| repeat | quiet s | loaded s | loaded / quiet |\n|---|---|---|---|")
    ratios = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            quiet = timed_run(args.case, args.set, env, os.path.join(tmp, "quiet"))
            hogs = [subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(args.busy)]
            try:
                time.sleep(1.0)
                loaded = timed_run(args.case, args.set, env, os.path.join(tmp, "loaded"))
            finally:
                for h in hogs:
                    h.kill()
                    h.wait()
            ratios.append(loaded / quiet)
            print(f"| {r + 1} | {quiet:.1f} | {loaded:.1f} | {loaded / quiet:.2f} |", flush=True)
    cores = os.cpu_count() or 1
    threads = int(env.get("OMP_NUM_THREADS") or cores)
    fair = max(1.0, (args.busy + threads) / cores)  # the machine shared evenly among the runnable threads
    print(f"\nmedian loaded / quiet: {statistics.median(ratios):.2f} (a fair share of the cores: {fair:.1f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
