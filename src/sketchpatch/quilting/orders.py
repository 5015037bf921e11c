"""Traversal orders: in which order the non-empty patches are translated.

- ``raster``: row-major (paper, Fig. 4 a-c).
- ``bfs``: breadth-first search of the overlap graph from a random root in each connected
  component, components visited in a random order (paper, Sec. 3.3 "Inference time").
- ``bfs_mst``: breadth-first search of a maximum-ink-overlap spanning tree, from a random root
  whose ink fraction is moderate (reference behaviour, "Inference (full sketch)").
- ``ink_first``: best-first growth of each component from its most inked patch: of the
  patches next to those already translated, the one with the most plain ink goes next, so a
  stroke is drawn by the patches that hold it before those that only see its fringe.
- ``stroke_first``: best-first growth in which a patch waits for the neighbours that hold the
  strokes lying just outside its window (within ``FRINGE`` px): of the patches next to those
  translated, the one with the least such ink in untranslated neighbours goes next (then the
  most inked), so no patch draws a stroke's fringe before the patch that holds its body.

Every random choice comes from a seeded ``numpy.random.Generator``.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from sketchpatch.imaging.ink import INK_THRESHOLD
from sketchpatch.quilting.graph import (
    OverlapGraph,
    components,
    fringe_ink,
    ink_table,
    node,
    overlap_graph,
    patch_ink,
    patch_of,
    strip_area,
)
from sketchpatch.quilting.grid import Patch, PatchGrid

# Reference behaviour ("Inference (full sketch)"): the BFS root of the spanning-tree order is
# drawn among patches whose ink fraction lies in [0.1, 0.67] (any patch when none does).
ROOT_INK = (0.1, 0.67)

ORDERS = ("raster", "bfs", "bfs_mst", "ink_first", "stroke_first")
# stroke_first: how far beyond a window a stroke still makes the patch wait for its neighbour
FRINGE = 8


@dataclass
class Traversal:
    """An order over the non-empty patches.

    Attributes:
        order: every non-empty patch ``(r, c)`` exactly once, in translation order.
        roots: patches with no overlap-graph neighbour earlier in ``order``, i.e. translated
            with no styled guidance from their own stroke (one per connected component for
            ``bfs`` / ``bfs_mst``; possibly many per component for ``raster``).
        parents: BFS tree parent of each non-root patch (empty for ``raster``).
        name: the order's name.
    """

    order: list[Patch]
    roots: list[Patch]
    parents: dict[Patch, Patch] = field(default_factory=dict)
    name: str = ""


def _roots(order: list[Patch], graph: OverlapGraph, grid: PatchGrid) -> list[Patch]:
    """Patches of ``order`` that have no graph neighbour earlier in ``order``."""
    position = {node(rc, grid): i for i, rc in enumerate(order)}
    roots = []
    for i, rc in enumerate(order):
        nbrs = graph.neighbours(node(rc, grid))
        if not any(position.get(int(j), i) < i for j in nbrs):
            roots.append(rc)
    return roots


def _bfs(adjacency: OverlapGraph, root: int, grid: PatchGrid) -> tuple[list[Patch], dict]:
    """BFS from ``root``; neighbours are visited in increasing node index (raster) order."""
    seen = {root}
    queue = deque([root])
    order: list[Patch] = []
    parents: dict[Patch, Patch] = {}
    while queue:
        u = queue.popleft()
        order.append(patch_of(u, grid))
        for v in adjacency.neighbours(u).tolist():  # increasing
            if v not in seen:
                seen.add(v)
                parents[patch_of(v, grid)] = patch_of(u, grid)
                queue.append(v)
    return order, parents


def _ink_and_graph(
    canvas: np.ndarray, grid: PatchGrid, threshold: float, table: np.ndarray | None = None
) -> tuple[np.ndarray, OverlapGraph]:
    """Patch ink fractions and the overlap graph, from one summed-area table (``table``,
    when already computed)."""
    table = ink_table(canvas, threshold) if table is None else table
    return (
        patch_ink(canvas, grid, threshold, table),
        overlap_graph(canvas, grid, threshold, table),
    )


def raster_order(
    canvas: np.ndarray, grid: PatchGrid, threshold: float = INK_THRESHOLD
) -> Traversal:
    """Row-major order over the non-empty patches.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        threshold: a pixel is ink above this; a patch is empty without ink.
    """
    fraction, graph = _ink_and_graph(canvas, grid, threshold)
    order = [rc for rc in grid.positions() if fraction[rc] > 0]
    return Traversal(order=order, roots=_roots(order, graph, grid), name="raster")


def _tree_order(
    adjacency: OverlapGraph,
    comps: list[list[Patch]],
    candidates: list[list[Patch]],
    grid: PatchGrid,
    rng: np.random.Generator,
    name: str,
) -> Traversal:
    """BFS of ``adjacency`` per component, components in random order, random roots."""
    order: list[Patch] = []
    roots: list[Patch] = []
    parents: dict[Patch, Patch] = {}
    for k in rng.permutation(len(comps)):
        pool = candidates[k]
        root = pool[int(rng.integers(len(pool)))]
        part, part_parents = _bfs(adjacency, node(root, grid), grid)
        order.extend(part)
        roots.append(root)
        parents.update(part_parents)
    return Traversal(order=order, roots=roots, parents=parents, name=name)


def bfs_order(
    canvas: np.ndarray,
    grid: PatchGrid,
    rng: np.random.Generator | int | None = None,
    threshold: float = INK_THRESHOLD,
) -> Traversal:
    """BFS of the overlap graph from a uniformly random root in each connected component.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        rng: generator (or seed) for the component order and the roots.
        threshold: a pixel is ink above this; a patch is empty without ink.
    """
    rng = np.random.default_rng(rng)
    fraction, graph = _ink_and_graph(canvas, grid, threshold)
    comps = components(graph, fraction > 0, grid)
    return _tree_order(graph, comps, comps, grid, rng, "bfs")


def max_overlap_forest(graph: OverlapGraph, grid: PatchGrid) -> OverlapGraph:
    """Spanning forest of the overlap graph that maximises the total ink in the shared strips.

    Minimum spanning tree on ``strip_area - ink + 1`` (the reference minimises
    ``strip_area - ink``; the ``+ 1`` keeps fully inked strips as stored, non-zero edges,
    without changing which tree is minimal).

    Returns:
        The forest (edge weights 1), same nodes as ``graph``.
    """
    from scipy.sparse.csgraph import minimum_spanning_tree

    cost = graph.tocsr()
    cost.data = strip_area(grid) + 1.0 - cost.data
    tree = minimum_spanning_tree(cost).tocoo()
    return OverlapGraph.from_edges(graph.n, tree.row, tree.col, np.ones(tree.nnz))


def bfs_mst_order(
    canvas: np.ndarray,
    grid: PatchGrid,
    rng: np.random.Generator | int | None = None,
    root_ink: tuple[float, float] = ROOT_INK,
    threshold: float = INK_THRESHOLD,
) -> Traversal:
    """BFS of the maximum-ink-overlap spanning forest (the reference implementation's order).

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        rng: generator (or seed) for the component order and the roots.
        root_ink: ``(low, high)``; a component's root is drawn among its patches whose ink
            fraction is in ``[low, high]``, or among all its patches when none is.
        threshold: a pixel is ink above this; a patch is empty without ink.
    """
    rng = np.random.default_rng(rng)
    fraction, graph = _ink_and_graph(canvas, grid, threshold)
    comps = components(graph, fraction > 0, grid)
    low, high = root_ink
    candidates = []
    for comp in comps:
        good = [rc for rc in comp if low <= fraction[rc] <= high]
        candidates.append(good or comp)
    forest = max_overlap_forest(graph, grid)
    return _tree_order(forest, comps, candidates, grid, rng, "bfs_mst")


def ink_first_order(
    canvas: np.ndarray,
    grid: PatchGrid,
    rng: np.random.Generator | int | None = None,
    threshold: float = INK_THRESHOLD,
) -> Traversal:
    """Best-first growth over the overlap graph, most plain ink first.

    Each connected component starts from its most inked patch; then, of the patches that
    overlap one already in the order, the one with the largest ink fraction goes next (ties:
    raster order). Every patch but a root has a translated neighbour, as in BFS. (It is
    :func:`stroke_first_order` with no fringe.)

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        rng: generator (or seed) for the order of the components.
        threshold: a pixel is ink above this; a patch is empty without ink.
    """
    traversal = stroke_first_order(canvas, grid, rng, threshold, fringe=0)
    traversal.name = "ink_first"
    return traversal


def stroke_first_order(
    canvas: np.ndarray,
    grid: PatchGrid,
    rng: np.random.Generator | int | None = None,
    threshold: float = INK_THRESHOLD,
    fringe: int = FRINGE,
) -> Traversal:
    """Best-first growth in which a patch waits for the patches holding the strokes just
    outside its window.

    A patch's wait is the ink within ``fringe`` px beyond its sides whose neighbour is not yet
    translated (ink it would otherwise draw the decoration of without holding the stroke).
    Each component starts from its patch of least total fringe ink (then the most inked);
    then, of the patches that overlap one already in the order, the one of least wait goes
    next (then the most inked, then raster order).

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        rng: generator (or seed) for the order of the components.
        threshold: a pixel is ink above this; a patch is empty without ink.
        fringe: px beyond a window that count (0: the order is ``ink_first``'s).
    """
    rng = np.random.default_rng(rng)
    table = ink_table(canvas, threshold)
    fraction, graph = _ink_and_graph(canvas, grid, threshold, table)
    bands = fringe_ink(table, grid, fringe)
    comps = components(graph, fraction > 0, grid)
    done: set[Patch] = set()

    def wait(rc: Patch) -> int:
        return sum(int(bands[side][rc]) for side, nb in grid.neighbours4(rc) if nb not in done)

    def rank(rc: Patch) -> tuple[int, float, int]:
        return wait(rc), -float(fraction[rc]), node(rc, grid)

    order: list[Patch] = []
    roots: list[Patch] = []
    parents: dict[Patch, Patch] = {}
    for k in rng.permutation(len(comps)):
        root = min(comps[k], key=rank)
        roots.append(root)
        frontier = {root}
        while frontier:
            rc = min(frontier, key=rank)
            frontier.discard(rc)
            done.add(rc)
            order.append(rc)
            for v in graph.neighbours(node(rc, grid)).tolist():
                nb = patch_of(v, grid)
                if nb not in done and nb not in frontier:
                    frontier.add(nb)
                    parents[nb] = rc
    return Traversal(order=order, roots=roots, parents=parents, name="stroke_first")


def make_traversal(
    name: str,
    canvas: np.ndarray,
    grid: PatchGrid,
    seed: int | None = 0,
    *,
    root_ink: tuple[float, float] = ROOT_INK,
    threshold: float = INK_THRESHOLD,
) -> Traversal:
    """Build the traversal called ``name`` (one of :data:`ORDERS`).

    Args:
        name: one of :data:`ORDERS`.
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        seed: seed of the random choices (unused by ``raster``; ``ink_first``: the order of
            the components only).
        root_ink: root ink-fraction range of ``bfs_mst``.
        threshold: a pixel is ink above this; a patch is empty without ink.

    Raises:
        ValueError: for an unknown name.
    """
    if name == "raster":
        return raster_order(canvas, grid, threshold)
    if name == "bfs":
        return bfs_order(canvas, grid, np.random.default_rng(seed), threshold)
    if name == "bfs_mst":
        return bfs_mst_order(canvas, grid, np.random.default_rng(seed), root_ink, threshold)
    if name == "ink_first":
        return ink_first_order(canvas, grid, np.random.default_rng(seed), threshold)
    if name == "stroke_first":
        return stroke_first_order(canvas, grid, np.random.default_rng(seed), threshold)
    raise ValueError(f"unknown order {name!r}; expected one of {', '.join(ORDERS)}")
