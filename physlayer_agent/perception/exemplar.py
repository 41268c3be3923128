"""Exemplar-based inpainting (Criminisi, Perez & Toyama 2004), refined by patch voting
(Wexler, Shechtman & Irani 2007): structure first, then texture.

The hole is filled patch by patch from its border inwards. The next patch to fill is the
one where the border meets the strongest edge head-on (data term: the isophote's component
along the border's normal) among those with the most known pixels (confidence), so a
shelf's edge or a horizon is carried straight across the hole before the flat parts on
either side are filled. Each patch takes the mean of the few best-matching fully known
patches of the crop (sum of squared differences over the patch's known pixels,
``cv2.matchTemplate`` with a mask). Diffusion (Telea) would instead spread the edge into a
cone.

The greedy order makes mistakes (a block of the wrong texture that later patches then
continue). One voting round repairs them: patches on a grid over the filled hole look up
their best matches again, now with all their pixels, and each pixel takes the mean of what
the patches covering it say -- the structure the neighbours agree on -- plus the fine
texture of the single best match, so the fill is not a blur.
"""

from __future__ import annotations

import numpy as np

__all__ = ["exemplar_fill", "exemplar_fill_with_sources"]


def _gradients(img: np.ndarray, known: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Image gradients from known pixels only, spread over a 5x5 neighbourhood (so the
    border of the hole sees the edges just outside it)."""
    import cv2

    grey = cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)
    gx = cv2.Sobel(grey, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(grey, cv2.CV_32F, 0, 1, ksize=3)
    ok = cv2.erode(known.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(np.float32)
    w = cv2.boxFilter(ok, -1, (5, 5), normalize=False) + 1e-6
    sx = cv2.boxFilter(gx * ok, -1, (5, 5), normalize=False) / w
    return sx, cv2.boxFilter(gy * ok, -1, (5, 5), normalize=False) / w


GREEDY_K = 4  # the greedy fill copies the mean of up to this many good matches...
VOTE_K = 8  # ...and each voting patch contributes up to this many
AVERAGE_RATIO = 2.0  # a match counts if its distance is within this factor of the best one's
DETAIL_SIGMA = 0.7  # px: below this scale the fill's texture is the single best match's


def _best_sources(res: np.ndarray, r: int, k: int) -> list[tuple[int, int]]:
    """Up to ``k`` distinct best matches (top-left offsets in ``res``), each at least a
    patch apart from the others and within AVERAGE_RATIO of the best's distance."""
    res = res.copy()
    out: list[tuple[int, int]] = []
    first = None
    while len(out) < k:
        i = int(np.argmin(res))
        v = float(res.flat[i])
        if not np.isfinite(v) or (first is not None and v > AVERAGE_RATIO * first + 1e-6):
            break
        first = v if first is None else first
        y, x = np.unravel_index(i, res.shape)
        out.append((int(y), int(x)))
        res[max(0, y - r):y + r + 1, max(0, x - r):x + r + 1] = np.inf
    return out


REFINE_ROUNDS = 1  # voting rounds after the greedy fill (a second gains ~0.1 dB for +60% time)
STRIDE = 4  # grid step of the voting patches (each pixel is covered by ~5 of 9x9 patches)
VOTE_SEARCH = 40  # half-side of the voting search window: what matches is close by


def _vote(img: np.ndarray, hole: np.ndarray, src_ok: np.ndarray, patch: int,
          search: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One refinement round (Wexler et al. 2007): every patch on a grid over the hole, now
    complete, looks up its best known match nearby; each hole pixel becomes the mean of
    what the matches of the patches covering it say. Mismatched blocks of the greedy fill
    are corrected by their neighbours' agreement. Also returns, per pixel, where its fine
    texture came from (padded row, column; -1 where no patch voted)."""
    import cv2

    r = patch // 2
    H, W = hole.shape
    acc = np.zeros_like(img)
    cnt = np.zeros((H, W, 1), np.float32)
    sharp = img.copy()
    best_d = np.full((H, W), np.inf, np.float32)
    win_y = np.full((H, W), -1, np.int32)
    win_x = np.full((H, W), -1, np.int32)
    ys, xs = np.nonzero(cv2.dilate(hole.astype(np.uint8), np.ones((patch, patch), np.uint8)))
    sel = (ys % STRIDE == 0) & (xs % STRIDE == 0)
    for py, px in zip(ys[sel], xs[sel], strict=True):
        py, px = min(max(int(py), r), H - r - 1), min(max(int(px), r), W - r - 1)
        y0, x0 = max(0, py - search), max(0, px - search)
        y1, x1 = min(H, py + search + 1), min(W, px + search + 1)
        ok = src_ok[y0 + r:y1 - r, x0 + r:x1 - r]
        if not ok.any():
            continue
        tpl = img[py - r:py + r + 1, px - r:px + r + 1]
        res = cv2.matchTemplate(img[y0:y1, x0:x1], tpl, cv2.TM_SQDIFF)
        res = np.where(ok, res, np.inf)
        best = _best_sources(res, r, VOTE_K)
        for by, bx in best:
            acc[py - r:py + r + 1, px - r:px + r + 1] += img[by + y0:by + y0 + patch, bx + x0:bx + x0 + patch]
            cnt[py - r:py + r + 1, px - r:px + r + 1] += 1
        by, bx = best[0]
        d = float(res[by, bx])
        win = best_d[py - r:py + r + 1, px - r:px + r + 1] > d
        sharp[py - r:py + r + 1, px - r:px + r + 1][win] = img[by + y0:by + y0 + patch, bx + x0:bx + x0 + patch][win]
        best_d[py - r:py + r + 1, px - r:px + r + 1][win] = d
        oy, ox = np.mgrid[by + y0:by + y0 + patch, bx + x0:bx + x0 + patch]
        win_y[py - r:py + r + 1, px - r:px + r + 1][win] = oy[win]
        win_x[py - r:py + r + 1, px - r:px + r + 1][win] = ox[win]
    out = img.copy()
    m = hole & (cnt[..., 0] > 0)
    mean = img.copy()
    mean[m] = acc[m] / cnt[m]
    # The mean of many matches gets the structure right but averages texture into a blur:
    # keep its coarse part and take the fine detail from the single best match.
    low = cv2.GaussianBlur(mean, (0, 0), DETAIL_SIGMA)
    detail = sharp - cv2.GaussianBlur(sharp, (0, 0), DETAIL_SIGMA)
    out[m] = low[m] + detail[m]
    return out, np.where(m, win_y, -1), np.where(m, win_x, -1)


def exemplar_fill(rgb: np.ndarray, hole: np.ndarray, patch: int = 9, search: int = 80) -> np.ndarray:
    """Fill ``hole`` (HxW bool) in ``rgb`` (HxWx3 uint8) from its own known patches.

    ``patch``: side of the square patch (odd); ``search``: half-side of the window around the
    patch to fill in which sources are sought (the crop's neighbourhood is what matches).
    """
    return exemplar_fill_with_sources(rgb, hole, patch, search)[0]


def exemplar_fill_with_sources(rgb: np.ndarray, hole: np.ndarray, patch: int = 9, search: int = 80,
                               band: float | None = None,
                               source: np.ndarray | None = None,
                               rounds: int = REFINE_ROUNDS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`exemplar_fill` plus, per hole pixel, the (row, column) it was copied from
    (-1 outside the hole). Sources lie within ``band`` px of the hole (default: 3 patches or
    half the hole's equivalent side, whichever is more): what surrounds the hole is what
    lies behind it, not a face further up the picture. ``source`` (HxW bool), if given,
    holds the only pixels patches may come from (a support's own surface under the hole);
    without a patch wholly inside it the hole keeps its pixels. ``rounds``: voting rounds."""
    import cv2

    r = patch // 2
    img = cv2.copyMakeBorder(rgb, r, r, r, r, cv2.BORDER_REFLECT).astype(np.float32)
    todo = cv2.copyMakeBorder(hole.astype(np.uint8), r, r, r, r, cv2.BORDER_CONSTANT, value=0).astype(bool)
    H, W = todo.shape
    inside = np.zeros_like(todo)
    inside[r:H - r, r:W - r] = True
    conf = (~todo).astype(np.float32)
    # A source patch must lie wholly in the original known pixels (and in the picture).
    src_ok = ~cv2.dilate(todo.astype(np.uint8), np.ones((patch, patch), np.uint8)).astype(bool)
    src_ok &= cv2.erode(inside.astype(np.uint8), np.ones((patch, patch), np.uint8)).astype(bool)
    if source is not None:
        allowed = cv2.copyMakeBorder(source.astype(np.uint8), r, r, r, r, cv2.BORDER_CONSTANT, value=0)
        src_ok &= cv2.erode(allowed, np.ones((patch, patch), np.uint8)).astype(bool)
    reach = band if band is not None else max(3.0 * patch, 0.5 * float(np.sqrt(todo.sum())))
    dist = cv2.distanceTransform((~todo).astype(np.uint8), cv2.DIST_L2, 3)
    near = src_ok & (dist <= reach + r)
    if near.any():
        src_ok = near
    if not src_ok.any():
        none = np.full(hole.shape, -1, np.int32)
        return rgb.copy(), none, none.copy()
    gx, gy = _gradients(img.astype(np.uint8), ~todo)
    # Where each filled pixel was copied from (padded coordinates): lets a caller that
    # filled a downscaled picture copy the same offsets at full resolution.
    src_y = np.full((H, W), -1, np.int32)
    src_x = np.full((H, W), -1, np.int32)
    while todo.any():
        known = ~todo
        front = todo & cv2.dilate(known.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
        ys, xs = np.nonzero(front)
        c = cv2.boxFilter(conf, -1, (patch, patch))[ys, xs]
        nm = cv2.GaussianBlur(todo.astype(np.float32), (5, 5), 1.0)
        nx = cv2.Sobel(nm, cv2.CV_32F, 1, 0, ksize=3)[ys, xs]
        ny = cv2.Sobel(nm, cv2.CV_32F, 0, 1, ksize=3)[ys, xs]
        nn = np.hypot(nx, ny) + 1e-6
        # isophote (-gy, gx) against the normal (nx, ny)
        d = np.abs(-gy[ys, xs] * nx + gx[ys, xs] * ny) / nn / 255.0
        k = int(np.argmax(c * (d + 0.01)))
        py, px = int(ys[k]), int(xs[k])
        py, px = min(max(py, r), H - r - 1), min(max(px, r), W - r - 1)
        y0, x0 = max(0, py - search), max(0, px - search)
        y1, x1 = min(H, py + search + 1), min(W, px + search + 1)
        tpl = img[py - r:py + r + 1, px - r:px + r + 1]
        tmask = np.repeat(known[py - r:py + r + 1, px - r:px + r + 1, None], 3, axis=2).astype(np.float32)
        ok = src_ok[y0 + r:y1 - r, x0 + r:x1 - r]
        if not ok.any():  # no source near: look everywhere
            y0, x0, y1, x1 = 0, 0, H, W
            ok = src_ok[r:H - r, r:W - r]
        res = cv2.matchTemplate(img[y0:y1, x0:x1], tpl, cv2.TM_SQDIFF, mask=tmask)
        res = np.where(ok, res, np.inf)
        best = _best_sources(res, r, GREEDY_K)
        qy, qx = best[0]
        qy, qx = qy + y0 + r, qx + x0 + r
        fill = todo[py - r:py + r + 1, px - r:px + r + 1].copy()
        img[py - r:py + r + 1, px - r:px + r + 1][fill] = np.mean(
            [img[by + y0:by + y0 + patch, bx + x0:bx + x0 + patch][fill] for by, bx in best], axis=0)
        oy, ox = np.mgrid[qy - r:qy + r + 1, qx - r:qx + r + 1]
        src_y[py - r:py + r + 1, px - r:px + r + 1][fill] = oy[fill]
        src_x[py - r:py + r + 1, px - r:px + r + 1][fill] = ox[fill]
        gx[py - r:py + r + 1, px - r:px + r + 1][fill] = gx[qy - r:qy + r + 1, qx - r:qx + r + 1][fill]
        gy[py - r:py + r + 1, px - r:px + r + 1][fill] = gy[qy - r:qy + r + 1, qx - r:qx + r + 1][fill]
        conf[py - r:py + r + 1, px - r:px + r + 1][fill] = c[k]
        todo[py - r:py + r + 1, px - r:px + r + 1] = False
    hole_p = cv2.copyMakeBorder(hole.astype(np.uint8), r, r, r, r, cv2.BORDER_CONSTANT, value=0).astype(bool)
    for _ in range(rounds):
        img, vy, vx = _vote(img, hole_p, src_ok, patch, VOTE_SEARCH)
        voted = vy >= 0  # a caller copying offsets at full size copies the repaired ones
        src_y[voted], src_x[voted] = vy[voted], vx[voted]
    out = np.clip(img[r:H - r, r:W - r], 0, 255).astype(np.uint8)
    res_img = rgb.copy()
    res_img[hole] = out[hole]
    return res_img, src_y[r:H - r, r:W - r] - r, src_x[r:H - r, r:W - r] - r
