"""Words for a segmented object: dominant colour name, shape word, a unique id.

A planner matches a sentence ("push the red ball") against these words, so they use the
plain vocabulary people type: ``red``, ``round``, ``tall``...
"""

from __future__ import annotations

import re

import numpy as np

__all__ = ["color_name", "shape_word", "describe", "slugify", "unique_id"]

# OpenCV hue is 0..180; bins of the usual colour names (upper bound, name).
_HUES = [(8, "red"), (20, "orange"), (33, "yellow"), (78, "green"), (100, "cyan"), (130, "blue"),
         (150, "purple"), (170, "pink"), (181, "red")]


def _object_pixels(rgb: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The masked pixels that show the object's own colour: the rim (mixed with the
    background) and small specular highlights left out; at most ~20k of them."""
    import cv2

    m = mask.astype(bool)
    core = cv2.erode(m.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    if core.sum() >= max(30, 0.3 * m.sum()):
        m = core
    px = rgb[m]
    if len(px) > 20000:  # a sample is plenty for a histogram
        px = px[:: len(px) // 20000 + 1]
    return px


def color_name(rgb: np.ndarray, mask: np.ndarray) -> str:
    """Dominant colour name of the masked pixels (achromatic: white / grey / black).

    Robust to what light does to a surface: small specular highlights are left out (a black
    8 ball's shine does not make it grey), and an achromatic object is named from its lit
    side (75th percentile of brightness), so a white cue ball half in shadow stays white while
    a black ball with a white number disc stays black (the disc is a minority of its pixels).
    """
    import cv2

    px = _object_pixels(rgb, mask)
    if px.size == 0:
        return "grey"
    img = px.reshape(-1, 1, 3).astype(np.uint8)
    hsv = cv2.cvtColor(img, cv2.COLOR_RGB2HSV).reshape(-1, 3).astype(np.int32)
    lab = cv2.cvtColor(img, cv2.COLOR_RGB2LAB).reshape(-1, 3).astype(np.float32)
    h, s, v = hsv[:, 0], hsv[:, 1], hsv[:, 2]
    cab = np.hypot(lab[:, 1] - 128.0, lab[:, 2] - 128.0)  # Lab chroma: warm light on white stays low
    specular = (v > 240) & (s < 40)
    if 0 < specular.mean() < 0.25:
        h, s, v, cab = h[~specular], s[~specular], v[~specular], cab[~specular]
    chroma = (cab > 20) & (s > 60) & (v > 45)
    if chroma.mean() < 0.3:
        lit = float(np.percentile(v, 75))
        return "white" if lit > 170 else "black" if lit < 70 else "grey"
    hh = h[chroma]
    bounds = np.array([b for b, _ in _HUES])
    idx = np.searchsorted(bounds, hh, side="right")
    idx = np.minimum(idx, len(_HUES) - 1)
    names = [n for _, n in _HUES]
    counts: dict[str, int] = {}
    for i, c in zip(*np.unique(idx, return_counts=True), strict=True):
        counts[names[i]] = counts.get(names[i], 0) + int(c)
    name = max(counts, key=lambda k: counts[k])
    # Dark or dull orange/yellow reads as brown to people (wood, cardboard).
    if name in ("orange", "yellow") and (float(np.median(v[chroma])) < 130 or float(np.median(cab[chroma])) < 35):
        return "brown"
    return name


def shape_word(mask: np.ndarray) -> str:
    """round | tall | flat | box | irregular, from aspect, fill and circularity."""
    import cv2

    m = mask.astype(np.uint8)
    ys, xs = np.nonzero(m)
    if len(xs) == 0:
        return "irregular"
    w = xs.max() - xs.min() + 1
    h = ys.max() - ys.min() + 1
    area = float(len(xs))
    contours, _ = cv2.findContours(m, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    perim = sum(cv2.arcLength(c, True) for c in contours) or 1.0
    circularity = 4 * np.pi * area / perim**2
    fill = area / float(w * h)
    aspect = h / float(w)
    if circularity > 0.75 and 0.7 < aspect < 1.4 and 0.70 < fill < 0.86:
        return "round"
    if fill > 0.86 and 0.4 < aspect < 2.5:
        return "box"
    if aspect >= 1.6:
        return "tall"
    if aspect <= 0.6:
        return "flat"
    return "round" if circularity > 0.7 else "irregular"


def describe(rgb: np.ndarray, mask: np.ndarray) -> tuple[str, str, str]:
    """(colour, shape, label) e.g. ('red', 'round', 'red round object')."""
    c = color_name(rgb, mask)
    s = shape_word(mask)
    return c, s, f"{c} {s} object"


def slugify(label: str) -> str:
    """An id from a label: lower case, runs of other characters -> '_' ('Red cup!' -> 'red_cup')."""
    s = re.sub(r"[^a-z0-9]+", "_", label.lower()).strip("_")
    return (s or "object")[:56]


def unique_id(label: str, taken: set[str]) -> str:
    """slugify(label), then label_2, label_3... if taken; adds the result to ``taken``."""
    base = slugify(label)
    oid, n = base, 1
    while oid in taken:
        n += 1
        oid = f"{base}_{n}"
    taken.add(oid)
    return oid
