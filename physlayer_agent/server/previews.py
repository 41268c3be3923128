"""Small pictures for the client: thumbnails of artifacts and a colour view of depth.

Tool results carry images inline (base64), so they are downscaled to a few hundred pixels
and JPEG-encoded: a model sees the scene, the transport stays light. Full-size files stay
readable as resources.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputFileError
from ..rundir import RunDir

__all__ = ["thumbnail", "depth_preview", "DEPTH_PREVIEW"]

DEPTH_PREVIEW = "depth_preview.png"


def thumbnail(path: Path, max_side: int = 512, quality: int = 85) -> tuple[bytes, str]:
    """(encoded bytes, mime type) of the picture at ``path``, longest side <= max_side."""
    import cv2

    from ..imageio import read_image

    img = read_image(path, "unchanged", exif=False)
    if img.dtype != np.uint8:
        img = (img >> 8).astype(np.uint8)
    if img.ndim == 3:  # RGB(A) -> OpenCV's BGR(A) for the encoder
        img = cv2.cvtColor(img, cv2.COLOR_RGBA2BGRA if img.shape[2] == 4 else cv2.COLOR_RGB2BGR)
    h, w = img.shape[:2]
    s = max_side / max(h, w)
    if s < 1:
        img = cv2.resize(img, (max(1, round(w * s)), max(1, round(h * s))), interpolation=cv2.INTER_AREA)
    if img.ndim == 3 and img.shape[2] == 4:  # keep transparency (sprites, masks over alpha)
        ok, buf = cv2.imencode(".png", img)
        return buf.tobytes(), "image/png"
    ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:  # pragma: no cover - cv2 encodes any 8-bit image
        raise InputFileError(path, "cannot be encoded as JPEG")
    return buf.tobytes(), "image/jpeg"


def depth_preview(run: RunDir, depth_rel: str = "depth.npy") -> Path:
    """Write (once per depth file) a colour picture of the depth map: near = warm, far = cool."""
    import cv2

    src = run.file(depth_rel)
    out = run.file(DEPTH_PREVIEW)
    if not src.is_file():
        raise InputFileError(src, "no depth map in this run yet; call analyze_scene or estimate_depth first")
    if out.is_file() and out.stat().st_mtime >= src.stat().st_mtime:
        return out
    depth = np.load(src, allow_pickle=False).astype(np.float32)
    finite = np.isfinite(depth)
    if not finite.any():
        norm = np.zeros(depth.shape, np.uint8)
    else:
        lo, hi = np.percentile(depth[finite], [2, 98])
        scaled = (np.clip(depth, lo, hi) - lo) / max(float(hi - lo), 1e-9)
        norm = (255 * (1 - np.where(finite, scaled, 1))).astype(np.uint8)  # near = bright
    colour = cv2.applyColorMap(norm, cv2.COLORMAP_TURBO)
    run.write_image(DEPTH_PREVIEW, cv2.cvtColor(colour, cv2.COLOR_BGR2RGB), stage="preview")
    return out
