periodic_checkpoint:
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.output_dir}/checkpoints
  filename: "epoch{epoch:03d}"
  auto_insert_metric_name: false
  save_top_k: -1
  every_n_epochs: 10
  save_last: false
last_checkpoint:         # last.ckpt after every epoch, at the end, and on interruption
  _target_: sketchpatch.training.callbacks.LastCheckpoint
  dirpath: ${paths.output_dir}/checkpoints
  every_n_steps: 1000    # also every 1000 optimiser steps (a killed run loses at most that)
