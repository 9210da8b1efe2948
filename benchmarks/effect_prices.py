# SPDX-License-Identifier: BSD-3-Clause
"""The price of each effect in wall time per simulated second (issue 29, item 2), timed in turns: one solver per
variant, each run untimed to t0 (never the first steps on the lattice), then rounds in which every variant in
turn advances by the same simulated time, so a busy machine slows every variant alike. A variant's price includes
what it does to the time step (a laminar viscosity's viscous limit, a filter's extra reductions). Prints per
variant the compiled effect set, the density filter and shifting, steps per simulated second, ms per step, wall
s per simulated s (the median over the rounds) and its ratio to the first variant, and writes them as CSV.

  python3 benchmarks/effect_prices.py --case spheric-2 --set dx=0.02 --at 0.02 --advance 0.002 --rounds 3 \\
      [--variant baseline --variant density_treatment=delta ...] [--backend cuda] [--precision float] \\
      [--csv benchmarks/results/effect_prices.csv]

Without --variant: every effect a scene can switch on in a closed tank (the level outlet needs a scene with an
outlet: price it with --case channel-inflow --set tailwater_level=... against the same case without). A variant
is `baseline` or one or more KEY=VALUE separated by commas, applied on top of --set."""

from __future__ import annotations

import argparse
import datetime
import statistics
import time
from pathlib import Path

from performance import append_rows, card, commit

from sphcore import InputError, load_scene, make_solver, parse_overrides

#: every effect a scene can switch on in a closed tank, one at a time (and the cubic kernel, an accuracy option)
DEFAULT_VARIANTS = [
    "baseline",
    "kernel=cubic",
    "density_treatment=delta",
    "density_treatment=global",
    "density_treatment=hydrostatic",
    "viscosity=vorticity",
    "c_rough=0.001",
    "viscosity=laminar",
    "shifting=fickian",
]
COLUMNS = [
    "date", "commit", "card", "backend", "precision", "case", "settings", "variant", "effect_set", "density_filter",
    "shifting", "n_fluid", "n_wall", "steps_per_sim_s", "ms_per_step", "wall_s_per_sim_s", "ratio",
]  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="spheric-2")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--at", type=float, default=0.02, help="simulated time each variant runs to untimed (s)")
    ap.add_argument("--advance", type=float, default=0.002, help="simulated time per variant per round (s)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--variant", action="append", metavar="baseline|KEY=VALUE[,KEY=VALUE]")
    ap.add_argument("--backend", default="omp", choices=("omp", "cuda"))
    ap.add_argument("--precision", default="double", choices=("float", "double"))
    ap.add_argument("--csv", type=Path, help="append the rows to this CSV")
    args = ap.parse_args(argv)
    base = dict(parse_overrides(args.set), output_interval=0.0)
    runs = []
    for variant in args.variant or DEFAULT_VARIANTS:
        settings = {} if variant == "baseline" else parse_overrides(variant.split(","))
        try:
            scene = load_scene(args.case, dict(base, **settings))
            solver = make_solver(scene, args.backend, args.precision)
        except InputError as e:
            print(f"{variant}: skipped ({str(e).splitlines()[0]})")
            continue
        solver.advance(args.at)
        config = scene.solver_config(args.backend, args.precision)
        runs.append({"variant": variant, "scene": scene, "solver": solver, "config": config, "walls": [], "steps": []})
    if not runs:
        print("effect_prices: no variant could run")
        return 2
    t = args.at
    for _ in range(args.rounds):
        t += args.advance
        for run in runs:
            steps0, t0 = run["solver"].steps, time.perf_counter()
            run["solver"].advance(t)
            run["walls"].append(time.perf_counter() - t0)
            run["steps"].append(run["solver"].steps - steps0)
    first = None
    rows = []
    today, sha, gpu = datetime.date.today().isoformat(), commit(), card(args.backend)  # once, not per row
    for run in runs:
        wall_per_sim = statistics.median(run["walls"]) / args.advance
        first = first or wall_per_sim
        kinds = run["solver"].field("kind", run["scene"].dim)
        steps = sum(run["steps"])
        rows.append(
            {
                "date": today, "commit": sha, "card": gpu,
                "backend": args.backend, "precision": args.precision, "case": args.case,
                "settings": " ".join(args.set), "variant": run["variant"], "effect_set": run["solver"].kernel_name,
                "density_filter": run["config"]["density_filter"], "shifting": run["config"]["shifting"],
                "n_fluid": int((kinds == 0).sum()), "n_wall": int((kinds != 0).sum()),
                "steps_per_sim_s": round(steps / (args.rounds * args.advance), 1),
                "ms_per_step": round(1e3 * sum(run["walls"]) / max(1, steps), 2),
                "wall_s_per_sim_s": round(wall_per_sim, 2), "ratio": round(wall_per_sim / first, 3),
            }
        )  # fmt: skip
    print(f"{args.case} ({' '.join(args.set) or 'its defaults'}), {args.precision}, {args.backend} on {gpu}")
    print(f"from t = {args.at:g} s, {args.rounds} rounds of {args.advance:g} s per variant, in turns")
    print("| variant | effect set | filter | shifting | steps per sim s | ms per step | wall s per sim s | ratio |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['variant']} | {r['effect_set']} | {r['density_filter']} | {r['shifting']} | {r['steps_per_sim_s']:g} "
            f"| {r['ms_per_step']:g} | {r['wall_s_per_sim_s']:g} | {r['ratio']:.3f} |"
        )
    if args.csv:
        append_rows(args.csv, COLUMNS, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
