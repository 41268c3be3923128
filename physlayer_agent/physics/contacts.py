"""Collision outlines of objects in contact at rest: side by side, or one on others.

Two blocks standing side by side in a photo share a boundary. Their masks do not share a
pixel, but their collision pieces do: the outline runs through the boundary pixels' centres
with a half-pixel skin, a segmentation's boundary wiggles a pixel or two from row to row,
and a hull reaches the outermost of them. Overlapping pieces of a real contact either push
apart at t=0 (the scene is not at rest) or, deeper, look like an occlusion and are ghosted
(then the pushed block slides through its neighbour). So each pair that touches at rest
(:attr:`Scene.touching`) has its *collision* masks cut at one vertical line between the two
(the middle of where the boundary runs), with half a pixel left on each side of it: the
pieces start touching, not interpenetrating. The drawn cut-outs keep their full masks.

An object held by other objects (a block on two blocks) rests on all of them in the photo,
but segmented masks end a pixel or a few short of, or beyond, each other: the block's
squared-off base then overlaps one holder and floats above the other, and it tips at t=0.
So its collision base sits on its highest holder (the rows below that holder's top are cut
off) and a thin foot reaches down to each lower holder within the contact tolerance
(:func:`feet_on_holders`, at most :data:`FOOT_MAX_PX` long: the foot moves with the body, and
a long one would prop it up on whatever it slides onto; larger gaps are the settle's to
reseat): a rigid body touching every support the support graph found.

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

__all__ = ["split_pair", "collision_masks", "feet_on_holders", "reseated"]

MAX_CUT = 0.2  # a cut that would take more than this share of a mask is not a side contact
FOOT_MAX_PX = 2.0  # a foot no longer than this: it moves with the body, and a long one would prop it up elsewhere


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


def top_at(geo, x: float) -> float | None:
    """Highest point (smallest y, at its skin) of a collision geometry at column ``x``."""
    if geo.kind == "circle":
        cx, cy, r = geo.circle
        return float(cy - np.sqrt(r * r - (x - cx) ** 2)) if abs(x - cx) <= r else None
    best = None
    for poly in geo.polygons:
        p = np.asarray(poly, np.float64)
        q = np.roll(p, -1, axis=0)
        lo, hi = np.minimum(p[:, 0], q[:, 0]), np.maximum(p[:, 0], q[:, 0])
        on = (lo <= x) & (x <= hi) & (hi > lo)
        if not on.any():
            continue
        t = (x - p[on, 0]) / (q[on, 0] - p[on, 0])
        y = float((p[on, 1] + t * (q[on, 1] - p[on, 1])).min()) - geo.skin
        best = y if best is None else min(best, y)
    return best


def feet_on_holders(mask: np.ndarray, holders: list, tol: int) -> tuple[np.ndarray, list[list[tuple]]]:
    """``mask`` cut to rest on its highest holder, and one foot (a convex piece in pixel-centre
    coordinates, to be given the half-pixel skin) down to each lower holder at most ``tol``
    px below its base. ``holders``: (mask, collision geometry) of each object holding it.
    Unchanged (and no feet) when the holders do not lie under it or it would lose more than
    ``tol`` rows."""
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0 or not holders:
        return mask, []
    bottom = float(rows[-1]) + 0.5  # its lower edge
    cols = mask.any(axis=0)
    under: list[tuple[int, int, float, float]] = []  # (first col, last col, holder's top edge at each)
    for m, geo in holders:
        shared = np.flatnonzero(cols & m.any(axis=0))
        if shared.size == 0:
            continue
        tl, tr = top_at(geo, float(shared[0])), top_at(geo, float(shared[-1]))
        if tl is None or tr is None or not (bottom - tol <= min(tl, tr) and max(tl, tr) <= bottom + tol):
            continue  # not right under its base
        under.append((int(shared[0]), int(shared[-1]), tl, tr))
    if not under:
        return mask, []
    base = min(bottom, min(min(tl, tr) for _, _, tl, tr in under))  # where its lower edge may be
    last = int(np.floor(base - 0.5 + 1e-6))  # its last pixel row
    if rows[-1] - last > tol or last - int(rows[0]) < 2:
        return mask, []
    out = mask
    if last < rows[-1]:
        out = mask.copy()
        out[last + 1:] = False
    edge = last + 0.5
    # a foot's underside follows the holder's top (a tilted top would tip a flat base)
    feet = [[(float(c0), float(last)), (float(c1), float(last)), (float(c1), tr - 0.5), (float(c0), tl - 0.5)]
            for c0, c1, tl, tr in under if 0.25 < max(tl, tr) - edge <= FOOT_MAX_PX]
    return out, feet


def reseated(geo, pose: list[float]):
    """``geo`` turned by ``pose[2]`` about ``(pose[3], pose[4])`` and shifted by ``pose[:2]``:
    the outline where the t=0 settle found it at rest (:attr:`SceneObject.rest_pose`)."""
    import math

    dx, dy, a, cx, cy = pose
    c, s = math.cos(a), math.sin(a)

    def move(x: float, y: float) -> tuple[float, float]:
        return cx + c * (x - cx) - s * (y - cy) + dx, cy + s * (x - cx) + c * (y - cy) + dy

    g = geo.scaled(1.0, (0.0, 0.0))
    g.polygons = [[move(x, y) for x, y in p] for p in geo.polygons]
    if geo.circle is not None:
        x, y = move(geo.circle[0], geo.circle[1])
        g.circle = (x, y, geo.circle[2])
    g.centroid = move(*geo.centroid)
    g.bottom = geo.bottom + dy
    return g
