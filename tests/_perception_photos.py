"""Synthetic photos with known masks and geometry, shared by the perception tests."""

from __future__ import annotations

import numpy as np


def textured_background(h: int, w: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    v, u = np.mgrid[0:h, 0:w].astype(np.float32)
    base = np.stack([120 + 40 * u / w, 130 + 30 * v / h, 150 - 30 * u / w], axis=-1)
    return np.clip(base + rng.normal(0, 6, (h, w, 3)), 0, 255).astype(np.uint8)


def shapes_photo(h: int = 240, w: int = 320, seed: int = 0):
    """A photo with a red disk, a green box and a yellow tall ellipse; (rgb, {name: mask})."""
    import cv2

    rgb = textured_background(h, w, seed)
    masks = {}
    m = np.zeros((h, w), np.uint8)
    cv2.circle(m, (80, 150), 45, 1, -1)
    masks["ball"] = m.astype(bool)
    m = np.zeros((h, w), np.uint8)
    cv2.rectangle(m, (150, 110), (215, 200), 1, -1)
    masks["box"] = m.astype(bool)
    m = np.zeros((h, w), np.uint8)
    cv2.ellipse(m, (270, 120), (22, 60), 0, 0, 360, 1, -1)
    masks["bottle"] = m.astype(bool)
    rng = np.random.default_rng(seed + 1)
    for (name, col) in [("ball", (200, 40, 40)), ("box", (40, 160, 60)), ("bottle", (230, 210, 40))]:
        px = masks[name]
        rgb[px] = np.clip(np.array(col) + rng.normal(0, 5, (px.sum(), 3)), 0, 255).astype(np.uint8)
    return rgb, masks


def box_of(mask: np.ndarray, pad: int = 6) -> tuple[int, int, int, int]:
    ys, xs = np.nonzero(mask)
    h, w = mask.shape
    return max(0, xs.min() - pad), max(0, ys.min() - pad), min(w, xs.max() + 1 + pad), min(h, ys.max() + 1 + pad)


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max(1, (a | b).sum()))


def checker_floor(h: int = 240, w: int = 320, horizon: float = 60.0, f: float = 280.0, cam_h: float = 1.0,
                  square: float = 0.5) -> np.ndarray:
    """A level camera over a checkerboard floor: the exact horizon is known."""
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    rgb = np.zeros((h, w, 3), np.uint8)
    rgb[:] = (170, 180, 200)
    below = v > horizon + 1
    Z = f * cam_h / np.where(below, v - horizon, 1.0)
    X = (u - w / 2) * Z / f
    chk = ((np.floor(X / square) + np.floor(Z / square)) % 2).astype(bool)
    rgb[below & chk] = (60, 50, 40)
    rgb[below & ~chk] = (220, 210, 190)
    return rgb
