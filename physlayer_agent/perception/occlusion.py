"""Exclusive masks: a pixel belongs to one object only.

Boxes given for a cup and for the saucer under it both grab the cup's pixels. Left that way,
the saucer's cut-out carries a copy of the cup, and moving the cup leaves its twin behind.
A pixel claimed by several objects goes to the smallest of them: the smaller object is the
one in front (a cup on a saucer, a spoon on a table) far more often than not.
"""

from __future__ import annotations

import numpy as np

__all__ = ["exclusive_masks"]


def exclusive_masks(masks: list[np.ndarray], min_keep: float = 0.2) -> list[np.ndarray]:
    """Masks with overlaps resolved in favour of the smaller object.

    An object that would keep less than ``min_keep`` of its pixels (it lies almost wholly
    inside a smaller one -- a bad box, not an occlusion) keeps its own mask unchanged.
    """
    if len(masks) < 2:
        return [m.copy() for m in masks]
    areas = [int(m.sum()) for m in masks]
    order = sorted(range(len(masks)), key=lambda i: areas[i])  # smallest first
    claimed = np.zeros_like(masks[0], dtype=bool)
    out: list[np.ndarray] = [None] * len(masks)  # type: ignore[list-item]
    for i in order:
        own = masks[i] & ~claimed
        if own.sum() < min_keep * max(areas[i], 1):
            own = masks[i].copy()
        out[i] = own
        claimed |= own
    return out
