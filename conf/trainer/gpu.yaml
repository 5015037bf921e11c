defaults:
  - cpu
accelerator: gpu
devices: 1
precision: auto          # auto: bf16-mixed on a GPU with bf16, else 32-true
