"""Minimum-error cuts through overlap strips, and the hybrid strip width."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from sketchpatch.quilting.grid import build_canvas, place_back
from sketchpatch.quilting.orders import make_traversal
from sketchpatch.quilting.quilt import quilt
from sketchpatch.quilting.seams import min_cut_keep_mask, min_cut_path, min_cut_paths
from test_quilting import ORDERS, identity, multi_component, nonlinear


def test_min_cut_path_follows_the_cheap_valley() -> None:
    rng = np.random.default_rng(0)
    cost = rng.uniform(1.0, 2.0, size=(40, 16))
    valley = np.clip(np.round(8 + 5 * np.sin(np.arange(40) / 6)), 0, 15).astype(int)
    cost[np.arange(40), valley] = 0.0  # a free path, moving at most 1 px per row
    assert np.all(np.abs(np.diff(valley)) <= 1)
    assert np.array_equal(min_cut_path(cost), valley)


def test_min_cut_path_moves_one_step_at_a_time_and_ties_go_to_the_middle() -> None:
    rng = np.random.default_rng(1)
    path = min_cut_path(rng.uniform(size=(64, 16)))
    assert path.min() >= 0 and path.max() <= 15 and np.abs(np.diff(path)).max() <= 1
    flat = min_cut_path(np.zeros((64, 16)))
    assert set(flat.tolist()) <= {7, 8}


def test_min_cut_paths_are_the_cheapest_paths_by_exhaustive_search() -> None:
    rng = np.random.default_rng(2)
    costs = rng.integers(0, 4, size=(5, 6, 4)).astype(float)  # 5 strips, 6 steps, 4 wide

    def cost_of(path: tuple[int, ...], c: np.ndarray) -> float:
        return float(sum(c[i, j] for i, j in enumerate(path)))

    paths = min_cut_paths(costs, bias=0.0)
    for c, path in zip(costs, paths, strict=True):
        legal = [
            q
            for q in itertools.product(range(4), repeat=6)
            if all(abs(a - b) <= 1 for a, b in itertools.pairwise(q))
        ]
        assert np.all(np.abs(np.diff(path)) <= 1)
        assert cost_of(tuple(path), c) == min(cost_of(q, c) for q in legal)
        assert np.array_equal(min_cut_path(c, bias=0.0), path)  # one strip = the batch row


def test_keep_mask_stays_in_finished_strips_and_cuts_where_outputs_agree() -> None:
    p, o = 64, 16
    canvas = np.zeros((1, p, p), np.float32)
    new = np.zeros((1, p, p), np.float32)
    # they disagree in the left strip's outer 10 columns only: the cut goes inside that
    new[:, :, :10] = 1.0
    keep = min_cut_keep_mask(canvas, new, ["left"], o)
    assert not keep[:, o:].any()  # never beyond the strip
    assert keep[:, :10].all()  # the disagreeing part keeps the canvas
    keep2 = min_cut_keep_mask(canvas, new, ["left", "top"], o)
    assert not keep2[o:, o:].any() and keep2[:, :10].all() and keep2.sum() > keep.sum()
    for side, region in {
        "right": np.s_[:, p - o :],
        "bottom": np.s_[p - o :, :],
        "top": np.s_[:o, :],
    }.items():
        m = min_cut_keep_mask(canvas, new, [side], o)
        outside = np.ones((p, p), bool)
        outside[region] = False
        assert not m[outside].any() and m.any(), side


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize(
    "kwargs", [{"seam": "mincut"}, {"strip": 12}, {"seam": "mincut", "strip": 8}]
)
def test_identity_and_wavefront_exactness_hold_for_new_stitching(order, kwargs) -> None:
    sketch = multi_component()
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal(order, canvas, grid, seed=3)
    styled, _ = quilt(canvas, grid, traversal, identity, margins=True, **kwargs)
    assert np.abs(place_back(styled, grid) - sketch).max() == 0.0
    seq, _ = quilt(canvas, grid, traversal, nonlinear, wavefront=False, margins=True, **kwargs)
    wave, _ = quilt(canvas, grid, traversal, nonlinear, wavefront=True, margins=True, **kwargs)
    assert np.abs(seq - wave).max() == 0.0
    straight, _ = quilt(canvas, grid, traversal, nonlinear, margins=True)
    assert np.abs(straight - seq).max() > 0  # the option changes something


def test_bad_seam_and_strip_are_refused() -> None:
    canvas, grid = build_canvas(multi_component())
    traversal = make_traversal("bfs", canvas, grid, seed=0)
    with pytest.raises(ValueError, match="seam"):
        quilt(canvas, grid, traversal, identity, seam="curvy")
    with pytest.raises(ValueError, match="strip"):
        quilt(canvas, grid, traversal, identity, strip=grid.overlap + 1)
