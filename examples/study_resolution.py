# SPDX-License-Identifier: BSD-3-Clause
"""A study (docs/accuracy-cost.md): the 2D dam break at three resolutions, scored by the surge front's error
against Martin & Moyce 1952, with each member's wall time: what accuracy costs. Writes study.csv, study.md
and study.png in the study folder. About 2 min on 2 cores.

    python examples/study_resolution.py [out_dir]
    sphcore study dam-break-2d --grid dx=0.02,0.01,0.005 --set t_end=0.4 --out studies/resolution
"""

from __future__ import annotations

import sys

from sphcore import run_study

if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "studies/resolution"
    rows = run_study(
        "dam-break-2d", {"dx": ["0.02", "0.01", "0.005"]}, overrides={"t_end": "0.4"}, out=out, overwrite=True
    )
    for r in rows:
        print({k: r[k] for k in r if k in ("member", "dx", "status", "metric", "wall_time_s")})
