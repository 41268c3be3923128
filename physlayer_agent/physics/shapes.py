"""Collision geometry from a mask: contour -> simplified polygon -> convex pieces (or a circle).

The geometry is kept in *image* coordinates (pixel centres at integer coordinates, x right,
y down), so a body whose local frame is the image frame moves its cut-out by exactly the
transform the trajectory records.

How a mask becomes pieces:

1. crop to the mask's box and pad one empty pixel on every side -- without the pad a mask
   touching the image border gives an open outline that cannot be decomposed;
2. trace the outer boundaries (OpenCV ``findContours``, in C: ``autogeometry.march_soft``
   samples through a Python callback and took 15 ms a mask, 2 s for 128 objects) and simplify
   them to about ``GRID`` segments across the object (``approxPolyDP``). The outline runs
   through the boundary pixels' centres, so the pieces carry a half-pixel rounded skin
   (pymunk's ``Poly`` radius) that puts the collision edge on the mask's edge;
3. holes are not traced: a rigid cut-out's hole is no passage in a 2-D world. The mass is
   still spread by the mask's own pixels (area and centroid come from the pixels);
4. the winding is normalised (y-down coordinates flip it; pymunk's decomposition wants the
   other sense, see :func:`_convex_pieces`); a round mask (area / minimum-enclosing-circle
   area above ``ROUND``) becomes one circle of equal area at the mask's centroid; a nearly
   convex one (area / hull area above ``CONVEX``) its hull; otherwise
   ``autogeometry.convex_decomposition``, falling back to the hull when the pieces are too
   many to be worth it (near-round outlines shatter).

>>> import numpy as np
>>> m = np.zeros((40, 60), bool); m[10:30, 5:45] = True
>>> g = shape_from_mask(m)
>>> g.kind, round(g.area), (round(g.centroid[0], 1), round(g.centroid[1], 1))
('polygon', 800, (24.5, 19.5))
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import UserError

__all__ = ["Geometry", "shape_from_mask", "primitive_geometry", "largest_outline", "circle_geometry", "box_geometry",
           "polygon_area", "flat_base", "GRID"]

GRID = 48  # outline segments across an object (FACTS: a ~48-cell grid covers 97-101 % of the area)
ROUND = 0.86  # area / enclosing-circle area above which a mask is a circle (a square is 0.64)
CONVEX = 0.95  # area / hull area above which the hull is the shape
MAX_PIECES = 12  # more convex pieces than this: use the hull (near-round outlines shatter)
MIN_PART = 0.02  # outline parts smaller than this share of the area are noise


@dataclass
class Geometry:
    """Collision shape in image coordinates: convex polygons, or one circle."""

    kind: str  # polygon | circle
    polygons: list[list[tuple[float, float]]] = field(default_factory=list)
    circle: tuple[float, float, float] | None = None  # (cx, cy, r)
    area: float = 0.0  # mask area in px^2 (what the mass is spread over)
    centroid: tuple[float, float] = (0.0, 0.0)  # mask centroid, px
    bottom: float = 0.0  # lowest mask row (ground contact), px
    radius: float = 0.0  # farthest mask pixel from the centroid, px
    # Traced outlines run through the boundary pixels' centres, half a pixel inside the mask's
    # edge; the pieces carry that half pixel as a rounded skin (pymunk's Poly radius).
    skin: float = 0.0

    def scaled(self, s: float, about: tuple[float, float]) -> Geometry:
        """The same geometry scaled by ``s`` about a point (perspective rescale)."""
        ax, ay = about
        g = Geometry(self.kind, area=self.area * s * s, centroid=(ax + s * (self.centroid[0] - ax), ay + s * (self.centroid[1] - ay)),
                     bottom=ay + s * (self.bottom - ay), radius=self.radius * s, skin=self.skin * s)
        g.polygons = [[(ax + s * (x - ax), ay + s * (y - ay)) for x, y in p] for p in self.polygons]
        if self.circle is not None:
            cx, cy, r = self.circle
            g.circle = (ax + s * (cx - ax), ay + s * (cy - ay), r * s)
        return g

    def piece_areas(self) -> list[float]:
        if self.kind == "circle":
            return [math.pi * self.circle[2] ** 2]  # type: ignore[index]
        r = self.skin
        return [abs(polygon_area(p)) + _perimeter(p) * r + math.pi * r * r for p in self.polygons]


def _perimeter(pts) -> float:
    return sum(math.dist(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts)))


def polygon_area(pts) -> float:
    """Signed area (shoelace); positive for clockwise-on-screen outlines in y-down coordinates."""
    a = 0.0
    n = len(pts)
    for i in range(n):
        x0, y0 = pts[i]
        x1, y1 = pts[(i + 1) % n]
        a += x0 * y1 - x1 * y0
    return a / 2


def _stats(mask: np.ndarray, offset: tuple[float, float]) -> tuple[float, tuple[float, float], float, float]:
    ys, xs = np.nonzero(mask)
    cx, cy = xs.mean() + offset[0], ys.mean() + offset[1]
    r = float(np.sqrt(((xs + offset[0] - cx) ** 2 + (ys + offset[1] - cy) ** 2).max())) + 0.5
    return float(xs.size), (float(cx), float(cy)), float(ys.max() + offset[1]) + 0.5, r


def circle_geometry(cx: float, cy: float, r: float) -> Geometry:
    return Geometry("circle", circle=(cx, cy, r), area=math.pi * r * r, centroid=(cx, cy), bottom=cy + r, radius=r)


def box_geometry(x0: float, y0: float, x1: float, y1: float) -> Geometry:
    """An axis-aligned box from pixel edges x0..x1, y0..y1."""
    pts = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    w, h = x1 - x0, y1 - y0
    return Geometry("polygon", polygons=[pts], area=w * h, centroid=((x0 + x1) / 2, (y0 + y1) / 2), bottom=y1,
                    radius=math.hypot(w, h) / 2)


def _trace(crop: np.ndarray) -> tuple[list[list[tuple[float, float]]], float]:
    """Outer outlines of a cropped mask (crop pixel coordinates) and the simplification
    tolerance used. The crop is padded by one empty pixel so a mask cut by the image border
    still gives a closed outline; holes are not traced (RETR_EXTERNAL)."""
    import cv2

    h, w = crop.shape
    padded = cv2.copyMakeBorder(crop.astype(np.uint8), 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    contours, _ = cv2.findContours(padded, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    tol = max(0.5, max(h, w) / (2 * GRID))  # ~GRID segments across the object, as FACTS' grid
    out = []
    for c in contours:
        if len(c) < 3:
            continue
        pts = cv2.approxPolyDP(c, tol, True)[:, 0, :]
        if len(pts) < 3:
            continue
        out.append([(float(x) - 1.0, float(y) - 1.0) for x, y in pts])
    return out, tol


def shape_from_mask(mask: np.ndarray, offset: tuple[float, float] = (0.0, 0.0), hint: str | None = None,
                    name: str = "mask") -> Geometry:
    """Collision geometry for a boolean mask whose pixel (0, 0) lies at ``offset`` in the image.

    ``hint`` ('circle', 'box', 'polygon') comes from a sprite that knows its own shape. Raises
    :class:`UserError` for an empty mask.
    """
    m = np.asarray(mask)
    if m.ndim != 2:
        raise UserError(f"{name}: a mask is a 2-D array, got shape {m.shape}")
    m = m > (127 if m.dtype == np.uint8 else 0)
    if not m.any():
        raise UserError(f"{name}: the mask is empty (zero area); an object needs at least one pixel")
    rows, cols = np.flatnonzero(m.any(axis=1)), np.flatnonzero(m.any(axis=0))  # the box, without a full nonzero
    y0, y1, x0, x1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
    crop = m[y0:y1, x0:x1]
    ox, oy = offset[0] + x0, offset[1] + y0
    area, (cx, cy), bottom, radius = _stats(crop, (ox, oy))
    if hint == "circle" or (hint is None and area >= 12 and area / (math.pi * radius * radius) > ROUND):
        g = circle_geometry(cx, cy, math.sqrt(area / math.pi))
        g.bottom, g.radius = bottom, radius
        return g
    if hint == "box":
        return box_geometry(ox - 0.5, oy - 0.5, ox + crop.shape[1] - 0.5, oy + crop.shape[0] - 0.5)
    if area < 12 or min(crop.shape) < 2:  # too small to trace: its pixel box
        g = box_geometry(ox - 0.5, oy - 0.5, ox + crop.shape[1] - 0.5, oy + crop.shape[0] - 0.5)
        g.area, g.centroid = area, (cx, cy)
        return g
    outlines, tol = _trace(flat_base(crop))
    # Normalise the winding: positive signed area (clockwise on screen in y-down coordinates).
    outers = [p if polygon_area(p) > 0 else p[::-1] for p in outlines if abs(polygon_area(p)) > 0]
    total = sum(polygon_area(p) for p in outers)
    outers = [p for p in outers if polygon_area(p) >= MIN_PART * total] or outers
    pieces: list[list[tuple[float, float]]] = []
    for outline in outers:
        pieces += _convex_pieces(outline, tol)
    pieces = [[(x + ox, y + oy) for x, y in p] for p in pieces if abs(polygon_area(p)) > 1e-6]
    if not pieces:
        return box_geometry(ox - 0.5, oy - 0.5, ox + crop.shape[1] - 0.5, oy + crop.shape[0] - 0.5)
    return Geometry("polygon", polygons=pieces, area=area, centroid=(cx, cy), bottom=bottom, radius=radius, skin=0.5)


def largest_outline(mask: np.ndarray) -> list[tuple[float, float]]:
    """The boundary-pixel outline (pixel centres) that covers the most pixels when filled.

    As PhysGen takes it (imantics ``Mask.polygons``: every contour of the mask padded by one
    pixel, holes included, ``CHAIN_APPROX_SIMPLE``), so its convex hull is PhysGen's polygon."""
    import cv2

    m = np.asarray(mask).astype(bool).astype(np.uint8)
    padded = cv2.copyMakeBorder(m, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    contours, _ = cv2.findContours(padded, cv2.RETR_LIST, cv2.CHAIN_APPROX_SIMPLE, offset=(-1, -1))
    if not contours:
        raise UserError("the mask is empty (zero area); an object needs at least one pixel")
    if len(contours) == 1:
        best = contours[0]
    else:
        canvas = np.zeros(m.shape, np.uint8)
        filled = []
        for c in contours:
            canvas[:] = 0
            cv2.fillPoly(canvas, [c.reshape(-1, 1, 2).astype(np.int32)], 1)
            filled.append(int(canvas.sum()))
        best = contours[int(np.argmax(filled))]
    return [(float(x), float(y)) for x, y in best.reshape(-1, 2)]


def primitive_geometry(mask: np.ndarray, primitive: str, name: str = "mask") -> Geometry:
    """Collision geometry as PhysGen builds a ``primitive``: ``circle`` = the minimum enclosing
    circle of the largest outline (not the equal-area circle), ``polygon`` = that outline,
    which pymunk's ``Poly`` turns into its convex hull (no skin: PhysGen's polygons have none).
    Area, centroid, bottom and radius still describe the mask's own pixels."""
    import cv2

    m = np.asarray(mask)
    m = m > (127 if m.dtype == np.uint8 else 0)
    if not m.any():
        raise UserError(f"{name}: the mask is empty (zero area); an object needs at least one pixel")
    area, centroid, bottom, radius = _stats(m, (0.0, 0.0))
    if primitive == "circle":
        contours, _ = cv2.findContours(m.astype(np.uint8) * 255, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        (cx, cy), r = cv2.minEnclosingCircle(max(contours, key=cv2.contourArea))
        g = circle_geometry(float(cx), float(cy), float(r))
        g.area, g.centroid, g.bottom = area, centroid, bottom
        return g
    if primitive != "polygon":
        raise UserError(f"{name}: primitive {primitive!r}; allowed: circle, polygon")
    outline = largest_outline(m)
    if len(outline) < 3 or abs(polygon_area(_hull(outline))) <= 0:
        x0, y0 = min(p[0] for p in outline), min(p[1] for p in outline)
        x1, y1 = max(p[0] for p in outline), max(p[1] for p in outline)
        raise UserError(f"{name}: a polygon needs an outline with area; "
                        f"this mask spans only ({x0:g}, {y0:g})-({x1:g}, {y1:g})")
    return Geometry("polygon", polygons=[outline], area=area, centroid=centroid, bottom=bottom, radius=radius)


def flat_base(crop: np.ndarray, wide: float = 0.5, depth: float = 0.15) -> np.ndarray:
    """The mask with its base squared off, for tracing the collision outline.

    A photo shows objects at rest, so they stand on a stable base; but the outline of a mug's
    bottom is an ellipse seen from above, and a box's is a V at its nearest corner -- traced
    as they are, the mug rocks and the box tips over on its own. The lowest row at least
    ``wide`` of the bottom quarter's width across (within ``depth`` of the height from the
    bottom) is extended straight down to the contact row. Only the collision shape changes:
    mass and centroid still come from the mask's pixels, and the cut-out is drawn as it is.
    """
    present = crop.any(axis=1)
    rows = np.flatnonzero(present)
    if len(rows) < 8:
        return crop
    top, bottom = int(rows[0]), int(rows[-1])
    h = bottom - top + 1
    first = np.where(present, crop.argmax(axis=1), 0)
    last = np.where(present, crop.shape[1] - 1 - crop[:, ::-1].argmax(axis=1), -1)
    width = np.where(present, last - first + 1, 0)
    quarter = max(2, h // 4)
    target = wide * width[bottom + 1 - quarter:bottom + 1].max()
    for r in range(bottom, bottom - int(h * depth) - 1, -1):
        if width[r] >= target:
            if r == bottom:
                return crop  # already flat
            out = crop.copy()
            out[r:bottom + 1, first[r]:last[r] + 1] = True
            return out
    return crop


def _hull(outline) -> list[tuple[float, float]]:
    import cv2

    pts = np.asarray(outline, np.float32)
    return [(float(x), float(y)) for x, y in cv2.convexHull(pts)[:, 0, :]]


def _convex_pieces(outline: list[tuple[float, float]], tol: float) -> list[list[tuple[float, float]]]:
    from pymunk import autogeometry as ag

    area = polygon_area(outline)
    hull = _hull(outline)
    hull_area = abs(polygon_area(hull))
    if hull_area <= 0 or area / hull_area > CONVEX:
        return [hull]
    # pymunk's decomposition wants counter-clockwise outlines in its y-up sense, which is
    # clockwise on screen: negative signed area here. Reverse our (positive) outer boundary.
    closed = outline[::-1] + [outline[-1]]
    try:
        parts = ag.convex_decomposition(closed, tol)
    except Exception:  # "Winding is backwards" on odd traces: the other way round
        try:
            parts = ag.convex_decomposition(outline + [outline[0]], tol)
        except Exception:
            return [hull]
    if not parts or len(parts) > MAX_PIECES:
        return [hull]
    out = []
    for part in parts:
        pts = [(p.x, p.y) for p in part]
        if len(pts) > 1 and pts[0] == pts[-1]:
            pts = pts[:-1]
        if len(pts) >= 3:
            out.append(pts)
    return out or [hull]
