"""Straight line segments of a photo (OpenCV's LSD), detected once per analysis.

Both the horizon (oblique segments meeting in a vanishing point) and the supports (long
horizontal edges under objects) read them, so analyze runs the detector once.
"""

from __future__ import annotations

import numpy as np

__all__ = ["line_segments"]


def line_segments(rgb: np.ndarray, max_side: int = 512) -> np.ndarray:
    """N x 4 float64 segments (x0, y0, x1, y1) in full-image pixels."""
    import cv2

    h, w = rgb.shape[:2]
    s = min(1.0, max_side / max(h, w))
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    if s < 1:
        grey = cv2.resize(grey, (max(1, round(w * s)), max(1, round(h * s))), interpolation=cv2.INTER_AREA)
    lines = cv2.createLineSegmentDetector().detect(grey)[0]
    if lines is None:
        return np.zeros((0, 4))
    return lines.reshape(-1, 4).astype(np.float64) / s
