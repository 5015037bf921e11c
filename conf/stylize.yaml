# python -m sketchpatch.stylize ckpt=PATH input=FILE_OR_DIR output=DIR [order=bfs|raster|bfs_mst|ink_first|stroke_first]
#   [method=st|pbcg|pix2pix|fscg|image_analogies|gpdm|nst]   (conf/method/: the paper's baselines)
defaults:
  # the stylization settings below (grid, paste_keep, seam, margins, clean_*, stroke, crop,
  # batch, wavefront, gif, max_pixels) with the defaults of the code (QuiltSettings), stored
  # by sketchpatch/app/configs.py; `--cfg job` or `--help` shows their values
  - stylize_defaults
  - order: bfs
  # style=<hatched|beads|double|barbed>: with no ckpt=, ST uses the model shipped for it
  - style: null
  - _self_
  - method: st

task: stylize
ckpt: ???              # the method's checkpoint (ST: last.ckpt of a training run)
input: ???             # a sketch file (PNG, JPEG, BMP, TIFF, WebP, SVG) or a folder of them
output: stylized       # output folder (never the input files); <stem>.png per sketch, two
                       # inputs of one stem (x.png, x.jpg) are refused, never renamed
exemplar: null         # optional styled exemplar image, recorded for the evaluation step
device: auto           # auto | cpu | gpu
precision: auto        # auto: bf16 where native (AMX / AVX-512 BF16 CPU, bf16 GPU), else 32;
                       # on ONNX Runtime int8 where the CPU has int8 dot products (VNNI / AMX)
                       # | bf16 | 32 | int8 (ST on ONNX Runtime, the model quantized once)
compile: false         # torch.compile the generator (frozen weights): ~2x faster bf16 on
                       # CPU at the paper's size after 30-50 s of one-off graph building per
                       # process (kernels cached on disk); pays off from a few hundred patches
backend: ${oc.env:SKETCHPATCH_BACKEND,auto}  # auto | onnx | aot | eager | compile. onnx:
                       # ONNX Runtime, float32 or int8, CPU, no torch imported (the ONNX file exported
                       # once per checkpoint, cached like aot's; shipped models have theirs).
                       # auto: onnx on a CPU with onnxruntime when fp32, or when bf16 is native
                       # and the run is small enough that the saved torch import (~1.25 s)
                       # beats bf16's faster patches (inference/backend_choice.py); else aot
                       # for generators of 2 M parameters or more (the paper's size),
                       # else eager (no gain at the shipped size). aot: the generator
                       # compiled ahead of time once per checkpoint and machine (~1 min at the
                       # paper's size, cached beside the checkpoint or in ~/.cache/sketchpatch),
                       # then loaded in < 1 s; 2-3x faster bf16 on an AMX CPU; eager where no
                       # C++ compiler is found. compile: true overrides it
# batch                 most patches per forward pass (wavefront batches are split)
# wavefront             exact wavefront batching (false: one patch per forward pass)
# grid.overlap          paper Sec. 3.3: overlap o = 16 (stride 48), 1..32 (at most half the
#                       patch); the limits of every option: sketchpatch/inference/limits.py
#                       (the API's and the web demo's too)
# grid.pad              reference: 40 px of paper around the ink box, 0..1024
# grid.strip            px of a finished neighbour given to the hybrid, 1..overlap (null:
#                       the overlap)
# grid.strip_notch      px: a plain stroke ending this close inside a strip's inner edge
#                       stays plain in the hybrid, so strokes along a patch row keep the
#                       decoration they spill past it (0: whole strips, the paper;
#                       experiments/quality/lost_lines)
# grid.strip_along      px: a plain stroke crossing a strip's inner edge along this many px
#                       in a row (it runs along the patch row, mostly under the strip)
#                       stays plain in the hybrid too, so the later patch sees all of it
#                       (default auto: 4/3 of the training stroke width, 8 px at 6 px;
#                       0: off; experiments/quality/validation/along_*)
# grid.defer            true: a patch leaves the band a later neighbour overwrites anyway
#                       unwritten, so that neighbour's hybrid shows it plain
# grid.context          px of canvas around each window the network also sees, its output
#                       there dropped (default 8: fewer fragments and knots; 0: none;
#                       experiments/quality/validation/context_*)
# grid.plain_gate       true: each translated patch keeps ink only within the model's reach
#                       gate (a disc) of the plain sketch, not of the hybrid's styled strips
#                       (experiments/quality/validation/plain_gate_*)
# paste_keep            reference 0.5: half of a finished neighbour's strip keeps its pixels
# seam                  mincut (minimum-error cut per strip: no knots) | straight (cut at
#                       paste_keep, the reference)
# margins               true: complete empty patches that ornaments spilled into (off by
#                       default: only stray ink on the validation split,
#                       experiments/quality/fragments)
# clean_paper           ink fainter than this where the sketch is paper becomes paper (0: off)
# clean_detached        ink wholly farther than this (px) from every stroke is cleared: stray
#                       fragments; auto = max(12, 2 x training stroke width); 0: off
# stroke.adjust         auto (scale when the width ratio is outside [0.67, 1.5], morphology
#                       inside) | scale (resample, stylize, resample back) | morphology |
#                       N in -10..10 (N > 0 dilates, N < 0 erodes, binary morphology)
# stroke.output         input (the output at the input's size) | training (where the sketch
#                       was resampled, the output stays at the training stroke width: a thin
#                       sketch keeps the style's decoration at its learned size)
# seed_orientation      paste an exemplar sub-patch into each root's empty area (Sec. 5)
# crop.enabled, .margin false: the input's own canvas, pixel aligned; true: cropped to the
#                       ink with this margin (px)
# gif                   <stem>.gif: the canvas after each wavefront
# max_pixels            the largest width x height of an input image
order_png: false       # <stem>_order.png: traversal order, blue (first) to red (last)
svg: false             # <stem>.svg beside <stem>.png: the result traced to vectors (extra
                       # svg-out); rendered back it matches the PNG (inference/svg.py)
truth: false           # built-in procedural styles: also write <stem>_truth.png
progress: true

hydra:
  callbacks:             # config and path checks before the run folder is made (cli.py)
    preflight:
      _target_: sketchpatch.app.cli.Preflight
  run:
    dir: ${output}
  help:
    app_name: sketchpatch.stylize
    # only the groups stylization reads (Hydra's default lists every group of conf/, the
    # training ones too); tests/test_layout.py checks the lists against conf/
    template: |
      ${hydra.help.header}
      == Configuration groups ==
      Compose your configuration from those groups (group=option)

      method: fscg, gpdm, image_analogies, nst, pbcg, pix2pix, st
      order: bfs, bfs_mst, ink_first, raster, stroke_first

      == Config ==
      Override anything in the config (foo.bar=value)

      $CONFIG

      == Outputs ==
      <stem>.png per sketch in output=DIR (gif, order_png, truth, svg: also <stem>.gif,
      <stem>_order.png, <stem>_truth.png, <stem>.svg) and manifest.json. Names are never
      made unique: inputs that would write one name twice (x.png and x.jpg) are refused
      before any work, in one error line naming both (exit 2). Exit codes: 0 all written,
      1 some sketches failed (one error line and one manifest entry each, the others
      written), 2 nothing could start, 130 / 143 stopped by SIGINT / SIGTERM (manifest.json
      lists what finished).

      ${hydra.help.footer}
  output_subdir: .hydra
  job_logging:
    handlers:
      console:
        stream: ext://sys.stderr  # the log on stderr: stdout lists the written files only
  job:
    chdir: false
