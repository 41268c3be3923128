"""Which object rests on which: a mug standing on a book touches the book, not the floor.

An object whose lowest mask pixels sit right on top of another object's mask rests on it.
It then shares that object's depth and layer (so physics lets the two collide and the top
one falls when the bottom one is removed) and gets no ground line of its own -- the
contact-row depth of the ground plane would put it far behind its support.
"""

from __future__ import annotations

import numpy as np

__all__ = ["rests_on"]


def _bottom_rows(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Columns of ``mask`` and the lowest object row in each."""
    cols = np.flatnonzero(mask.any(axis=0))
    h = mask.shape[0]
    lowest = h - 1 - np.argmax(mask[::-1, cols], axis=0)
    return cols, lowest


def rests_on(masks: dict[str, np.ndarray], min_touch: float = 0.3, gap_px: int | None = None) -> dict[str, str]:
    """``{top_id: support_id}`` for each object standing on another one.

    A rests on B when, over the columns the two share, at least ``min_touch`` of A's lowest
    pixels have B's mask within ``gap_px`` rows below them, the shared columns cover at least
    a third of A's width, and B reaches lower than A. Chains resolve to the lowest support.
    """
    ids = list(masks)
    if len(ids) < 2:
        return {}
    h = next(iter(masks.values())).shape[0]
    gap = gap_px if gap_px is not None else max(3, int(round(0.015 * h)))
    bottoms = {i: _bottom_rows(m) for i, m in masks.items() if m.any()}
    out: dict[str, str] = {}
    for a, (cols, low) in bottoms.items():
        best, best_touch = None, 0.0
        for b, mb in masks.items():
            if b == a or b not in bottoms:
                continue
            if bottoms[b][1].max() <= low.max() + 1:  # a support reaches lower than what it holds
                continue
            shared = mb[:, cols].any(axis=0)
            if shared.sum() < max(2, len(cols) / 3):
                continue
            c, r = cols[shared], low[shared]
            touch = np.zeros(len(c), bool)
            for k in range(1, gap + 1):
                rows = np.minimum(r + k, h - 1)
                touch |= mb[rows, c]
            frac = float(touch.mean())
            if frac >= min_touch and frac > best_touch:
                best, best_touch = b, frac
        if best is not None:
            out[a] = best
    # Resolve chains (cup on book on box): every object takes its lowest support's depth.
    resolved = {}
    for a in out:
        b, seen = out[a], {a}
        while b in out and b not in seen:
            seen.add(b)
            b = out[b]
        resolved[a] = b
    return resolved
