"""Embedded segmentation: box- or point-seeded GrabCut at a working resolution, refined
by a full-resolution watershed; automatic proposals when nothing is given.

GrabCut costs about 1 s per object at 512x512 on this kind of CPU, almost all of it in the
GMM/graph-cut iterations, so it runs on a crop of the box downscaled to ``work_side``
pixels. Upsampling that mask blurs the outline by ~1/scale px; a watershed on the
full-resolution crop, seeded with the eroded mask (object) and the dilated complement
(background), puts the outline back on the image edges in a few milliseconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Segmentation", "segment_box", "segment_point", "propose_objects", "mask_score"]


@dataclass
class Segmentation:
    mask: np.ndarray  # HxW bool, full image size
    score: float  # 0..1, how well the mask separates from its surroundings
    box: tuple[int, int, int, int]  # the box the segmenter used (x0, y0, x1, y1)


def _clip_box(box, w: int, h: int) -> tuple[int, int, int, int]:
    x0, y0, x1, y1 = box
    x0 = int(np.clip(np.floor(x0), 0, w - 1))
    y0 = int(np.clip(np.floor(y0), 0, h - 1))
    x1 = int(np.clip(np.ceil(x1), x0 + 1, w))
    y1 = int(np.clip(np.ceil(y1), y0 + 1, h))
    return x0, y0, x1, y1


def _largest_parts(mask: np.ndarray, keep_frac: float = 0.15) -> np.ndarray:
    """Keep connected parts at least ``keep_frac`` of the largest (drops GrabCut speckle)."""
    import cv2

    n, lab, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n <= 2:
        return mask.astype(bool)
    areas = stats[1:, cv2.CC_STAT_AREA]
    keep = np.nonzero(areas >= keep_frac * areas.max())[0] + 1
    return np.isin(lab, keep)


def _fill_small_holes(mask: np.ndarray, max_frac: float = 0.01) -> np.ndarray:
    """Fill holes smaller than ``max_frac`` of the mask (a cup handle's hole stays)."""
    import cv2

    inv = (~mask).astype(np.uint8)
    n, lab, stats, _ = cv2.connectedComponentsWithStats(inv, connectivity=4)
    out = mask.copy()
    limit = max_frac * max(1, int(mask.sum()))
    h, w = mask.shape
    for i in range(1, n):
        x, y, bw, bh, a = stats[i]
        touches = x == 0 or y == 0 or x + bw == w or y + bh == h
        if not touches and a <= limit:
            out[lab == i] = True
    return out


def mask_score(rgb: np.ndarray, mask: np.ndarray, box) -> float:
    """1 - histogram intersection of the object's colours and a ring around it (0..1)."""
    import cv2

    h, w = mask.shape
    x0, y0, x1, y1 = _clip_box(box, w, h)
    pad = max(4, int(0.1 * max(x1 - x0, y1 - y0)))
    X0, Y0, X1, Y1 = max(0, x0 - pad), max(0, y0 - pad), min(w, x1 + pad), min(h, y1 + pad)
    m = mask[Y0:Y1, X0:X1].astype(np.uint8)
    if m.sum() == 0:
        return 0.0
    ring = cv2.dilate(m, np.ones((2 * pad + 1, 2 * pad + 1), np.uint8)) & (1 - m)
    if ring.sum() == 0:
        return 0.5
    crop = np.ascontiguousarray(rgb[Y0:Y1, X0:X1])
    hf = cv2.calcHist([crop], [0, 1, 2], m, [8, 8, 8], [0, 256] * 3)
    hb = cv2.calcHist([crop], [0, 1, 2], ring, [8, 8, 8], [0, 256] * 3)
    hf /= hf.sum()
    hb /= hb.sum()
    return float(np.clip(1.0 - np.minimum(hf, hb).sum(), 0.0, 1.0))


def _run_grabcut(small: np.ndarray, gc: np.ndarray, iters: int, models: list | None = None) -> np.ndarray:
    """GrabCut from an initial label mask (not modified); the object pixels. ``models``, if
    given, receives GrabCut's (background, object) colour GMMs."""
    import cv2

    gc = gc.copy()
    bgd = np.zeros((1, 65), np.float64)
    fgd = np.zeros((1, 65), np.float64)
    try:
        # GrabCut seeds its colour models' k-means from OpenCV's per-thread RNG: reseed it so
        # the same photo and box give the same mask whatever ran before on this thread.
        cv2.setRNGSeed(0x5EED)
        cv2.grabCut(small, gc, None, bgd, fgd, iters, cv2.GC_INIT_WITH_MASK)
        if models is not None:
            models[:] = [bgd, fgd]
        return (gc == cv2.GC_FGD) | (gc == cv2.GC_PR_FGD)
    except cv2.error:
        # Degenerate colour statistics (a flat box): fall back to the box itself.
        return gc != cv2.GC_BGD


def gmm_loglik(model: np.ndarray, px: np.ndarray) -> np.ndarray:
    """Log-likelihood of pixels (N x 3) under one of GrabCut's 5-component GMMs (1 x 65:
    weights, means, covariances)."""
    m = model.ravel()
    k = 5
    w, mu, cov = m[:k], m[k:4 * k].reshape(k, 3), m[4 * k:].reshape(k, 3, 3)
    x = px.astype(np.float64)
    out = np.full(len(x), -np.inf)
    for i in range(k):
        if w[i] <= 0:
            continue
        c = cov[i] + np.eye(3) * 1e-3
        d = x - mu[i]
        inv = np.linalg.inv(c)
        q = np.einsum("ni,ij,nj->n", d, inv, d)
        ll = np.log(w[i]) - 0.5 * (q + np.log(np.linalg.det(c)) + 3 * np.log(2 * np.pi))
        out = np.logaddexp(out, ll)
    return out


TIGHT_INSET = 0.08  # a user's box is drawn within this share of the object's size of its edges
# A box-shaped object fills about half of its box's corners outside the inscribed ellipse
# (with a user's 5% margin); a round one none: the colour cut may fill at most half of half.
ROUND_CORNERS = 0.25
ROUND_LOST = 0.05  # the share of a round outline the colour cut must miss before it is added
MIN_MISSED = 0.03  # share of the box's rows + columns the mask must miss before seeds are added


def _missing_lines(fg: np.ndarray, rect: tuple[int, int, int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of the tight box (inset by TIGHT_INSET) that the mask does not cross."""
    bx0, by0, bx1, by1 = rect
    iy, ix = int(TIGHT_INSET * (by1 - by0)), int(TIGHT_INSET * (bx1 - bx0))
    inner = fg[by0:by1, bx0:bx1]
    row_hit = np.asarray(inner.any(axis=1), bool)
    col_hit = np.asarray(inner.any(axis=0), bool)
    rows = np.zeros(fg.shape[0], bool)
    cols = np.zeros(fg.shape[1], bool)
    rows[by0 + iy:by1 - iy] = ~row_hit[iy:by1 - by0 - iy]
    cols[bx0 + ix:bx1 - ix] = ~col_hit[ix:bx1 - bx0 - ix]
    return rows, cols


def _region_seeds(small: np.ndarray, allowed: np.ndarray, rect: tuple[int, int, int, int],
                  rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Whole colour regions (graph segmentation) that lie inside the box and cross a missed
    row or column: the cup's red body, one region apart from the red saucer round it
    (the saucer's region runs out of the cup's box, so it is not taken)."""
    import cv2

    bx0, by0, bx1, by1 = rect
    gs = cv2.ximgproc.segmentation.createGraphSegmentation(sigma=0.8, k=300, min_size=max(20, small.size // 3 // 500))
    lab = gs.processImage(cv2.cvtColor(small, cv2.COLOR_RGB2BGR))
    inbox = np.zeros(lab.shape, bool)
    inbox[by0:by1, bx0:bx1] = True
    crosses = rows[:, None] | cols[None, :]
    n = int(lab.max()) + 1
    total = np.bincount(lab.ravel(), minlength=n)
    inside = np.bincount(lab[inbox & allowed], minlength=n)
    hits = np.bincount(lab[crosses & inbox], minlength=n)
    box_area = (by1 - by0) * (bx1 - bx0)
    good = (inside >= 0.9 * total) & (hits > 0) & (total <= 0.5 * box_area)
    return good[lab] & allowed


def _tightness_seeds(small: np.ndarray, fg: np.ndarray, models: list, rect: tuple[int, int, int, int],
                     allowed: np.ndarray | None = None) -> np.ndarray:
    """Certain-object seeds that make the mask touch every row and column of a tight box.

    A box drawn around an object touches it on all four sides, so each of its rows and
    columns (but for a thin margin) crosses the object. Where the mask misses some, the
    colour regions wholly inside the box that cross them are seeded, and in each line still
    missed, the pixel the colour models find most object-like.
    """
    bx0, by0, bx1, by1 = rect
    seeds = np.zeros_like(fg)
    if len(models) != 2:
        return seeds
    allowed = np.ones_like(fg) if allowed is None else allowed
    rows, cols = _missing_lines(fg, rect)
    if rows.sum() + cols.sum() < MIN_MISSED * ((by1 - by0) + (bx1 - bx0)):
        return seeds  # a line or two: a gap in the outline (a roof's finial), not a lost part
    seeds |= _region_seeds(small, allowed, rect, rows, cols)
    rows, cols = _missing_lines(fg | seeds, rect)
    sub = small[by0:by1, bx0:bx1].reshape(-1, 3)
    score = (gmm_loglik(models[1], sub) - gmm_loglik(models[0], sub)).reshape(by1 - by0, bx1 - bx0)
    score[~allowed[by0:by1, bx0:bx1]] = -np.inf
    for r in np.nonzero(rows)[0]:
        seeds[r, bx0 + int(np.argmax(score[r - by0]))] = True
    for c in np.nonzero(cols)[0]:
        seeds[by0 + int(np.argmax(score[:, c - bx0])), c] = True
    return seeds & allowed


def _grabcut_refine(rgb: np.ndarray, box, init: np.ndarray | None, work_side: int, iters: int,
                    seed_fg: np.ndarray | None = None, fixed_bg: np.ndarray | None = None,
                    tight: bool = False) -> np.ndarray:
    """GrabCut inside ``box`` (+ margin) at ``work_side`` px, watershed back at full size.

    ``init`` (crop-sized bool, optional) marks probable object pixels inside the box
    (a point's region); ``seed_fg`` marks certain object pixels (a clicked point);
    ``fixed_bg`` (full-size bool) marks pixels that belong to other objects; ``tight``: the box
    was drawn around the object (it touches all four sides). Returns a full-size bool mask.
    """
    import cv2

    h, w = rgb.shape[:2]
    x0, y0, x1, y1 = _clip_box(box, w, h)
    bw, bh = x1 - x0, y1 - y0
    margin = max(6, int(0.15 * max(bw, bh)))
    X0, Y0, X1, Y1 = max(0, x0 - margin), max(0, y0 - margin), min(w, x1 + margin), min(h, y1 + margin)
    crop = np.ascontiguousarray(rgb[Y0:Y1, X0:X1])
    ch, cw = crop.shape[:2]
    s = min(1.0, work_side / max(ch, cw))
    sw, sh = max(2, round(cw * s)), max(2, round(ch * s))
    small = cv2.resize(crop, (sw, sh), interpolation=cv2.INTER_AREA) if s < 1 else crop.copy()
    # Flat or grey regions give GrabCut's colour GMMs singular covariances (it then fails or
    # keeps the box): a fixed +-1 dither keeps them invertible without changing the picture.
    dither = np.random.default_rng(7).integers(-1, 2, small.shape, dtype=np.int16)
    small = np.clip(small.astype(np.int16) + dither, 0, 255).astype(np.uint8)
    sx, sy = sw / cw, sh / ch
    gc = np.full((sh, sw), cv2.GC_BGD, np.uint8)
    bx0, by0 = int(np.floor((x0 - X0) * sx)), int(np.floor((y0 - Y0) * sy))
    bx1, by1 = max(bx0 + 1, int(np.ceil((x1 - X0) * sx))), max(by0 + 1, int(np.ceil((y1 - Y0) * sy)))
    gc[by0:by1, bx0:bx1] = cv2.GC_PR_FGD
    if init is not None:
        small_init = cv2.resize(init.astype(np.uint8), (sw, sh), interpolation=cv2.INTER_NEAREST).astype(bool)
        inside = gc == cv2.GC_PR_FGD
        gc[inside & ~small_init] = cv2.GC_PR_BGD
    if seed_fg is not None:
        small_seed = cv2.resize(seed_fg.astype(np.uint8), (sw, sh), interpolation=cv2.INTER_NEAREST).astype(bool)
        gc[small_seed] = cv2.GC_FGD
    other = None
    if fixed_bg is not None:
        other = fixed_bg[Y0:Y1, X0:X1]
        small_other = cv2.resize(other.astype(np.uint8), (sw, sh), interpolation=cv2.INTER_NEAREST).astype(bool)
        gc[small_other & (gc != cv2.GC_FGD)] = cv2.GC_BGD
    if not (gc == cv2.GC_BGD).any():
        # The box is the whole picture: let its outermost ring be probable background so the
        # background model has samples.
        gc[0, :] = gc[-1, :] = cv2.GC_PR_BGD
        gc[:, 0] = gc[:, -1] = cv2.GC_PR_BGD
    models: list = []
    fg_small = _run_grabcut(small, gc, iters, models)
    box_area = (by1 - by0) * (bx1 - bx0)
    if fg_small.sum() < 0.08 * box_area:
        # GrabCut collapsed to "all background" (an object that resembles its surroundings,
        # or a box that is mostly background): a user's box is drawn around the object, so
        # its centre is the object -- retry with that as certain object.
        retry = gc.copy()
        cy, cx = (by0 + by1) // 2, (bx0 + bx1) // 2
        ry, rx = max(1, (by1 - by0) // 10), max(1, (bx1 - bx0) // 10)
        retry[cy - ry:cy + ry + 1, cx - rx:cx + rx + 1] = cv2.GC_FGD
        again_models: list = []
        again = _run_grabcut(small, retry, iters, again_models)
        if again.sum() > fg_small.sum():
            fg_small, gc, models = again, retry, again_models
    if tight and fg_small.any():
        seeds = _tightness_seeds(small, fg_small, models, (bx0, by0, bx1, by1), gc != cv2.GC_BGD)
        if seeds.any():
            gc = gc.copy()
            gc[seeds] = cv2.GC_FGD
            fg_small = _run_grabcut(small, gc, max(1, iters - 1))
    if not fg_small.any():
        fg_small = np.zeros_like(fg_small)
        fg_small[by0:by1, bx0:bx1] = True
    fg_small = _largest_parts(fg_small)
    if s < 1:
        up = cv2.resize(fg_small.astype(np.float32), (cw, ch), interpolation=cv2.INTER_LINEAR) > 0.5
        band = max(2, int(round(1.0 / s)) + 1)
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * band + 1, 2 * band + 1))
        sure_fg = cv2.erode(up.astype(np.uint8), k).astype(bool)
        sure_bg = ~cv2.dilate(up.astype(np.uint8), k).astype(bool)
        box_crop = np.zeros((ch, cw), bool)
        box_crop[y0 - Y0:y1 - Y0, x0 - X0:x1 - X0] = True
        sure_bg |= ~box_crop
        if other is not None:
            sure_bg |= other
        if seed_fg is not None:
            sure_fg |= seed_fg
        markers = np.zeros((ch, cw), np.int32)
        markers[sure_bg] = 1
        markers[sure_fg] = 2
        if sure_fg.any():
            cv2.watershed(cv2.cvtColor(crop, cv2.COLOR_RGB2BGR), markers)
            fg = markers == 2
        else:  # a sliver thinner than the band: keep the upsampled mask
            fg = up
        fg &= box_crop
    else:
        fg = fg_small
    fg = _thin_path(crop, fg, (x0 - X0, y0 - Y0, x1 - X0, y1 - Y0), tight)
    fg = _round_path(crop, fg, (x0 - X0, y0 - Y0, x1 - X0, y1 - Y0), tight)
    if other is not None:
        fg &= ~other
    fg = _fill_small_holes(_largest_parts(fg))
    out = np.zeros((h, w), bool)
    out[Y0:Y1, X0:X1] = fg
    return out


def _thin_path(crop: np.ndarray, fg: np.ndarray, rect: tuple[int, int, int, int], tight: bool) -> np.ndarray:
    """``fg`` (crop-sized), or the tubes of a thin structure in the box ``rect`` where the
    colour cut took the background between them (tubes.py). Only for a box drawn round the
    object (``tight``): a padded guess holds other things' edges."""
    import cv2

    from .tubes import thin_structure

    if not tight:
        return fg
    bx0, by0, bx1, by1 = rect
    gray = cv2.cvtColor(np.ascontiguousarray(crop[by0:by1, bx0:bx1]), cv2.COLOR_RGB2GRAY)
    tubes = thin_structure(gray, fg[by0:by1, bx0:bx1])
    if tubes is None:
        return fg
    out = np.zeros_like(fg)
    out[by0:by1, bx0:bx1] = tubes
    return out


def _round_path(crop: np.ndarray, fg: np.ndarray, rect: tuple[int, int, int, int], tight: bool) -> np.ndarray:
    """``fg`` (crop-sized) with the inside of the round outline that spans the box ``rect``
    added, where the box holds one (round_outline.py: a headlight's dark ring, which the
    colour cut gives to the bike round it). Only for a box drawn round the object."""
    import cv2

    from .round_outline import round_outline

    if not tight:
        return fg
    bx0, by0, bx1, by1 = rect
    gray = cv2.cvtColor(np.ascontiguousarray(crop[by0:by1, bx0:bx1]), cv2.COLOR_RGB2GRAY)
    inside = round_outline(gray)
    box_fg = fg[by0:by1, bx0:bx1]
    # A round object leaves its box's corners (outside the outline) to the background; a
    # box-shaped one (a book, a block, a candle) fills them, and its sides only look like an
    # ellipse's.
    if inside is None or box_fg[~inside].mean() > ROUND_CORNERS:
        return fg
    if (inside & ~box_fg).sum() < ROUND_LOST * inside.sum():
        return fg  # a sliver along the outline: the colour cut has the object, to the pixel
    out = fg.copy()
    out[by0:by1, bx0:bx1] |= inside
    return out


def segment_box(rgb: np.ndarray, box, work_side: int = 192, iters: int = 3, tight: bool = True) -> Segmentation:
    """Segment the object inside ``box`` = (x0, y0, x1, y1) in image pixels; ``tight``: the
    box was drawn around the object (not a padded guess)."""
    h, w = rgb.shape[:2]
    b = _clip_box(box, w, h)
    mask = _grabcut_refine(rgb, b, None, work_side, iters, tight=tight)
    if not mask.any():
        mask[b[1]:b[3], b[0]:b[2]] = True
    return Segmentation(mask=mask, score=mask_score(rgb, mask, b), box=b)


def _region_at(rgb_small: np.ndarray, px: int, py: int) -> np.ndarray:
    """The graph-segmentation region under a point, grown by similar-coloured neighbours."""
    import cv2

    gs = cv2.ximgproc.segmentation.createGraphSegmentation(sigma=0.8, k=400, min_size=20)
    lab = gs.processImage(cv2.cvtColor(rgb_small, cv2.COLOR_RGB2BGR))
    region = lab == lab[py, px]
    lab_img = cv2.cvtColor(rgb_small, cv2.COLOR_RGB2LAB).astype(np.float32)
    total = region.size
    # A click on a textured object lands in a small fragment: grow by neighbours whose mean
    # Lab colour is close, until the region is a plausible object size.
    for _ in range(6):
        if region.sum() > 0.02 * total:
            break
        ring = cv2.dilate(region.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool) & ~region
        mean = lab_img[region].mean(axis=0)
        added = False
        for l in np.unique(lab[ring]):
            seg = lab == l
            if np.linalg.norm(lab_img[seg].mean(axis=0) - mean) < 25:
                region |= seg
                added = True
        if not added:
            break
    return region


def segment_point(rgb: np.ndarray, point, work_side: int = 192, iters: int = 3) -> Segmentation:
    """Segment the object under ``point`` = (x, y): a region guess, then GrabCut from its box."""
    import cv2

    h, w = rgb.shape[:2]
    x, y = float(point[0]), float(point[1])
    s = min(1.0, 256 / max(h, w))
    sw, sh = max(2, round(w * s)), max(2, round(h * s))
    small = cv2.resize(rgb, (sw, sh), interpolation=cv2.INTER_AREA) if s < 1 else rgb
    px, py = min(sw - 1, int(x * sw / w)), min(sh - 1, int(y * sh / h))
    region_small = _region_at(small, px, py)
    region = cv2.resize(region_small.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST).astype(bool)
    ys, xs = np.nonzero(region)
    rx0, rx1, ry0, ry1 = xs.min(), xs.max() + 1, ys.min(), ys.max() + 1
    # A click on the background region would give a whole-image box: cap it around the point.
    cap_w, cap_h = 0.5 * w, 0.5 * h
    rx0, rx1 = max(rx0, int(x - cap_w / 2)), min(rx1, int(x + cap_w / 2) + 1)
    ry0, ry1 = max(ry0, int(y - cap_h / 2)), min(ry1, int(y + cap_h / 2) + 1)
    pad_x, pad_y = max(6, int(0.15 * (rx1 - rx0))), max(6, int(0.15 * (ry1 - ry0)))
    box = _clip_box((rx0 - pad_x, ry0 - pad_y, rx1 + pad_x, ry1 + pad_y), w, h)
    x0, y0, x1, y1 = box
    margin = max(6, int(0.15 * max(x1 - x0, y1 - y0)))
    X0, Y0, X1, Y1 = max(0, x0 - margin), max(0, y0 - margin), min(w, x1 + margin), min(h, y1 + margin)
    init = region[Y0:Y1, X0:X1]
    seed = np.zeros_like(init)
    r = max(2, int(0.03 * min(x1 - x0, y1 - y0)))
    cv2.circle(seed.view(np.uint8), (int(x) - X0, int(y) - Y0), r, 1, -1)
    mask = _grabcut_refine(rgb, box, init, work_side, iters, seed_fg=seed.astype(bool))
    if not mask.any():
        mask = region
    return Segmentation(mask=mask, score=mask_score(rgb, mask, box), box=box)


def propose_objects(rgb: np.ndarray, max_objects: int = 3, work_side: int = 192) -> list[Segmentation]:
    """Automatic object proposals: salient, compact graph-segmentation regions -> GrabCut.

    Regions touching two image borders or covering over a third of the picture are taken
    for background; the rest are ranked by mean saliency relative to the picture. Masks
    that overlap a better one are dropped.
    """
    import cv2

    h, w = rgb.shape[:2]
    s = min(1.0, 200 / max(h, w))
    sw, sh = max(8, round(w * s)), max(8, round(h * s))
    small = cv2.resize(rgb, (sw, sh), interpolation=cv2.INTER_AREA)
    bgr = cv2.cvtColor(small, cv2.COLOR_RGB2BGR)
    sal_alg = cv2.saliency.StaticSaliencySpectralResidual_create()
    ok, sal = sal_alg.computeSaliency(bgr)
    sal = cv2.GaussianBlur(sal.astype(np.float32), (0, 0), 3) if ok else np.ones((sh, sw), np.float32)
    # Colour distinctiveness from the border (background) colours backs up the weak saliency.
    lab = cv2.cvtColor(small, cv2.COLOR_RGB2LAB).astype(np.float32)
    border = np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]])
    bmean = np.median(border, axis=0)
    distinct = np.linalg.norm(lab - bmean, axis=2)
    sal = sal / (sal.mean() + 1e-6) + distinct / (distinct.mean() + 1e-6)
    gs = cv2.ximgproc.segmentation.createGraphSegmentation(sigma=0.8, k=500, min_size=int(0.004 * sw * sh) + 10)
    labels = gs.processImage(bgr)
    cands = []
    mean_sal = float(sal.mean())
    for l in range(int(labels.max()) + 1):
        seg = labels == l
        a = int(seg.sum())
        if a < 0.005 * sw * sh or a > 0.33 * sw * sh:
            continue
        ys, xs = np.nonzero(seg)
        borders = int(xs.min() == 0) + int(ys.min() == 0) + int(xs.max() == sw - 1) + int(ys.max() == sh - 1)
        if borders >= 2:
            continue
        fill = a / float((np.ptp(xs) + 1) * (np.ptp(ys) + 1))
        score = float(sal[seg].mean()) / mean_sal * (0.5 + fill) * (0.6 if borders else 1.0)
        cands.append((score, (xs.min() / s, ys.min() / s, (xs.max() + 1) / s, (ys.max() + 1) / s)))
    cands.sort(key=lambda c: -c[0])
    out: list[Segmentation] = []
    for _, (x0, y0, x1, y1) in cands[: 4 * max_objects]:
        if len(out) >= max_objects:
            break
        pw, ph = 0.12 * (x1 - x0) + 4, 0.12 * (y1 - y0) + 4
        seg = segment_box(rgb, (x0 - pw, y0 - ph, x1 + pw, y1 + ph), work_side=work_side, iters=3, tight=False)
        area = seg.mask.sum()
        if area < 0.002 * h * w or area > 0.4 * h * w:
            continue
        if any((seg.mask & o.mask).sum() > 0.4 * min(area, o.mask.sum()) for o in out):
            continue
        out.append(seg)
    return out
