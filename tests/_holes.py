"""Object-shaped holes cut into background regions of real photos, where the truth is known.

Shapes are hand-drawn ground-truth objects (tests/data/ground_truth.json) scaled to ``size``
px and centred at (x, y); ``edge`` marks holes that cross a straight edge (a shelf's front,
the horizon line, a flag's stripe, a table's border).
"""

from __future__ import annotations

import _ground_truth as G
import numpy as np

# photo, (photo, object) of the shape, centre x, y, size px, crosses a straight edge
HOLES = [
    ("motorcycle", ("coins", "coin_a"), 600, 105, 34, True), ("motorcycle", ("motorcycle", "tub"), 650, 176, 40, True),
    ("motorcycle", ("chelsea", "nose"), 697, 60, 30, True), ("camera", ("coins", "coin_e"), 450, 246, 36, True),
    ("camera", ("astronaut", "name_tag"), 380, 243, 40, True), ("camera", ("chelsea", "left_eye"), 430, 165, 30, True),
    ("rocket", ("coins", "coin_b"), 230, 374, 30, True), ("china", ("motorcycle", "headlight"), 490, 224, 30, True),
    ("coffee", ("chelsea", "nose"), 78, 52, 40, True), ("astronaut", ("coins", "coin_h"), 45, 330, 36, True),
    ("coffee", ("coins", "coin_c"), 530, 80, 44, False), ("coffee", ("chelsea", "right_eye"), 540, 310, 44, False),
    ("chelsea", ("coins", "coin_d"), 90, 40, 40, False), ("astronaut", ("chelsea", "nose"), 325, 40, 36, False),
    ("flower", ("motorcycle", "tub"), 100, 100, 60, False), ("flower", ("coins", "coin_a"), 560, 300, 56, False),
    ("coins", ("coins", "coin_i"), 130, 160, 16, False), ("rocket", ("astronaut", "patch"), 460, 60, 50, False),
    ("rocket", ("chelsea", "left_eye"), 150, 80, 44, False), ("motorcycle", ("coins", "coin_g"), 250, 450, 50, False),
    ("china", ("coins", "coin_f"), 450, 60, 50, False), ("camera", ("astronaut", "patch"), 420, 420, 50, False),
]


def hole_for(shape: tuple[int, int], src: tuple[str, str], cx: float, cy: float, size: int) -> np.ndarray:
    import cv2

    photo, obj = src
    rgb = G.photo(photo)
    m = G.masks_of(photo, G.load()[photo], rgb.shape[:2])[obj]
    ys, xs = np.nonzero(m)
    c = m[ys.min():ys.max() + 1, xs.min():xs.max() + 1].astype(np.uint8)
    s = size / max(c.shape)
    c = cv2.resize(c, (max(1, round(c.shape[1] * s)), max(1, round(c.shape[0] * s))), interpolation=cv2.INTER_NEAREST)
    out = np.zeros(shape, bool)
    y0, x0 = int(cy - c.shape[0] / 2), int(cx - c.shape[1] / 2)
    out[y0:y0 + c.shape[0], x0:x0 + c.shape[1]] = c.astype(bool)
    return out


def psnr(a: np.ndarray, b: np.ndarray, m: np.ndarray) -> float:
    d = (a[m].astype(np.float64) - b[m]) ** 2
    return float(10 * np.log10(255.0**2 / max(float(d.mean()), 1e-9)))


def ssim(a: np.ndarray, b: np.ndarray, m: np.ndarray) -> float:
    """Mean SSIM (grey, 7x7 windows) over the hole's pixels."""
    import cv2
    from skimage.metrics import structural_similarity

    ga, gb = cv2.cvtColor(a, cv2.COLOR_RGB2GRAY), cv2.cvtColor(b, cv2.COLOR_RGB2GRAY)
    _, full = structural_similarity(ga, gb, full=True, data_range=255)
    return float(full[m].mean())
