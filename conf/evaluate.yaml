# python -m sketchpatch.evaluate run=RUN_DIR [exemplar=IMAGE] [inputs=DIR] [truth=DIR]
# Scores a stylization run folder (manifest.json + <stem>.png outputs, as written by
# sketchpatch.stylize) and writes metrics.json, metrics.md and contact_sheet.png into it.
defaults:
  - _self_
  # log to the console only: no log file, no .hydra folder (see hydra: below)
  - override hydra/job_logging: stdout

task: evaluate
# the run folder (required)
run: ???
# styled exemplar image for the style distance; null: the manifest's "exemplar"
exemplar: null
# folder of the plain inputs, matched by file name or stem; null: the manifest's paths
inputs: null
# folder of styled ground truths, matched by file name or stem; null: the manifest's paths
truth: null

metrics:
  # sliced Wasserstein distance of local ink patches (evaluation.metrics.style_distance)
  style:
    patch: 8
    n_patches: 4000
    n_projections: 64
    seed: 0
    scales: [1]
    min_ink: 0.05
  # Gaussian std (px) of the phase-tolerant L1 to the ground truth
  blur_sigma: 2.0
  # seam offset from a patch edge; null: half the overlap (reference stitching keeps 8 of
  # 16 px); 0 for patches pasted whole over earlier ones
  seam_cut: null

outputs:
  json: metrics.json
  markdown: metrics.md
  contact_sheet: contact_sheet.png
  # contact sheet cell size and label font size, px
  cell: 256
  font_size: 14

hydra:
  callbacks:             # config and path checks before the run folder is made (cli.py)
    preflight:
      _target_: sketchpatch.app.cli.Preflight
  output_subdir: null
  run:
    dir: .
  job:
    chdir: false
