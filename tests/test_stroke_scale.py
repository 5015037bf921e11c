"""stroke.adjust=scale / auto: resample the sketch to the training stroke width and back."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import draw_strokes
from sketchpatch.imaging.strokes import (
    SCALE_ABOVE,
    SCALE_BELOW,
    estimate_stroke_width,
    match_mode,
    resample,
    resize_to,
)
from sketchpatch.inference.sketch import QuiltSettings, stroke_match, stylize_array


def identity(batch: np.ndarray) -> np.ndarray:
    return batch.copy()


@pytest.mark.parametrize("scale", [0.5, 2.5, 3.3])
def test_resampling_round_trip_preserves_the_sketch(scale):
    sketch = draw_strokes(size=200, width=7, seed=1)
    big = resample(sketch, scale)
    assert big.shape == (1, round(200 * scale), round(200 * scale)) and big.dtype == np.float32
    assert big.min() >= 0.0 and big.max() <= 1.0
    back = resize_to(big, sketch.shape[-2:])
    assert back.shape == sketch.shape
    # upsampling then back is near exact; halving loses the antialiased edge only
    tol = 0.15 if scale > 1 else 0.3
    assert np.abs(back - sketch).mean() < 0.02 and np.abs(back - sketch).max() <= 1.0
    assert np.mean(np.abs((back > 0.5).astype(float) - (sketch > 0.5))) < tol * 0.1
    if scale > 1:  # the stroke width follows the factor
        ratio = estimate_stroke_width(big) / estimate_stroke_width(sketch)
        assert abs(ratio / scale - 1) < 0.15


def test_auto_picks_scale_outside_the_ratio_band():
    assert match_mode("auto", 10.0, 10.0 * SCALE_ABOVE * 1.1) == "scale"
    assert match_mode("auto", 10.0, 10.0 * SCALE_BELOW * 0.9) == "scale"
    assert match_mode("auto", 10.0, 12.0) == "morphology"
    assert match_mode("morphology", 7.0, 40.0) == "morphology"
    sketch = draw_strokes(size=160, width=5, seed=2)
    n, scale, widths = stroke_match(sketch, "auto", 25.0)
    assert n == 0 and scale == pytest.approx(25.0 / widths["sketch"])
    n, scale, _ = stroke_match(sketch, "auto", widths["sketch"] + 2.0)
    assert scale == 1.0 and n == 1
    assert stroke_match(sketch, 3, 25.0)[:2] == (3, 1.0)


@pytest.mark.parametrize("crop", [False, True])
def test_scaled_stylization_with_identity_returns_the_asked_size(crop):
    sketch = draw_strokes(size=150, width=5, seed=3)
    settings = QuiltSettings(stroke_adjust="scale", crop=crop, clean_detached=0)
    result = stylize_array(sketch, identity, settings, exemplar_width=12.0)
    assert result.stroke_scale == pytest.approx(12.0 / result.widths["sketch"])
    assert result.canvas is not None and result.canvas.shape[-1] > sketch.shape[-1]
    if crop:
        plain = stylize_array(sketch, identity, QuiltSettings(crop=True), exemplar_width=12.0)
        assert np.abs(np.subtract(result.styled.shape, plain.styled.shape)).max() <= 6  # edges
    else:
        assert result.styled.shape == sketch.shape
        assert np.abs(result.styled - sketch).mean() < 0.02


def test_scale_leaves_matching_sketches_and_empty_ones_alone():
    sketch = draw_strokes(size=120, width=5, seed=4)
    width = estimate_stroke_width(sketch)
    result = stylize_array(
        sketch, identity, QuiltSettings(stroke_adjust="scale"), exemplar_width=width
    )
    assert result.stroke_scale == 1.0 and np.abs(result.styled - sketch).max() == 0.0
    empty = np.zeros((1, 80, 80), np.float32)
    out = stylize_array(empty, identity, QuiltSettings(stroke_adjust="scale"), exemplar_width=20.0)
    assert out.empty and out.styled.shape == empty.shape


def test_training_scale_output_is_kept_and_read_back_at_that_scale(tmp_path):
    from sketchpatch.data.io import write_ink
    from sketchpatch.evaluation.report import load_run
    from sketchpatch.inference.writer import StylizedWriter

    sketch = draw_strokes(size=150, width=5, seed=3)
    settings = QuiltSettings(stroke_adjust="scale", stroke_output="training", clean_detached=0)
    result = stylize_array(sketch, identity, settings, exemplar_width=12.0)
    assert result.output_scale == result.stroke_scale > 1.5
    assert result.styled is result.styled_at_scale
    assert result.styled.shape[-1] == round(150 * result.stroke_scale)
    asked = stylize_array(
        sketch,
        identity,
        QuiltSettings(stroke_adjust="scale", clean_detached=0),
        exemplar_width=12.0,
    )
    assert asked.output_scale == 1.0 and asked.styled.shape == sketch.shape
    # written and read back: the evaluator enlarges the input to the output, not the reverse
    write_ink(tmp_path / "in.png", sketch)
    item = {"stem": "s", "path": str(tmp_path / "in.png"), "ink": sketch}
    writer = StylizedWriter(tmp_path / "run")
    writer.write_batch([item], [{"result": result, "cropped": False}])
    writer.finish()
    run = load_run(tmp_path / "run")
    (loaded,) = run.items
    assert loaded.output.shape == result.styled.shape
    assert loaded.sketch.shape == result.styled.shape
    assert np.abs(loaded.output - loaded.sketch).mean() < 0.02  # identity: aligned
    with pytest.raises(ValueError, match="stroke_output"):
        QuiltSettings(stroke_output="asked")
