# SPDX-License-Identifier: BSD-3-Clause
"""Throughput of a case over a window of simulated time (issue 23), never the first steps on the lattice: runs
to t0 untimed, counts the real pairs on the particles there, times t0 ... t1, prints what matters and appends
one row to benchmarks/results/performance.csv.

  python3 benchmarks/performance.py --case spheric-2 --dx 0.02 --window 0.2 0.4 [--backend cuda]
      [--precision float] [--set h_over_dx=2 --set density_treatment=delta ...] [--card "NVIDIA H100 80GB HBM3"]

Counted, not modelled: a real pair is a fluid particle and another fluid particle within the kernel's support
(2h) at t0, the sums the derivative pass makes (walls enter through the Lennard-Jones push within r0 only);
candidates are the particles in the cells the pass visits around each fluid particle (the rows of the (2 c + 1)^3
cells of side 2h / c, c = cells_per_support, that come within 2h of it). A force pass is one derivative evaluation
of every particle (RK3: 3 per step).
The bound (bound_pairs_per_s) is given only for a card whose model is written here, with its inputs."""

from __future__ import annotations

import argparse
import csv
import datetime
import os
import platform
import time
from pathlib import Path

import numpy as np

from sphcore import _core, load_scene, make_solver, parse_overrides
from sphcore.run.runner import git_commit

ROOT = Path(__file__).resolve().parents[1]
CSV = ROOT / "benchmarks" / "results" / "performance.csv"
COLUMNS = [
    "date", "commit", "card", "backend", "case", "n_fluid", "n_wall", "h_over_dx", "effect_set", "precision",
    "t_window", "particle_steps_per_s", "force_passes_per_s", "fluid_force_passes_per_s", "pairs_per_s",
    "neighbours_per_fluid", "candidates_per_fluid", "memory_peak_bytes", "bound_pairs_per_s", "fraction_of_bound",
    "sim_s_per_wall_s",
]  # fmt: skip
#: the issue's count model of the H100's cell-list bound: 3.35e13 FP32 thread-instructions/s over about 90
#: issue slots per real pair, the candidate test included (issue 23); the H200 is the same GH100 chip at the same
#: clocks (only its memory differs), so the same bound; other cards: not modelled
#: fluid particles above which the neighbours are counted on a slab of them (pair_counts)
MAX_COUNTED = 2_000_000
BOUNDS = {"NVIDIA H100 80GB HBM3": (3.35e13, 90), "NVIDIA H200": (3.35e13, 90)}


def append_rows(path: Path, columns: list[str], rows: list[dict]) -> None:
    """Appends rows to the CSV at path (its folders made), with the header of these columns when it is new."""
    new = not path.is_file()
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        if new:
            w.writeheader()
        w.writerows(rows)


def commit() -> str:
    """The tree's commit, short (sphcore's git_commit: SPHCORE_GIT_COMMIT where the tree travelled without its
    history)."""
    full = git_commit()
    return full[:7] if full and len(full) == 40 else (full or "unknown")


def card(backend: str) -> str:
    if backend == "cuda":
        gpus = _core.build_info()["gpus"]
        return gpus[0] if gpus else "unknown GPU"
    model = "CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.environ.get('OMP_NUM_THREADS', os.cpu_count())} threads"


def wall_radius(config: dict) -> float | None:
    """How far the pass searches the walls (derivative_pass.hpp): the Lennard-Jones r0, or the support (None)
    where the laminar viscosity sums over them."""
    return None if config["viscosity"] == "laminar" else config["lj_r0"]


def pair_counts(
    pos: np.ndarray,
    fluid: np.ndarray,
    support: float,
    cells_per_support: int,
    lo,
    hi,
    clip: bool = True,
    wall_radius: float | None = None,
) -> tuple:
    """(fluid neighbours within the support per fluid particle, candidates per fluid particle) at these
    positions: the first from the grid's own pair search (over more than MAX_COUNTED fluid particles, on the middle
    MAX_COUNTED / 2 of them by x), the second from the cell counts (candidate_count)."""
    fp = pos[fluid]
    if len(fp) <= MAX_COUNTED:
        pairs = _core.neighbour_pairs(fp, list(lo), list(hi), support, [False] * 3)
        neighbours = len(pairs["first"]) / max(1, len(fp))
    else:  # the middle MAX_COUNTED / 2 by x, with every particle within the support of them (the pairs of all
        # 1e7 would take tens of GB)
        x = fp[:, 0]
        ranked = np.sort(x)
        half = MAX_COUNTED // 4
        a, b = ranked[len(x) // 2 - half], ranked[len(x) // 2 + half]
        outer = (x >= a - support) & (x <= b + support)
        inner = (x[outer] >= a) & (x[outer] <= b)
        pairs = _core.neighbour_pairs(fp[outer], list(lo), list(hi), support, [False] * 3)
        neighbours = np.count_nonzero(inner[pairs["first"]]) / max(1, np.count_nonzero(inner))
    return neighbours, candidate_count(pos, fluid, support, cells_per_support, lo, clip, wall_radius)


def candidate_count(
    pos: np.ndarray, fluid: np.ndarray, support: float, c: int, lo, clip: bool = True, wall_radius: float | None = None
) -> float:
    """Candidates per fluid particle as the pass visits them (grid.hpp's for_each_fluid_neighbour and
    for_each_wall_neighbour, closed domain, nothing moved since the binning): the fluid's rows of the (2c+1)^3 block
    of cells of side support / c, with clip the rows whose box lies beyond the support skipped and the others cut to
    the cells within it; then the walls' rows within wall_radius (the pass: the Lennard-Jones r0; None: the
    support, as a term that sums over walls searches them)."""
    side = support / c
    walls = _block_candidates(pos, ~fluid, pos[fluid], wall_radius or support, side, c, lo, clip)
    return float((_block_candidates(pos, fluid, pos[fluid], support, side, c, lo, clip) - 1 + walls).mean())


def _block_candidates(pos, members, queries, radius: float, side: float, c: int, lo, clip: bool) -> np.ndarray:
    """Per query point, the particles of one block (pos[members]) in the rows of cells the grid visits."""
    u = (pos - np.asarray(lo)) / side
    cell = np.floor(u).astype(np.int64)
    n = cell.max(axis=0) + 1 + 2 * c
    cell += c
    mine = cell[members]
    flat = (mine[:, 0] * n[1] + mine[:, 1]) * n[2] + mine[:, 2]
    grid = np.bincount(flat, minlength=int(np.prod(n))).reshape(n)
    rows = np.concatenate([np.zeros((1, n[1], n[2]), np.int64), np.cumsum(grid, axis=0)])  # along x, per row
    uq = (queries - np.asarray(lo)) / side
    q = np.floor(uq).astype(np.int64)
    t = uq - q  # where each query lies in its cell, in cells
    q += c
    reach = min(c, int(np.ceil(radius / side))) if clip else c

    def gap(t_axis, k):  # in cells, from a point at t_axis in its cell to the cell k away
        return np.maximum(0.0, np.maximum(k - t_axis, t_axis - (k + 1)))

    total = np.zeros(len(q), np.int64)
    for dz in range(-reach, reach + 1):
        for dy in range(-reach, reach + 1):
            k0, k1, within = np.full(len(q), -reach), np.full(len(q), reach), np.ones(len(q), bool)
            if clip:
                rest = (radius / side) ** 2 - gap(t[:, 1], dy) ** 2 - gap(t[:, 2], dz) ** 2
                within = rest > 0
                half = np.sqrt(np.maximum(rest, 0.0))
                k0 = np.maximum(-reach, np.floor(t[:, 0] - half)).astype(np.int64)
                k1 = np.minimum(reach, np.floor(t[:, 0] + half)).astype(np.int64)
            got = rows[q[:, 0] + k1 + 1, q[:, 1] + dy, q[:, 2] + dz] - rows[q[:, 0] + k0, q[:, 1] + dy, q[:, 2] + dz]
            total += np.where(within, got, 0)
    return total


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="spheric-2")
    ap.add_argument("--dx", type=float, default=0.02)
    ap.add_argument("--window", type=float, nargs=2, default=(0.2, 0.4), metavar=("T0", "T1"))
    ap.add_argument("--backend", default="omp", choices=("omp", "cuda"))
    ap.add_argument("--precision", default="float", choices=("float", "double"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--card", help="the card's name as the results write it (default: what the build sees)")
    ap.add_argument("--csv", type=Path, default=CSV)
    args = ap.parse_args()
    over = dict(parse_overrides(args.set), dx=args.dx, t_end=args.window[1], output_interval=0.0)
    scene = load_scene(args.case, over)
    t0, t1 = args.window
    solver = make_solver(scene, args.backend, args.precision)
    solver.advance(t0)
    pos, kind = solver.field("pos", 3), solver.field("kind", 3)
    config = scene.solver_config(args.backend, args.precision)
    neighbours, candidates = pair_counts(
        pos,
        kind == 0,
        2 * scene.h,
        config["cells_per_support"],
        scene.lo,
        scene.hi,
        config["clip_rows"],
        wall_radius(config),
    )
    s0, start = solver.steps, time.perf_counter()
    solver.advance(t1)
    wall = time.perf_counter() - start
    steps = solver.steps - s0
    n_fluid = int(np.count_nonzero(solver.field("kind", 3) == 0))
    n_total = int(solver.size)
    passes = 3 * steps
    name = args.card or card(args.backend)
    pairs_per_s = n_fluid * neighbours * passes / wall
    # the card's name as the build reports it carries its architecture and memory after the model
    bound = next((v for model, v in BOUNDS.items() if name.startswith(model)), None)
    bound_pairs = bound[0] / bound[1] if bound else None
    row = {
        "date": datetime.date.today().isoformat(), "commit": commit(), "card": name, "backend": args.backend,
        "case": args.case, "n_fluid": n_fluid, "n_wall": n_total - n_fluid, "h_over_dx": scene.params["h_over_dx"],
        "effect_set": solver.kernel_name, "precision": args.precision, "t_window": f"{t0:g}-{t1:g}",
        "particle_steps_per_s": f"{n_total * steps / wall:.4g}", "force_passes_per_s": f"{n_total * passes / wall:.4g}",
        "fluid_force_passes_per_s": f"{n_fluid * passes / wall:.4g}", "pairs_per_s": f"{pairs_per_s:.4g}",
        "neighbours_per_fluid": f"{neighbours:.1f}", "candidates_per_fluid": f"{candidates:.1f}",
        "memory_peak_bytes": int(solver.memory()["peak_bytes"]),
        "bound_pairs_per_s": f"{bound_pairs:.3g}" if bound_pairs else "",
        "fraction_of_bound": f"{pairs_per_s / bound_pairs:.3f}" if bound_pairs else "",
        "sim_s_per_wall_s": f"{(float(solver.time) - t0) / wall:.4g}",
    }  # fmt: skip
    append_rows(args.csv, COLUMNS, [row])
    width = max(len(k) for k in row)
    for k, v in row.items():
        print(f"{k:<{width}}  {v}")
    per = row["memory_peak_bytes"] / max(1, n_total)
    print(f"{'bytes_per_particle':<{width}}  {per:.1f} (fluid {n_fluid}, walls {n_total - n_fluid})")
    # the plan's buffers by what they scale with: every particle alike, walls only (their normals), the grid
    n_wall = n_total - n_fluid
    plan = _core.memory_plan(scene.solver_config(args.backend, args.precision), n_total, n_wall)
    wall_only = sum(i["bytes"] for i in plan if i["what"] == "wall normals")
    shared = sum(i["bytes"] for i in plan if i["part"] in ("grid", "scratch") and i["what"] != "permutation")
    each = (sum(i["bytes"] for i in plan) - wall_only - shared) / max(1, n_total)
    grid_share = shared / max(1, n_total)
    print(
        f"{'bytes_per_fluid_particle':<{width}}  {each + grid_share:.1f} ({each:.1f} its buffers + {grid_share:.1f} "
        f"its share of the grid and scratch; plan)"
    )
    print(
        f"{'bytes_per_wall_particle':<{width}}  {each + grid_share + wall_only / max(1, n_wall):.1f} (the same + "
        f"{wall_only / max(1, n_wall):.1f} for its normal)"
    )
    if bound:
        print(f"bound: {bound[0]:.3g} thread-instructions/s / {bound[1]} per real pair (issue 23's model)")
    print(f"steps {steps} in {wall:.2f} s on {platform.node()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
