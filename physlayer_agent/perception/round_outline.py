"""Round objects (headlights, coins, plates, eyes): the closed elliptic outline that spans
a tight box.

A headlight's chrome ring and dark housing have the colours of the bike round it, so the
colour cut keeps only its bright lens. But a round object's outline is one closed edge,
and a box drawn round it touches that outline on all four sides: the ellipse inscribed in
the box (give or take the margin a user leaves) runs along image edges nearly all the way
round. Where it does, its inside is object.
"""

from __future__ import annotations

import numpy as np

__all__ = ["round_outline"]

SUPPORT = 0.85  # share of the outline within 1.5 px of an image edge: a closed round outline
MAX_SHRINK = 0.16  # the outline's axes are at most this share inside the box's half-sizes
N_POINTS = 48  # points sampled round each candidate outline
_T = np.linspace(0.0, 2.0 * np.pi, N_POINTS, endpoint=False)


def _support(dist: np.ndarray, cx, cy, ax, ay, angle_deg=0.0) -> np.ndarray:
    """Share of each candidate ellipse's points within 1.5 px of an edge (``dist``: the
    distance to the nearest edge pixel)."""
    h, w = dist.shape
    a = np.radians(angle_deg)
    u, v = np.multiply.outer(ax, np.cos(_T)), np.multiply.outer(ay, np.sin(_T))
    px = np.clip((np.asarray(cx)[..., None] + u * np.cos(a) - v * np.sin(a) + 0.5).astype(int), 0, w - 1)
    py = np.clip((np.asarray(cy)[..., None] + u * np.sin(a) + v * np.cos(a) + 0.5).astype(int), 0, h - 1)
    return (dist[py, px] <= 1.5).mean(axis=-1)


def round_outline(gray: np.ndarray) -> np.ndarray | None:
    """The inside of the closed elliptic outline spanning the box ``gray`` (the box's grey
    crop), as a bool mask of its size, or None where no such outline is on the image edges.

    Inscribed ellipses (axes a little inside the box, centre a few px off) are scored by how
    much of their outline lies on Canny edges; the best is refitted to the edge pixels that
    run along it (``_refit``: sub-pixel, and tilted where the object is) and kept if that fit
    stays the size of the box and lies on edges for SUPPORT of its length."""
    import cv2

    h, w = gray.shape
    if min(h, w) < 8:
        return None
    edges = cv2.Canny(cv2.GaussianBlur(gray, (3, 3), 0), 50, 150)
    dist = cv2.distanceTransform((edges == 0).astype(np.uint8), cv2.DIST_L2, 3)
    ks = np.linspace(0.0, MAX_SHRINK, 9)
    offs = np.arange(-2, 3, 2)
    kx, ky, ox, oy = (g.ravel() for g in np.meshgrid(ks, ks, offs, offs, indexing="ij"))
    ax, ay = w / 2 * (1 - kx), h / 2 * (1 - ky)
    cx, cy = w / 2 + ox - 0.5, h / 2 + oy - 0.5
    i = int(np.argmax(_support(dist, cx, cy, ax, ay)))
    fit = _refit(gray, edges, (float(cx[i]), float(cy[i]), float(ax[i]), float(ay[i])))
    if fit is None:
        return None
    (fx, fy), (fw, fh), ang = fit
    if not 0.75 <= (fw * fh) / (4 * ax[i] * ay[i]) <= 1.25:  # the fit left the box's size
        return None
    if _support(dist, fx, fy, np.float64(fw / 2), np.float64(fh / 2), ang) < SUPPORT:
        return None
    out = np.zeros((h, w), np.uint8)
    # The fit runs through the edge pixels' centres, half a pixel outside the step between
    # object and background; a filled ellipse also takes every pixel its outline touches.
    cv2.ellipse(out, ((fx, fy), (max(1.0, fw - 1), max(1.0, fh - 1)), ang), 1, -1)
    return out.astype(bool)


def _refit(gray: np.ndarray, edges: np.ndarray, cand: tuple[float, float, float, float]):
    """fitEllipse to the edge pixels within 3 px of the candidate ellipse ``cand`` (cx, cy,
    ax, ay) that run along it (gradient within 30 degrees of its normal: the wood grain or a
    coin's relief next to the outline runs across it); None with too few."""
    import cv2

    cx, cy, ax, ay = cand
    ring = np.zeros(gray.shape, np.uint8)
    cv2.ellipse(ring, ((cx, cy), (2 * ax, 2 * ay), 0.0), 1, 7)
    ys, xs = np.nonzero((edges > 0) & (ring > 0))
    smooth = cv2.GaussianBlur(gray.astype(np.float32), (0, 0), 1.0)
    gx, gy = cv2.Sobel(smooth, cv2.CV_32F, 1, 0)[ys, xs], cv2.Sobel(smooth, cv2.CV_32F, 0, 1)[ys, xs]
    nx, ny = (xs - cx) / ax**2, (ys - cy) / ay**2
    cos = np.abs(gx * nx + gy * ny) / (np.hypot(gx, gy) * np.hypot(nx, ny) + 1e-9)
    keep = cos >= np.cos(np.radians(30))
    if keep.sum() < 10:
        return None
    return cv2.fitEllipse(np.column_stack([xs[keep], ys[keep]]).astype(np.float32))
