"""Collision outlines of objects that touch side by side: split at one line, never overlapping.

Two blocks standing side by side in a photo share a boundary. Their masks do not share a
pixel, but their collision pieces do: the outline runs through the boundary pixels' centres
with a half-pixel skin, a segmentation's boundary wiggles a pixel or two from row to row,
and a hull reaches the outermost of them. Overlapping pieces of a real contact either push
apart at t=0 (the scene is not at rest) or, deeper, look like an occlusion and are ghosted
(then the pushed block slides through its neighbour). So each pair that touches at rest
(:attr:`Scene.touching`) has its *collision* masks cut at one vertical line between the two
(the middle of where the boundary runs), with half a pixel left on each side of it: the
pieces start touching, not interpenetrating. The drawn cut-outs keep their full masks.

>>> import numpy as np
>>> a = np.zeros((10, 20), bool); a[2:8, 2:11] = True      # columns 2..10
>>> b = np.zeros((10, 20), bool); b[2:8, 10:18] = True     # columns 10..17: one shared column
>>> ca, cb = split_pair(a, b)
>>> int(np.flatnonzero(ca.any(axis=0)).max()), int(np.flatnonzero(cb.any(axis=0)).min())
(9, 11)
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["split_pair", "collision_masks"]

MAX_CUT = 0.2  # a cut that would take more than this share of a mask is not a side contact


def _boundary_cols(left: np.ndarray, right: np.ndarray) -> tuple[float, float] | None:
    """Per shared row, the right end of ``left`` and the left end of ``right``: their medians."""
    rows = np.flatnonzero(left.any(axis=1) & right.any(axis=1))
    if rows.size == 0:
        return None
    w = left.shape[1]
    lr = w - 1 - np.argmax(left[rows, ::-1], axis=1)
    rl = np.argmax(right[rows], axis=1)
    return float(np.median(lr)), float(np.median(rl))


def split_pair(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``a`` and ``b`` cut at one vertical line between them: every kept pixel centre lies at
    least half a pixel from it, so outlines with a half-pixel skin meet exactly there."""
    ca, cb = np.flatnonzero(a.any(axis=0)), np.flatnonzero(b.any(axis=0))
    if ca.size == 0 or cb.size == 0:
        return a, b
    swap = (ca.mean() > cb.mean())
    left, right = (b, a) if swap else (a, b)
    ends = _boundary_cols(left, right)
    if ends is None:
        return a, b
    cut = (ends[0] + ends[1]) / 2  # the boundary's middle
    cols = np.arange(a.shape[1])
    nl, nr = left & (cols <= cut - 0.5)[None, :], right & (cols >= cut + 0.5)[None, :]
    if (left.sum() - nl.sum()) > MAX_CUT * left.sum() or (right.sum() - nr.sum()) > MAX_CUT * right.sum():
        return a, b  # not side by side (one stands in front of the other): leave it
    return (nr, nl) if swap else (nl, nr)


def collision_masks(touching: list[list[str]], masks: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The masks physics builds shapes from: each touching pair split at its boundary (ids
    not in a pair keep their mask)."""
    out = dict(masks)
    for pair in touching:
        if len(pair) != 2 or pair[0] == pair[1] or pair[0] not in out or pair[1] not in out:
            continue
        a, b = pair
        out[a], out[b] = split_pair(out[a], out[b])
    return out
