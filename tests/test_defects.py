"""Self-checks of the defect measures: each defect injected into ground truths is flagged,
the clean truths pass (and, where it matters, the older measure misses it)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from sketchpatch.data.procedural import apply_style, sample_sketches
from sketchpatch.evaluation.defects import (
    _core,
    _distance_to,
    element_agreement,
    fragment_mask,
    fragments,
    ink_recall,
    joint_continuity,
    joint_points,
    periodic_error,
    score_defects,
    score_truth_free,
    small_pieces,
)
from sketchpatch.evaluation.metrics import content_preservation
from sketchpatch.evaluation.seams import STRIDE, profile_peak, seam_profile

W = 6.0  # stroke width of the bundled samples


@pytest.fixture(scope="module")
def sketches() -> dict[str, np.ndarray]:
    return {k: v for k, v in sample_sketches().items() if k in ("house", "flower", "cat")}


@pytest.fixture(scope="module")
def truths(sketches) -> dict[tuple[str, str], np.ndarray]:
    return {
        (name, style): apply_style(sk, style, stroke_width=W)
        for name, sk in sketches.items()
        for style in ("double", "beads", "barbed", "hatched")
    }


def test_clean_truths_pass_every_measure(sketches, truths):
    for (name, _), truth in truths.items():
        scores = score_defects(truth, truth, sketches[name])
        assert scores["recall_1px"] == scores["precision_2px"] == 1.0
        assert scores["fragments"] == 0 and scores["joints_broken"] == 0
        assert scores["element_error"] == 0 and scores["joint_recall"] == 1.0
        assert scores["knot_error"] == 0.0


def _shift_bands(image: np.ndarray, starts: np.ndarray, width: int, jog: int) -> np.ndarray:
    """Move the ink of the columns (and rows) ``[s, s + width)`` by ``jog`` px across them:
    a 2 px jog of every stroke that crosses those bands."""
    out = image.copy()
    for s in starts:
        out[0, :, s : s + width] = np.roll(image[0, :, s : s + width], jog, axis=0)
        out[0, s : s + width, :] = np.roll(out[0, s : s + width, :], jog, axis=1)
    return out


@pytest.mark.parametrize("style", ["double", "barbed"])
def test_periodic_jogs_are_flagged_at_any_phase_and_random_ones_are_not(truths, style):
    truth = truths[("house", style)]
    size = truth.shape[-1]
    rng = np.random.default_rng(0)
    for phase in (5, 30):  # any place of the patch, not only the reference cut
        starts = np.arange(phase, size - 4, STRIDE)
        knotted = _shift_bands(truth, starts, 4, 2)
        scattered = _shift_bands(truth, np.sort(rng.choice(size - 4, starts.size, False)), 4, 2)
        periodic = periodic_error(knotted, truth)
        random = periodic_error(scattered, truth)
        assert periodic["peak"] > 3.0, periodic["peak"]
        assert periodic["phase"] in range(phase - 1, phase + 5)
        assert random["peak"] < 0.6 * periodic["peak"], (random["peak"], periodic["peak"])
        # the truth-free profile of oriented steps sees the same jogs (no truth needed)
        jogged = profile_peak(seam_profile(knotted))
        assert jogged > profile_peak(seam_profile(truth)) + 0.5
        assert jogged > profile_peak(seam_profile(scattered))


def _upper_line_removed(truth: np.ndarray, sketch: np.ndarray) -> np.ndarray:
    """The truth without the ink above the middle of the sketch's longest horizontal stroke
    (the lost upper line of a horizontal double stroke)."""
    rows = (sketch[0] > 0.5).sum(axis=1)
    y = int(np.argmax(rows))
    xs = np.nonzero(sketch[0, y] > 0.5)[0]
    x0, x1 = np.percentile(xs, [20, 80]).astype(int)
    out = truth.copy()
    out[0, y - int(2.5 * W) : y - int(W // 2), x0:x1] = 0.0
    return out


@pytest.mark.parametrize("style", ["double", "hatched"])
def test_a_lost_line_lowers_recall_not_precision(sketches, truths, style):
    truth = truths[("house", style)]
    lost = _upper_line_removed(truth, sketches["house"])
    scores = ink_recall(lost, truth, reach=2.0)
    assert scores["recall"] < 0.97 and scores["precision"] == 1.0
    # the older coverage measure (sketch skeleton within 1.5 stroke widths) does not see it
    assert content_preservation(lost, sketches["house"])["coverage"] > 0.99
    # a line shifted by one pixel is not lost
    assert ink_recall(np.roll(truth, 1, axis=-1), truth, reach=2.0)["recall"] == 1.0


def _specks(truth: np.ndarray, count: int, side: int, near: tuple[float, float], seed: int):
    """``count`` squares of ``side`` px whose centres lie ``near`` px from the truth's ink."""
    dist = _distance_to(truth[0] > 0.5)
    rng = np.random.default_rng(seed)
    ys, xs = np.nonzero((dist >= near[0]) & (dist <= near[1]))
    out, placed = truth.copy(), []
    for i in rng.permutation(ys.size):
        y, x = ys[i], xs[i]
        if all(abs(y - py) + abs(x - px) > 4 * side for py, px in placed):
            out[0, y - side // 2 : y - side // 2 + side, x - side // 2 : x - side // 2 + side] = 1
            placed.append((y, x))
        if len(placed) == count:
            break
    return out


@pytest.mark.parametrize("style", ["beads", "double"])
def test_fragments_near_the_strokes_are_counted(sketches, truths, style):
    truth = truths[("flower", style)]
    dirty = _specks(truth, 6, 3, (5.0, 7.0), seed=1)
    scores = fragments(dirty, truth, W)
    assert scores["count"] == 6 and scores["largest"] == 9
    assert scores["largest_w2"] == pytest.approx(9 / W**2)
    # within four stroke widths of the sketch: the older spurious-ink measure misses them
    assert content_preservation(dirty, sketches["flower"])["spurious"] == 0.0
    assert ink_recall(dirty, truth)["precision"] < 1.0
    pieces = small_pieces(dirty, W)["count"] - small_pieces(truth, W)["count"]
    assert pieces == 6
    # the mask holds exactly the injected specks' pixels: 6 pieces of 9 px
    mask = fragment_mask(dirty, truth)
    assert mask.sum() == 6 * 9 and not (mask & (truth[0] > 0.5)).any()
    assert not fragment_mask(truth, truth).any()


def test_merged_and_missing_beads_change_the_element_count(sketches, truths):
    sketch, truth = sketches["house"], truths[("house", "beads")]
    merged = truth.copy()  # the beads of the left half run together into one tube
    tube = _core(sketch, W, 1.1)
    tube[:, truth.shape[-1] // 2 :] = False
    merged[0][tube] = 1.0
    assert element_agreement(merged, truth, sketch)["count_ratio"] < 0.9
    off = (truth[0] > 0.5) & ~_core(sketch, W, 0.75)
    caps, n = ndimage.label(off, structure=np.ones((3, 3)))
    missing = truth.copy()
    missing[0][np.isin(caps, np.arange(1, n + 1, 4))] = 0.0  # a quarter of the caps gone
    agreement = element_agreement(missing, truth, sketch)
    assert agreement["count_error"] > 0.15 and agreement["count_ratio"] < 1.0
    assert element_agreement(truth, truth, sketch)["count_error"] == 0.0


def test_a_broken_double_line_raises_the_element_count(sketches, truths):
    sketch, truth = sketches["cat"], truths[("cat", "double")]
    broken = truth.copy()
    for x in range(40, truth.shape[-1] - 40, 40):  # cut every line crossing these columns
        broken[0, :, x : x + 3] = 0.0
    assert element_agreement(broken, truth, sketch)["count_ratio"] > 1.2


def test_joint_points_are_ends_junctions_and_corners(sketches):
    points = joint_points(sketches["house"], W)
    windows = _distance_to(points) <= 2.5 * W
    groups = ndimage.label(windows, structure=np.ones((3, 3)))[1]
    assert 12 <= groups <= 25  # house: roof apex, wall corners, ground ends, windows, door, ...
    # a straight line's ends are joints; its middle is not
    line = np.zeros((1, 64, 160), np.float32)
    line[0, 29:35, 20:140] = 1.0
    mask = joint_points(line, W)
    xs = np.nonzero(mask)[1]
    assert xs.size and ((xs < 30) | (xs > 130)).all()


@pytest.mark.parametrize("style", ["double", "beads", "barbed"])
def test_breaks_at_joints_are_flagged(sketches, truths, style):
    sketch, truth = sketches["house"], truths[("house", style)]
    points = joint_points(sketch, W)
    clusters, n = ndimage.label(ndimage.binary_dilation(points, iterations=int(W)))
    centres = ndimage.center_of_mass(points, clusters, range(1, n + 1))
    rng = np.random.default_rng(2)
    broken = truth.copy()
    chosen = [np.round(centres[k]).astype(int) for k in rng.permutation(n)[:3]]
    yy, xx = np.indices(truth.shape[1:])
    for y, x in chosen:
        broken[0][(yy - y) ** 2 + (xx - x) ** 2 <= (2.5 * W) ** 2] = 0.0
    joints = joint_continuity(broken, truth, sketch)
    assert joints["broken"] >= 3 and joints["worst"] < 0.8
    assert joints["recall"] < ink_recall(broken, truth)["recall"]


def test_truth_free_measures_flag_specks_that_the_spurious_measure_misses(sketches, truths):
    for (name, _), truth in truths.items():  # every built-in truth: nothing detached
        assert score_truth_free(truth, sketches[name], W)["detached"] == 0
    sketch = sketches["flower"]
    assert score_truth_free(sketch, sketch, W)["small_pieces"] == 0
    far = _distance_to(sketch[0] > 0.5)
    dirty = sketch.copy()  # three 3x3 specks 2-3 stroke widths off the strokes
    ys, xs = np.nonzero((far > 2 * W) & (far < 3 * W))
    picks = np.random.default_rng(0).choice(len(ys), 200, replace=False)
    placed: list[tuple[int, int]] = []
    for i in picks:
        y, x = int(ys[i]), int(xs[i])
        if all(abs(y - a) > 8 or abs(x - b) > 8 for a, b in placed):
            dirty[0, y - 1 : y + 2, x - 1 : x + 2] = 1.0
            placed.append((y, x))
        if len(placed) == 3:
            break
    scores = score_truth_free(dirty, sketch, W)
    assert scores["detached"] == 3 and scores["small_pieces"] == 3
    assert scores["detached_largest_w2"] == pytest.approx(9 / W**2)
    assert content_preservation(dirty, sketch)["spurious"] == 0.0
