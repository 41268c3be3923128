"""Composition with OpenCV: one frame at a time, touching only the crops that change.

Per frame: start from the photo; erase the holes of moved objects with the inpainted
background; darken under the shadows; draw the objects far-to-near, each warped from its
premultiplied crop with ``cv2.warpAffine`` (bilinear, inverse map) into its destination
rectangle only. Premultiplied colour keeps the soft edges free of dark fringes.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from .cutout import Canvas, Layer, on_still_supports
from .placement import FrameOps, Placement
from .relight import base_shading, shading_ratio

__all__ = ["Composed", "compose_opencv", "warp_crop", "relit_crop", "base_shadings"]


class Composed:
    """One composed frame plus what quality needs: the warped alpha centroids (output px)."""

    __slots__ = ("index", "image", "centroids")

    def __init__(self, index: int, image: np.ndarray, centroids: dict[int, np.ndarray]):
        self.index, self.image, self.centroids = index, image, centroids


def base_shadings(layers: list[Layer], placement: Placement) -> dict[int, np.ndarray]:
    """The model shading of each layer at t=0 (the denominator of the relighting ratio)."""
    return {lay.index: base_shading(lay.normals, placement.light, placement.k, placement.ambient)
            for lay in layers if lay.normals is not None}


def relit_crop(lay: Layer, d, s_old: dict[int, np.ndarray], placement: Placement,
               planes: dict[int, list[np.ndarray]] | None = None) -> np.ndarray:
    """The layer's premultiplied crop with this frame's shading ratio applied."""
    import cv2

    if d.l_obj is None and d.gain == 1.0:
        return lay.premul
    if planes is None or lay.index not in planes:
        ch = [np.ascontiguousarray(lay.premul[..., i]) for i in range(4)]
        if planes is None:
            planes = {}
        planes[lay.index] = ch
    ch = planes[lay.index]
    if d.l_obj is not None:
        r = shading_ratio(lay.normals, s_old[lay.index], d.l_obj, placement.k, placement.ambient, d.gain)
        return cv2.merge([cv2.multiply(ch[0], r), cv2.multiply(ch[1], r), cv2.multiply(ch[2], r), ch[3]])
    g = float(d.gain)
    return cv2.merge([ch[0] * g, ch[1] * g, ch[2] * g, ch[3]])


def warp_crop(src: np.ndarray, M: np.ndarray, w: int, h: int) -> np.ndarray:
    import cv2

    return cv2.warpAffine(src, M, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                          borderMode=cv2.BORDER_CONSTANT, borderValue=(0, 0, 0, 0))


def _centroid(alpha: np.ndarray, x0: int, y0: int) -> np.ndarray | None:
    import cv2

    m = cv2.moments(alpha)
    if m["m00"] <= 1e-6:
        return None
    return np.array([x0 + m["m10"] / m["m00"], y0 + m["m01"] / m["m00"]])


def compose_opencv(canvas: Canvas, layers: list[Layer], placement: Placement) -> Iterator[Composed]:
    cache = _Cache(canvas, layers, placement)
    for ops in placement.frames:
        yield _compose_one(canvas, layers, placement, ops, cache)


class _Cache:
    """Per-layer arrays reused by every frame: 3-channel alphas, premultiplied background."""

    def __init__(self, canvas: Canvas, layers: list[Layer], placement: Placement):
        self.canvas, self.layers = canvas, layers
        self.s_old = base_shadings(layers, placement)
        self.planes: dict[int, list[np.ndarray]] = {}
        self._hole: dict[tuple[int, bool], tuple[np.ndarray, np.ndarray]] = {}
        self._ident: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def hole(self, li: int, erased: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """(1 - h, background * h) for the hole of layer ``li``, 3 channels. While none of the
        layers it rests on is erased in this frame (``erased``: moved or removed), the
        background is the one with its supports' surface under it; else what lies below them."""
        import cv2

        lay = self.layers[li]
        on = on_still_supports(self.canvas, lay, erased)
        if (li, on) not in self._hole:
            x0, y0, x1, y1 = lay.hole_rect
            h3 = cv2.cvtColor(lay.hole, cv2.COLOR_GRAY2RGB)
            src = self.canvas.on_supports if on and self.canvas.on_supports is not None else self.canvas.background
            bg = src[y0:y1, x0:x1].astype(np.float32)
            self._hole[(li, on)] = (1.0 - h3, bg * h3)
        return self._hole[(li, on)]

    def identity(self, li: int) -> tuple[np.ndarray, np.ndarray]:
        if li not in self._ident:
            self._ident[li] = _split(self.layers[li].premul)
        return self._ident[li]


def _split(src: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(1 - alpha as 3 channels, premultiplied rgb), contiguous for cv2."""
    import cv2

    return cv2.cvtColor(1.0 - src[..., 3], cv2.COLOR_GRAY2RGB), cv2.cvtColor(src, cv2.COLOR_RGBA2RGB)


def _clusters(rects: list[tuple[int, int, int, int]]) -> list[list[int]]:
    """Groups of overlapping rectangles (indices, in order). Ops in different groups touch
    different pixels, so each group is composed in its own small working region."""
    parent = list(range(len(rects)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, (ax0, ay0, ax1, ay1) in enumerate(rects):
        for j in range(i):
            bx0, by0, bx1, by1 = rects[j]
            if ax0 < bx1 and bx0 < ax1 and ay0 < by1 and by0 < ay1:
                parent[find(i)] = find(j)
    groups: dict[int, list[int]] = {}
    for i in range(len(rects)):
        groups.setdefault(find(i), []).append(i)
    return list(groups.values())


def _compose_one(canvas: Canvas, layers: list[Layer], placement: Placement, ops: FrameOps, cache: _Cache) -> Composed:
    import cv2

    centroids: dict[int, np.ndarray] = {}
    # Every op in drawing order: holes, then shadows, then objects far to near.
    seq = [("hole", layers[i].hole_rect, i) for i in ops.holes] + [("shadow", s.rect, s) for s in ops.shadows] \
        + [("draw", d.rect, d) for d in ops.draws]
    if not seq:  # nothing changed: the photo itself
        return Composed(ops.index, canvas.photo.copy(), centroids)
    frame = (canvas.photo if canvas.stage is None or not ops.holes else canvas.stage).copy()
    for group in _clusters([r for _, r, _ in seq]):
        # One float working region per group: convert in once, round out once; the per-op
        # arithmetic runs in cv2 on views of it (in place), not in numpy broadcasts.
        r = np.array([seq[i][1] for i in group])
        X0, Y0, X1, Y1 = int(r[:, 0].min()), int(r[:, 1].min()), int(r[:, 2].max()), int(r[:, 3].max())
        work = frame[Y0:Y1, X0:X1].astype(np.float32)
        for i in group:
            kind, (x0, y0, x1, y1), item = seq[i]
            roi = work[y0 - Y0:y1 - Y0, x0 - X0:x1 - X0]
            if kind == "hole":
                keep, fill = cache.hole(item, ops.holes)
                cv2.multiply(roi, keep, dst=roi)
                cv2.add(roi, fill, dst=roi)
                continue
            if kind == "shadow":
                cv2.multiply(roi, cv2.cvtColor(1.0 - item.alpha, cv2.COLOR_GRAY2RGB), dst=roi)
                continue
            d = item
            if d.identity:
                keep, rgb = cache.identity(d.layer)
            else:
                src = warp_crop(relit_crop(layers[d.layer], d, cache.s_old, placement, cache.planes), d.M,
                                x1 - x0, y1 - y0)
                if d.inside:
                    c = _centroid(cv2.extractChannel(src, 3), x0, y0)
                    if c is not None:
                        centroids[d.layer] = c
                keep, rgb = _split(src)
            cv2.multiply(roi, keep, dst=roi)
            cv2.add(roi, rgb, dst=roi)
        frame[Y0:Y1, X0:X1] = cv2.convertScaleAbs(work)  # rounds and saturates to 0..255
    return Composed(ops.index, frame, centroids)
