"""What the server lets a client touch: files under the configured roots, bounded inputs.

An MCP client is a program driven by a model; it may send any path or any number. So
every image path is resolved (symlinks followed) and must land inside one of the roots;
a ``..`` component is refused outright, even when it would stay inside, so the rule is
easy to state. Image sizes are checked from the header before anything is decoded, so a
decompression bomb costs nothing. Every refusal is a :class:`UserError` that names the
value and what is allowed; the tool layer turns it into an ``isError`` result.
"""

from __future__ import annotations

import base64
import binascii
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputFileError, UserError

__all__ = ["Limits", "Roots", "ImageInput", "decode_base64_image", "check_image_bytes", "read_image_file", "IMAGE_SUFFIXES"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")
_DATA_URL = re.compile(r"^data:(image/[A-Za-z0-9.+-]+);base64,", re.IGNORECASE)


@dataclass(frozen=True)
class Limits:
    """Upper bounds on what one request may ask for (defaults fit a laptop)."""

    max_image_bytes: int = 25 * 1024 * 1024
    max_image_pixels: int = 40_000_000  # e.g. 8000 x 5000
    max_image_side: int = 12_000
    max_objects: int = 32
    max_steps: int = 3000
    max_frames: int = 600
    max_video_size: int = 2048
    max_instruction_chars: int = 2000
    max_attempts: int = 5

    def check_count(self, what: str, value: int, limit: int) -> None:
        if value > limit:
            raise UserError(f"{what}={value} is over this server's limit of {limit}; ask for {limit} or fewer")


@dataclass
class Roots:
    """The folders whose files a client may name. Relative paths resolve against the first."""

    folders: list[Path] = field(default_factory=lambda: [Path.cwd()])

    def __post_init__(self) -> None:
        if not self.folders:
            self.folders = [Path.cwd()]
        resolved = []
        for f in self.folders:
            p = Path(f).expanduser()
            if not p.is_dir():
                raise InputFileError(p, "is not a folder; --root must name an existing folder")
            resolved.append(p.resolve())
        self.folders = resolved

    def describe(self) -> str:
        return ", ".join(str(f) for f in self.folders)

    def resolve(self, path: str, what: str = "image") -> Path:
        """The real path of ``path`` if it is an existing file under a root, else UserError."""
        if not isinstance(path, str) or not path.strip():
            raise UserError(f"{what}: expected a file path, got {path!r}")
        if "\x00" in path:
            raise UserError(f"{what}: the path contains a NUL byte")
        raw = Path(os.path.expanduser(path))
        if ".." in raw.parts:
            raise UserError(f"{what}: {path!r} contains '..'; give a path under the allowed roots ({self.describe()}) without '..'")
        candidate = raw if raw.is_absolute() else self.folders[0] / raw
        # resolve() follows every symlink, so a link pointing outside is caught below.
        real = candidate.resolve()
        if not any(real == r or r in real.parents for r in self.folders):
            hint = " (a symlink there points outside)" if candidate.absolute() != real else ""
            raise UserError(f"{what}: {path!r} is outside the allowed roots{hint}; allowed: files under {self.describe()} "
                            "(start the server with --root DIR to allow another folder)")
        if not real.exists():
            raise InputFileError(path, f"no such file under the allowed roots ({self.describe()})")
        if not real.is_file():
            raise InputFileError(path, "is not a regular file")
        return real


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


def check_image_bytes(data: bytes, limits: Limits, what: str = "image") -> ImageInput:
    """Check size and pixel count from the header, without decoding the pixels."""
    if len(data) == 0:
        raise UserError(f"{what}: the image is empty (0 bytes)")
    if len(data) > limits.max_image_bytes:
        raise UserError(f"{what}: {len(data)} bytes is over the limit of {limits.max_image_bytes} bytes; send a smaller or compressed image")
    import io
    import warnings

    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(io.BytesIO(data)) as im:  # lazy: reads only the header
                width, height, fmt = im.size[0], im.size[1], im.format or "PNG"
    except (UnidentifiedImageError, Image.DecompressionBombError, Image.DecompressionBombWarning, OSError, ValueError) as e:
        if isinstance(e, (Image.DecompressionBombError, Image.DecompressionBombWarning)):
            raise UserError(f"{what}: the image declares too many pixels; allowed: at most {limits.max_image_pixels} pixels") from None
        raise UserError(f"{what}: not a readable image (PNG, JPEG, BMP, TIFF or WebP expected)") from None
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
    if size > limits.max_image_bytes:
        raise UserError(f"{what}: {path.name} is {size} bytes, over the limit of {limits.max_image_bytes} bytes")
    try:
        data = path.read_bytes()
    except OSError as e:
        raise InputFileError(path, f"cannot be read ({e.strerror})") from None
    return check_image_bytes(data, limits, what)
