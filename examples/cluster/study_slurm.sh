#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# A sphcore study across the GPUs of several SLURM nodes on Dask distributed (docs/ensembles.md):
# one scheduler, one Dask worker per GPU (srun's --gpus-per-task=1 sets each worker's CUDA_VISIBLE_DEVICES),
# then `sphcore study --scheduler`. The study folder must be on a filesystem every node sees.
#   sbatch examples/cluster/study_slurm.sh
#SBATCH --job-name=sphcore-study
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=4
#SBATCH --gpus-per-node=4
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
set -euo pipefail
STUDY=${STUDY:-$PWD/studies/dam-break-3d-ladder}
SCHED=$STUDY.scheduler.json
mkdir -p "$(dirname "$STUDY")"
rm -f "$SCHED"
dask scheduler --scheduler-file "$SCHED" --port 0 --dashboard-address :8787 &
while [ ! -f "$SCHED" ]; do sleep 1; done
# one member at a time per worker (--nthreads 1); the member's own memory is in its own process (no limit here)
srun --ntasks="$SLURM_NTASKS" --gpus-per-task=1 --cpus-per-task="$SLURM_CPUS_PER_TASK" \
  env OMP_NUM_THREADS="$SLURM_CPUS_PER_TASK" \
  dask worker --scheduler-file "$SCHED" --nworkers 1 --nthreads 1 --memory-limit 0 &
sleep 20
# --resume picks up a study an earlier job left unfinished (members killed at the time limit keep a checkpoint)
if [ -f "$STUDY/study.json" ]; then
  sphcore study --resume "$STUDY" --scheduler "$SCHED"
else
  sphcore study dam-break-3d --grid dx=0.01,0.007,0.005,0.004 --set t_end=2 --backend cuda --precision float \
    --scheduler "$SCHED" --out "$STUDY"
fi
