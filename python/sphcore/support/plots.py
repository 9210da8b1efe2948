# SPDX-License-Identifier: BSD-3-Clause
"""Shared plotting helpers for the run reports (matplotlib, Agg backend, imported only when a report runs)."""

from __future__ import annotations

from pathlib import Path

from .atomic import atomic_path


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path: Path) -> str:
    """Writes fig to path atomically (a killed run leaves the previous PNG intact), closes it, returns the name."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    pyplot().close(fig)
    return Path(path).name
