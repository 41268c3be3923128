"""Object layers at the output size: each object's cut-out, soft alpha, hole and normals.

Computed once per render; every frame only warps these crops. Coordinates: output pixels
with pixel centres at integer positions. A photo pixel coordinate ``p`` maps to
``(p + 0.5) * s - 0.5`` in the output (the convention ``cv2.resize`` uses).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .inputs import RenderInputs

__all__ = ["Layer", "Canvas", "build_canvas", "build_layers", "on_still_supports", "FEATHER_PX"]

FEATHER_PX = 0.7  # sigma of the alpha edge blur, output px: soft but not blurry
HOLE_GROW_PX = 2  # the hole covers the object's anti-aliased rim in the photo
PAD = 3  # crop margin around a mask, px: room for the feather


@dataclass
class Canvas:
    """The photo and background at the output size, plus the mapping to it."""

    width: int
    height: int
    sx: float  # output px per photo px
    sy: float
    photo: np.ndarray  # HxWx3 uint8
    background: np.ndarray  # HxWx3 uint8
    normals: np.ndarray | None  # HxWx3 float32, unit
    # Where frames with motion start (None: the photo). A scene whose background is "full"
    # (PhysGen's inpainting also removed shadows and outlines) starts them from the
    # background outside the objects' masks, as PhysGen composites.
    stage: np.ndarray | None = None
    # The background where an object resting on another has the support's surface under it
    # (perception's support fill); a hole uses it while the object's supports stay put.
    on_supports: np.ndarray | None = None

    def to_out(self, x: float, y: float) -> np.ndarray:
        return np.array([(x + 0.5) * self.sx - 0.5, (y + 0.5) * self.sy - 0.5])

    def to_photo(self, u: float, v: float) -> np.ndarray:
        return np.array([(u + 0.5) / self.sx - 0.5, (v + 0.5) / self.sy - 0.5])


@dataclass
class Layer:
    id: str
    index: int
    kind: str  # scene | inserted | static (a scene object without a track)
    removed: bool
    z0: float
    origin: np.ndarray  # (2,) centre of mass at t=0, output px
    offset: np.ndarray  # (2,) output position of crop pixel (0, 0); integer for photo cut-outs
    premul: np.ndarray  # hxwx4 float32: rgb * alpha (0..255), alpha (0..1)
    normals: np.ndarray | None  # hxwx3 float32 or None: no rotation relighting
    hull: np.ndarray  # (k, 2) silhouette points relative to origin, output px (for shadows)
    alpha_centroid: np.ndarray  # (2,) output px: where the cut-out's alpha mass sits at t=0
    hole: np.ndarray | None = None  # hxw float32 erase alpha (scene objects), same crop as premul
    hole_rect: tuple[int, int, int, int] | None = None  # x0, y0, x1, y1 in the frame
    supports: tuple[int, ...] = ()  # indices of the layers this one rests on (scene held_by)

    @property
    def h(self) -> int:
        return self.premul.shape[0]

    @property
    def w(self) -> int:
        return self.premul.shape[1]

    @property
    def rect(self) -> tuple[int, int, int, int]:
        """Integer frame rectangle of the crop at t=0 (photo cut-outs)."""
        x0, y0 = int(round(self.offset[0])), int(round(self.offset[1]))
        return x0, y0, x0 + self.w, y0 + self.h


def on_still_supports(canvas: Canvas, lay: Layer, erased: list[int]) -> bool:
    """Whether the hole of ``lay`` shows its supports' surface (perception's support fill):
    it rests on other layers and none of them is erased in this frame (``erased``: the layers
    moved or removed); otherwise the hole shows what lies below them all."""
    return canvas.on_supports is not None and bool(lay.supports) and not set(lay.supports) & set(erased)


def _resize(img: np.ndarray, w: int, h: int) -> np.ndarray:
    import cv2

    if img.shape[1] == w and img.shape[0] == h:
        return img
    down = w < img.shape[1]
    return cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA if down else cv2.INTER_LINEAR)


def output_size(photo_w: int, photo_h: int, longest: int | None) -> tuple[int, int]:
    if not longest:
        return photo_w, photo_h
    s = longest / max(photo_w, photo_h)
    return max(1, round(photo_w * s)), max(1, round(photo_h * s))


def build_canvas(inputs: RenderInputs, width: int, height: int) -> Canvas:
    W, H = inputs.size
    normals = None
    if inputs.normals is not None:
        n = _resize(np.asarray(inputs.normals, np.float32), width, height)
        normals = n / np.maximum(np.linalg.norm(n, axis=2, keepdims=True), 1e-6)
    photo, background = _resize(inputs.photo, width, height), _resize(inputs.background, width, height)
    on_supports = _resize(inputs.on_supports, width, height) if inputs.on_supports is not None else None
    return Canvas(width, height, width / W, height / H, photo, background, normals, _stage(inputs, photo, background),
                  on_supports)


def _stage(inputs: RenderInputs, photo: np.ndarray, background: np.ndarray) -> np.ndarray | None:
    """The full background with every object's photo pixels kept (holes are erased per frame)."""
    if not inputs.scene.files.background_full:
        return None
    h, w = photo.shape[:2]
    inside = np.zeros((h, w), bool)
    for m in inputs.masks.values():
        inside |= _resize((np.asarray(m) > 0).astype(np.uint8) * 255, w, h) > 0
    return np.where(inside[..., None], photo, background)


def _soft_alpha(mask: np.ndarray, sigma: float) -> np.ndarray:
    import cv2

    a = cv2.GaussianBlur(mask.astype(np.float32), (0, 0), sigma) if sigma > 0 else mask.astype(np.float32)
    a[a > 0.998] = 1.0  # interiors are exactly opaque: an unmoved object re-pastes the photo exactly
    a[a < 0.004] = 0.0
    return a


def _matte(photo: np.ndarray, mask: np.ndarray, sigma: float) -> np.ndarray:
    """Soft alpha at full resolution that follows the photo's own edges: the binary mask
    (physics' outline) through a guided filter with the photo as guide, so a rim of hair or
    a blurred edge keeps its partial coverage instead of a uniform feather. The interior
    stays exactly opaque and nothing beyond 2 px of the mask is taken."""
    import cv2

    m = (mask > 0.5).astype(np.float32)
    if not m.any() or min(m.shape) < 5:
        return _soft_alpha(mask, sigma)
    a = cv2.ximgproc.guidedFilter(np.ascontiguousarray(photo), m, 2, 0.01 * 255.0**2)
    k = np.ones((3, 3), np.uint8)
    inner = cv2.erode(m.astype(np.uint8), k, iterations=2).astype(bool)
    outer = cv2.dilate(m.astype(np.uint8), k, iterations=2).astype(bool)
    a = np.clip(0.5 * a + 0.5 * _soft_alpha(mask, sigma), 0.0, 1.0)
    a[inner] = 1.0
    a[~outer] = 0.0
    return _soft_alpha(a, 0.0)


def _hull(alpha: np.ndarray, origin_in_crop: np.ndarray) -> np.ndarray:
    import cv2

    pts = cv2.findNonZero((alpha >= 0.5).astype(np.uint8))
    if pts is None:
        return np.zeros((1, 2))
    hull = cv2.convexHull(pts).reshape(-1, 2).astype(np.float64)
    return hull - origin_in_crop


def _centroid(alpha: np.ndarray) -> np.ndarray:
    import cv2

    m = cv2.moments(alpha)
    if m["m00"] <= 0:
        return np.array([alpha.shape[1] / 2, alpha.shape[0] / 2])
    return np.array([m["m10"] / m["m00"], m["m01"] / m["m00"]])


def _photo_layer(canvas: Canvas, oid: str, index: int, kind: str, mask: np.ndarray, origin: np.ndarray,
                 z0: float, removed: bool) -> Layer | None:
    import cv2

    m = _resize((mask > 0).astype(np.float32), canvas.width, canvas.height)
    ys, xs = np.nonzero(m > 0.02)
    if len(xs) == 0:
        return None
    grow = HOLE_GROW_PX + PAD
    x0, y0 = max(0, xs.min() - grow), max(0, ys.min() - grow)
    x1, y1 = min(canvas.width, xs.max() + 1 + grow), min(canvas.height, ys.max() + 1 + grow)
    mc = m[y0:y1, x0:x1]
    alpha = _matte(canvas.photo[y0:y1, x0:x1], mc, FEATHER_PX)
    rgb = canvas.photo[y0:y1, x0:x1].astype(np.float32)
    premul = np.dstack([rgb * alpha[..., None], alpha]).astype(np.float32)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * HOLE_GROW_PX + 1, 2 * HOLE_GROW_PX + 1))
    hole = _soft_alpha(cv2.dilate((mc > 0.02).astype(np.uint8), k).astype(np.float32), 1.0)
    normals = canvas.normals[y0:y1, x0:x1].copy() if canvas.normals is not None else None
    offset = np.array([x0, y0], np.float64)
    return Layer(oid, index, kind, removed, z0, origin, offset, premul, normals, _hull(alpha, origin - offset),
                 _centroid(alpha) + offset, hole, (x0, y0, x1, y1))


def _sprite_layer(canvas: Canvas, oid: str, index: int, rgba: np.ndarray, kind: str | None, origin: np.ndarray,
                  z0: float, removed: bool) -> Layer:
    import cv2

    from ..sprites import primitive_normals

    h0, w0 = rgba.shape[:2]
    w, h = max(1, round(w0 * canvas.sx)), max(1, round(h0 * canvas.sy))
    img = _resize(rgba, w, h)
    img = cv2.copyMakeBorder(img, PAD, PAD, PAD, PAD, cv2.BORDER_CONSTANT, value=(0, 0, 0, 0))
    alpha = img[..., 3].astype(np.float32) / 255.0
    alpha[alpha < 0.004] = 0.0
    premul = np.dstack([img[..., :3].astype(np.float32) * alpha[..., None], alpha]).astype(np.float32)
    c = _centroid(alpha)
    offset = origin - c  # the sprite's alpha centroid sits on the track's origin (its centre of mass)
    normals = None
    if kind:
        n = primitive_normals(kind, w, h)
        normals = cv2.copyMakeBorder(n, PAD, PAD, PAD, PAD, cv2.BORDER_CONSTANT, value=(0, 0, -1))
    return Layer(oid, index, "inserted", removed, z0, origin, offset, premul, normals, _hull(alpha, c), origin.copy())


def build_layers(inputs: RenderInputs, canvas: Canvas) -> list[Layer]:
    """One layer per track (removed ones too: their hole is erased), then the static objects."""
    layers: list[Layer] = []
    tracked = set()
    for tr in inputs.trajectory.tracks:
        tracked.add(tr.id)
        origin = canvas.to_out(tr.origin.x, tr.origin.y)
        if tr.source == "inserted":
            if tr.removed:
                continue
            layers.append(_sprite_layer(canvas, tr.id, len(layers), inputs.sprites[tr.id],
                                        inputs.sprite_kinds.get(tr.id), origin, tr.z0, tr.removed))
            continue
        lay = _photo_layer(canvas, tr.id, len(layers), "scene", inputs.masks[tr.id], origin, tr.z0, tr.removed)
        if lay is not None:
            layers.append(lay)
    plan = inputs.plan
    removed = set(plan.remove.object_ids) if plan is not None and plan.remove is not None else set()
    for obj in inputs.scene.objects:
        if obj.id in tracked or obj.id not in inputs.masks:
            continue
        c = canvas.to_out(obj.centroid.x, obj.centroid.y)
        gone = obj.id in removed  # removed by the plan but not tracked: still erased from every frame
        lay = _photo_layer(canvas, obj.id, len(layers), "scene" if gone else "static", inputs.masks[obj.id], c,
                           obj.depth, gone)
        if lay is not None:
            layers.append(lay)
    index = {lay.id: lay.index for lay in layers}
    for obj in inputs.scene.objects:
        if obj.id in index:
            layers[index[obj.id]].supports = tuple(index[s] for s in obj.held_by if s in index and s != obj.id)
    return layers
