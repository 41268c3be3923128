"""Soft contact shadows on the support under each moving object.

Side view: a blurred ellipse on the support line below the object (the nearest roughly
horizontal support segment under it, else the row it rested on at t=0). It is shifted away
from the light in proportion to the object's height above the support, and it grows
fainter, wider and softer as the object rises, so a falling ball's shadow sharpens as it
lands. Top view: the object's silhouette, blurred and offset a little away from the light.

Each shadow is a small float patch (opacity 0..1) and a frame rectangle; compositing
multiplies the frame by ``1 - patch`` before the objects are drawn, so objects hide it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Shadow", "SupportLines", "support_lines", "contact_shadow", "silhouette_shadow", "strength_for"]

HORIZONTAL_KINDS = {"floor", "ground", "table", "shelf", "edge"}
FLATTEN = 0.18  # ellipse height / width: a support seen at a shallow angle


@dataclass
class Shadow:
    rect: tuple[int, int, int, int]  # x0, y0, x1, y1 in the frame
    alpha: np.ndarray  # (y1-y0) x (x1-x0) float32 opacity


@dataclass
class SupportLines:
    """Roughly horizontal support segments in output px: rows of (ax, ay, bx, by)."""

    segs: np.ndarray

    def below(self, x: float, y_bottom: float, tol: float) -> float | None:
        """Row of the nearest support under ``x`` at or below ``y_bottom - tol``."""
        if not len(self.segs):
            return None
        ax, ay, bx, by = self.segs.T
        lo, hi = np.minimum(ax, bx), np.maximum(ax, bx)
        inside = (x >= lo) & (x <= hi)
        if not inside.any():
            return None
        t = np.where(bx != ax, (x - ax) / np.where(bx != ax, bx - ax, 1.0), 0.0)
        y = ay + t * (by - ay)
        y = y[inside & (y >= y_bottom - tol)]
        return float(y.min()) if len(y) else None


def support_lines(scene, sx: float, sy: float) -> SupportLines:
    rows = []
    for s in scene.surfaces:
        if s.kind not in HORIZONTAL_KINDS:
            continue
        a, b = s.segment.a, s.segment.b
        if abs(b.y - a.y) > abs(b.x - a.x):  # steeper than 45 degrees: a wall, nothing rests on it
            continue
        rows.append(((a.x + 0.5) * sx - 0.5, (a.y + 0.5) * sy - 0.5, (b.x + 0.5) * sx - 0.5, (b.y + 0.5) * sy - 0.5))
    return SupportLines(np.array(rows, np.float64).reshape(-1, 4))


def strength_for(ambient: float) -> float:
    """Peak opacity: dark ambient light gives dark shadows."""
    return float(np.clip(0.15 + 0.5 * (1.0 - ambient), 0.15, 0.6))


def _clip_patch(patch: np.ndarray, x0: int, y0: int, fw: int, fh: int) -> Shadow | None:
    h, w = patch.shape
    cx0, cy0, cx1, cy1 = max(0, x0), max(0, y0), min(fw, x0 + w), min(fh, y0 + h)
    if cx1 <= cx0 or cy1 <= cy0:
        return None
    return Shadow((cx0, cy0, cx1, cy1), np.ascontiguousarray(patch[cy0 - y0:cy1 - y0, cx0 - x0:cx1 - x0]))


def contact_shadow(cx: float, left: float, right: float, bottom: float, support_y: float, l: np.ndarray,
                   strength: float, frame_w: int, frame_h: int) -> Shadow | None:
    """Side-view shadow of an object spanning ``left..right`` with lowest row ``bottom``."""
    import cv2

    width = max(right - left, 2.0)
    height = max(0.0, support_y - bottom)  # how far above its support the object is
    rel = height / width
    opacity = strength / (1.0 + 1.5 * rel * rel)  # fades with height
    if opacity < 0.04:  # too faint to see: skip the (wide) patch
        return None
    # Away from the light: a light up-left (l.x < 0, l.y < 0) throws the shadow right.
    shift = float(np.clip(-l[0] / max(-l[1], 0.25), -2.0, 2.0)) * height * 0.5
    ax = 0.5 * width * (0.9 + 0.35 * min(rel, 2.0))
    ay = max(1.5, ax * FLATTEN)
    sigma = 1.0 + 0.12 * ax + 0.12 * height
    m = int(np.ceil(2.5 * sigma)) + 2
    ex, ey = cx + shift, support_y
    x0, y0 = int(np.floor(ex - ax)) - m, int(np.floor(ey - ay)) - m
    w, h = int(np.ceil(2 * ax)) + 2 * m + 2, int(np.ceil(2 * ay)) + 2 * m + 2
    # A wide blur is drawn small and scaled up: a soft shape has no detail to lose, and the
    # blur's cost falls with the square of the factor.
    f = max(1.0, sigma / 1.5)
    sw, shh = max(2, int(np.ceil(w / f))), max(2, int(np.ceil(h / f)))
    fx, fy = w / sw, h / shh
    patch = np.zeros((shh, sw), np.uint8)
    sh = 4  # sub-pixel precision of cv2.ellipse
    center = (int(round((ex - x0 + 0.5) / fx * (1 << sh) - (1 << (sh - 1)))),
              int(round((ey - y0 + 0.5) / fy * (1 << sh) - (1 << (sh - 1)))))
    axes = (max(1, int(round(ax / fx * (1 << sh)))), max(1, int(round(ay / fy * (1 << sh)))))
    cv2.ellipse(patch, center, axes, 0, 0, 360, 255, -1, cv2.LINE_AA, sh)
    soft = cv2.GaussianBlur(patch.astype(np.float32) * np.float32(opacity / 255.0), (0, 0), sigma / f)
    if f > 1.0:
        soft = cv2.resize(soft, (w, h), interpolation=cv2.INTER_LINEAR)
    return _clip_patch(soft, x0, y0, frame_w, frame_h)


def silhouette_shadow(points: np.ndarray, l: np.ndarray, size: float, strength: float, frame_w: int,
                      frame_h: int) -> Shadow | None:
    """Top-view shadow: the silhouette (frame points, k x 2) blurred and pushed from the light."""
    import cv2

    off = -np.asarray(l[:2], np.float64)
    norm = float(np.hypot(*off))
    off = off / norm * 0.06 * size if norm > 1e-6 else np.zeros(2)
    pts = points + off
    sigma = 1.0 + 0.04 * size
    m = int(np.ceil(3 * sigma)) + 2
    x0, y0 = int(np.floor(pts[:, 0].min())) - m, int(np.floor(pts[:, 1].min())) - m
    x1, y1 = int(np.ceil(pts[:, 0].max())) + m + 1, int(np.ceil(pts[:, 1].max())) + m + 1
    patch = np.zeros((y1 - y0, x1 - x0), np.uint8)
    sh = 4
    poly = np.round((pts - [x0, y0]) * (1 << sh)).astype(np.int32)
    cv2.fillPoly(patch, [poly], 255, cv2.LINE_AA, sh)
    soft = cv2.GaussianBlur(patch.astype(np.float32) * np.float32(strength * 0.8 / 255.0), (0, 0), sigma)
    return _clip_patch(soft, x0, y0, frame_w, frame_h)
