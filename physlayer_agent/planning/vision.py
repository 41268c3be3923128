"""The photo as a vision model receives it: resized and compressed to each provider's limits.

The method's scene understanding is one pass of a vision-language model over the photo, so
the planner sends the photo itself, not only a summary of boxes. Each API has its own limits;
the image is scaled so its long side fits, then JPEG-compressed until it fits the byte limit.
Box coordinates stay in the ORIGINAL photo's pixels: the prompt says so, and the scale is
recorded with the image so a reply's boxes need no conversion.

>>> import numpy as np
>>> part = encode_image(np.zeros((1200, 3000, 3), np.uint8), IMAGE_LIMITS["anthropic"])
>>> (part.width, part.height, part.mime, part.source_size)
(1568, 627, 'image/jpeg', (3000, 1200))
"""

from __future__ import annotations

import base64
import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["ImageLimits", "IMAGE_LIMITS", "ImagePart", "encode_image"]


@dataclass(frozen=True)
class ImageLimits:
    max_side: int  # longest side sent, px
    max_bytes: int  # encoded size, bytes (before base64)


# What each API documents (2026): OpenAI scales "high detail" images into 2048 px and takes
# up to 20 MB; Anthropic recommends at most 1568 px on the long edge (larger ones are scaled
# down server-side at a cost in latency) and refuses images over 5 MB; Gemini's inline data
# must keep the whole request under 20 MB (base64 adds a third).
IMAGE_LIMITS: dict[str, ImageLimits] = {
    "openai": ImageLimits(2048, 20 * 1024 * 1024),
    "anthropic": ImageLimits(1568, 5 * 1024 * 1024),
    "gemini": ImageLimits(3072, 14 * 1024 * 1024),
}


@dataclass(frozen=True)
class ImagePart:
    """One encoded image in a message."""

    data: bytes
    mime: str
    width: int
    height: int
    source_size: tuple[int, int]  # (width, height) of the photo the boxes refer to

    @property
    def scale(self) -> float:
        """Sent px per photo px."""
        return self.width / self.source_size[0]

    def b64(self) -> str:
        return base64.b64encode(self.data).decode("ascii")

    def data_url(self) -> str:
        return f"data:{self.mime};base64,{self.b64()}"

    def digest(self) -> str:
        return hashlib.sha256(self.data).hexdigest()

    def describe(self) -> dict[str, Any]:
        """What the transcript keeps of it (never the bytes)."""
        return {"mime": self.mime, "width": self.width, "height": self.height, "bytes": len(self.data),
                "source_size": list(self.source_size), "sha256": self.digest()[:16]}


def _read(image: Any):
    import numpy as np

    if isinstance(image, (str, Path)):
        from ..perception.io import load_image

        image = load_image(image)
    arr = np.asarray(image)
    if arr.ndim == 2:
        arr = np.repeat(arr[..., None], 3, axis=2)
    if arr.dtype != np.uint8:
        arr = np.clip(arr * (255.0 if arr.max() <= 1.0 else 1.0), 0, 255).astype(np.uint8)
    return arr[..., :3]


def encode_image(image: Any, limits: ImageLimits) -> ImagePart:
    """``image``: an RGB array or a path. Scaled to ``limits.max_side`` (never up), then JPEG at
    falling quality (and, if need be, smaller sizes) until it fits ``limits.max_bytes``."""
    import cv2

    rgb = _read(image)
    h, w = rgb.shape[:2]
    scale = min(1.0, limits.max_side / max(h, w))
    while True:
        size = (max(1, round(w * scale)), max(1, round(h * scale)))
        small = rgb if size == (w, h) else cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)
        bgr = cv2.cvtColor(small, cv2.COLOR_RGB2BGR)
        for quality in (90, 80, 70, 55, 40):
            ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, quality])
            if ok and buf.size <= limits.max_bytes:
                return ImagePart(buf.tobytes(), "image/jpeg", size[0], size[1], (w, h))
        scale *= 0.7
