# SPDX-License-Identifier: BSD-3-Clause
"""The capacity curve of finished Nagore runs (issue 28, step 5; docs/spillway.md): for each run folder, when its
discharges settled (the first 20 s window whose mean discharges down the shaft and along the gallery are both
within 2 % of the inflow), the reservoir's level over the run's last 20 s, the head over the crest, and USBR's
straight-crest relation beside it (scene.py's usbr_head and usbr_coefficient: the level it gives for the same
discharge, and the discharge it gives at the same head), and whether the gallery ran free or full over that window.
Writes capacity.csv, capacity.png (the curve), stabilisation.png (the discharges down the shaft and along the
gallery and the reservoir's level against time, as the paper's Fig. 10) and gallery.png (the depth along the
gallery's axis over the last window).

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
    """The end of the first window of scene.py's SETTLE_S (at a sample time) whose mean shaft and gallery discharges
    are both within its SETTLE_TOLERANCE of q_in, by the test a run's steady stop makes (scene.py's settle_stop);
    None if there is none."""
    return _scene().settle_stop(q_in).settled_at(t, [q_shaft, q_gallery])


def gallery_depths(g: np.ndarray, last: np.ndarray, dims: dict) -> tuple[np.ndarray, np.ndarray]:
    """The positions along the gallery's axis (m from its entrance) and the mean depth there over `last` (the level
    line of scene.py: from 1 m after the entrance to 1 m before the end, over the 1 % floor)."""
    x0, x1 = dims["gallery_x_m"]
    cols = [c for c in g.dtype.names if c.startswith("level_gallery_")]
    x = np.linspace(1.0, x1 - x0 - 1.0, len(cols))
    level = np.array([np.nanmean(g[c][last]) if np.isfinite(g[c][last]).any() else np.nan for c in cols])
    return x, level + dims["gallery_slope"] * x


def capacity_row(
    run_dir: Path, g: np.ndarray, crest_m: float, crest_length: float, crest_height: float, dims: dict
) -> tuple[dict, tuple[np.ndarray, np.ndarray]]:
    """One run's point of the curve from its run.json and its gauges (gauges.csv, read), and the depth along the
    gallery's axis over its last window (gallery_depths)."""
    sc = _scene()
    record = json.loads((run_dir / "run.json").read_text())
    params = record["parameters"]
    q_in, datum = float(params["discharge"]), float(params["datum_m"])
    t = g["t_s"]
    if t[-1] - t[0] < sc.SETTLE_S:
        raise ValueError(f"{run_dir}: {t[-1] - t[0]:.1f} s of gauges, fewer than the {sc.SETTLE_S:g} s window")
    when = settled_at(t, g["q_shaft_m3s"], g["q_gallery_m3s"], q_in)
    last = t >= t[-1] - sc.SETTLE_S
    level = float(g["level_reservoir_m"][last].mean()) + datum
    head = level - crest_m
    usbr_head = sc.usbr_head(q_in, crest_length, crest_height)
    usbr_q = sc.usbr_coefficient(head, crest_height) * crest_length * head**1.5
    x, depth = gallery_depths(g, last, dims)
    if len(depth) < 3 or not np.isfinite(depth).any():
        raise ValueError(f"{run_dir}: gauges.csv has no level_gallery_<k>_m columns (scene.py's level line)")
    mid = np.nanmean(depth[len(depth) // 3 : 2 * len(depth) // 3])
    full = np.nanmean(depth[2 * len(depth) // 3 :]) > 0.9 * dims["gallery_m"][1]  # its last third near the roof
    return {
        "discharge_m3s": q_in,
        "start": params.get("conduit", "full"),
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
        "gallery_depth_mid_m": round(float(mid), 2),
        "gallery": "full" if full else "free",
        "wall_time_s": round(float(record.get("wall_time_s", float("nan"))), 1),
        "run": run_dir.name,
    }, (x, depth)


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
        runs = []  # (row, its gauges, its gallery profile), by discharge and start
        for r in args.runs:
            g = np.genfromtxt(r / "gauges.csv", delimiter=",", names=True)
            row, profile = capacity_row(r, g, crest_m, length, height, d)
            runs.append((row, g, profile))
        runs.sort(key=lambda run: (run[0]["discharge_m3s"], run[0]["start"]))
    except (OSError, ValueError, KeyError) as e:
        print(f"capacity: error: {e}", file=sys.stderr)
        return 2
    rows = [run[0] for run in runs]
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
        for gallery, fill in (("free", "tab:blue"), ("full", "none")):
            pts = [r for r in rows if r["status"] == status and r["gallery"] == gallery]
            if pts:
                ax.plot([r["discharge_m3s"] for r in pts], [r["head_m"] for r in pts], marker, ls="none",
                        color="tab:blue", mfc=fill, label=f"sphcore, {status}, the gallery {gallery}"
                        + (" (a lower bound)" if status != "settled" else ""))  # fmt: skip
    ax.plot([PAPER_POINT[0]], [PAPER_POINT[1] - crest_m], "s", mfc="none", color="tab:green",
            label="the paper: 378 m$^3$/s at 590.87 m")  # fmt: skip
    ax.set_xlim(0, 1.5 * max(r["discharge_m3s"] for r in rows))
    ax.set_xlabel("discharge Q (m$^3$/s)")
    ax.set_ylabel(f"head over the crest (m; crest at {crest_m:g} m a.s.l.)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out / "capacity.png", dpi=120)
    plt.close(fig)
    _records(runs, d, args.out, plt)
    print(f"wrote {args.out / 'capacity.csv'}, capacity.png, stabilisation.png and gallery.png in {args.out}")
    return 0


def _records(runs: list[tuple], dims: dict, out: Path, plt) -> None:
    """stabilisation.png (1 s means against time) and gallery.png (the depth along the axis) of the runs, each
    (row, gauges, gallery profile) as main collects them."""
    window = _scene().SETTLE_S
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    fig2, ax2 = plt.subplots(figsize=(7, 3.6))
    for row, g, (x, depth) in runs:
        t = g["t_s"]
        bins = np.floor(t).astype(int)
        sec = np.unique(bins)

        def mean(col):
            return np.array([g[col][bins == b].mean() for b in sec])

        (line,) = axes[0].plot(
            sec + 0.5, mean("q_shaft_m3s"), lw=1, label=f"{row['discharge_m3s']:g} m$^3$/s, {row['start']}: shaft"
        )
        axes[0].plot(sec + 0.5, mean("q_gallery_m3s"), lw=1, ls="--", color=line.get_color(), label="gallery")
        axes[0].axhline(row["discharge_m3s"], color=line.get_color(), lw=0.5, ls=":")
        axes[1].plot(sec + 0.5, mean("level_reservoir_m") + dims["datum_m"], lw=1, color=line.get_color())
        axes[1].axhline(row["usbr_level_m_asl"], color=line.get_color(), lw=0.5, ls=":")
        ax2.plot(x, depth, "-o", ms=2, lw=1, color=line.get_color(),
                 label=f"{row['discharge_m3s']:g} m$^3$/s, {row['start']} at the start: {row['gallery']} "
                 f"over {t[-1] - window:.0f}-{t[-1]:.0f} s")  # fmt: skip
    axes[0].set_ylabel("discharge (m$^3$/s; 1 s means)")
    axes[0].legend(fontsize=6, ncol=2)
    axes[1].set_ylabel("reservoir level (m a.s.l.)\n(dotted: USBR straight crest)")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "stabilisation.png", dpi=120)
    ax2.axhline(dims["gallery_m"][1], color="k", lw=0.8, label="the gallery's roof (5.75 m)")
    ax2.set_xlabel("distance along the gallery (m)")
    ax2.set_ylabel("depth on the axis (m; mean)")
    ax2.set_ylim(0, 6.5)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7)
    fig2.tight_layout()
    fig2.savefig(out / "gallery.png", dpi=120)
    plt.close(fig)
    plt.close(fig2)


if __name__ == "__main__":
    raise SystemExit(main())
