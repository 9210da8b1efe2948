# SPDX-License-Identifier: BSD-3-Clause
"""Why the 2D dam break's front error against Martin & Moyce stops falling (docs/accuracy-cost.md): a resolution
study's fronts against the experiment and against its finest member, beside how far the experiments of the same
problem lie from each other under the same metric (Martin & Moyce's Fig. 3 against their Table 2, Koshizuka &
Oka's column of the same aspect ratio, n^2 = 2). Prints the table and writes the figure.

    sphcore study dam-break-2d --grid dx=0.005715,0.0028575,0.00142875,0.000714375,0.0003571875 \\
        --set t_end=0.16 --out studies/db2d
    python3 benchmarks/front_plateau.py studies/db2d [--figure docs/figures/dam_break_2d_plateau.png]

The metric is the case's (model/validation.py front_error): the RMS relative error of Z = x / a at Table 2's
points with T = t sqrt(2 g / a) <= 2.5, after the one time shift |dT| <= 0.25 that fits best, and without it.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from sphcore.model.validation import front_error, reference
from sphcore.support.plots import pyplot, save_png

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
from front_vs_reference_run import _front, front_vs_finest  # noqa: E402  (examples/' self-convergence metric)

G = 9.81
EXPERIMENTS = {
    "Martin & Moyce 1952, Fig. 3": "mm1952_front_n2_2_a2.25in_fig3_pysph.csv",
    "Koshizuka & Oka 1996": "ko1996_front_experiment_pysph.csv",
}


def run_front(run_dir: Path) -> tuple[np.ndarray, np.ndarray, float]:
    """The run's front as Z(T) (examples/front_vs_reference_run.py reads it) and its column width a."""
    t, x, p = _front(run_dir)
    a = p["column_width"]
    return t * math.sqrt(p["column_aspect"] * G / a), x / a, a


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study", type=Path)
    ap.add_argument("--figure", type=Path, default=Path("docs/figures/dam_break_2d_plateau.png"))
    args = ap.parse_args(argv)
    meta = json.loads((args.study / "study.json").read_text())
    members = sorted((r for r in meta["rows"] if r["status"] == "ok"), key=lambda r: -float(r["dx"]))
    table = reference("mm1952_front_n2_2_a2.25in_table2.csv")
    rows = []
    for r in members:
        run = args.study / r["run_dir"]
        T, Z, a = run_front(run)
        e = front_error(T, Z, table["T_nondim"], table["Z_nondim"])
        finest = front_vs_finest(run)
        rows.append((float(r["dx"]), T, Z, e, finest))
        print(
            f"dx = a/{a / float(r['dx']):.0f}: against Table 2 {100 * e['rms_rel_error']:.2f} % (shift "
            f"{e['shift_T']:+.3f}), unshifted {100 * e['rms_rel_error_unshifted']:.2f} %; against the finest "
            f"member {100 * finest:.2f} %"
        )
    spread = {}
    for name, file in EXPERIMENTS.items():
        ref = reference(file)
        e = front_error(ref["T_nondim"], ref["Z_nondim"], table["T_nondim"], table["Z_nondim"])
        spread[name] = e
        print(
            f"{name} against Table 2: {100 * e['rms_rel_error']:.2f} % (shift {e['shift_T']:+.3f}), unshifted "
            f"{100 * e['rms_rel_error_unshifted']:.2f} % ({e['points']} points)"
        )

    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.8), dpi=110)
    keep = table["T_nondim"] <= 3.0
    left.plot(table["T_nondim"][keep], table["Z_nondim"][keep], "ks", ms=5, label="Martin & Moyce 1952, Table 2")
    for (name, file), marker in zip(EXPERIMENTS.items(), ("^", "o")):
        ref = reference(file)
        k = ref["T_nondim"] <= 3.0
        left.plot(ref["T_nondim"][k], ref["Z_nondim"][k], marker, mfc="none", color="0.3", label=name)
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, len(rows)))
    for (dx, T, Z, _, _), c in zip(rows, colours):
        k = T <= 3.0
        left.plot(T[k], Z[k], color=c, lw=1.2, label=f"sphcore a/{a / dx:.0f}")
    left.set_xlabel("T = t sqrt(2 g / a)")
    left.set_ylabel("Z = x / a")
    left.set_title("the surge front")
    left.grid(alpha=0.3)
    left.legend(fontsize=7)

    dx_a = np.array([a / r[0] for r in rows])
    right.plot(dx_a, [100 * r[3]["rms_rel_error"] for r in rows], "o-", label="against Table 2 (shifted)")
    right.plot(dx_a, [100 * r[3]["rms_rel_error_unshifted"] for r in rows], "s--", label="against Table 2, unshifted")
    fin = [(d, 100 * r[4]) for d, r in zip(dx_a, rows) if r[4] > 0]
    right.plot(*zip(*fin), "^-", label="against the finest member (self-convergence)")
    for (name, e), ls in zip(spread.items(), (":", "-.")):
        right.axhline(100 * e["rms_rel_error"], color="0.4", ls=ls, lw=1, label=f"{name} against Table 2")
    right.set_xscale("log", base=2)
    right.set_yscale("log")
    right.set_xticks(dx_a, [f"a/{d:.0f}" for d in dx_a])
    right.tick_params(axis="both", which="minor", labelbottom=False, labelleft=False)
    right.set_yticks([1, 2, 3, 5, 10, 15], ["1", "2", "3", "5", "10", "15"])
    right.set_xlabel("dx")
    right.set_ylabel("front error, RMS relative (%)")
    right.set_title("the error stops falling where the experiments disagree")
    right.grid(alpha=0.3, which="both")
    right.legend(fontsize=7)
    fig.suptitle(
        f"dam-break-2d (Martin & Moyce, a = {a:g} m), {meta['engine_description']}, {meta['started'][:10]}, "
        f"commit {meta['git_commit'][:7]}",
        fontsize=9,
    )
    fig.tight_layout()
    save_png(fig, args.figure)
    print(f"figure: {args.figure}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
