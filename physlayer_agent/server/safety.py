"""What the server lets a client touch: files under the configured roots, bounded inputs.

An MCP client is a program driven by a model; it may send any path or any number. So
every path goes through :class:`physlayer_agent.roots.Roots` (symlinks followed, inside a
root, one message for outside and missing). Image sizes are checked from the header before anything is decoded, so a
decompression bomb costs nothing. Every refusal is a :class:`UserError` that names the
value and what is allowed; the tool layer turns it into an ``isError`` result.
"""

from __future__ import annotations

import base64
import binascii
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputFileError, UserError
from ..roots import Roots

__all__ = ["Limits", "Roots", "ImageInput", "decode_base64_image", "check_image_bytes", "read_image_file", "IMAGE_SUFFIXES"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")
_DATA_URL = re.compile(r"^data:(image/[A-Za-z0-9.+-]+);base64,", re.IGNORECASE)


@dataclass(frozen=True)
class Limits:
    """Upper bounds on what one request may ask for (defaults fit a laptop)."""

    # base64 grows bytes by 4/3 and the HTTP transport refuses bodies over 4 MiB
    # (mcp.server.transport_security.DEFAULT_MAX_REQUEST_BODY_SIZE): 3 MB is what fits.
    max_image_bytes: int = 3_000_000
    max_request_bytes: int = 4 * 1024 * 1024
    max_file_bytes: int = 64 * 1024 * 1024  # a photo named by path (no transport limit)
    max_image_pixels: int = 40_000_000  # e.g. 8000 x 5000
    max_image_side: int = 12_000
    max_objects: int = 32
    max_steps: int = 3000
    max_frames: int = 600
    max_video_size: int = 2048
    max_instruction_chars: int = 2000
    max_attempts: int = 5

    def check_count(self, what: str, value: int, limit: int, low: int = 0) -> None:
        if value > limit or value < low:
            raise UserError(f"{what}={value} is outside this server's limits; allowed: {low} to {limit}")


@dataclass(frozen=True)
class ImageInput:
    """An image a client sent, checked: the bytes plus what the header says."""

    data: bytes
    width: int
    height: int
    format: str  # PIL's name: PNG, JPEG, ...

    @property
    def suffix(self) -> str:
        return {"JPEG": ".jpg", "PNG": ".png", "BMP": ".bmp", "TIFF": ".tif", "WEBP": ".webp"}.get(self.format, ".png")


def check_image_bytes(data: bytes, limits: Limits, what: str = "image", max_bytes: int | None = None) -> ImageInput:
    """Check size and pixel count from the header, without decoding the pixels."""
    cap = limits.max_image_bytes if max_bytes is None else max_bytes
    if len(data) == 0:
        raise UserError(f"{what}: the image is empty (0 bytes)")
    if len(data) > cap:
        raise UserError(f"{what}: {len(data)} bytes is over the limit of {cap} bytes; send a smaller or compressed image, "
                        "or a path under the server's roots")
    from ..imageio import read_header

    try:
        h = read_header(data, what)
    except InputFileError:
        raise UserError(f"{what}: not a readable image (PNG, JPEG, BMP, TIFF or WebP expected)") from None
    width, height, fmt = h.width, h.height, h.format
    if width < 1 or height < 1:
        raise UserError(f"{what}: image size {width}x{height} is empty")
    if max(width, height) > limits.max_image_side or width * height > limits.max_image_pixels:
        raise UserError(f"{what}: {width}x{height} px is over the limit (at most {limits.max_image_side} px a side and "
                        f"{limits.max_image_pixels} pixels); downscale it first")
    return ImageInput(data, width, height, fmt)


def decode_base64_image(text: str, limits: Limits, what: str = "image_base64") -> ImageInput:
    """Decode plain base64 or a ``data:image/...;base64,`` URL and check the image."""
    if not isinstance(text, str) or not text.strip():
        raise UserError(f"{what}: expected base64 text, got an empty value")
    body = _DATA_URL.sub("", text.strip(), count=1)
    # base64 grows data by 4/3: refuse before decoding anything huge.
    if len(body) > limits.max_image_bytes * 4 // 3 + 8:
        raise UserError(f"{what}: {len(body)} base64 characters decode to more than the limit of {limits.max_image_bytes} bytes")
    try:
        data = base64.b64decode("".join(body.split()), validate=True)
    except (binascii.Error, ValueError):
        raise UserError(f"{what}: not valid base64 (expected the image file's bytes in standard base64, optionally as a data: URL)") from None
    return check_image_bytes(data, limits, what)


def read_image_file(path: Path, limits: Limits, what: str = "image") -> ImageInput:
    """Read a file already confined by :meth:`Roots.resolve`, with the same checks."""
    size = path.stat().st_size
    if size > limits.max_file_bytes:
        raise UserError(f"{what}: {path.name} is {size} bytes, over the limit of {limits.max_file_bytes} bytes")
    try:
        data = path.read_bytes()
    except OSError as e:
        raise InputFileError(path, f"cannot be read ({e.strerror})") from None
    return check_image_bytes(data, limits, what, limits.max_file_bytes)
