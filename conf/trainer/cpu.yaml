_target_: lightning.Trainer
accelerator: cpu
devices: 1
precision: 32-true       # bf16-mixed: autocast to bf16 (fast on CPUs with AMX)
max_epochs: 200
max_steps: -1
log_every_n_steps: 10
enable_progress_bar: true
enable_model_summary: true
default_root_dir: ${paths.output_dir}
