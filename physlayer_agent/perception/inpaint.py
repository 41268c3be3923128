"""The background with the objects removed: exemplar patches (default), xphoto shift-map,
OpenCV Telea/NS, xphoto FSR, or LaMa ONNX.

Telea and NS diffuse the hole's border inwards: a shelf's white edge becomes a bright cone,
texture becomes a blur. The default copies real patches instead, edges first (exemplar.py),
so straight edges and texture continue across the hole. It runs per hole on a crop around
it; a big hole is filled at a smaller scale and its patch offsets copied at full size.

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

__all__ = ["METHODS", "dilate_hole", "contact_shadow", "reflection", "fill_region", "inpaint", "patch_fill",
           "LamaModel"]

METHODS = ("patch", "shiftmap", "telea", "ns", "fsr")
PATCH_HOLE_PX = 2500  # larger hole parts are filled at a scale that brings them to this many pixels


def dilate_hole(mask: np.ndarray, px: int | None = None) -> np.ndarray:
    import cv2

    h, w = mask.shape
    r = px if px is not None else max(3, int(round(0.008 * max(h, w))))
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
    return cv2.dilate(mask.astype(np.uint8), k).astype(bool)


def contact_shadow(rgb: np.ndarray, mask: np.ndarray, others: np.ndarray | None = None) -> np.ndarray:
    """The dark region touching the object's base: its contact shadow, which must go with it.

    Pixels just under and beside the base that are clearly darker (Lab L below 75% of the
    surface's median a little further out) and connected to the object; capped at 30% of
    the object's area so a dark floor is not taken for a shadow.
    """
    import cv2

    h, w = mask.shape
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return np.zeros_like(mask)
    oh, ow = int(np.ptp(ys)) + 1, int(np.ptp(xs)) + 1
    y0, y1 = max(0, ys.max() - int(0.2 * oh)), min(h, ys.max() + 1 + int(0.12 * oh) + 2)
    x0, x1 = max(0, xs.min() - int(0.15 * ow)), min(w, xs.max() + 1 + int(0.15 * ow))
    ry0, ry1 = max(0, y0 - int(0.1 * oh)), min(h, y1 + int(0.3 * oh))
    rx0, rx1 = max(0, x0 - int(0.3 * ow)), min(w, x1 + int(0.3 * ow))
    lum = cv2.cvtColor(np.ascontiguousarray(rgb[ry0:ry1, rx0:rx1]), cv2.COLOR_RGB2LAB)[..., 0].astype(np.float32)
    busy = mask[ry0:ry1, rx0:rx1].copy()
    if others is not None:
        busy |= others[ry0:ry1, rx0:rx1]
    band = np.zeros_like(busy)
    band[y0 - ry0:y1 - ry0, x0 - rx0:x1 - rx0] = True
    surface = ~busy & ~band
    if surface.sum() < 20:
        return np.zeros_like(mask)
    dark = (lum < 0.75 * float(np.median(lum[surface]))) & band & ~busy
    near = cv2.dilate(mask[ry0:ry1, rx0:rx1].astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    n, lab = cv2.connectedComponents(dark.astype(np.uint8), connectivity=8)
    touching = np.unique(lab[dark & near])
    shadow = np.isin(lab, touching[touching > 0])
    out = np.zeros_like(mask)
    n_shadow = int(shadow.sum())
    if n_shadow and n_shadow <= 0.3 * len(xs):
        out[ry0:ry1, rx0:rx1] = shadow
    return out


def _ncc(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a - a.mean(), b - b.mean()
    return float((a * b).sum() / (np.sqrt((a * a).sum() * (b * b).sum()) + 1e-6))


def reflection(rgb: np.ndarray, mask: np.ndarray, others: np.ndarray | None = None, min_ncc: float = 0.35,
               depth: float = 0.5) -> np.ndarray:
    """The object's mirror image on a glossy surface under it, if there is one.

    The object mirrored about its lowest row is compared (normalised cross-correlation of
    grey levels, per column band of the mask) with what lies under that row, down to
    ``depth`` of the object's height; where it matches at least ``min_ncc`` the mirrored
    mask is the reflection (it fades with distance, so the correlation is computed on
    locally normalised values).
    """
    import cv2

    h, w = mask.shape
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return np.zeros_like(mask)
    bottom = int(ys.max())
    oh = bottom - int(ys.min()) + 1
    d = min(int(depth * oh), h - 1 - bottom)
    if d < 12:
        return np.zeros_like(mask)
    x0, x1 = int(xs.min()), int(xs.max()) + 1
    obj = mask[bottom - d + 1:bottom + 1, x0:x1][::-1]
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY).astype(np.float32)
    above = grey[bottom - d + 1:bottom + 1, x0:x1][::-1]
    below = grey[bottom + 1:bottom + 1 + d, x0:x1]
    free = ~(others[bottom + 1:bottom + 1 + d, x0:x1] if others is not None else np.zeros_like(obj))
    sel = obj & free
    # The rows next to the contact are left out of the comparison: any edge whose profile is
    # symmetric (a rim and its shadow) matches itself flipped there; a reflection goes on.
    sel[:max(2, d // 5)] = False
    if sel.sum() < 30:
        return np.zeros_like(mask)
    flipped = _ncc(above[sel], below[sel])
    # Something that simply goes on below the mask (a rocket's base, a coat under the hands)
    # matches the object unflipped as well: a mirror image must match better flipped.
    straight = _ncc(above[::-1][sel[::-1]], below[sel[::-1]])
    out = np.zeros_like(mask)
    if flipped >= min_ncc and flipped >= straight + 0.1:
        out[bottom + 1:bottom + 1 + d, x0:x1] = obj & free
    return out


def fill_region(rgb: np.ndarray, masks: list[np.ndarray]) -> np.ndarray:
    """What inpainting must replace: the objects with their soft rims, contact shadows and
    reflections on a glossy surface."""
    h, w = rgb.shape[:2]
    union = np.zeros((h, w), bool)
    for m in masks:
        union |= m
    if not union.any():
        return union
    region = dilate_hole(union)
    for m in masks:
        region |= dilate_hole(contact_shadow(rgb, m, union & ~m), 2)
        region |= dilate_hole(reflection(rgb, m, union & ~m), 2)
    return region


def _hole_crops(hole: np.ndarray, margin_k: float) -> list[tuple[int, int, int, int]]:
    """Crops (x0, y0, x1, y1) around the hole's parts, with room for source patches; parts
    whose crops overlap share one."""
    import cv2

    h, w = hole.shape
    n, _, stats, _ = cv2.connectedComponentsWithStats(hole.astype(np.uint8), connectivity=8)
    rects = []
    for i in range(1, n):
        x, y, bw, bh, _ = stats[i]
        m = int(max(16, margin_k * max(bw, bh)))
        rects.append([max(0, x - m), max(0, y - m), min(w, x + bw + m), min(h, y + bh + m)])
    merged = True
    while merged:
        merged = False
        for i in range(len(rects)):
            for j in range(i + 1, len(rects)):
                a, b = rects[i], rects[j]
                if a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]:
                    rects[i] = [min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3])]
                    del rects[j]
                    merged = True
                    break
            if merged:
                break
    return [tuple(r) for r in rects]


def _upsampled_copy(crop: np.ndarray, hole: np.ndarray, small_hole: np.ndarray, sy: np.ndarray, sx: np.ndarray,
                    small_fill: np.ndarray, source: np.ndarray | None = None) -> np.ndarray:
    """Full-resolution fill from a fill found at a smaller scale: each hole pixel copies the
    full-resolution pixels at the offsets of the four low-resolution pixels around it,
    weighted bilinearly (so texture comes back sharp where they agree, and where two copied
    patches meet they cross-fade over one low-resolution cell instead of leaving a block
    edge); where no copy lands outside the hole, the upsampled low-resolution fill."""
    import cv2

    ch, cw = hole.shape
    sh, sw = small_hole.shape
    ys, xs = np.nonzero(hole)
    fy = np.clip((ys + 0.5) * sh / ch - 0.5, 0, sh - 1)
    fx = np.clip((xs + 0.5) * sw / cw - 0.5, 0, sw - 1)
    y0, x0 = np.floor(fy).astype(int), np.floor(fx).astype(int)
    acc = np.zeros((len(ys), crop.shape[2]), np.float32)
    wsum = np.zeros(len(ys), np.float32)
    for dy, dx in ((0, 0), (0, 1), (1, 0), (1, 1)):
        ly, lx = np.minimum(y0 + dy, sh - 1), np.minimum(x0 + dx, sw - 1)
        w = (1 - np.abs(fy - ly)).clip(0, 1) * (1 - np.abs(fx - lx)).clip(0, 1)
        qy, qx = sy[ly, lx], sx[ly, lx]
        ty = np.round(ys + (qy - ly) * ch / sh).astype(int)
        tx = np.round(xs + (qx - lx) * cw / sw).astype(int)
        ok = (qy >= 0) & (ty >= 0) & (ty < ch) & (tx >= 0) & (tx < cw) & (w > 0)
        ok[ok] &= ~hole[ty[ok], tx[ok]]
        if source is not None:
            ok[ok] &= source[ty[ok], tx[ok]]
        acc[ok] += w[ok, None] * crop[ty[ok], tx[ok]].astype(np.float32)
        wsum[ok] += w[ok]
    out = crop.copy()
    up = cv2.resize(small_fill, (cw, ch), interpolation=cv2.INTER_LINEAR)
    out[ys, xs] = up[ys, xs]
    got = wsum > 1e-6
    out[ys[got], xs[got]] = np.clip(acc[got] / wsum[got, None] + 0.5, 0, 255).astype(crop.dtype)
    return out


def patch_fill(rgb: np.ndarray, hole: np.ndarray, margin_k: float = 1.0, hole_px: int = PATCH_HOLE_PX,
               method: str = "exemplar", source: np.ndarray | None = None, rounds: int | None = None) -> np.ndarray:
    """Exemplar (or xphoto shift-map) fill of ``hole`` on a crop around each part.

    A part with more than ``hole_px`` pixels is filled at a scale that brings it there, and
    the patch offsets found are then copied at full resolution. ``source`` (exemplar only)
    limits where patches may come from, ``rounds`` the voting rounds (default: the exemplar's
    own; see :func:`exemplar_fill_with_sources`).
    """
    import cv2

    from .exemplar import REFINE_ROUNDS, exemplar_fill_with_sources

    out = rgb.copy()
    for x0, y0, x1, y1 in _hole_crops(hole, margin_k):
        crop = np.ascontiguousarray(rgb[y0:y1, x0:x1])
        hm = hole[y0:y1, x0:x1]
        ch, cw = hm.shape
        s = min(1.0, math.sqrt(hole_px / max(1, int(hm.sum()))))
        small: np.ndarray = crop
        small_hole: np.ndarray = hm.astype(np.uint8)
        allowed = None if source is None else source[y0:y1, x0:x1]
        small_src = allowed
        if s < 1:
            size = (max(8, round(cw * s)), max(8, round(ch * s)))
            small = cv2.resize(crop, size, interpolation=cv2.INTER_AREA)
            small_hole = cv2.resize(small_hole, size, interpolation=cv2.INTER_NEAREST)
            small_hole = cv2.dilate(small_hole, np.ones((3, 3), np.uint8))
            if allowed is not None:  # a downscaled source pixel must be wholly inside the source
                small_src = cv2.erode(cv2.resize(allowed.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST),
                                      np.ones((3, 3), np.uint8)).astype(bool)
        if method == "shiftmap":
            src = cv2.cvtColor(small, cv2.COLOR_RGB2BGR)
            src[small_hole > 0] = 0
            dst = np.zeros_like(src)
            # xphoto takes the mask of *valid* pixels and a preallocated output.
            cv2.xphoto.inpaint(src, (1 - small_hole).astype(np.uint8), dst, cv2.xphoto.INPAINT_SHIFTMAP)
            filled = cv2.cvtColor(dst, cv2.COLOR_BGR2RGB)
            if s < 1:
                filled = cv2.resize(filled, (cw, ch), interpolation=cv2.INTER_LINEAR)
        else:
            filled, sy, sx = exemplar_fill_with_sources(small, small_hole.astype(bool), source=small_src,
                                                        rounds=REFINE_ROUNDS if rounds is None else rounds)
            if s < 1:
                filled = _upsampled_copy(crop, hm, small_hole.astype(bool), sy, sx, filled, allowed)
        region = out[y0:y1, x0:x1]
        region[hm] = filled[hm]
    return out


def inpaint(rgb: np.ndarray, hole: np.ndarray, method: str = "patch", work_side: int = 256) -> np.ndarray:
    """Fill ``hole`` (HxW bool) in ``rgb``; the pixels outside the hole are returned unchanged."""
    import cv2

    if method not in METHODS:
        raise UserError(f"--inpaint {method!r}; allowed: {', '.join(METHODS)}")
    if not hole.any():
        return rgb.copy()
    if method in ("patch", "shiftmap"):
        return patch_fill(rgb, hole, method="exemplar" if method == "patch" else "shiftmap")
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

