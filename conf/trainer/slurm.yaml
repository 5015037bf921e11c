# DDP on a SLURM allocation: one process per SLURM task, one task per GPU. Lightning detects
# SLURMEnvironment when srun (or the submitit launcher, which uses srun) starts the tasks and
# takes every rank from SLURM: global rank = SLURM_PROCID, local rank = SLURM_LOCALID, node
# rank = SLURM_NODEID, world size = SLURM_NTASKS. devices and num_nodes follow the allocation
# (--ntasks-per-node = GPUs per node, --nodes), so Lightning's check that they match passes;
# outside SLURM both are 1. data.batch_size is per GPU: the effective batch is it x ranks.
defaults:
  - ddp
accelerator: gpu
devices: ${oc.decode:${oc.env:SLURM_NTASKS_PER_NODE,1}}
num_nodes: ${oc.decode:${oc.env:SLURM_NNODES,1}}
