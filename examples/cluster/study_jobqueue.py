# SPDX-License-Identifier: BSD-3-Clause
"""A sphcore study on a SLURM (or PBS, with PBSCluster) cluster through dask-jobqueue (docs/ensembles.md):
jobqueue submits batch jobs that each start one Dask worker with one GPU, and the study runs on their scheduler.

    pip install "sphcore[cluster]"
    python examples/cluster/study_jobqueue.py [out_dir]

Adapt the queue, account and resources to your site. The study folder must be on a filesystem every node sees.
"""

from __future__ import annotations

import sys

from dask_jobqueue import SLURMCluster

from sphcore import run_study

if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "studies/dam-break-3d-oat"
    cluster = SLURMCluster(
        cores=8,  # the member's OpenMP threads for its set-up; one member at a time per worker (processes=1)
        processes=1,
        memory="32GB",
        walltime="04:00:00",
        job_extra_directives=["--gres=gpu:1"],  # SLURM sets CUDA_VISIBLE_DEVICES for the worker
        worker_extra_args=["--nthreads", "1", "--memory-limit", "0"],
    )
    cluster.scale(jobs=8)  # eight GPUs, one job each
    try:
        rows = run_study(
            "dam-break-3d",
            {"kernel": ["wendland", "cubic"], "h_over_dx": [1.5, 1.3, 2.0]},
            mode="oat",
            overrides={"dx": 0.005, "t_end": 2.0},
            backend="cuda",
            precision="float",
            out=out,
            scheduler=cluster.scheduler_address,
        )
    finally:
        cluster.close()
    print(f"{sum(r['status'] == 'ok' for r in rows)} of {len(rows)} members ok; {out}/study.md")
