# Distributed data parallel across GPUs and nodes (gloo on CPU, nccl on GPU).
defaults:
  - cpu
accelerator: auto
devices: auto
num_nodes: 1
strategy: ddp_find_unused_parameters_true   # G and D are updated by separate backward passes
