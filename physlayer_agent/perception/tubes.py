"""Thin structures (tripod legs, poles, rods): long pairs of parallel straight edges.

GrabCut needs the object's colours to differ from the background's, and a box round a
tripod is nine parts grass: its legs are a tenth of the box, grey like the ground, so the
colour models take the grass between them. A tube shows instead as two long straight edges
a few pixels apart. Line segments (FastLineDetector) are paired each with its nearest
parallel partner; the strip between a pair is object, and so is the colour cut close to a
tube's ends (hubs, joints, feet).
"""

from __future__ import annotations

import numpy as np

__all__ = ["tube_mask", "thin_structure"]

MAX_ANGLE_DEG = 4.0  # two edges of one tube are parallel to within this
MAX_WIDTH = 0.08  # a tube is at most this share of the box's smaller side wide
MIN_TUBE = 0.25  # a tube runs at least this share of the box's larger side
MIN_ASPECT = 10.0  # and at least this many times its width (a text stroke is not a tube)
END_REACH = 3.0  # hubs and feet: the colour cut within this many tube widths of a tube's end
MIN_TOTAL = 2.5  # thin-structure path: the tubes together run this many box lengths (legs)


def _segments(gray: np.ndarray) -> np.ndarray:
    import cv2

    h, w = gray.shape
    fld = cv2.ximgproc.createFastLineDetector(max(8, int(0.1 * max(h, w))), 1.5, 30, 60, 3, True)
    ls = fld.detect(gray)
    if ls is None:
        return np.zeros((0, 4), np.float64)
    ls = ls.reshape(-1, 4).astype(np.float64)
    # A strip is no longer than its shorter edge: shorter segments cannot make a tube.
    return ls[np.hypot(ls[:, 2] - ls[:, 0], ls[:, 3] - ls[:, 1]) >= MIN_TUBE * max(h, w)]


def _strip(a: np.ndarray, b: np.ndarray, max_w: float) -> tuple[float, np.ndarray] | None:
    """(width, quadrilateral) between segments ``a`` and ``b`` where they run side by side
    as the two edges of one tube, else None."""
    da, db = a[2:] - a[:2], b[2:] - b[:2]
    la, lb = float(np.linalg.norm(da)), float(np.linalg.norm(db))
    if la < 1 or lb < 1:
        return None
    u, ub = da / la, db / lb
    if abs(u @ ub) < np.cos(np.radians(MAX_ANGLE_DEG)):
        return None
    n = np.array([-u[1], u[0]])
    width = abs(((b[:2] + b[2:]) / 2 - a[:2]) @ n)
    if width < 2 or width > max_w:
        return None
    tb = sorted(((b[:2] - a[:2]) @ u, (b[2:] - a[:2]) @ u))
    lo, hi = max(0.0, tb[0]), min(la, tb[1])
    if hi - lo < 0.5 * min(la, lb):
        return None

    def on_b(t: float) -> np.ndarray:
        return b[:2] + ub * ((t - (b[:2] - a[:2]) @ u) / (ub @ u))

    return width, np.array([a[:2] + u * lo, a[:2] + u * hi, on_b(hi), on_b(lo)])


def _pairs(gray: np.ndarray) -> list[tuple[float, np.ndarray]]:
    """(width, quadrilateral) of each tube: every segment with its nearest parallel partner,
    kept where the strip is long (a quarter of the box) and thin (10x longer than wide)."""
    h, w = gray.shape
    ls = _segments(gray)
    max_w = max(3.0, MAX_WIDTH * min(h, w))
    best: dict[int, tuple[float, np.ndarray]] = {}
    for i in range(len(ls)):
        for j in range(len(ls)):
            s = _strip(ls[i], ls[j], max_w) if i != j else None
            if s is not None and s[0] < best.get(i, (np.inf,))[0]:
                best[i] = s
    return [(wd, poly) for wd, poly in best.values()
            if np.linalg.norm(poly[1] - poly[0]) >= max(MIN_TUBE * max(h, w), MIN_ASPECT * wd)]


def tube_mask(gray: np.ndarray, pairs: list | None = None) -> tuple[np.ndarray, float]:
    """The tubes in a box's grey crop (bool mask) and their total length in px."""
    import cv2

    out = np.zeros(gray.shape, np.uint8)
    total = 0.0
    for _, poly in _pairs(gray) if pairs is None else pairs:
        cv2.fillConvexPoly(out, np.round(poly).astype(np.int32), 1)
        total += float(np.linalg.norm(poly[1] - poly[0]))
    # The strip's corners are rounded inward: one pixel back to the edges themselves.
    return cv2.dilate(out, np.ones((3, 3), np.uint8)).astype(bool), total


def _tube_ends(shape: tuple[int, ...], pairs: list) -> np.ndarray:
    """Discs of END_REACH tube widths round each tube's two ends: where hubs, joints and
    feet sit."""
    import cv2

    out = np.zeros(shape[:2], np.uint8)
    for wd, poly in pairs:
        for p in ((poly[0] + poly[3]) / 2, (poly[1] + poly[2]) / 2):
            cv2.circle(out, (int(p[0]), int(p[1])), int(END_REACH * wd), 1, -1)
    return out.astype(bool)


def thin_structure(gray: np.ndarray, mask: np.ndarray) -> np.ndarray | None:
    """The thin structure, where the box holds one that ``mask`` (a colour-based cut of the
    same crop) overfills: tubes that run several box lengths together and cover less than
    half the mask. Else None. At the tubes' ends (a tripod's hub and feet, which are not
    tubes) the colour cut is kept."""
    h, w = gray.shape
    pairs = _pairs(gray)
    tubes, total = tube_mask(gray, pairs)
    if total < MIN_TOTAL * max(h, w) or tubes.sum() >= 0.5 * max(1, int(mask.sum())):
        return None
    return tubes | (mask & _tube_ends(gray.shape, pairs))
