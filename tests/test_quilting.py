"""Quilting: canvas, overlap graph, traversal orders, hybrid stitching, wavefronts, pictures."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from scipy.ndimage import distance_transform_edt as ndimage_distance
from scipy.ndimage import gaussian_filter, maximum_filter
from scipy.sparse.csgraph import connected_components
from skimage.draw import circle_perimeter_aa, line_aa

from sketchpatch.imaging.ink import INK_THRESHOLD, ink_mask
from sketchpatch.quilting import (
    ORDERS,
    PatchGrid,
    Traversal,
    build_canvas,
    make_traversal,
    order_image,
    overlap_graph,
    patch_ink,
    place_back,
    quilt,
    save_gif,
    wavefront_levels,
)
from sketchpatch.quilting.graph import (
    component_labels,
    components,
    fringe_ink,
    ink_table,
    node,
    strip_area,
)
from sketchpatch.quilting.grid import SIDES
from sketchpatch.quilting.orders import FRINGE
from sketchpatch.quilting.quilt import near_ink

# ---------------------------------------------------------------- synthetic sketches


def _stroke(img: np.ndarray, r0: int, c0: int, r1: int, c1: int, width: int = 2) -> None:
    """Draw an anti-aliased line of about ``width`` px into an ``(H, W)`` ink image."""
    for d in range(width):
        rr, cc, val = line_aa(r0 + d, c0, r1 + d, c1)
        ok = (rr >= 0) & (rr < img.shape[0]) & (cc >= 0) & (cc < img.shape[1])
        np.maximum.at(img, (rr[ok], cc[ok]), val[ok])


def _ring(img: np.ndarray, r: int, c: int, radius: int) -> None:
    rr, cc, val = circle_perimeter_aa(r, c, radius, shape=img.shape)
    np.maximum.at(img, (rr, cc), val)


def multi_component(h: int = 101, w: int = 257) -> np.ndarray:
    """``(1, h, w)`` float32 sketch of 3 pieces: a thick diagonal, a small ring and a dot.

    At the default size the ring's patch is a 4-neighbour of a diagonal's patch without
    sharing ink with it (two components side by side).
    """
    img = np.zeros((h, w), dtype=np.float64)
    _stroke(img, 10, 3, 90, 60, width=3)
    _ring(img, 88, 145, 6)
    img[90:93, 250:253] = 1.0
    return img[None].astype(np.float32)


def border_touching(h: int = 120, w: int = 90) -> np.ndarray:
    """``(1, h, w)`` sketch whose strokes run off every image edge."""
    img = np.zeros((h, w), dtype=np.float64)
    _stroke(img, -5, 10, h + 5, 70, width=2)
    _stroke(img, 0, 0, 0, w - 1, width=1)
    _stroke(img, 60, -3, 80, w + 3, width=2)
    return img[None].astype(np.float32)


def rgb_sketch() -> np.ndarray:
    """``(3, 150, 170)`` natural-media-like sketch (coloured, blurred strokes)."""
    base = multi_component(150, 170)[0]
    out = np.stack([base, 0.6 * base, gaussian_filter(base, 1.0)])
    return np.clip(out, 0.0, 1.0).astype(np.float32)


# ---------------------------------------------------------------- translators


def identity(batch: np.ndarray) -> np.ndarray:
    return batch.copy()


def nonlinear(batch: np.ndarray) -> np.ndarray:
    """Deterministic per-sample translator depending on the whole hybrid, its mean and strips."""
    out = np.empty_like(batch)
    p = batch.shape[-1]
    yy, xx = np.mgrid[0:p, 0:p].astype(np.float32)
    for i, x in enumerate(batch):
        blurred = gaussian_filter(x, (0, 1.5, 1.5))
        context = x[:, :16].mean() + 2 * x[:, :, :16].mean() + 3 * x[:, -16:].mean()
        pattern = 0.5 + 0.5 * np.sin(yy * (0.3 + 5 * x.mean()) + xx * (0.2 + 7 * context))
        out[i] = np.tanh(3 * blurred) * pattern + 0.4 * blurred**2 + 0.1 * np.roll(x, 3, -1)
    return np.clip(out, 0.0, 1.0)


def spilling(batch: np.ndarray) -> np.ndarray:
    """Grows every stroke by 10 px (ornaments that spill out of the patch)."""
    return maximum_filter(batch, size=(1, 1, 21, 21))


class Recorder:
    """Wraps a translator and keeps every batch it received."""

    def __init__(self, fn):
        self.fn = fn
        self.batches: list[np.ndarray] = []

    def __call__(self, batch: np.ndarray) -> np.ndarray:
        self.batches.append(batch.copy())
        return self.fn(batch)


@pytest.fixture(scope="module")
def sketch() -> np.ndarray:
    return multi_component()


# ---------------------------------------------------------------- grid


def test_build_canvas_geometry(sketch):
    canvas, grid = build_canvas(sketch)
    assert grid.stride == 48
    assert canvas.shape == (1, grid.rows * 48 + 16, grid.cols * 48 + 16) == (1, *grid.canvas_shape)
    assert canvas.dtype == np.float32
    mask = ink_mask(sketch)
    ys, xs = np.nonzero(mask)
    assert grid.origin == (ys.min() - 40, xs.min() - 40)
    # The padded ink box fits, and one grid row / column fewer would not.
    assert grid.canvas_shape[0] >= ys.max() + 1 - ys.min() + 80 > grid.canvas_shape[0] - 48
    assert grid.canvas_shape[1] >= xs.max() + 1 - xs.min() + 80 > grid.canvas_shape[1] - 48
    # Canvas pixel (y, x) is input pixel (y + oy, x + ox).
    oy, ox = grid.origin
    assert np.array_equal(
        canvas[0, 40 : 40 + 20, 40 : 40 + 20], sketch[0, oy + 40 : oy + 60, ox + 40 : ox + 60]
    )
    assert grid.window(1, 2) == (slice(48, 112), slice(96, 160))
    with pytest.raises(IndexError):
        grid.window(grid.rows, 0)


def test_build_canvas_rejects_empty_and_bad_grids():
    with pytest.raises(ValueError, match="no ink"):
        build_canvas(np.zeros((1, 30, 30), np.float32))
    with pytest.raises(ValueError):
        build_canvas(np.full((1, 30, 30), 0.1, np.float32))  # faint only: below threshold
    with pytest.raises(ValueError):
        PatchGrid(patch=64, overlap=40, rows=1, cols=1)


def test_place_back_crop(sketch):
    canvas, grid = build_canvas(sketch)
    cropped = place_back(canvas, grid, crop=True, margin=4)
    ys, xs = np.nonzero(ink_mask(sketch))
    assert cropped.shape == (1, ys.max() - ys.min() + 9, xs.max() - xs.min() + 9)
    assert np.array_equal(ink_mask(cropped)[4:-4, 4:-4], mask_crop(sketch))


def mask_crop(sketch: np.ndarray) -> np.ndarray:
    mask = ink_mask(sketch)
    ys, xs = np.nonzero(mask)
    return mask[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1]


# ---------------------------------------------------------------- identity round trip


@pytest.mark.parametrize(
    "make", [multi_component, border_touching, rgb_sketch], ids=["multi", "border", "rgb"]
)
@pytest.mark.parametrize("order", ORDERS)
def test_identity_translator_reproduces_input(make, order):
    sketch = make()
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal(order, canvas, grid, seed=3)
    styled, info = quilt(canvas, grid, traversal, identity, margins=True)
    out = place_back(styled, grid)
    assert out.shape == sketch.shape and out.dtype == np.float32
    assert np.abs(out - sketch).max() == 0.0
    assert info.translated == len(traversal.order) and info.margin_patches == []


def test_quilt_does_not_modify_canvas(sketch):
    canvas, grid = build_canvas(sketch)
    before = canvas.copy()
    quilt(canvas, grid, make_traversal("bfs", canvas, grid, 0), nonlinear, margins=True)
    assert np.array_equal(canvas, before)


# ---------------------------------------------------------------- overlap graph and orders


def test_patch_ink_and_overlap_graph_weights():
    grid = PatchGrid(patch=64, overlap=16, rows=2, cols=2)
    canvas = np.zeros((1, *grid.canvas_shape), np.float32)
    canvas[0, 10:30, 50:62] = 1.0  # strip (0,0)-(0,1): 240 px
    canvas[0, 50:62, 10:20] = 1.0  # strip (0,0)-(1,0): 120 px
    canvas[0, 80:81, 50:52] = 0.9  # strip (1,0)-(1,1): 2 px
    canvas[0, 30:40, 80:90] = 0.1  # faint, below the threshold: no edge (0,1)-(1,1)
    graph = overlap_graph(canvas, grid)
    dense = graph.toarray()
    assert np.array_equal(dense, dense.T)
    assert dense[node((0, 0), grid), node((0, 1), grid)] == 240
    assert dense[node((0, 0), grid), node((1, 0), grid)] == 120
    assert dense[node((1, 0), grid), node((1, 1), grid)] == 2
    assert dense[node((0, 1), grid), node((1, 1), grid)] == 0
    assert graph.nnz == 6
    ink = patch_ink(canvas, grid)
    assert ink.shape == (2, 2)
    assert ink[0, 0] == pytest.approx((240 + 120) / 64**2)
    assert ink[1, 1] == pytest.approx(2 / 64**2)


def test_patch_ink_and_overlap_graph_match_direct_counts():
    rng = np.random.default_rng(3)
    grid = PatchGrid(patch=32, overlap=8, rows=4, cols=5)
    canvas = (rng.random((2, *grid.canvas_shape)) > 0.97).astype(np.float32)
    canvas[:, :, 60:90] = 0.0  # a clean vertical band: some strips without ink
    ink = ink_mask(canvas)
    s, p, o = grid.stride, grid.patch, grid.overlap
    dense = overlap_graph(canvas, grid).toarray()
    fraction = patch_ink(canvas, grid)
    for r, c in grid.positions():
        y, x = r * s, c * s
        assert fraction[r, c] * p * p == ink[y : y + p, x : x + p].sum()
        if c + 1 < grid.cols:
            strip = ink[y : y + p, x + s : x + s + o].sum()
            assert dense[node((r, c), grid), node((r, c + 1), grid)] == strip
        if r + 1 < grid.rows:
            strip = ink[y + s : y + s + o, x : x + p].sum()
            assert dense[node((r, c), grid), node((r + 1, c), grid)] == strip
    assert 0 < np.count_nonzero(dense) < dense.size


def _nonempty(canvas, grid):
    return {rc for rc in grid.positions() if patch_ink(canvas, grid)[rc] > 0}


@pytest.mark.parametrize("order", ORDERS)
def test_every_nonempty_patch_once_and_roots(sketch, order):
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal(order, canvas, grid, seed=1)
    assert len(traversal.order) == len(set(traversal.order))
    assert set(traversal.order) == _nonempty(canvas, grid)
    graph = overlap_graph(canvas, grid)
    pos = {rc: i for i, rc in enumerate(traversal.order)}
    for rc in traversal.order:
        nbrs = [nb for _, nb in grid.neighbours4(rc) if graph[node(rc, grid), node(nb, grid)] > 0]
        assert (rc in traversal.roots) == (not any(pos[nb] < pos[rc] for nb in nbrs))
    for child, parent in traversal.parents.items():
        assert pos[parent] < pos[child]
        assert graph[node(child, grid), node(parent, grid)] > 0


@pytest.mark.parametrize("order", ["bfs", "bfs_mst", "ink_first"])
def test_bfs_one_root_per_component(order):
    sketch = multi_component()
    sketch[0, 5:8, 195:198] = 1.0  # one more isolated dot: its own component
    canvas, grid = build_canvas(sketch)
    graph = overlap_graph(canvas, grid)
    comps = components(graph, patch_ink(canvas, grid) > 0, grid)
    assert len(comps) >= 3
    assert any(len(c) == 1 for c in comps)
    _, labels = connected_components(graph.tocsr(), directed=False)
    traversal = make_traversal(order, canvas, grid, seed=5)
    assert len(traversal.roots) == len(comps)
    assert sorted(labels[node(rc, grid)] for rc in traversal.roots) == sorted(
        labels[node(c[0], grid)] for c in comps
    )
    # A component is translated as one contiguous run starting at its root.
    runs = [labels[node(rc, grid)] for rc in traversal.order]
    starts = [i for i in range(len(runs)) if i == 0 or runs[i] != runs[i - 1]]
    assert [traversal.order[i] for i in starts] == traversal.roots


def test_component_labels_match_scipy_and_csr_round_trip():
    rng = np.random.default_rng(8)
    grid = PatchGrid(patch=32, overlap=8, rows=9, cols=11)
    canvas = (rng.random((1, *grid.canvas_shape)) > 0.9995).astype(np.float32)
    graph = overlap_graph(canvas, grid)
    csr = graph.tocsr()
    n_scipy, scipy_labels = connected_components(csr, directed=False)
    labels = component_labels(graph)
    assert 3 < n_scipy < graph.n  # several components, some nodes joined
    assert np.array_equal(labels, scipy_labels)
    assert np.array_equal(csr.toarray(), graph.toarray())
    u, v = np.argwhere(graph.toarray() > 0)[0]
    assert graph[u, v] == csr[u, v] > 0 and graph[u, u] == 0.0


def test_seeds_drive_roots(sketch):
    canvas, grid = build_canvas(sketch)
    for order in ("bfs", "bfs_mst"):
        a = make_traversal(order, canvas, grid, seed=11)
        b = make_traversal(order, canvas, grid, seed=11)
        assert a.order == b.order and a.roots == b.roots
        roots = {tuple(make_traversal(order, canvas, grid, seed=s).roots) for s in range(8)}
        assert len(roots) > 1
    assert make_traversal("raster", canvas, grid, 0).order == sorted(_nonempty(canvas, grid))
    with pytest.raises(ValueError, match="raster, bfs, bfs_mst"):
        make_traversal("spiral", canvas, grid, 0)


def test_bfs_mst_follows_max_ink_tree_and_root_ink():
    # A 2x2 cycle of patches; the strip between (0,0) and (0,1) holds the least ink, so the
    # maximum-overlap spanning tree is the path (0,1)-(1,1)-(1,0)-(0,0).
    grid = PatchGrid(patch=64, overlap=16, rows=2, cols=2)
    canvas = np.zeros((1, *grid.canvas_shape), np.float32)
    canvas[0, 20:24, 52:60] = 1.0  # (0,0)-(0,1): 32 px, weak
    canvas[0, 50:62, 5:40] = 1.0  # (0,0)-(1,0)
    canvas[0, 50:62, 72:107] = 1.0  # (0,1)-(1,1)
    canvas[0, 72:107, 50:62] = 1.0  # (1,0)-(1,1)
    canvas[0, 70:74, 5:10] = 1.0
    for seed in range(6):
        t = make_traversal("bfs_mst", canvas, grid, seed)
        edges = {frozenset(e) for e in t.parents.items()}
        assert frozenset({(0, 0), (0, 1)}) not in edges
        assert len(edges) == 3
    # The root is drawn among patches with ink fraction in [low, high]; fallback: any patch.
    ink = patch_ink(canvas, grid)
    low = high = ink.max()
    best = [rc for rc in grid.positions() if ink[rc] == low]
    for seed in range(4):
        t = make_traversal("bfs_mst", canvas, grid, seed, root_ink=(low, high))
        assert len(t.roots) == 1 and t.roots[0] in best
    roots = {
        make_traversal("bfs_mst", canvas, grid, s, root_ink=(2.0, 3.0)).roots[0] for s in range(12)
    }
    assert len(roots) > 1
    assert strip_area(grid) == 1024


def _frontier(done: set, graph, grid) -> set:
    """The patches not in ``done`` that overlap one in it (share ink in a strip)."""
    return {
        nb
        for d in done
        for _, nb in grid.neighbours4(d)
        if nb not in done and graph[node(d, grid), node(nb, grid)] > 0
    }


def test_ink_first_takes_the_most_inked_patch_next_to_those_done(sketch):
    canvas, grid = build_canvas(sketch)
    ink = patch_ink(canvas, grid)
    graph = overlap_graph(canvas, grid)
    t = make_traversal("ink_first", canvas, grid, seed=0)
    done: set = set()
    for rc in t.order:
        frontier = _frontier(done, graph, grid)
        if rc in t.roots:  # a new component starts at its most inked patch
            assert not frontier
            comp = next(c for c in components(graph, ink > 0, grid) if rc in c)
            assert ink[rc] == max(ink[x] for x in comp)
        else:
            assert rc in frontier and ink[rc] == max(ink[x] for x in frontier)
        done.add(rc)
    # the rule, not the seed, picks the patches: only the order of the components is random
    assert set(make_traversal("ink_first", canvas, grid, seed=5).order) == set(t.order)


def test_stroke_first_translates_the_patch_holding_a_stroke_before_its_fringe():
    # a horizontal stroke just above the lower patch's window (rows 42-47; the lower window
    # starts at 48) and a vertical one through both: the lower patch would draw the fringe
    # of the horizontal stroke without holding it, so it waits; BFS takes either first
    grid = PatchGrid(patch=64, overlap=16, rows=2, cols=1)
    canvas = np.zeros((1, *grid.canvas_shape), np.float32)
    canvas[0, 42:48, 4:60] = 1.0
    canvas[0, 30:110, 28:34] = 1.0
    for seed in range(6):
        assert make_traversal("stroke_first", canvas, grid, seed).order == [(0, 0), (1, 0)]
    firsts = {make_traversal("bfs", canvas, grid, seed).order[0] for seed in range(12)}
    assert firsts == {(0, 0), (1, 0)}


def test_fringe_ink_counts_the_band_beyond_each_side(sketch):
    canvas, grid = build_canvas(sketch)
    bands = fringe_ink(ink_table(canvas), grid, 8)
    ink = ink_mask(canvas)
    p, s = grid.patch, grid.stride
    for r, c in grid.positions():
        y, x = r * s, c * s
        want = {
            "top": ink[y - 8 : y, x : x + p].sum() if r > 0 else 0,
            "bottom": ink[y + p : y + p + 8, x : x + p].sum() if r < grid.rows - 1 else 0,
            "left": ink[y : y + p, x - 8 : x].sum() if c > 0 else 0,
            "right": ink[y : y + p, x + p : x + p + 8].sum() if c < grid.cols - 1 else 0,
        }
        assert {side: int(bands[side][r, c]) for side in want} == want
    with pytest.raises(ValueError, match="fringe"):
        fringe_ink(ink_table(canvas), grid, grid.stride + 1)


def test_stroke_first_never_takes_a_patch_that_waits_longer(sketch):
    canvas, grid = build_canvas(sketch)
    bands = fringe_ink(ink_table(canvas), grid, FRINGE)
    graph = overlap_graph(canvas, grid)
    t = make_traversal("stroke_first", canvas, grid, seed=0)
    done: set = set()

    def wait(rc):
        return sum(bands[side][rc] for side, nb in grid.neighbours4(rc) if nb not in done)

    for rc in t.order:
        frontier = _frontier(done, graph, grid)
        if rc not in t.roots:
            assert rc in frontier and wait(rc) == min(wait(x) for x in frontier)
        done.add(rc)


# ---------------------------------------------------------------- quilting


def test_plain_reach_keeps_ink_only_within_a_disc_of_the_plain_strokes(sketch):
    # a translator that inks every pixel of its window: with plain_reach, what is left is
    # exactly the disc dilation of the plain ink (where patches were translated); the hybrid's
    # styled strips (here all ink) do not widen it
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal("bfs", canvas, grid, seed=0)
    styled, _ = quilt(canvas, grid, traversal, np.ones_like, margins=False, plain_reach=5)
    covered = np.zeros(grid.canvas_shape, dtype=bool)
    for rc in traversal.order:
        covered[grid.window(*rc)] = True
    near = ndimage_distance(~ink_mask(canvas)) <= 5
    assert np.array_equal(styled[0] > 0.5, near & covered)
    ungated, _ = quilt(canvas, grid, traversal, np.ones_like, margins=False)
    assert (ungated[0] > 0.5).sum() > (styled[0] > 0.5).sum()
    assert np.array_equal(near_ink(canvas, 5), near)


# ---------------------------------------------------------------- quilting (order, seams)


def test_wavefront_levels_rule():
    grid = PatchGrid(patch=64, overlap=16, rows=3, cols=3)
    order = [(0, 0), (2, 2), (1, 1), (0, 2), (2, 0), (0, 1)]
    assert wavefront_levels(order, grid) == [0, 0, 1, 2, 2, 3]


@pytest.mark.parametrize("order", ORDERS)
def test_wavefront_is_bit_identical_to_sequential(sketch, order):
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal(order, canvas, grid, seed=2)
    seed = np.zeros((1, 64, 64), np.float32)
    seed[0, :, ::6] = 1.0  # vertical stripes
    kwargs = {"margins": True, "seed_patch": seed, "notch": 3}
    seq, seq_info = quilt(canvas, grid, traversal, nonlinear, wavefront=False, **kwargs)
    wave, wave_info = quilt(canvas, grid, traversal, nonlinear, wavefront=True, **kwargs)
    small, _ = quilt(canvas, grid, traversal, nonlinear, wavefront=True, max_batch=2, **kwargs)
    assert np.abs(seq - wave).max() == 0.0
    assert np.abs(seq - small).max() == 0.0
    assert seq_info.calls == seq_info.translated > wave_info.calls
    assert wave_info.translated == seq_info.translated
    assert wave_info.margin_patches == seq_info.margin_patches
    assert np.array_equal(wave_info.level_map, seq_info.level_map)
    assert seq.min() >= 0.0 and seq.max() <= 1.0 and seq.max() > 0.5
    # Without the seed and margins the result differs (both options do something).
    plain_run, _ = quilt(canvas, grid, traversal, nonlinear, margins=False)
    assert np.abs(plain_run - seq).max() > 0


@pytest.mark.parametrize("side", ["top", "bottom", "left", "right"])
def test_strip_mask_notches_strokes_that_end_inside_the_strip(side):
    from sketchpatch.imaging.sides import side_unview, side_view
    from sketchpatch.quilting.quilt import strip_mask

    up = np.zeros((64, 64), bool)  # drawn with ``side`` as row 0, then turned into place
    up[9:15, 5:30] = True  # a stroke along the edge, ending 2 px inside the 16 px strip
    up[0:40, 45:51] = True  # a stroke crossing the edge into the interior
    up[2:5, 35:40] = True  # a stroke deep inside the strip
    ink = side_unview(up, side)
    band = side_unview(np.arange(64)[:, None].repeat(64, 1) < 16, side)
    assert np.array_equal(strip_mask(side, 16, ink, 0), band)  # notch 0: the whole band
    got = side_view(strip_mask(side, 16, ink, 3), side)
    assert not got[9:16, 5:30].any()  # the stroke along the edge stays plain, its run whole
    assert got[:9, 5:30].all()  # above it (its decoration's other side) stays styled
    assert got[:16, 45:51].all() and got[:16, 35:40].all()  # crossing / deep strokes: band
    assert not got[16:].any()  # never past the strip


def test_runs_at_least_keeps_only_long_runs():
    from sketchpatch.quilting.quilt import runs_at_least

    row = np.array([1, 1, 0, 1, 1, 1, 1, 0, 1, 1, 1], bool)
    assert runs_at_least(row, 3).tolist() == [0, 0, 0, 1, 1, 1, 1, 0, 1, 1, 1]
    assert runs_at_least(row, 4).tolist() == [0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 0]
    assert not runs_at_least(row, 5).any() and runs_at_least(row, 1).tolist() == row.tolist()
    assert not runs_at_least(np.zeros(0, bool), 2).size


@pytest.mark.parametrize("side", ["top", "bottom", "left", "right"])
def test_strip_mask_leaves_plain_a_stroke_running_along_the_inner_edge(side):
    from sketchpatch.imaging.sides import side_unview, side_view
    from sketchpatch.quilting.quilt import strip_mask

    up = np.zeros((64, 64), bool)  # drawn with ``side`` as row 0, then turned into place
    up[11:19, 2:40] = True  # a stroke along the edge (row 16), 38 px of it across the edge
    up[0:40, 50:56] = True  # a stroke crossing the edge: 6 px of the edge
    ink = side_unview(up, side)
    band = side_unview(np.arange(64)[:, None].repeat(64, 1) < 16, side)
    assert np.array_equal(strip_mask(side, 16, ink, 3, 0), band)  # along 0: whole bands
    got = side_view(strip_mask(side, 16, ink, 3, 16), side)
    assert not got[11:16, 2:40].any()  # the stroke's part under the strip stays plain
    assert got[:11, 2:40].all()  # outside it (its decoration's other side) stays styled
    assert got[:16, 50:56].all() and got[:16, 40:50].all()  # the crossing stroke: band
    assert not got[16:].any()  # never past the strip
    assert np.array_equal(strip_mask(side, 16, ink, 3, 39), band)  # a run too short


def test_along_px_counts_auto_in_training_stroke_widths():
    from sketchpatch.quilting.quilt import STRIP_ALONG_PX, along_px

    assert along_px("auto", 6.0) == 8  # the built-in styles' 6 px strokes
    assert along_px("auto", 22.4) == 30  # a typeface learned at 22.4 px
    assert along_px("auto", 0.0) == STRIP_ALONG_PX  # width unknown
    assert along_px(12, 22.4) == 12 and along_px(0, 6.0) == 0  # px as given


def test_strip_along_mends_a_stroke_on_a_patch_row_translated_from_below():
    """The upper patch, translated after the lower one, sees only a 3 px sliver of a stroke
    that lies under the lower one's strip; with ``along`` it sees the whole stroke plain. The
    translator stands in for a network that needs a stroke's plain source: it draws a line
    3 px above every plain run at least 6 px tall, nothing for slivers."""
    grid = PatchGrid(patch=64, overlap=16, rows=2, cols=1)  # rows 0..63 and 48..111
    canvas = np.zeros((1, *grid.canvas_shape), np.float32)
    canvas[0, 45:55, 4:60] = 1.0  # crosses the upper patch's strip edge (row 48) lengthwise
    traversal = Traversal(order=[(1, 0), (0, 0)], roots=[(1, 0)])

    def above(h: np.ndarray) -> np.ndarray:
        ink = h[:, 0] == 1.0
        tall = ink.copy()
        for k in range(1, 6):
            tall[:, :-k] &= ink[:, k:]
            tall[:, -k:] = False
        top = tall & ~np.pad(ink, ((0, 0), (1, 0), (0, 0)))[:, :-1]
        out = np.zeros_like(h)
        out[:, 0, :-3] = top[:, 3:]
        return out

    kw = {"margins": False, "wavefront": False, "seam": "straight", "notch": 3}
    whole, _ = quilt(canvas, grid, traversal, above, **kw)
    along, _ = quilt(canvas, grid, traversal, above, along=16, **kw)
    assert along[0, 42, 4:60].all()  # the line above the stroke, drawn by the upper patch
    assert not whole[0, 42].any()  # whole strips: the upper patch sees a sliver only


@pytest.mark.parametrize("seam", ["straight", "mincut"])
def test_deferred_bands_are_written_by_the_later_neighbour(sketch, seam):
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal("bfs", canvas, grid, seed=1)

    def ones(h: np.ndarray) -> np.ndarray:  # ink everywhere: every written pixel shows
        return np.ones_like(h)

    kw = {"seam": seam, "defer": True, "margins": False}
    seq, _ = quilt(canvas, grid, traversal, nonlinear, wavefront=False, **kw)
    wave, _ = quilt(canvas, grid, traversal, nonlinear, wavefront=True, **kw)
    assert np.array_equal(seq, wave)  # still exact
    assert not np.array_equal(seq, quilt(canvas, grid, traversal, nonlinear, seam=seam)[0])
    full, _ = quilt(canvas, grid, traversal, ones, **kw)
    covered = np.zeros(grid.canvas_shape, bool)
    for rc in traversal.order:
        covered[grid.window(*rc)] = True
    assert full[0][covered].min() == 1.0  # no band is left unwritten


def _noisy_sketch() -> np.ndarray:
    """Sketch with faint sub-threshold noise everywhere, so every window's interior is unique."""
    rng = np.random.default_rng(0)
    img = rng.uniform(0.0, 0.5 * INK_THRESHOLD, size=(1, 300, 330)).astype(np.float32)
    stroke = np.zeros((300, 330))
    _stroke(stroke, 110, 110, 160, 200, width=3)
    _ring(stroke, 180, 150, 20)
    return np.maximum(img, stroke[None].astype(np.float32))


def _which_window(hybrid: np.ndarray, canvas: np.ndarray, grid: PatchGrid):
    """Patch whose plain interior (never part of a strip) equals the hybrid's interior."""
    o, p = grid.overlap, grid.patch
    hits = [
        rc
        for rc in grid.positions()
        if np.array_equal(
            hybrid[:, o : p - o, o : p - o],
            canvas[(slice(None), *grid.window(*rc))][:, o : p - o, o : p - o],
        )
    ]
    assert len(hits) == 1
    return hits[0]


@pytest.mark.parametrize("wavefront", [False, True])
def test_each_patch_translated_once_plus_margins(wavefront):
    sketch = _noisy_sketch()
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal("bfs_mst", canvas, grid, seed=0)
    rec = Recorder(spilling)
    _, info = quilt(canvas, grid, traversal, rec, margins=True, wavefront=wavefront)
    seen = [_which_window(h, canvas, grid) for b in rec.batches for h in b]
    assert len(seen) == len(set(seen)) == info.translated
    assert set(seen) == set(traversal.order) | set(info.margin_patches)
    assert info.margin_patches  # the spilling translator leaves ink in empty neighbours
    nonempty = _nonempty(canvas, grid)
    for rc in info.margin_patches:
        assert rc not in nonempty
        assert any(nb in set(traversal.order) for _, nb in grid.neighbours4(rc))
        assert info.level_map[rc] > max(info.level_map[t] for t in traversal.order)
    assert (info.level_map >= 0).sum() == info.translated


def test_hybrid_inputs_take_styled_strips_of_finished_neighbours(sketch):
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal("bfs", canvas, grid, seed=4)
    rec = Recorder(nonlinear)
    snapshots: list[np.ndarray] = []
    quilt(
        canvas,
        grid,
        traversal,
        rec,
        wavefront=False,
        on_step=lambda c, d: snapshots.append(c),
        margins=False,
    )
    assert len(snapshots) == len(rec.batches) == len(traversal.order)
    o, p = grid.overlap, grid.patch
    done: set = set()
    styled_before = np.zeros_like(canvas)
    checked = 0
    for rc, batch in zip(traversal.order, rec.batches, strict=True):
        assert batch.shape == (1, 1, p, p) and batch.dtype == np.float32
        win = (slice(None), *grid.window(*rc))
        expected = canvas[win].copy()
        for side, nb in grid.neighbours4(rc):
            if nb in done:
                sl = {
                    "top": (slice(0, o), slice(None)),
                    "bottom": (slice(p - o, p), slice(None)),
                    "left": (slice(None), slice(0, o)),
                    "right": (slice(None), slice(p - o, p)),
                }[side]
                expected[(slice(None), *sl)] = styled_before[win][(slice(None), *sl)]
                checked += 1
        assert np.array_equal(batch[0], expected)
        done.add(rc)
        styled_before = snapshots[len(done) - 1]
    assert checked > 0 and set(SIDES) == {"top", "bottom", "left", "right"}


def test_paste_keeps_outer_band_of_finished_sides():
    grid = PatchGrid(patch=64, overlap=16, rows=1, cols=2)
    canvas = np.zeros((1, *grid.canvas_shape), np.float32)
    canvas[0, 20:40, 10:100] = 1.0
    traversal = Traversal(order=[(0, 0), (0, 1)], roots=[(0, 0)])
    calls = iter([0.25, 0.75])
    styled, _ = quilt(
        canvas,
        grid,
        traversal,
        lambda b: np.full_like(b, next(calls)),
        paste_keep=0.5,
        margins=False,
    )
    # Patch (0,1) starts at column 48; its left strip 48..63 keeps 8 px of (0,0)'s output.
    assert np.all(styled[0, :, :56] == 0.25)
    assert np.all(styled[0, :, 56:] == 0.75)


def test_max_batch_respected():
    img = np.zeros((1, 300, 300), np.float32)
    img[0, 10:290:25, 10:290] = 1.0  # parallel lines: one component over a 7 x 7 grid
    canvas, grid = build_canvas(img)
    traversal = make_traversal("bfs", canvas, grid, 0)
    rec = Recorder(identity)
    _, info = quilt(canvas, grid, traversal, rec, max_batch=3, margins=False)
    sizes = [len(b) for b in rec.batches]
    assert max(sizes) == 3 and sum(sizes) == info.translated == len(traversal.order)
    _, per_level = np.unique(info.level_map[info.level_map >= 0], return_counts=True)
    assert per_level.max() > 3
    assert info.levels == len(per_level)
    assert info.calls == len(sizes) == sum(-(-n // 3) for n in per_level)


def test_orientation_seed_only_touches_roots(sketch):
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal("bfs", canvas, grid, seed=0)
    seed = np.zeros((1, 64, 64), np.float32)
    seed[0, ::5, :] = 0.8
    rec = Recorder(identity)
    styled, info = quilt(
        canvas, grid, traversal, rec, seed_patch=seed, wavefront=False, margins=False
    )
    # The seed is removed again: an identity translator still gives the input back.
    assert np.abs(place_back(styled, grid) - sketch).max() == 0.0
    assert info.seeded == traversal.roots
    for rc, batch in zip(traversal.order, rec.batches, strict=True):
        plain = canvas[(slice(None), *grid.window(*rc))]
        if rc in traversal.roots:
            assert np.any(batch[0] == 0.8) and np.all(batch[0][plain > INK_THRESHOLD] < 0.8 + 1)
            assert np.array_equal(batch[0][ink_mask(plain)[None]], plain[ink_mask(plain)[None]])
        else:
            assert not np.any(batch[0] == 0.8)
    with pytest.raises(ValueError):
        quilt(
            canvas,
            grid,
            traversal,
            identity,
            seed_patch=np.zeros((3, 64, 64), np.float32),
            margins=False,
        )


def test_on_step_and_translator_shape_check(sketch):
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal("bfs_mst", canvas, grid, 0)
    counts: list[int] = []
    _, info = quilt(
        canvas, grid, traversal, identity, on_step=lambda c, d: counts.append(d), margins=False
    )
    assert counts[-1] == info.translated and len(counts) == info.levels
    assert counts == sorted(counts)
    with pytest.raises(ValueError, match="translator returned"):
        quilt(canvas, grid, traversal, lambda b: b[:, :, :10], margins=False)


# ---------------------------------------------------------------- pictures


def test_order_image(sketch):
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal("raster", canvas, grid, 0)
    img = order_image(canvas, grid, traversal)
    assert img.shape == (3, *grid.canvas_shape) and img.dtype == np.float32
    assert img.min() >= 0.0 and img.max() <= 1.0
    assert np.all(img[:, 5, 5] == 1.0)  # white paper away from borders
    first = traversal.order[0]
    ys, xs = np.nonzero(canvas[0] == 1.0)
    cells = [(y // 48, x // 48) for y, x in zip(ys, xs, strict=True)]
    y, x = next(
        (y, x) for (y, x), c in zip(zip(ys, xs, strict=True), cells, strict=True) if c == first
    )
    assert img[2, y, x] > img[0, y, x]  # first patch: blue
    last = traversal.order[-1]
    y, x = next(
        (y, x) for (y, x), c in zip(zip(ys, xs, strict=True), cells, strict=True) if c == last
    )
    assert img[0, y, x] > img[2, y, x]  # last patch: red


def test_save_gif(tmp_path, sketch):
    canvas, grid = build_canvas(sketch)
    frames: list[np.ndarray] = []
    quilt(
        canvas, grid, make_traversal("bfs", canvas, grid, 0), nonlinear, wavefront=False,
        on_step=lambda c, d: frames.append(c), margins=False,
    )  # fmt: skip
    path = save_gif(frames, tmp_path / "sub" / "quilt.gif", max_frames=5)
    with Image.open(path) as gif:
        assert gif.size == (grid.canvas_shape[1], grid.canvas_shape[0])
        n = getattr(gif, "n_frames", 1)
        assert 2 <= n <= 5
        gif.seek(n - 1)
        last = np.asarray(gif.convert("L"))
    assert last.min() < 128 < last.max()  # dark strokes on white paper
    assert sorted(p.name for p in path.parent.iterdir()) == ["quilt.gif"]
    rgb = save_gif([rgb_sketch()] * 3, tmp_path / "rgb.gif")
    with Image.open(rgb) as gif:
        assert gif.size == (170, 150)
    with pytest.raises(ValueError):
        save_gif([], tmp_path / "none.gif")


def test_context_ring_is_seen_then_dropped_and_wavefront_stays_exact(sketch):
    canvas, grid = build_canvas(sketch)
    traversal = make_traversal("bfs", canvas, grid, seed=2)
    rec = Recorder(nonlinear)
    seq, _ = quilt(canvas, grid, traversal, rec, wavefront=False, context=16)
    assert {b.shape[-2:] for b in rec.batches} == {(64 + 32, 64 + 32)}
    wave, _ = quilt(canvas, grid, traversal, nonlinear, wavefront=True, context=16)
    assert np.abs(seq - wave).max() == 0.0  # no ring reaches a window of its wavefront
    without, _ = quilt(canvas, grid, traversal, nonlinear, context=0)
    assert np.abs(seq - without).max() > 0  # the translator saw more than its window
    # an identity translator returns each hybrid itself once the ring is cut off
    same, _ = quilt(canvas, grid, traversal, identity, context=12)
    plain, _ = quilt(canvas, grid, traversal, identity)
    assert np.array_equal(same, plain)
    with pytest.raises(ValueError, match="context"):
        quilt(canvas, grid, traversal, identity, context=2 * grid.stride - grid.patch)


def test_max_context_is_even_and_within_the_ring_room_of_every_overlap():
    from sketchpatch.quilting.quilt import max_context, ring_room

    for overlap in range(1, 33):
        grid = PatchGrid(patch=64, overlap=overlap, rows=2, cols=2)
        room = ring_room(grid)
        assert room == max(2 * grid.stride - 64 - 1, 0)
        assert max_context(grid) % 2 == 0 and 0 <= max_context(grid) <= room
        assert room - max_context(grid) <= 1
    assert max_context(PatchGrid(patch=64, overlap=28, rows=2, cols=2)) == 6
