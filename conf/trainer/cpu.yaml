_target_: lightning.Trainer
accelerator: cpu
devices: 1
precision: auto          # auto: bf16-mixed where bf16 is native (AMX / AVX-512 BF16 CPU), else 32-true
max_epochs: 200
max_steps: -1
log_every_n_steps: 10
enable_progress_bar: true
enable_model_summary: true
default_root_dir: ${paths.output_dir}
