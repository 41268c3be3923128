"""Reading the inputs of analyze: the photo and a user depth file, with limits.

Everything a user names is checked here, before any artifact is written, so a bad input
fails fast with a message naming the file and what is wrong (never a traceback, never a
half-written run folder).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputFileError

__all__ = ["DEFAULT_MAX_PIXELS", "load_image", "load_mask_file", "as_rgb", "load_depth_file", "fill_invalid",
           "load_supports_file"]

DEFAULT_MAX_PIXELS = 40_000_000  # 40 MP: above this GrabCut/inpainting memory gets silly
MIN_SIDE = 8  # below this there is nothing to segment (and gradients/GrabCut degenerate)


def _check_pixels(source, width: int, height: int, max_pixels: int) -> None:
    if width <= 0 or height <= 0:
        raise InputFileError(source, f"image has 0 pixels ({width}x{height}); need at least {MIN_SIDE}x{MIN_SIDE}")
    if width < MIN_SIDE or height < MIN_SIDE:
        raise InputFileError(source, f"image is only {width}x{height} pixels; need at least {MIN_SIDE}x{MIN_SIDE}")
    if width * height > max_pixels:
        raise InputFileError(
            source,
            f"image is {width}x{height} = {width * height / 1e6:.1f} MP, over the limit of "
            f"{max_pixels / 1e6:.1f} MP; downscale it first",
        )


def as_rgb(array, source: str = "<array>", max_pixels: int = DEFAULT_MAX_PIXELS) -> np.ndarray:
    """An in-memory picture -> contiguous HxWx3 uint8 RGB (grey and RGBA accepted)."""
    a = np.asarray(array)
    if a.ndim == 2:
        a = np.repeat(a[..., None], 3, axis=2)
    if a.ndim != 3 or a.shape[2] not in (1, 3, 4):
        raise InputFileError(source, f"expected an HxW, HxWx3 or HxWx4 image, got shape {a.shape}")
    _check_pixels(source, a.shape[1], a.shape[0], max_pixels)
    if a.shape[2] == 1:
        a = np.repeat(a, 3, axis=2)
    a = a[..., :3]
    if a.dtype != np.uint8:
        if np.issubdtype(a.dtype, np.floating):
            if not np.isfinite(a).all():
                raise InputFileError(source, "image contains NaN or infinite values")
            scale = 255.0 if a.max() <= 1.0 else 1.0
            a = np.clip(a * scale, 0, 255).astype(np.uint8)
        elif a.dtype == np.uint16:
            a = (a >> 8).astype(np.uint8)
        else:
            a = np.clip(a, 0, 255).astype(np.uint8)
    return np.ascontiguousarray(a)


def load_image(path: str | Path, max_pixels: int = DEFAULT_MAX_PIXELS) -> np.ndarray:
    """Read a photo as HxWx3 uint8 RGB, upright (EXIF orientation applied).

    The size and the memory it needs are checked from the header before decoding (see
    :mod:`physlayer_agent.imageio`), and decoding is forced so a truncated file fails here
    rather than yielding a half-grey picture.
    """
    from ..imageio import read_header, read_image

    p = Path(path)
    rgb = read_image(p, "rgb", max_pixels=max_pixels)
    if rgb.shape[0] < MIN_SIDE or rgb.shape[1] < MIN_SIDE:
        h = read_header(p)
        _check_pixels(p, h.width, h.height, max_pixels)
    return as_rgb(rgb, str(p), max_pixels)


def load_depth_file(path: str | Path, shape: tuple[int, int]) -> np.ndarray:
    """A user depth map: float ``.npy`` (any units, > 0 = valid) or a 16-bit PNG (millimetres).

    Returns float32 HxW; invalid pixels (<= 0, NaN, inf) are filled from the nearest valid
    ones so downstream stages see a dense map. The shape must equal the photo's.
    """
    p = Path(path)
    if not p.is_file():
        raise InputFileError(p, "no such depth file")
    if p.stat().st_size == 0:
        raise InputFileError(p, "depth file is empty (0 bytes)")
    suffix = p.suffix.lower()
    if suffix == ".npy":
        try:
            d = np.load(p, allow_pickle=False)
        except (ValueError, OSError, EOFError) as e:
            raise InputFileError(p, f"is not a readable .npy array ({e})") from None
        if d.ndim == 3 and d.shape[0] == 1:
            d = d[0]
        elif d.ndim == 3 and d.shape[-1] == 1:
            d = d[..., 0]
        if not np.issubdtype(d.dtype, np.number):
            raise InputFileError(p, f"depth array must be numeric, got dtype {d.dtype}")
        d = d.astype(np.float32)
    elif suffix == ".png":
        from ..imageio import read_image

        d = read_image(p, "unchanged", exif=False, max_pixels=max(DEFAULT_MAX_PIXELS, shape[0] * shape[1]))
        if d.ndim == 3:
            raise InputFileError(p, f"depth PNG must be single-channel 16-bit, got {d.shape[2]} channels")
        if d.dtype != np.uint16:
            raise InputFileError(p, f"depth PNG must be 16-bit (millimetres), got {d.dtype}")
        d = d.astype(np.float32) / 1000.0
    else:
        raise InputFileError(p, f"unsupported depth file type {suffix!r}; use .npy (float) or .png (16-bit)")
    if d.ndim != 2 or d.shape != tuple(shape):
        raise InputFileError(p, f"depth map has shape {tuple(d.shape)}, the image is {shape[0]}x{shape[1]} (HxW); they must match")
    valid = np.isfinite(d) & (d > 0)
    if valid.mean() < 0.01:
        raise InputFileError(p, "depth map has no usable values (need finite values > 0)")
    if not valid.all():
        # Nearest-valid fill: distance transform gives the index of the closest valid pixel.
        d = fill_invalid(d, valid)
    return np.ascontiguousarray(d, dtype=np.float32)


def fill_invalid(values: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Replace invalid pixels by the value of the nearest valid pixel."""
    import cv2

    # Each valid (zero) pixel gets its own label; every pixel learns the label of the nearest one.
    _, labels = cv2.distanceTransformWithLabels((~valid).astype(np.uint8), cv2.DIST_L2, 5,
                                                labelType=cv2.DIST_LABEL_PIXEL)
    lut = np.zeros(int(labels.max()) + 1, np.float32)
    lut[labels[valid]] = values[valid]
    return lut[labels]


def load_supports_file(path: str | Path) -> list:
    """User support geometry: a JSON list of Support objects (or ``{"supports": [...]}``)."""
    from pydantic import TypeAdapter, ValidationError

    from ..schema.scene import Support
    from ..schema.validate import load_json, pydantic_problems

    data = load_json(path)
    if isinstance(data, dict) and "supports" in data:
        data = data["supports"]
    if not isinstance(data, list):
        raise InputFileError(path, "expected a JSON list of supports ({id, kind, segment: {a, b}, layers, ...})")
    try:
        return TypeAdapter(list[Support]).validate_python(data)
    except ValidationError as e:
        probs = "; ".join(str(p) for p in pydantic_problems(e)[:5])
        raise InputFileError(path, f"is not a valid list of supports: {probs}") from None


def load_mask_file(path: str | Path, size: tuple[int, int], label: str) -> np.ndarray:
    """A user's object mask (PNG/JPEG..., non-zero or alpha = the object) as HxW bool.

    ``size`` is the photo's (height, width); the mask must match it exactly and mark at
    least one pixel.
    """
    from ..imageio import read_image

    p = Path(path)
    if not p.is_file():
        raise InputFileError(p, f"--object {label}: no such mask file")
    a = read_image(p, "unchanged", what=f"--object {label}: mask {p}")
    if a.ndim == 3:
        # RGBA with a real alpha channel: the alpha is the mask; else the brightest channel.
        a = a[..., 3] if a.shape[2] == 4 and a[..., 3].min() < a[..., 3].max() else a[..., :3].max(axis=2)
    h, w = size
    if a.shape != (h, w):
        raise InputFileError(p, f"--object {label}: mask is {a.shape[1]}x{a.shape[0]} px; the photo is {w}x{h} "
                                "(the mask must have the photo's size)")
    m = a > (127 if a.dtype == np.uint8 else 32767)
    if not m.any():
        raise InputFileError(p, f"--object {label}: the mask is empty (no pixel above half scale); "
                                "mark the object with non-zero pixels")
    return m
