defaults:
  # max_pixels: refuse larger images (decompression bombs); the code's default
  # (sketchpatch.data.io.DEFAULT_MAX_PIXELS), stored by sketchpatch/app/configs.py
  - /data_defaults@_here_
  - _self_

channels: 1              # 3 keeps colour end to end (natural media, paper Fig. 12)
mining:                  # paper Sec. 3.1 / the reference implementation's mining
  patch_size: 64
  stride: 8              # p = 8
  rotation_step: 8.0     # d = 8 degrees
  ink_min: 0.1
  ink_max: 0.9
  pad: null              # null = patch_size / 2
  max_patches: 0         # 0 = keep all
  seed: ${seed}
hybrid:
  rule: reference        # reference | paper | none (no hybrids: patch pix2pix)
  delta: 8               # paper rule: extents in [0, p/2 - delta]
  flip: true
  spill: 0.0             # share of bordered hybrids with the edge where decoration spills
                         # past it (data/hybrid.py spill_extents; experiments/quality/lost_lines)
  context: 0             # px of ring mined around each 64 px window, styled beside styled
                         # borders; losses on the window only (grid.context at inference)
batch_size: 64
num_workers: auto
