"""Every image PhysLayer reads or writes goes through here: one set of limits, EXIF, errors.

A picture is checked from its header before a pixel is decoded: the pixel count against
``max_pixels`` and the memory the decode needs against what the machine has, so a
decompression bomb (a 31 KB PNG that declares 16000x16000) costs nothing. Phone photos
are turned upright from their EXIF orientation, so boxes in displayed coordinates match.
Errors name the file, what is wrong and the limit; they never say whether a file exists
somewhere it is not allowed to be read (that is the caller's root check).

>>> import numpy as np, tempfile, os
>>> p = os.path.join(tempfile.mkdtemp(), "a.png")
>>> _ = open(p, "wb").write(encode_image(np.zeros((9, 12, 3), np.uint8), ".png"))
>>> read_image(p).shape
(9, 12, 3)
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from .errors import InputFileError, UserError

__all__ = ["DEFAULT_MAX_PIXELS", "Header", "read_header", "read_image", "decode_image", "encode_image",
           "available_memory", "Mode"]

DEFAULT_MAX_PIXELS = 40_000_000
Mode = Literal["rgb", "rgba", "gray", "unchanged"]
FORMATS = "PNG, JPEG, BMP, TIFF or WebP"
_BYTES_PER_BAND = {"1": 1, "L": 1, "P": 1, "RGB": 1, "RGBA": 1, "LA": 1, "CMYK": 1, "YCbCr": 1, "I;16": 2,
                   "I;16B": 2, "I;16L": 2, "I": 4, "F": 4}
# The decoded array and the working copies the stages make of it (float copies, masks).
_WORK_FACTOR = 8


@dataclass(frozen=True)
class Header:
    width: int
    height: int
    format: str
    mode: str

    @property
    def pixels(self) -> int:
        return self.width * self.height

    def decode_bytes(self) -> int:
        """The decoded RGBA array, at the stored bit depth."""
        return self.pixels * 4 * _BYTES_PER_BAND.get(self.mode, 4)


def available_memory() -> int:
    """Bytes the machine can still give (MemAvailable), or a generous guess off Linux."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError):
        pass
    return 8 << 30


def _open(source: str | Path | bytes, what: str):
    from PIL import Image, UnidentifiedImageError

    try:
        fp = io.BytesIO(source) if isinstance(source, bytes) else source
        return Image.open(fp)
    except UnidentifiedImageError:
        raise InputFileError(what, f"is not an image format that can be read ({FORMATS} expected)") from None
    except (OSError, ValueError, SyntaxError) as e:
        detail = str(e)[:120]
        raise InputFileError(what, f"is not an image format that can be read ({FORMATS} expected; {detail})") from None


def _check(h: Header, what: str, max_pixels: int) -> None:
    if h.width < 1 or h.height < 1:
        raise InputFileError(what, f"image size {h.width}x{h.height} is empty")
    if h.pixels > max_pixels:
        raise InputFileError(what, f"image is {h.width}x{h.height} = {h.pixels / 1e6:.1f} MP, over the limit of "
                                   f"{max_pixels / 1e6:.1f} MP; downscale it first")
    need = h.decode_bytes() * _WORK_FACTOR
    have = available_memory()
    if need > have // 2:
        raise InputFileError(what, f"image is {h.width}x{h.height} px; working on it needs about {need >> 20} MiB, "
                                   f"more than half of the {have >> 20} MiB this machine has free; downscale it first")


def read_header(source: str | Path | bytes, what: str | None = None) -> Header:
    """Size, format and mode from the header alone (nothing decoded)."""
    from PIL import Image

    label = what or (str(source) if not isinstance(source, bytes) else "image")
    old = Image.MAX_IMAGE_PIXELS
    Image.MAX_IMAGE_PIXELS = None  # our limits replace Pillow's bomb guard, with our message
    try:
        with _open(source, label) as im:
            return Header(im.size[0], im.size[1], im.format or "PNG", im.mode)
    finally:
        Image.MAX_IMAGE_PIXELS = old


def _file(path: str | Path, what: str | None) -> tuple[Path, str]:
    p = Path(path)
    label = what or str(p)
    try:
        st = p.stat()
    except (OSError, ValueError) as e:
        reason = getattr(e, "strerror", None) or "cannot be opened"
        raise InputFileError(label, f"no such image file ({reason})") from None
    if not p.is_file():
        raise InputFileError(label, f"is not a file (expected a {FORMATS} image)")
    if st.st_size == 0:
        raise InputFileError(label, "image file is empty (0 bytes)")
    return p, label


def read_image(path: str | Path, mode: Mode = "rgb", *, max_pixels: int = DEFAULT_MAX_PIXELS,
               what: str | None = None, exif: bool = True) -> np.ndarray:
    """Read an image file as a numpy array in RGB channel order.

    ``mode``: ``rgb`` HxWx3 uint8, ``rgba`` HxWx4 uint8, ``gray`` HxW uint8, ``unchanged``
    as stored (uint8 or uint16; grey HxW, colour RGB/RGBA).
    """
    p, label = _file(path, what)
    return _decode(p, label, mode, max_pixels, exif)


def decode_image(data: bytes, mode: Mode = "rgb", *, max_pixels: int = DEFAULT_MAX_PIXELS, what: str = "image",
                 exif: bool = True) -> np.ndarray:
    """:func:`read_image` for bytes in memory (an upload)."""
    if not data:
        raise UserError(f"{what}: the image is empty (0 bytes)")
    return _decode(data, what, mode, max_pixels, exif)


def _decode(source: Path | bytes, label: str, mode: Mode, max_pixels: int, exif: bool) -> np.ndarray:
    from PIL import Image, ImageOps

    old = Image.MAX_IMAGE_PIXELS
    Image.MAX_IMAGE_PIXELS = None
    try:
        with _open(source, label) as im:
            _check(Header(im.size[0], im.size[1], im.format or "PNG", im.mode), label, max_pixels)
            try:
                im.load()
                if exif:
                    im = ImageOps.exif_transpose(im)
                return _convert(im, mode)
            except (OSError, SyntaxError, ValueError, EOFError) as e:
                raise InputFileError(label, f"image data is truncated or corrupt ({str(e)[:120]})") from None
            except MemoryError:
                size = f"{im.size[0]}x{im.size[1]}"
                raise InputFileError(label, f"image {size} does not fit in memory; downscale it") from None
    finally:
        Image.MAX_IMAGE_PIXELS = old


def _convert(im, mode: Mode) -> np.ndarray:
    if mode == "unchanged":
        if im.mode in ("I;16", "I;16B", "I;16L", "I"):
            a = np.asarray(im)
            return a.astype(np.uint16) if a.min() >= 0 and a.max() <= 65535 else a
        if im.mode in ("L", "RGB", "RGBA"):
            return np.asarray(im).copy()
        return np.asarray(im.convert("RGBA" if "A" in im.mode or "transparency" in im.info else "RGB")).copy()
    if im.mode in ("I;16", "I;16B", "I;16L", "I", "F"):  # 16-bit/float grey: scale to 8 bits
        a = np.asarray(im).astype(np.float64)
        top = max(1.0, float(a.max()))
        im = _from_array((np.clip(a, 0, None) / top * 255).astype(np.uint8))
    target = {"rgb": "RGB", "rgba": "RGBA", "gray": "L"}[mode]
    if mode == "rgba" and im.mode == "P" and "transparency" in im.info:
        im = im.convert("RGBA")
    return np.ascontiguousarray(np.asarray(im if im.mode == target else im.convert(target)))


def _from_array(a: np.ndarray):
    from PIL import Image

    return Image.fromarray(a)


def encode_image(image, ext: str = ".png", what: str = "image") -> bytes:
    """Encode an RGB/RGBA/grey uint8 or uint16 array (RGB order) as PNG/JPEG bytes."""
    import cv2

    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] == 3:
        img = cv2.cvtColor(img, cv2.COLOR_RGB2BGR)
    elif img.ndim == 3 and img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_RGBA2BGRA)
    ok, buf = cv2.imencode(ext, img)
    if not ok:
        raise UserError(f"{what}: cannot encode an image of shape {img.shape} as {ext}")
    return buf.tobytes()
