"""Hand-drawn ground-truth masks of objects in real photos (tests/data/ground_truth.json).

Each object is a list of shapes drawn on the photo: ``poly`` (x, y vertices, image px),
``circle`` (cx, cy, r) or ``ellipse`` (cx, cy, ax, ay, angle_deg), added by default, or
removed with ``"op": "sub"``; ``{"ref": NAME, "op": "sub"}`` removes another object of the
same photo (what lies in front of it). The photos come from scikit-image and scikit-learn.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

DATA = Path(__file__).parent / "data" / "ground_truth.json"
BAND_PX = 2  # hand-drawn outlines are off by a pixel or two: IoU ignores this band


def photo(name: str) -> np.ndarray:
    """The photo as HxWx3 uint8 RGB."""
    from skimage import data

    if name in ("china", "flower"):
        from sklearn.datasets import load_sample_image

        return load_sample_image(f"{name}.jpg")
    if name == "motorcycle":
        return data.stereo_motorcycle()[0]
    a = getattr(data, name)()
    return np.ascontiguousarray(np.dstack([a] * 3) if a.ndim == 2 else a[..., :3])


def load(path: Path = DATA) -> dict[str, dict[str, list[dict]]]:
    return json.loads(path.read_text())


def _shape(shape: dict, h: int, w: int) -> np.ndarray:
    import cv2

    m = np.zeros((h, w), np.uint8)
    if "poly" in shape:
        cv2.fillPoly(m, [np.round(np.array(shape["poly"], np.float64) * 8).astype(np.int32)], 1, cv2.LINE_8, 3)
    elif "circle" in shape:
        cx, cy, r = shape["circle"]
        cv2.circle(m, (round(cx * 8), round(cy * 8)), round(r * 8), 1, -1, cv2.LINE_8, 3)
    else:
        cx, cy, ax, ay, ang = shape["ellipse"]
        cv2.ellipse(m, ((cx, cy), (2 * ax, 2 * ay), ang), 1, -1)
    return m.astype(bool)


def masks_of(name: str, objects: dict[str, list[dict]], shape: tuple[int, int]) -> dict[str, np.ndarray]:
    """Rasterise every object of one photo (refs resolved in file order)."""
    h, w = shape
    out: dict[str, np.ndarray] = {}
    for label, shapes in objects.items():
        m = np.zeros((h, w), bool)
        for s in shapes:
            part = out[s["ref"]] if "ref" in s else _shape(s, h, w)
            m = m & ~part if s.get("op") == "sub" else m | part
        out[label] = m
    return out


def band(mask: np.ndarray, px: int = BAND_PX) -> np.ndarray:
    """Pixels within ``px`` of the drawn outline (both sides)."""
    import cv2

    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * px + 1, 2 * px + 1))
    m = mask.astype(np.uint8)
    return (cv2.dilate(m, k) - cv2.erode(m, k)).astype(bool)


def banded_iou(pred: np.ndarray, truth: np.ndarray, px: int = BAND_PX) -> float:
    keep = ~band(truth, px)
    p, t = pred & keep, truth & keep
    return float((p & t).sum() / max(1, (p | t).sum()))


def truth_box(mask: np.ndarray, pad_frac: float = 0.05) -> tuple[int, int, int, int]:
    """The box a user would draw: the tight box plus 5% of its size on each side."""
    ys, xs = np.nonzero(mask)
    h, w = mask.shape
    px = max(2, round(pad_frac * (xs.max() - xs.min() + 1)))
    py = max(2, round(pad_frac * (ys.max() - ys.min() + 1)))
    return (max(0, int(xs.min()) - px), max(0, int(ys.min()) - py),
            min(w, int(xs.max()) + 1 + px), min(h, int(ys.max()) + 1 + py))


def box_mask(box: tuple[int, int, int, int], shape: tuple[int, int]) -> np.ndarray:
    m = np.zeros(shape, bool)
    x0, y0, x1, y1 = box
    m[y0:y1, x0:x1] = True
    return m
