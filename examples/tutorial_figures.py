# SPDX-License-Identifier: BSD-3-Clause
"""The figures of docs/tutorial.md from a run of examples/tutorial_chute.py:

    python examples/tutorial_figures.py runs/chute docs/figures

tutorial_geometry.png: the wall particles the builder made from the meshes, with the inlet's first layer and
the gauges; tutorial_view.png: the water at the last snapshot coloured by speed, drawn with matplotlib from the
same particles.h5 that ParaView reads through particles.xdmf; tutorial_discharge.png and tutorial_levels.png:
the run's own plots (discharge.png, levels.png), copied."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import h5py
import numpy as np


def main(run_dir: Path, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sys.path.insert(0, str(Path(__file__).parent))
    import tutorial_chute

    out.mkdir(parents=True, exist_ok=True)
    scene = tutorial_chute.build({"dx": 0.01})
    walls = scene.walls
    fig = plt.figure(figsize=(8, 4.2), dpi=110)
    ax = fig.add_subplot(projection="3d")
    ax.scatter(*walls[::3].T, s=0.3, c="0.55", alpha=0.5, label="wall particles (every 3rd)")
    layer = scene.inlets[0].layer_points()
    ax.scatter(*layer.T, s=4, c="tab:blue", label="inlet layer")
    probes = np.concatenate([g.probes(scene) for g in scene.device_gauges if hasattr(g, "probes")])
    ax.scatter(*probes.T, s=1, c="tab:red", label="level and point probes")
    section = np.array(scene.device_gauges[0].points)
    ax.plot(*np.vstack([section, section[:1]]).T, c="tab:green", lw=1.5, label="discharge section")
    ax.set_box_aspect(np.ptp(walls, axis=0))
    ax.view_init(elev=22, azim=-62)
    ax.set_yticks([0.0, 0.2])
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.legend(loc="upper right", fontsize=7, markerscale=3)
    fig.tight_layout()
    fig.savefig(out / "tutorial_geometry.png")
    plt.close(fig)

    with h5py.File(run_dir / "particles.h5", "r") as f:
        last = sorted(f)[-1]
        snap = f[last]
        pos, vel, kind, t = snap["pos"][()], snap["vel"][()], snap["kind"][()], float(snap.attrs["time_s"])
    fluid = kind == 0
    speed = np.linalg.norm(vel[fluid], axis=1)
    fig = plt.figure(figsize=(8, 4.2), dpi=110)
    ax = fig.add_subplot(projection="3d")
    ax.scatter(*pos[~fluid][::4].T, s=0.2, c="0.7", alpha=0.3)
    sc = ax.scatter(*pos[fluid].T, s=1.5, c=speed, cmap="viridis", vmin=0, vmax=float(np.percentile(speed, 99)))
    ax.set_box_aspect(np.ptp(pos[~fluid], axis=0))
    ax.view_init(elev=22, azim=-62)
    ax.set_yticks([0.0, 0.2])
    ax.set_title(f"t = {t:.2f} s: {int(fluid.sum())} fluid particles coloured by speed", fontsize=9)
    fig.colorbar(sc, ax=ax, shrink=0.6, label="speed (m/s)")
    fig.tight_layout()
    fig.savefig(out / "tutorial_view.png")
    plt.close(fig)

    for name in ("discharge", "levels"):
        shutil.copyfile(run_dir / f"{name}.png", out / f"tutorial_{name}.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
