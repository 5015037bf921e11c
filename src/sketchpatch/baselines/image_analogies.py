"""Image Analogies (Hertzmann et al., SIGGRAPH 2001) as a stylization baseline.

Given an unfiltered exemplar ``A``, its styled version ``A'`` and a new unfiltered image ``B``,
synthesise ``B'`` so that ``A : A' :: B : B'``. All images follow the package convention:
``float32`` ``(C, H, W)`` in ``[0, 1]``, ink = 1, paper = 0.

What is implemented, level by level from the coarsest to the finest Gaussian-pyramid level:

* Feature of a pixel ``q`` of ``B`` (and, identically built, of a pixel ``p`` of ``A``/``A'``):
  the full ``patch x patch`` neighbourhood of ``B`` at this level, the causal half (the pixels
  before ``q`` in scan-line order) of the ``patch x patch`` neighbourhood of the ``B'``
  synthesised so far at this level, and the full ``coarse_patch x coarse_patch``
  neighbourhoods of ``B`` and ``B'`` at the next coarser level (centred at ``q // 2``). Each
  block is weighted by a normalised Gaussian (the causal block keeps the weights of the full
  kernel), so squared Euclidean distance is the Gaussian-weighted SSD. Matching uses
  luminance only; pixels outside an image read as paper (0).
* ``BestMatch`` exactly as in the paper: an approximate nearest neighbour ``p_app`` of the
  full feature over every pixel of ``A`` and the Ashikhmin coherence candidate ``p_coh``
  (the best of ``s(r) + (q - r)`` over the already synthesised neighbours ``r`` of ``q``);
  ``p_coh`` wins when ``d_coh <= d_app * (1 + 2 ** (l - L) * kappa)`` (``l`` this level,
  ``L`` the finest, squared distances in the full, un-reduced feature space).
  ``B'(q) = A'(p)`` for every channel of ``A'`` and the source map ``s(q) = p`` is recorded.

How it departs from the original sequential scan-line loop (and why it is fast):

* Order. Every dependency of ``q = (y, x)`` (its causal ``B'`` neighbours and their source
  map entries) lies at ``(y + dy, x + dx)`` with ``dy < 0, |dx| <= r`` or ``dy = 0, dx < 0``
  (``r = patch // 2``). With ``t = (r + 1) * y + x`` all of them have a strictly smaller
  ``t``, so the pixels of one anti-diagonal wavefront ``t = const`` are independent and are
  matched together as one vectorised batch (one KD-tree query, one coherence evaluation).
  Processing the wavefronts in increasing ``t`` is a valid topological order of the
  scan-line dependency graph, so the result equals the sequential scan-line result for the
  same nearest-neighbour oracle; it is not an approximation of the order.
* Nearest neighbour. ``search="kdtree"``: the ``A`` features are PCA-reduced to ``pca_dims``
  (fitted on ``A``'s features), exact duplicates are merged (blank paper and stroke interiors
  repeat a lot; which pixel represents a group of duplicates is drawn with ``seed``), and a
  ``scipy.spatial.cKDTree`` is queried with ``eps = 1`` (a (1 + eps)-approximate neighbour in
  PCA space), like the paper's ANN + PCA. ``search="static"`` is a hybrid ablation: the KD-tree
  holds only the non-causal part of the features (fine ``A`` and coarse ``A``/``A'``) and is
  queried once for all pixels of ``B`` before the sweep, so ``p_app`` ignores the causal
  ``B'`` neighbourhood (its ``d_app`` is still measured with the full feature); the
  wavefront sweep then only evaluates coherence. On ink images it is not faster than
  ``"kdtree"`` (about 5-7 s for a 512 x 512 ``B`` and a 400 x 400 ``A`` at 3 levels on two
  CPU cores, both modes). ``search="brute"`` is an exact nearest
  neighbour over all ``A`` pixels in the full feature space (slow; for checks on tiny
  images).
* No luminance remapping of ``B`` to ``A``'s statistics (ink images share them already),
  and no per-level weighting of the ``B`` vs ``B'`` blocks beyond the Gaussian kernels.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from skimage.transform import pyramid_gaussian

_LUMA = np.array([0.299, 0.587, 0.114], dtype=np.float32)
_ANN_EPS = 1.0


def _grey(img: np.ndarray) -> np.ndarray:
    """``(C, H, W)`` ink -> ``(H, W)`` float32 luminance ink (ink = 1); C in {1, 3}."""
    if img.shape[0] == 3:
        return np.tensordot(_LUMA, img.astype(np.float32), axes=1)
    return img.mean(axis=0, dtype=np.float32)


def _pyramid(img: np.ndarray, levels: int) -> list[np.ndarray]:
    """Gaussian pyramid of a ``(C, H, W)`` image, returned coarsest first (float32)."""
    pyr = pyramid_gaussian(
        img.astype(np.float64), max_layer=levels - 1, downscale=2, channel_axis=0
    )
    return [np.clip(lev, 0.0, 1.0).astype(np.float32) for lev in pyr][::-1]


def _offsets(k: int) -> np.ndarray:
    """``(k * k, 2)`` int offsets ``(dy, dx)`` of a ``k x k`` window in row-major order."""
    r = k // 2
    dy, dx = np.mgrid[-r : r + 1, -r : r + 1]
    return np.stack([dy.ravel(), dx.ravel()], axis=1)


def _gauss_sqrt_weights(k: int) -> np.ndarray:
    """Square roots of a normalised ``k x k`` Gaussian kernel (sigma = k / 4), ``(k * k,)``."""
    off = _offsets(k)
    sigma = max(k / 4.0, 0.5)
    w = np.exp(-(off**2).sum(axis=1) / (2.0 * sigma**2))
    return np.sqrt(w / w.sum()).astype(np.float32)


def _windows(img: np.ndarray, k: int) -> np.ndarray:
    """All ``k x k`` neighbourhoods of a zero-padded ``(H, W)`` image, ``(H, W, k * k)``."""
    r = k // 2
    padded = np.pad(img, r)
    win = np.lib.stride_tricks.sliding_window_view(padded, (k, k))
    return win.reshape(img.shape[0], img.shape[1], k * k)


def _coarse_at_fine(coarse: np.ndarray, k: int, shape: tuple[int, int]) -> np.ndarray:
    """Coarse ``k x k`` neighbourhoods centred at ``(y // 2, x // 2)``, ``(H * W, k * k)``."""
    win = _windows(coarse, k)
    ys = np.arange(shape[0]) // 2
    xs = np.arange(shape[1]) // 2
    return win[ys[:, None], xs[None, :]].reshape(shape[0] * shape[1], k * k)


@dataclass(frozen=True)
class _Kernels:
    """Offsets and weights shared by the features of one run."""

    fine_w: np.ndarray  # (patch * patch,) sqrt Gaussian weights
    causal_idx: np.ndarray  # (n_causal,) indices of the causal half inside the fine window
    causal_off: np.ndarray  # (n_causal, 2) offsets (dy, dx) of the causal half
    coarse_w: np.ndarray  # (coarse_patch * coarse_patch,) sqrt Gaussian weights
    patch: int
    coarse_patch: int


def _make_kernels(patch: int, coarse_patch: int) -> _Kernels:
    off = _offsets(patch)
    causal = (off[:, 0] < 0) | ((off[:, 0] == 0) & (off[:, 1] < 0))
    idx = np.flatnonzero(causal)
    return _Kernels(
        fine_w=_gauss_sqrt_weights(patch),
        causal_idx=idx,
        causal_off=off[idx],
        coarse_w=_gauss_sqrt_weights(coarse_patch),
        patch=patch,
        coarse_patch=coarse_patch,
    )


def _static_features(
    src: np.ndarray,
    coarse_src: np.ndarray | None,
    coarse_styled: np.ndarray | None,
    ker: _Kernels,
) -> np.ndarray:
    """Non-causal feature part ``[fine src | coarse src | coarse styled]``, ``(H * W, Ds)``."""
    h, w = src.shape
    parts = [_windows(src, ker.patch).reshape(h * w, -1) * ker.fine_w]
    if coarse_src is not None and coarse_styled is not None:
        parts.append(_coarse_at_fine(coarse_src, ker.coarse_patch, (h, w)) * ker.coarse_w)
        parts.append(_coarse_at_fine(coarse_styled, ker.coarse_patch, (h, w)) * ker.coarse_w)
    return np.ascontiguousarray(np.concatenate(parts, axis=1), dtype=np.float32)


def _causal_features(styled: np.ndarray, ker: _Kernels) -> np.ndarray:
    """Causal fine part of the features of a complete styled image, ``(H * W, Dc)``."""
    h, w = styled.shape
    win = _windows(styled, ker.patch).reshape(h * w, -1)
    return win[:, ker.causal_idx] * ker.fine_w[ker.causal_idx]


class _PCA:
    """Mean and leading principal axes of a set of feature rows."""

    def __init__(self, feats: np.ndarray, dims: int) -> None:
        self.mean = feats.mean(axis=0, dtype=np.float64)
        centred = feats - self.mean
        cov = centred.T @ centred / max(len(feats) - 1, 1)
        vals, vecs = np.linalg.eigh(cov)
        order = np.argsort(vals)[::-1][: min(dims, feats.shape[1])]
        self.axes = vecs[:, order].astype(np.float32)
        self.mean = self.mean.astype(np.float32)

    def __call__(self, feats: np.ndarray) -> np.ndarray:
        return (feats - self.mean) @ self.axes


class _Index:
    """Approximate nearest neighbour over the rows of a feature matrix (row ids returned)."""

    def __init__(self, feats: np.ndarray, mode: str, pca_dims: int, rng: np.random.Generator):
        self.mode = mode
        if mode == "brute":
            self.feats = feats
            return
        perm = rng.permutation(len(feats))
        _, first = np.unique(feats[perm], axis=0, return_index=True)
        self.reps = perm[np.sort(first)]
        uniq = feats[self.reps]
        self.pca = _PCA(uniq, pca_dims) if feats.shape[1] > pca_dims else None
        pts = self.pca(uniq) if self.pca is not None else uniq
        self.tree = cKDTree(pts, leafsize=16, balanced_tree=False, compact_nodes=False)

    def query(self, q: np.ndarray) -> np.ndarray:
        """Row ids of (approximate) nearest neighbours of the ``(n, D)`` queries, ``(n,)``."""
        if self.mode == "brute":
            chunk = max(1, (1 << 22) // max(self.feats.size, 1))
            out = [
                np.argmin(((self.feats[None] - q[i : i + chunk, None]) ** 2).sum(axis=2), axis=1)
                for i in range(0, len(q), chunk)
            ]
            return np.concatenate(out) if out else np.zeros(0, dtype=np.int64)
        pts = self.pca(q) if self.pca is not None else q
        _, i = self.tree.query(pts, k=1, eps=_ANN_EPS)
        return self.reps[i]


def _wavefronts(h: int, w: int, r: int) -> list[np.ndarray]:
    """Flat pixel indices grouped by ``t = (r + 1) * y + x``, increasing ``t``."""
    ys, xs = np.mgrid[0:h, 0:w]
    t = ((r + 1) * ys + xs).ravel()
    order = np.argsort(t, kind="stable")
    counts = np.bincount(t)
    return np.split(order, np.cumsum(counts)[:-1])


def _synthesise_level(
    a_feat: np.ndarray,
    a_styled_grey: np.ndarray,
    a_shape: tuple[int, int],
    b_static: np.ndarray,
    b_shape: tuple[int, int],
    index: _Index,
    static_match: np.ndarray | None,
    coherence_factor: float,
    ker: _Kernels,
    report: Callable[[float], None] | None,
) -> np.ndarray:
    """Wavefront-ordered BestMatch over one level; returns the source map ``(Hb * Wb,)``."""
    hb, wb = b_shape
    ha, wa = a_shape
    r = ker.patch // 2
    cw = ker.fine_w[ker.causal_idx]
    cdy, cdx = ker.causal_off[:, 0], ker.causal_off[:, 1]
    styled_pad = np.zeros((hb + 2 * r, wb + 2 * r), dtype=np.float32)
    src = np.full((hb, wb), -1, dtype=np.int64)
    a_styled_flat = a_styled_grey.ravel()
    fronts = _wavefronts(hb, wb, r)
    step = max(len(fronts) // 20, 1)
    for n_done, qi in enumerate(fronts):
        ys, xs = np.divmod(qi, wb)
        causal = styled_pad[ys[:, None] + r + cdy, xs[:, None] + r + cdx] * cw
        fq = np.concatenate([b_static[qi], causal], axis=1)
        p_app = index.query(fq) if static_match is None else static_match[qi]
        d_app = ((a_feat[p_app] - fq) ** 2).sum(axis=1)
        # Ashikhmin candidates s(r) + (q - r) from the synthesised causal neighbours r.
        ry, rx = ys[:, None] + cdy, xs[:, None] + cdx
        inside = (ry >= 0) & (rx >= 0) & (rx < wb)
        s_r = np.where(inside, src[np.clip(ry, 0, hb - 1), np.clip(rx, 0, wb - 1)], -1)
        sy, sx = np.divmod(np.maximum(s_r, 0), wa)
        cy, cx = sy - cdy, sx - cdx
        ok = (s_r >= 0) & (cy >= 0) & (cy < ha) & (cx >= 0) & (cx < wa)
        cand = np.where(ok, cy * wa + cx, 0)
        d_cand = ((a_feat[cand] - fq[:, None, :]) ** 2).sum(axis=2)
        d_cand[~ok] = np.inf
        best = np.argmin(d_cand, axis=1)
        rows = np.arange(len(qi))
        d_coh = d_cand[rows, best]
        p_coh = cand[rows, best]
        p = np.where(d_coh <= d_app * coherence_factor, p_coh, p_app)
        src[ys, xs] = p
        styled_pad[ys + r, xs + r] = a_styled_flat[p]
        if report is not None and (n_done % step == 0 or n_done == len(fronts) - 1):
            report((n_done + 1) / len(fronts))
    return src.ravel()


def image_analogies(
    a: np.ndarray,
    a_styled: np.ndarray,
    b: np.ndarray,
    *,
    levels: int = 3,
    patch: int = 5,
    coarse_patch: int = 3,
    kappa: float = 2.0,
    search: str = "kdtree",
    pca_dims: int = 25,
    seed: int | np.random.Generator = 0,
    progress: Callable[[int, float], None] | None = None,
) -> np.ndarray:
    """Synthesise ``B'`` with ``A : A' :: B : B'`` (Hertzmann et al. 2001).

    See the module docstring for the exact algorithm and its departures from the paper.

    Args:
        a: ``(C, Ha, Wa)`` unfiltered exemplar, ink in [0, 1] (ink = 1, paper = 0).
        a_styled: ``(C', Ha, Wa)`` styled exemplar ``A'``, same polarity and size as ``a``.
        b: ``(C, Hb, Wb)`` unfiltered target, same polarity. ``C``, ``C'`` in {1, 3}; colour
            images are matched on their luminance.
        levels: Gaussian-pyramid levels (reduced when the coarsest would be under ``patch``).
        patch: odd side of the fine neighbourhood.
        coarse_patch: odd side of the coarser-level neighbourhood.
        kappa: coherence parameter; larger favours coherent copies of ``A'``.
        search: ``"kdtree"`` (ANN on the full feature), ``"static"`` (ANN on the non-causal
            part, queried once per level) or ``"brute"`` (exact, tiny images only).
        pca_dims: PCA dimensions of the KD-tree features.
        seed: seed or Generator (only picks representatives among identical ``A`` features).
        progress: optional ``callback(level, fraction)``, level 0 = coarsest, fraction in
            (0, 1].

    Returns:
        ``B'`` as ``(C', Hb, Wb)`` float32 ink in [0, 1] (B's shape when ``C' == C``); every
        pixel is a copy of a pixel of ``A'``.
    """
    if a.ndim != 3 or a_styled.ndim != 3 or b.ndim != 3:
        raise ValueError("a, a_styled and b must be (C, H, W) arrays")
    if a.shape[1:] != a_styled.shape[1:]:
        raise ValueError(f"A {a.shape} and A' {a_styled.shape} differ in size")
    if patch % 2 == 0 or coarse_patch % 2 == 0 or patch < 1 or coarse_patch < 1:
        raise ValueError("patch and coarse_patch must be odd and positive")
    if search not in ("kdtree", "static", "brute"):
        raise ValueError(f"unknown search {search!r}")
    rng = np.random.default_rng(seed)
    min_side = min(*a.shape[1:], *b.shape[1:])
    levels = max(1, min(levels, 1 + int(np.floor(np.log2(max(min_side / patch, 1.0))))))
    ker = _make_kernels(patch, coarse_patch)

    a_pyr = _pyramid(_grey(a)[None], levels)
    b_pyr = _pyramid(_grey(b)[None], levels)
    as_pyr = _pyramid(a_styled, levels)
    as_grey_pyr = [_grey(lev) for lev in as_pyr]

    prev_b_styled: np.ndarray | None = None
    out = None
    for lev in range(levels):
        a_l, b_l = a_pyr[lev][0], b_pyr[lev][0]
        a_s_l = as_grey_pyr[lev]
        coarse_a = a_pyr[lev - 1][0] if lev > 0 else None
        coarse_as = as_grey_pyr[lev - 1] if lev > 0 else None
        coarse_b = b_pyr[lev - 1][0] if lev > 0 else None
        a_static = _static_features(a_l, coarse_a, coarse_as, ker)
        a_feat = np.ascontiguousarray(
            np.concatenate([a_static, _causal_features(a_s_l, ker)], axis=1)
        )
        b_static = _static_features(b_l, coarse_b, prev_b_styled, ker)
        if search == "static":
            index = _Index(a_static, "kdtree", pca_dims, rng)
            static_match = index.query(b_static)
        else:
            index = _Index(a_feat, search, pca_dims, rng)
            static_match = None
        factor = 1.0 + 2.0 ** (lev - (levels - 1)) * kappa

        def report(frac: float, lev: int = lev) -> None:
            if progress is not None:
                progress(lev, frac)

        src = _synthesise_level(
            a_feat,
            a_s_l,
            a_l.shape,
            b_static,
            b_l.shape,
            index,
            static_match,
            factor,
            ker,
            report if progress is not None else None,
        )
        out = as_pyr[lev].reshape(as_pyr[lev].shape[0], -1)[:, src]
        out = out.reshape(-1, *b_l.shape)
        prev_b_styled = _grey(out)
    assert out is not None
    return np.ascontiguousarray(out, dtype=np.float32)
