"""The background with the objects removed: OpenCV Telea/NS, xphoto FSR, or LaMa ONNX.

The object masks are dilated first so the halo of object-coloured pixels at the outline
(anti-aliasing, segmentation slack) is filled too, not smeared into the background.
Telea/NS on large holes is slow at full size, so the hole is filled at a working resolution
and only the hole is pasted back into the full-size photo.

Note the two mask conventions: ``cv2.inpaint`` takes the *hole* (non-zero = fill),
``cv2.xphoto.inpaint`` the *valid* pixels (non-zero = keep).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InputFileError, UserError
from .onnx_models import load_session, static_hw

__all__ = ["METHODS", "dilate_hole", "inpaint", "LamaModel"]

METHODS = ("telea", "ns", "fsr")


def dilate_hole(mask: np.ndarray, px: int | None = None) -> np.ndarray:
    import cv2

    h, w = mask.shape
    r = px if px is not None else max(3, int(round(0.008 * max(h, w))))
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
    return cv2.dilate(mask.astype(np.uint8), k).astype(bool)


def inpaint(rgb: np.ndarray, hole: np.ndarray, method: str = "telea", work_side: int = 256) -> np.ndarray:
    """Fill ``hole`` (HxW bool) in ``rgb``; the pixels outside the hole are returned unchanged."""
    import cv2

    if method not in METHODS:
        raise UserError(f"--inpaint {method!r}; allowed: {', '.join(METHODS)}")
    if not hole.any():
        return rgb.copy()
    h, w = hole.shape
    # Telea/NS cost grows with the hole's pixel count: big holes are filled coarser (their
    # fill is smooth anyway), keeping the fill at ~20k pixels.
    s = min(1.0, work_side / max(h, w), math.sqrt(20_000 / max(1, int(hole.sum()))))
    small, small_hole = rgb, hole.astype(np.uint8)
    if s < 1:
        size = (max(1, round(w * s)), max(1, round(h * s)))
        small = cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)
        small_hole = cv2.resize(small_hole, size, interpolation=cv2.INTER_NEAREST)
        # A hole pixel lost in the downscale would leave object colour behind.
        small_hole = cv2.dilate(small_hole, np.ones((3, 3), np.uint8))
    bgr = cv2.cvtColor(small, cv2.COLOR_RGB2BGR)
    if method == "fsr":
        dst = np.zeros_like(bgr)
        cv2.xphoto.inpaint(bgr, (1 - small_hole).astype(np.uint8), dst, cv2.xphoto.INPAINT_FSR_FAST)
        filled = dst
    else:
        flag = cv2.INPAINT_TELEA if method == "telea" else cv2.INPAINT_NS
        filled = cv2.inpaint(bgr, small_hole * 255, 3, flag)
    filled = cv2.cvtColor(filled, cv2.COLOR_BGR2RGB)
    if s < 1:
        filled = cv2.resize(filled, (w, h), interpolation=cv2.INTER_LINEAR)
    out = rgb.copy()
    out[hole] = filled[hole]
    return out


class LamaModel:
    """LaMa ONNX: ``image`` [1,3,H,W] RGB in [0,1] and ``mask`` [1,1,H,W] (1 = hole) -> ``output``.

    Fixed-size exports (usually 512x512) get the photo resized to their size; the output
    (0-1 or 0-255, detected) is resized back and used inside the hole only.
    """

    def __init__(self, path: str | Path, size: int = 512):
        self.path = Path(path)
        self.session = load_session(path, "LaMa inpainting", needs=({"image", "mask"},))
        self.size = size
        self.name = self.path.name

    def __call__(self, rgb: np.ndarray, hole: np.ndarray) -> np.ndarray:
        import cv2

        h, w = hole.shape
        fixed = static_hw(self.session, "image")
        ih, iw = fixed if fixed else (max(8, (h * self.size // max(h, w)) // 8 * 8), max(8, (w * self.size // max(h, w)) // 8 * 8))
        x = cv2.resize(rgb, (iw, ih), interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0
        m = cv2.resize(hole.astype(np.uint8), (iw, ih), interpolation=cv2.INTER_NEAREST).astype(np.float32)
        feeds = {"image": np.ascontiguousarray(x.transpose(2, 0, 1)[None]), "mask": m[None, None]}
        try:
            out = self.session.run(None, feeds)[0]
        except Exception as e:
            raise InputFileError(self.path, f"LaMa model failed on a {iw}x{ih} input ({str(e).splitlines()[0][:200]})") from None
        out = np.asarray(out, np.float32)
        if out.ndim != 4 or out.shape[1] != 3:
            raise InputFileError(self.path, f"LaMa output has shape {out.shape}; expected [1,3,H,W]")
        img = out[0].transpose(1, 2, 0)
        if img.max() <= 1.5:  # some exports return 0-1, others 0-255
            img = img * 255.0
        img = cv2.resize(np.clip(img, 0, 255).astype(np.uint8), (w, h), interpolation=cv2.INTER_LINEAR)
        res = rgb.copy()
        res[hole] = img[hole]
        return res

