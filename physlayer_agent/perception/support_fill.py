"""What lies under a resting object: its support's surface, not the table under everything.

The background (inpaint.py) has every object removed, so the hole of a cup moved off its
saucer would show the table in the middle of the saucer. For each object resting on
another object (the support graph's ``held_by``), the part of its hole that lies over the
support -- the support's outline completed by its convex hull, since the resting object
hid part of it -- is filled again from the support's own pixels only: its shading carried
across from the rim and its grain copied from its surface. Supports are done
first (bottom up), so a stack fills each level from the one below it.

It is for photos seen from above, where a resting object hides its support; seen from the
side an object stands above its support and hides the wall behind it (analyze calls this
for top views only). The result is a second background; synthesis uses it for a hole
while the object's supports stay put, and the plain background where a support moves or
is removed.
"""

from __future__ import annotations

import numpy as np

from .inpaint import dilate_hole

__all__ = ["support_fill", "completed_outline"]

SOURCE_ERODE_PX = 3  # the support's rim next to other objects (shadows, anti-aliasing) is no source
ELLIPSE_INSIDE = 0.97  # share of the support's mask an ellipse fit must hold to complete it
ELLIPSE_GROWTH = 1.25  # ...and at most this much area against the convex hull
MIN_PART_PX = 150  # a hole over a support smaller than this (a stray rim in a side view) keeps its fill
MIN_SOURCE_PX = 200  # a support with less of its surface showing is too little to copy from


def completed_outline(mask: np.ndarray) -> np.ndarray:
    """The support's outline with what lay on it filled in: its convex hull, grown to the
    ellipse through the hull's corners where that fits (a plate or saucer seen from above,
    whose far rim the cup hid; the hull alone would cut it off along a straight chord)."""
    import cv2

    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    out = np.zeros(mask.shape, np.uint8)
    if not contours:
        return out.astype(bool)
    hull = cv2.convexHull(np.concatenate(contours))
    cv2.fillConvexPoly(out, hull, 1)
    if len(hull) >= 5:
        ell = np.zeros_like(out)
        cv2.ellipse(ell, cv2.fitEllipse(hull), 1, -1)
        inside = float(ell[mask].mean()) if mask.any() else 0.0
        # an ellipse fits if it holds the mask and adds little beyond the hull
        if inside >= ELLIPSE_INSIDE and ell.sum() <= ELLIPSE_GROWTH * out.sum():
            out |= ell
    return out.astype(bool)


def _local_mean(rgb: np.ndarray, source: np.ndarray, sigma: float = 20.0) -> np.ndarray:
    """The mean colour of the ``source`` pixels near each pixel (normalised convolution),
    at a quarter of the resolution: it is smooth anyway."""
    import cv2

    h, w = source.shape
    size = (max(1, w // 4), max(1, h // 4))
    src = cv2.resize(source.astype(np.float32), size, interpolation=cv2.INTER_AREA)
    col = cv2.resize(rgb.astype(np.float32) * source[..., None], size, interpolation=cv2.INTER_AREA)
    wgt = cv2.GaussianBlur(src, (0, 0), sigma / 4)
    acc = cv2.GaussianBlur(col, (0, 0), sigma / 4)
    # far from any source pixel the local mean fades to the support's overall mean, not black
    overall = rgb[source].reshape(-1, 3).mean(0) if source.any() else np.zeros(3)
    eps = 0.02
    mean = np.clip((acc + eps * overall) / (wgt + eps)[..., None], 0, 255).astype(np.uint8)
    return cv2.resize(mean, (w, h), interpolation=cv2.INTER_LINEAR)


def _parts(masks: dict[str, np.ndarray], held_by: dict[str, list[str]], hole: np.ndarray, order: list[str],
           outlines: dict[str, np.ndarray]) -> list[tuple[str, np.ndarray]]:
    """(support id, the hole to fill from it) for each object support, bottom up;
    ``outlines`` collects the supports' completed outlines."""
    h, w = hole.shape
    r = 2 * max(3, int(round(0.008 * max(h, w))))  # the hole's rims and contact shadows go too
    taken = np.zeros_like(hole)
    parts: dict[str, np.ndarray] = {}
    for oid in order:
        sids = [sid for sid in held_by.get(oid, []) if sid in masks and sid != oid and oid in masks]
        near = _nearest_support(masks, sids, hole.shape)
        for k, sid in enumerate(sids):
            if sid not in outlines:
                outlines[sid] = completed_outline(masks[sid])
            # the support's own pixels are redrawn from the photo while it stays: not part
            part = hole & dilate_hole(masks[oid], r) & outlines[sid] & ~masks[sid] & ~taken & (near == k)
            if int(part.sum()) >= MIN_PART_PX:
                taken |= part
                parts[sid] = parts.get(sid, np.zeros_like(hole)) | part
    # supports lower in the stack first: what rests on them is filled from them afterwards
    rank = {oid: i for i, oid in enumerate(order)}
    return sorted(parts.items(), key=lambda kv: rank.get(kv[0], -1))


def _nearest_support(masks: dict[str, np.ndarray], sids: list[str], shape: tuple[int, ...]) -> np.ndarray:
    """Per pixel, the index in ``sids`` of the support whose own pixels are nearest. An object
    resting on two (a spoon on its saucer, leaning on the cup) lies over the one whose
    surface shows round it: the cup's completed outline (the hull over its handle) reaches
    over the spoon's bowl, but the saucer's surface is what surrounds the bowl."""
    import cv2

    if len(sids) < 2:
        return np.zeros(shape, np.int32)
    dist = [cv2.distanceTransform((~masks[sid]).astype(np.uint8), cv2.DIST_L2, 3) for sid in sids]
    return np.argmin(np.stack(dist), axis=0).astype(np.int32)


def _crop(part: np.ndarray, k: float = 0.5) -> tuple[slice, slice]:
    """The part's box grown by ``k`` of its longer side: room for the source patches."""
    ys, xs = np.nonzero(part)
    m = int(max(16, k * max(np.ptp(ys) + 1, np.ptp(xs) + 1))) + 2 * SOURCE_ERODE_PX
    h, w = part.shape
    return (slice(max(0, int(ys.min()) - m), min(h, int(ys.max()) + 1 + m)),
            slice(max(0, int(xs.min()) - m), min(w, int(xs.max()) + 1 + m)))


def _two_scale_fill(work: np.ndarray, part: np.ndarray, source: np.ndarray) -> np.ndarray:
    """``part`` of ``work`` filled as shading plus grain. A support is a smooth surface with
    its light and shadows on it (a glossy saucer, half in the cup's shadow): copying whole
    patches puts patches of different shading side by side (blocks). So the shading -- the
    picture blurred at the scale of the part -- is interpolated across the part from its
    rim (diffusion is right for smooth data), and only the grain that is left, the picture
    minus its shading, is copied as patches from the support's own surface."""
    import cv2

    ys, xs = np.nonzero(part)
    thin = max(1.0, min(float(np.ptp(ys)), float(np.ptp(xs))) + 1.0)
    sigma = float(np.clip(0.15 * thin, 1.5, 6.0))  # the grain is finer than the part
    f = work.astype(np.float32)
    valid = (~part).astype(np.float32)
    wgt = cv2.GaussianBlur(valid, (0, 0), sigma)
    shading = cv2.GaussianBlur(f * valid[..., None], (0, 0), sigma) / np.maximum(wgt, 1e-3)[..., None]
    # smooth, so interpolated at a scale where the blur is about a pixel (Telea is slow)
    h, w = part.shape
    k = max(1.0, sigma / 1.5)
    size = (max(4, round(w / k)), max(4, round(h / k)))
    small = cv2.resize(np.clip(shading, 0, 255).astype(np.uint8), size, interpolation=cv2.INTER_AREA)
    small_part = cv2.dilate(cv2.resize(part.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST),
                            np.ones((3, 3), np.uint8))
    small = cv2.inpaint(small, small_part, 3, cv2.INPAINT_TELEA)
    shading_in = shading.copy()
    shading_in[part] = cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR).astype(np.float32)[part]
    # the grain without its outliers: a speck of highlight copied into every patch is a pattern
    g = f - shading
    spread = float(np.median(np.abs(g[source]))) * 1.4826 + 1.0 if source.any() else 8.0
    grain = np.clip(np.clip(g, -3.0 * spread, 3.0 * spread) + 128.0, 0, 255).astype(np.uint8)
    grain_in = _shifted_grain(grain.astype(np.float32) - 128.0, part, source & (wgt > 0.99))
    return np.clip(shading_in + grain_in, 0, 255).astype(np.uint8)


def _shifted_grain(grain: np.ndarray, part: np.ndarray, source: np.ndarray) -> np.ndarray:
    """The grain for ``part``: the grain of the support's surface a shift away -- shifts of
    about a part's size in 8 directions, the one that finds most of the part on the surface
    first, the next ones for what it left. The grain is noise-like and low: shifted copies
    look like the surface, at no cost (patch matching on it cost ~0.1 s a part)."""
    h, w = part.shape
    ys, xs = np.nonzero(part)
    ph, pw = int(np.ptp(ys)) + 1, int(np.ptp(xs)) + 1
    shifts = []
    for k in (1.0, 1.5, 0.6, 2.0):
        for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)):
            oy, ox = round(dy * k * ph), round(dx * k * pw)
            ty, tx = ys + oy, xs + ox
            ok = (ty >= 0) & (ty < h) & (tx >= 0) & (tx < w)
            ok[ok] &= source[ty[ok], tx[ok]]
            shifts.append((int(ok.sum()), oy, ox, ok))
    out = np.zeros_like(grain)
    todo = np.ones(len(ys), bool)
    for n, oy, ox, ok in sorted(shifts, key=lambda t: -t[0]):
        take = ok & todo
        if n == 0 or not take.any():
            continue
        out[ys[take], xs[take]] = grain[ys[take] + oy, xs[take] + ox]
        todo &= ~take
        if not todo.any():
            break
    return out


def support_fill(rgb: np.ndarray, background: np.ndarray, masks: dict[str, np.ndarray], held_by: dict[str, list[str]],
                 hole: np.ndarray, order: list[str]) -> np.ndarray | None:
    """``background`` (``rgb`` with every object removed) with each
    resting object's hole over its object support refilled from
    that support's own pixels; None when no object rests on another (nothing differs).

    ``hole``: what inpainting replaced (the objects, their rims and shadows); ``order``: the
    object ids bottom up (supports before what rests on them). Works on a crop around each
    support's part.
    """
    import cv2

    outlines: dict[str, np.ndarray] = {}
    parts = _parts(masks, held_by, hole, order, outlines)
    if not parts:
        return None
    out = background.copy()
    k = np.ones((2 * SOURCE_ERODE_PX + 1,) * 2, np.uint8)
    for sid, full_part in parts:
        c = _crop(full_part)
        part, own, hl = full_part[c], masks[sid][c], hole[c]
        # the support's visible surface, away from the other objects, their rims and shadows
        others = cv2.dilate((hl & ~own).astype(np.uint8), k).astype(bool)
        source = cv2.erode(own.astype(np.uint8), k).astype(bool) & ~others & ~part
        if int(source.sum()) < MIN_SOURCE_PX:
            continue
        work = background[c].copy()
        work[source] = rgb[c][source]  # the background lost the support too: put its pixels back
        # The rest of the crop that is not the support's own surface (rims, shadows, other
        # holes, and the table beyond its outline) gets the support's local mean colour, so
        # the fill continues the support, not the table's fill.
        mean = _local_mean(rgb[c], source)
        work[~source & ~part] = mean[~source & ~part]
        filled = _two_scale_fill(work, part, source)
        out[c][part] = filled[part]
    return out
