"""Every shipped model still draws its style: fixed metric thresholds on one fixed sketch.

The thresholds sit a safe margin below what each model scored when it was shipped
(``src/sketchpatch/assets/checkpoints/README.md``), far above what an untrained or broken
model scores, so a damaged file, a changed network or a stitching regression fails here.
"""

from __future__ import annotations

import numpy as np
import pytest

from sketchpatch.app.methods import load_st_generator
from sketchpatch.assets import shipped_checkpoint, shipped_styles
from sketchpatch.data.procedural import STYLE_NAMES, apply_style, sample_sketches
from sketchpatch.evaluation.metrics import (
    content_preservation,
    ground_truth_similarity,
    seam_visibility,
)
from sketchpatch.inference.sketch import QuiltSettings, stylize_array
from sketchpatch.inference.translator import torch_translator
from sketchpatch.models.checkpoint import read_checkpoint

# style -> (min GT SSIM, max seam visibility, max spurious ink, min coverage) on the house
# (shipped with 0.700 / 0.758 / 0.910 / 0.785 GT SSIM; an untrained model scores about 0.06)
THRESHOLDS = {
    "hatched": (0.65, 1.8, 0.02, 0.97),
    "beads": (0.70, 1.8, 0.02, 0.97),
    "double": (0.87, 1.8, 0.02, 0.97),
    "barbed": (0.74, 1.8, 0.02, 0.97),
}
MAX_BYTES = 5 * 1024 * 1024


def test_every_built_in_style_has_a_shipped_model() -> None:
    assert shipped_styles() == sorted(STYLE_NAMES)
    for style in STYLE_NAMES:
        path = shipped_checkpoint(style)
        assert path is not None and path.stat().st_size <= MAX_BYTES
        meta = read_checkpoint(path)["sketchpatch"]
        assert meta["kind"] == "st" and meta["style"] == style


@pytest.mark.parametrize("style", sorted(THRESHOLDS))
def test_shipped_model_meets_its_thresholds(style: str) -> None:
    path = shipped_checkpoint(style)
    assert path is not None, f"no shipped model for {style}"
    generator, meta, seed = load_st_generator(path)
    translate = torch_translator(generator, "cpu")  # fp32: the same on every CPU
    sketch = sample_sketches()["house"]
    result = stylize_array(
        sketch, translate, QuiltSettings(), exemplar_width=meta["exemplar_stroke_width"]
    )
    truth = apply_style(sketch, style, 6.0, 0)
    ssim = ground_truth_similarity(result.styled, truth)["ssim"]
    g = result.grid
    seams = seam_visibility(result.styled, g.stride, g.overlap, g.origin)
    content = content_preservation(result.styled, sketch)
    min_ssim, max_seams, max_spurious, min_coverage = THRESHOLDS[style]
    assert np.isfinite(ssim) and ssim >= min_ssim, ssim
    assert seams <= max_seams, seams
    assert content["spurious"] <= max_spurious and content["coverage"] >= min_coverage, content


def test_stylizer_gates_each_patch_by_the_reach_around_the_plain_sketch() -> None:
    from scipy import ndimage

    from sketchpatch.api import Stylizer
    from sketchpatch.imaging.ink import ink_mask

    model = Stylizer.from_pretrained("hatched", backend="onnx")
    reach = model.gate_reach
    assert (
        reach
        == read_checkpoint(shipped_checkpoint("hatched"))["sketchpatch"]["generator"]["reach"]
    )
    house = sample_sketches(384, 6.0)["house"]
    raw = {"clean_paper": 0, "clean_detached": 0}
    gated = model.stylize_ink(house, model.settings(**raw)).styled
    far = ndimage.distance_transform_edt(~ink_mask(house)) > reach
    assert reach > 0 and not ink_mask(gated)[far].any()
    ungated = model.stylize_ink(house, model.settings(plain_gate=False, **raw)).styled
    # without it, ink the hybrid's styled strips let through lies beyond the reach (316 px)
    assert ink_mask(ungated)[far].sum() > 50
