# SPDX-License-Identifier: BSD-3-Clause
"""The capacity curve of finished Nagore runs (issue 28, step 5; docs/spillway.md): for each run folder, when its
discharges settled (the first 20 s window whose mean discharges down the shaft and along the gallery are both
within 2 % of the inflow), the reservoir's level over the run's last 20 s, the head over the crest, and USBR's
straight-crest relation beside it (scene.py's usbr_head and usbr_coefficient: the level it gives for the same
discharge, and the discharge it gives at the same head). Writes capacity.csv and capacity.png.

    python3 examples/nagore/capacity.py runs/nagore-244 runs/nagore-335 runs/nagore-378 --out runs/capacity

A run that did not settle is kept with status "not settled" (its level a lower bound of the settled one)."""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
WINDOW_S = 20.0
TOLERANCE = 0.02
#: the paper's design discharge and its reservoir level (m a.s.l.; ../shared/reference/METHOD.md, "The case study")
PAPER_POINT = (378.0, 590.87)


def _scene():
    if "nagore_scene" in sys.modules:
        return sys.modules["nagore_scene"]
    spec = importlib.util.spec_from_file_location("nagore_scene", HERE / "scene.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def settled_at(t: np.ndarray, q_shaft: np.ndarray, q_gallery: np.ndarray, q_in: float) -> float | None:
    """The end of the first WINDOW_S window (starts every 0.5 s) whose mean shaft and gallery discharges are both
    within TOLERANCE of q_in; None if there is none."""
    for t0 in np.arange(t[0], t[-1] - WINDOW_S + 1e-9, 0.5):
        w = (t >= t0) & (t < t0 + WINDOW_S)
        if not w.any():
            continue
        if all(abs(q[w].mean() - q_in) <= TOLERANCE * q_in for q in (q_shaft, q_gallery)):
            return float(t0 + WINDOW_S)
    return None


def capacity_row(run_dir: Path, crest_m: float, crest_length: float, crest_height: float) -> dict:
    """One run's point of the curve from its run.json and gauges.csv."""
    sc = _scene()
    record = json.loads((run_dir / "run.json").read_text())
    params = record["parameters"]
    q_in, datum = float(params["discharge"]), float(params["datum_m"])
    g = np.genfromtxt(run_dir / "gauges.csv", delimiter=",", names=True)
    t = g["t_s"]
    if t[-1] - t[0] < WINDOW_S:
        raise ValueError(f"{run_dir}: {t[-1] - t[0]:.1f} s of gauges, fewer than the {WINDOW_S:g} s window")
    when = settled_at(t, g["q_shaft_m3s"], g["q_gallery_m3s"], q_in)
    last = t >= t[-1] - WINDOW_S
    level = float(g["level_reservoir_m"][last].mean()) + datum
    head = level - crest_m
    usbr_head = sc.usbr_head(q_in, crest_length, crest_height)
    usbr_q = sc.usbr_coefficient(head, crest_height) * crest_length * head**1.5
    return {
        "discharge_m3s": q_in,
        "status": "settled" if when is not None else "not settled",
        "settled_at_s": "" if when is None else round(when, 1),
        "t_end_s": round(float(t[-1]), 1),
        "level_m_asl": round(level, 3),
        "head_m": round(head, 3),
        "usbr_level_m_asl": round(crest_m + usbr_head, 3),
        "usbr_head_m": round(usbr_head, 3),
        "head_diff_pct": round(100 * (head / usbr_head - 1), 1),
        "usbr_q_at_head_m3s": round(usbr_q, 1),
        "q_diff_pct": round(100 * (q_in / usbr_q - 1), 1),
        "shaft_m3s": round(float(g["q_shaft_m3s"][last].mean()), 1),
        "gallery_m3s": round(float(g["q_gallery_m3s"][last].mean()), 1),
        "tail_m_asl": round(float(g["outlet_tailwater_level_m"][last].mean()) + datum, 3),
        "run": run_dir.name,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path, help="finished run folders (run.json and gauges.csv)")
    ap.add_argument("--out", type=Path, default=Path("capacity"))
    args = ap.parse_args(argv)
    sc = _scene()
    d = sc.G.build().dims
    crest_m, length = d["crest_m"], d["crest_length_m"]
    height = crest_m - d["guessed"]["reservoir_floor_m"]
    try:
        rows = sorted((capacity_row(r, crest_m, length, height) for r in args.runs), key=lambda r: r["discharge_m3s"])
    except (OSError, ValueError, KeyError) as e:
        print(f"capacity: error: {e}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "capacity.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(
            f"Q {r['discharge_m3s']:g} m^3/s: {r['status']}"
            + (f" at {r['settled_at_s']} s" if r["settled_at_s"] != "" else "")
            + f", level {r['level_m_asl']:.2f} m a.s.l. (head {r['head_m']:.2f} m; USBR {r['usbr_level_m_asl']:.2f} m,"
            f" {r['head_diff_pct']:+.1f} % in head, {r['q_diff_pct']:+.1f} % in discharge)"
        )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    heads = np.linspace(0.3, max(4.0, max(r["head_m"] for r in rows) + 0.3), 100)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot([sc.usbr_coefficient(h, height) * length * h**1.5 for h in heads], heads, "k-",
            label=f"USBR straight crest, L = {length:.2f} m, P = {height:.1f} m")  # fmt: skip
    for status, marker in (("settled", "o"), ("not settled", "^")):
        pts = [r for r in rows if r["status"] == status]
        if pts:
            ax.plot([r["discharge_m3s"] for r in pts], [r["head_m"] for r in pts], marker, ls="none",
                    label=f"sphcore, {status}" + (" (a lower bound)" if status != "settled" else ""))  # fmt: skip
    ax.plot([PAPER_POINT[0]], [PAPER_POINT[1] - crest_m], "s", mfc="none", color="tab:green",
            label="the paper: 378 m$^3$/s at 590.87 m")  # fmt: skip
    ax.set_xlim(0, 1.5 * max(r["discharge_m3s"] for r in rows))
    ax.set_xlabel("discharge Q (m$^3$/s)")
    ax.set_ylabel(f"head over the crest (m; crest at {crest_m:g} m a.s.l.)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out / "capacity.png", dpi=120)
    print(f"wrote {args.out / 'capacity.csv'} and {args.out / 'capacity.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
