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


def color_name(rgb: np.ndarray, mask: np.ndarray) -> str:
    """Dominant colour name of the masked pixels (achromatic: white / grey / black)."""
    import cv2

    px = rgb[mask.astype(bool)]
    if px.size == 0:
        return "grey"
    if len(px) > 20000:  # a sample is plenty for a histogram
        px = px[:: len(px) // 20000 + 1]
    hsv = cv2.cvtColor(px.reshape(-1, 1, 3).astype(np.uint8), cv2.COLOR_RGB2HSV).reshape(-1, 3).astype(np.int32)
    h, s, v = hsv[:, 0], hsv[:, 1], hsv[:, 2]
    chroma = (s > 60) & (v > 45)
    if chroma.mean() < 0.3:
        med = float(np.median(v))
        return "white" if med > 175 else "black" if med < 60 else "grey"
    hh = h[chroma]
    bounds = np.array([b for b, _ in _HUES])
    idx = np.searchsorted(bounds, hh, side="right")
    idx = np.minimum(idx, len(_HUES) - 1)
    names = [n for _, n in _HUES]
    counts: dict[str, int] = {}
    for i, c in zip(*np.unique(idx, return_counts=True)):
        counts[names[i]] = counts.get(names[i], 0) + int(c)
    name = max(counts, key=counts.get)
    # Dark orange/red reads as brown to people.
    if name in ("orange", "yellow") and float(np.median(v[chroma])) < 130:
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
