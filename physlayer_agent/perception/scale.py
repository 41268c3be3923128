"""Metric scale from what the objects are: a mug is about 10 cm tall.

Ground-plane depth ``Z = f h / (v_b - v0)`` is exact up to the camera height ``h``, which a
single photo does not tell. Left at a guess (1 m), a table-top scene comes out ten times too
large, and everything then falls in slow motion. Objects of a standard size fix it: an object
``H_px`` tall at depth ``Z`` (computed with h = 1) is ``H_px Z / f`` metres tall at that guess,
so ``h = H_true f / (H_px Z)``; the median over the recognised objects is the estimate.
"""

from __future__ import annotations

import statistics
from collections.abc import Iterable

from ..materials import typical_height

__all__ = ["camera_height_from_sizes"]


def camera_height_from_sizes(objects: Iterable[tuple[str, float, float]], focal_px: float,
                             unit_height_m: float = 1.0) -> tuple[float, int] | None:
    """Camera height (m) from ``(label, height_px, depth_at_unit_height)`` triples, and how
    many objects voted; None when no label has a standard size."""
    votes = []
    for label, height_px, depth in objects:
        true_h = typical_height(label)
        if true_h is None or height_px < 4 or depth <= 0:
            continue
        seen_h = height_px * depth / focal_px  # metres, at the assumed camera height
        votes.append(unit_height_m * true_h / seen_h)
    if not votes:
        return None
    return float(statistics.median(votes)), len(votes)
