# Sweeps on a SLURM cluster through Hydra's submitit launcher (extra `cluster`): one job per
# sweep point, submitted as one job array; with trainer=slurm every job is a DDP run with one
# task per GPU. Site settings come from the environment or the command line, e.g.
#   SKETCHPATCH_SLURM_PARTITION=gpu python -m sketchpatch.train -m hydra/launcher=slurm \
#     trainer=slurm experiment=paper style=hatched,beads,double,barbed
#   ... hydra.launcher.gpus_per_node=4 hydra.launcher.nodes=2 hydra.launcher.timeout_min=720
# All other keys: hydra_plugins.hydra_submitit_launcher.config.SlurmQueueConf.
defaults:
  - submitit_slurm
  - _self_

partition: ${oc.env:SKETCHPATCH_SLURM_PARTITION,null}
account: ${oc.env:SKETCHPATCH_SLURM_ACCOUNT,null}
qos: ${oc.env:SKETCHPATCH_SLURM_QOS,null}
nodes: 1
gpus_per_node: 1
tasks_per_node: ${.gpus_per_node}   # one Lightning rank per GPU
cpus_per_task: 8                     # data loader workers of one rank (data.num_workers=auto)
mem_gb: 64
timeout_min: 1440                    # 24 h, a placeholder: set it to your run's length
array_parallelism: 16                # jobs of one sweep running at once
# commands run in the batch script before srun, e.g. ["module load cuda", "source .venv/bin/activate"]
setup: null
