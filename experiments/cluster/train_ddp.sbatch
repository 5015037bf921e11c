#!/bin/bash
# One training run as DDP over SLURM: one task per GPU, one Lightning rank per task.
#   sbatch experiments/cluster/train_ddp.sbatch experiment=paper style=beads
#   sbatch --nodes=2 --ntasks-per-node=4 --gpus-per-node=4 experiments/cluster/train_ddp.sbatch ...
# trainer=slurm reads devices = $SLURM_NTASKS_PER_NODE and num_nodes = $SLURM_NNODES, so keep
# --ntasks-per-node equal to the GPUs per node. Arguments are Hydra overrides. Site settings
# (partition, account) go on the sbatch command line or in #SBATCH lines below.
#SBATCH --job-name=sketchpatch
#SBATCH --nodes=1
#SBATCH --ntasks-per-node=4
#SBATCH --gpus-per-node=4
#SBATCH --cpus-per-task=8
#SBATCH --mem=64G
#SBATCH --time=24:00:00
#SBATCH --output=slurm-%j.out
set -euo pipefail

# the environment with sketchpatch installed, e.g. `module load cuda; source .venv/bin/activate`
PYTHON=${PYTHON:-python}
# every rank must write into one run folder: fix it instead of Hydra's per-second default;
# the cache (mined patches, pairing stages) should sit on a file system all nodes share
srun "$PYTHON" -m sketchpatch.train trainer=slurm \
  "hydra.run.dir=outputs/train/slurm-${SLURM_JOB_ID}" \
  "paths.cache_dir=${SKETCHPATCH_CACHE:-$HOME/.cache/sketchpatch}" \
  "$@"
