"""Joint segmentation of all given objects: contested pixels go to the object that explains them.

Each object is first cut out on its own (box- or point-seeded GrabCut, segment.py). Boxes of
objects that touch, nest (a cup in its saucer) or stack overlap, so two masks claim the same
pixels. Then, per object, GrabCut runs again with the other objects' uncontested pixels as
fixed background: the saucer becomes a ring round the cup instead of a disc under it, a
book loses the piggy bank standing on it. Pixels still claimed twice go to the object whose
colour model (a Lab histogram of its own uncontested pixels) explains them far better --
not to the smaller box; where the claimants share their colours (a red cup in a red
saucer), to the one they reach without crossing an edge (a watershed from each object's
own pixels).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .segment import Segmentation, _clip_box, _grabcut_refine, mask_score, segment_box, segment_point

__all__ = ["segment_objects", "resolve_contested"]

CONTEXT = 0.25  # context round the contested pixels, of their extent: each claimant's own
#   pixels next to them, and the whole of the colour regions they lie in
DECISIVE = 3.0  # nats: one colour model explains a contested pixel this much better, it wins
REGION_OWNED = 0.5  # a claimant owns a region: half its owned pixels, and they half of it
BINS = 12  # Lab histogram bins per channel: coarse enough to generalise from a few thousand pixels


def _boxes_overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _lab_bins(rgb: np.ndarray) -> np.ndarray:
    import cv2

    lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).astype(np.int32)
    q = np.minimum(lab * BINS // 256, BINS - 1)
    return (q[..., 0] * BINS + q[..., 1]) * BINS + q[..., 2]


def _colour_model(bins: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Smoothed log-likelihood of each Lab bin under the masked pixels."""
    import cv2

    counts = np.bincount(bins[mask], minlength=BINS**3).astype(np.float32).reshape(BINS, BINS * BINS)
    smooth = cv2.GaussianBlur(counts, (3, 3), 0).ravel() + 1.0
    return np.log(smooth / smooth.sum())


def resolve_contested(rgb: np.ndarray, masks: list[np.ndarray], boxes: list | None = None) -> list[np.ndarray]:
    """Masks with each pixel claimed by several given to one of them: to a far better colour
    model, else along the edges between the claimants (``_edge_split``).

    With ``boxes``, an object whose box holds another claimant's box is behind it (the
    saucer under the cup) and gives way before any vote."""
    import cv2

    n = len(masks)
    if n < 2:
        return [m.copy() for m in masks]
    count = np.sum([m.astype(np.uint8) for m in masks], axis=0)
    contested = count > 1
    if not contested.any():
        return [m.copy() for m in masks]
    ys, xs = np.nonzero(contested)
    h, w = contested.shape
    pad = max(8, int(CONTEXT * max(np.ptp(ys), np.ptp(xs))))
    y0, y1 = max(0, ys.min() - pad), min(h, ys.max() + 1 + pad)
    x0, x1 = max(0, xs.min() - pad), min(w, xs.max() + 1 + pad)
    crop = np.ascontiguousarray(rgb[y0:y1, x0:x1])
    bins = _lab_bins(crop)
    full_bins = _lab_bins(rgb)
    score = np.full((n, y1 - y0, x1 - x0), -np.inf, np.float32)
    for i, m in enumerate(masks):
        own = m & ~contested
        if own.sum() < 50:  # hardly any pixels of its own: judge it by all of them
            own = m
        model = _colour_model(full_bins, own)
        claim = m[y0:y1, x0:x1]
        # Likelihoods are noisy per pixel: average them over a small window before voting.
        s = cv2.blur(model[bins].astype(np.float32), (7, 7))
        # No prior for the smaller object: a spoon whose box takes in half the cup must not
        # win the cup's coffee. What is in front is settled by the boxes below.
        score[i][claim] = s[claim]
    if boxes is not None:
        for i in range(n):
            for j in range(n):
                if i == j:
                    continue
                both = masks[i][y0:y1, x0:x1] & masks[j][y0:y1, x0:x1]
                if _contains(boxes[j], boxes[i]):
                    score[j][both] = -np.inf

    sub = contested[y0:y1, x0:x1]
    winner = _edge_split(crop, [m[y0:y1, x0:x1] & ~sub for m in masks], sub, score)
    out = [m.copy() for m in masks]
    for i in range(n):
        region = out[i][y0:y1, x0:x1]
        region[sub & (winner != i)] = False
    return out


def _edge_split(crop: np.ndarray, own: list[np.ndarray], contested: np.ndarray, score: np.ndarray) -> np.ndarray:
    """The winner (object index) of each contested pixel of ``crop``.

    Where one colour model explains a pixel clearly better (by DECISIVE nats), it wins. Where
    the objects share their colours (a red cup standing in a red saucer, a metal spoon
    mirroring the cup) colour cannot tell them apart, but the edges between them can: those
    pixels are flooded (watershed on the image's edges) from each object's own uncontested
    pixels, so the split runs along the strongest edge between the two (the spoon's bowl's
    rim), not through the middle; and a colour region (no edge inside it) that one claimant
    owns most of is that claimant's, however far its own pixels are (``_region_owners``).
    """
    import cv2

    n = len(own)
    order = np.sort(score, axis=0)
    winner = np.argmax(score, axis=0)
    if n < 2:
        return winner
    with np.errstate(invalid="ignore"):  # -inf - -inf: pixels no one claims
        clear = (order[-1] - order[-2]) >= DECISIVE
    markers = np.full(contested.shape, n + 1, np.int32)  # claimed by nobody: background
    for i, m in enumerate(own):
        markers[m] = i + 1
    markers[contested] = 0
    markers[contested & clear] = winner[contested & clear] + 1
    if (markers == 0).any():
        cv2.watershed(cv2.cvtColor(crop, cv2.COLOR_RGB2BGR), markers)
        flooded = contested & ~clear & (markers >= 1) & (markers <= n)
        fy, fx = np.nonzero(flooded)
        lab = markers[fy, fx] - 1
        # A claimant that does not claim the pixel cannot win it (it lost it to the box order).
        ok = np.isfinite(score[lab, fy, fx])
        winner[fy[ok], fx[ok]] = lab[ok]
        _region_owners(crop, own, contested & ~clear, score, winner)
    return winner


def _region_owners(crop: np.ndarray, own: list[np.ndarray], ambiguous: np.ndarray, score: np.ndarray,
                   winner: np.ndarray) -> None:
    """Ambiguous pixels of a colour region (graph segmentation: no edge inside it) that one
    claimant owns most of go to that claimant (``winner``, in place): the cup's white inner
    wall, all one region with the rest of its rim, is not the spoon's that leans beside it,
    however far the flood from the cup's own pixels had to come."""
    import cv2

    gs = cv2.ximgproc.segmentation.createGraphSegmentation(sigma=0.8, k=300, min_size=50)
    lab = gs.processImage(cv2.cvtColor(crop, cv2.COLOR_RGB2BGR))
    k = int(lab.max()) + 1
    owned = np.stack([np.bincount(lab[m], minlength=k) for m in own])  # claimant x region
    size = np.bincount(lab.ravel(), minlength=k)
    best = np.argmax(owned, axis=0)
    total = owned.sum(axis=0)
    strong = (owned.max(axis=0) >= REGION_OWNED * total) & (total >= REGION_OWNED * size)
    ys, xs = np.nonzero(ambiguous & strong[lab])
    cand = best[lab[ys, xs]]
    ok = np.isfinite(score[cand, ys, xs])
    winner[ys[ok], xs[ok]] = cand[ok]


def _area(box) -> int:
    return max(1, (box[2] - box[0]) * (box[3] - box[1]))


def _contains(outer, inner, slack: float = 0.05) -> bool:
    """``inner`` box lies within ``outer`` (give or take ``slack`` of outer's size) but for its
    top, which may rise above: the nested object, or one standing in or on the other (a cup
    in its saucer, its rim well above the saucer's box), is the one in front."""
    sx, sy = slack * (outer[2] - outer[0]), slack * (outer[3] - outer[1])
    return (inner[0] >= outer[0] - sx and inner[2] <= outer[2] + sx and outer[1] <= inner[3] <= outer[3] + sy
            and _area(inner) < _area(outer))


def _others_background(segs: list[Segmentation], settled: list[np.ndarray], i: int) -> np.ndarray:
    """Pixels object ``i`` cannot have: the other objects' settled pixels, but for an object
    likely behind it (whose box holds most of its box: the saucer under the cup), which
    takes nothing from it."""
    me = segs[i]
    fixed = np.zeros_like(me.mask)
    for j, o in enumerate(segs):
        if j != i and not _mostly_inside(o.box, me.box):
            fixed |= settled[j]
    return fixed


def _waves(segs: list[Segmentation], todo: list[int]) -> list[list[int]]:
    """``todo`` in waves: an object comes after every object whose box lies inside its box."""
    left = sorted(todo, key=lambda i: _area(segs[i].box))
    waves: list[list[int]] = []
    while left:
        wave = [i for i in left if not any(j != i and _contains(segs[i].box, segs[j].box) for j in left)]
        wave = wave or left[:1]
        waves.append(wave)
        left = [i for i in left if i not in wave]
    return waves


def _mostly_inside(outer, inner) -> bool:
    """``inner`` is a clearly smaller box with most of it (60%) inside ``outer``'s: a cup
    whose rim rises above its saucer's box."""
    ix = max(0, min(outer[2], inner[2]) - max(outer[0], inner[0]))
    iy = max(0, min(outer[3], inner[3]) - max(outer[1], inner[1]))
    return _area(inner) < 0.7 * _area(outer) and ix * iy >= 0.6 * _area(inner)


def _mask_box(mask: np.ndarray) -> tuple[int, int, int, int]:
    ys, xs = np.nonzero(mask)
    return int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1


def _first_pass(rgb: np.ndarray, hint, work_side: int, iters: int) -> Segmentation:
    if hint.box is not None:
        return segment_box(rgb, hint.box, work_side, iters)
    return segment_point(rgb, hint.point, work_side, iters)


def segment_objects(rgb: np.ndarray, hints: list, work_side: int = 192, iters: int = 3,
                    rounds: int = 1, given: dict[int, np.ndarray] | None = None) -> list[Segmentation]:
    """Segment all ``hints`` (objects with a box or a point) together; one mask per hint.

    ``given`` maps hint indices to the user's own masks: those are kept exactly, and their
    pixels are fixed background for every other object.
    """
    h, w = rgb.shape[:2]
    given = given or {}
    workers = max(1, min(len(hints), os.cpu_count() or 1, 8))

    def first(i: int) -> Segmentation:
        if i in given:
            return Segmentation(mask=given[i].copy(), score=1.0, box=_mask_box(given[i]))
        return _first_pass(rgb, hints[i], work_side, iters)

    with ThreadPoolExecutor(max_workers=workers) as pool:
        segs = list(pool.map(first, range(len(hints))))
        for _ in range(rounds):
            todo = [i for i, s in enumerate(segs) if i not in given and any(
                j != i and _boxes_overlap(s.box, t.box) and (s.mask & t.mask).any() for j, t in enumerate(segs))]
            # Objects in front first (a box inside another's: the cup in its saucer's box), so
            # the object behind is cut with their final masks as background; objects of one
            # wave do not hold one another and are cut in parallel.
            # Contested pixels are settled first, and each object is cut against the others'
            # settled masks: the spoon's bowl is the spoon's, so the cup must find the rows of
            # its box elsewhere (its own lower body).
            settled = resolve_contested(rgb, [s.mask for s in segs])
            for wave in _waves(segs, todo):
                def again(i: int, settled: list[np.ndarray] = settled) -> np.ndarray:
                    return _grabcut_refine(rgb, segs[i].box, None, work_side, iters,
                                           fixed_bg=_others_background(segs, settled, i),
                                           tight=hints[i].box is not None)

                for i, m in zip(wave, pool.map(again, wave), strict=True):
                    if m.sum() >= 0.3 * segs[i].mask.sum():
                        segs[i] = Segmentation(mask=m, score=segs[i].score, box=segs[i].box)
                    # What is in front is now cut against the objects it stands in front
                    # of: the objects behind it take its mask as it is, unvoted.
                    settled[i] = segs[i].mask
    final = resolve_contested(rgb, [s.mask for s in segs], [s.box for s in segs])
    for i, m in given.items():  # the user's masks win their pixels, whatever the colours say
        final = [f & ~m if j != i else m.copy() for j, f in enumerate(final)]
    return [Segmentation(mask=m, score=mask_score(rgb, m, _clip_box(s.box, w, h)), box=s.box)
            for m, s in zip(final, segs, strict=True)]
