#!/bin/bash
# The paper's recipe (experiment=paper, full loss) for the four built-in styles: one SLURM job
# per style, submitted as one job array by Hydra's submitit launcher (extra `cluster`); each
# job is DDP on one node with GPUS GPUs, one task per GPU.
#   SKETCHPATCH_SLURM_PARTITION=gpu GPUS=4 bash experiments/cluster/paper_styles.sh [overrides]
# The per-GPU batch is 64 / GPUS, so the global batch stays the paper's 64. The command waits
# until every job has finished (run it in tmux / screen on the login node); outputs go to
# multirun/train/<date>/<time>/<n>_style=<name>/, which must be on a shared file system.
set -euo pipefail
GPUS=${GPUS:-1}
exec "${PYTHON:-python}" -m sketchpatch.train -m \
  "hydra/launcher=${LAUNCHER:-slurm}" trainer=slurm experiment=paper loss=full \
  style=hatched,beads,double,barbed \
  "hydra.launcher.gpus_per_node=${GPUS}" \
  "data.batch_size=$((64 / GPUS))" \
  "$@"
