"""The support graph: for each object, what holds it, from mask contact under its base.

Side view: the pixels directly under an object's base (its lowest row in each column, up to
``tol`` rows below) that belong to another object's mask or lie on a surface's top edge are
what holds it. Several supports are allowed (a block on two blocks, a candle on books); no
chain is collapsed (the candle is held by the books, the books by the shelf). Nothing under
it: airborne. Box overlap is never used.

A mask under the base is not a support when it is an occluder: measured depth says it is
much nearer, or it rises beside the object's base (the base is hidden behind it), or a
surface line runs on behind it under the object (a bottle on a shelf behind a motorcycle
stands on the shelf), or it runs on across the surface line the object's base stands on (a
chair back before the shelf a book stands on: it is not at the shelf's depth). An object
whose base lies inside another's outline (that outline rises on both sides of it) lies on
that object's face and is held by it. Top view: an object lying
inside another's outline (a cup on its saucer) is held by it.

Touching pairs are outlines that share a boundary at their sides and stand at one depth; a
contact group joins touching objects, an object and what it holds, and objects side by side
on one surface -- a layer boundary never splits one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..schema.scene import TOP_CUT, Surface

__all__ = ["SupportGraph", "support_graph", "set_floor", "base_profile", "contact_tolerance"]


@dataclass
class SupportGraph:
    held_by: dict[str, list[str]] = field(default_factory=dict)
    surfaces: list[Surface] = field(default_factory=list)  # the horizontal surfaces actually used (extended)
    on_floor: dict[str, str] = field(default_factory=dict)  # object -> floor source (detected | guessed)
    touching: list[tuple[str, str]] = field(default_factory=list)
    groups: list[list[str]] = field(default_factory=list)
    bottoms: dict[str, int] = field(default_factory=dict)  # lowest mask row per object
    centres: dict[str, float] = field(default_factory=dict)  # base centre column per object
    edges: list[Surface] = field(default_factory=list)  # the horizontal candidates
    height: int = 0


def set_floor(g: SupportGraph, floor_row: float | None, horizon: float | None) -> None:
    """Decide again which objects with nothing under them stand on the floor, given a
    floor/wall boundary found after the graph (``floor_row``). A guessed floor is never
    put above a shelf or table edge that runs under the object: it is airborne over it."""
    tol = contact_tolerance(g.height)
    g.on_floor = {}
    for a, held in g.held_by.items():
        if not held and a in g.bottoms:
            src = _floor_source(g.bottoms[a], g.height, tol, floor_row, horizon)
            if src == "guessed" and g.bottoms[a] < g.height - 1 - tol and _edge_below(g, a, tol):
                src = None
            if src is not None:
                g.on_floor[a] = src


def _edge_below(g: SupportGraph, a: str, tol: int) -> bool:
    x = g.centres.get(a)
    for s in g.edges:
        y = s.y_at(x) if x is not None else None
        if y is not None and y > g.bottoms[a] + tol:
            return True
    return False


def contact_tolerance(h: int) -> int:
    return max(3, round(0.015 * h))


def base_profile(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Columns of ``mask`` and the lowest object row in each."""
    cols = np.flatnonzero(mask.any(axis=0))
    h = mask.shape[0]
    low = h - 1 - np.argmax(mask[::-1, cols], axis=0)
    return cols, low


CUT = TOP_CUT  # a band whose top is the edge of the box the object was given by: not its top


def top_profile(mask: np.ndarray, box: tuple[float, float, float, float], n: int = 24,
                cut_row: float | None = None, cut_cols: np.ndarray | None = None) -> list[float]:
    """The highest object row in each of ``n`` equal column bands across ``box`` (-1 where a
    band is empty): the upper surface a dropped thing lands on. With ``cut_row`` (the top of
    the box the user gave), a band whose top lies on it is ``CUT``: the object goes on above
    the box there (a temple's upper tiers), so that straight line is no surface -- where
    ``cut_cols`` (per image column) says the picture runs on across it (no top edge there:
    a box drawn tight on a book's top is the book's top)."""
    x0, x1 = max(0, int(box[0])), min(mask.shape[1], int(math.ceil(box[2])))
    if x1 <= x0 or not mask.any():
        return []
    cols = mask[:, x0:x1].any(axis=0)
    top = np.where(cols, np.argmax(mask[:, x0:x1], axis=0), -1)
    edges = np.linspace(0, x1 - x0, n + 1).round().astype(int)
    out = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        band = top[a:max(b, a + 1)]
        band = band[band >= 0]
        top_row = float(band.min()) if band.size else -1.0
        cut = cut_row is not None and 0 <= top_row <= cut_row + 2
        if cut and cut_cols is not None:
            cut = bool(cut_cols[x0 + a:x0 + max(b, a + 1)].mean() > 0.5)
        out.append(CUT if cut else top_row)
    return out


def _labels(masks: dict[str, np.ndarray], ids: list[str]) -> np.ndarray:
    h, w = next(iter(masks.values())).shape
    lab = np.zeros((h, w), np.int32)
    for i, oid in enumerate(ids):
        lab[masks[oid] & (lab == 0)] = i + 1
    return lab


def _hits_below(lab: np.ndarray, cols: np.ndarray, low: np.ndarray, tol: int, n: int) -> np.ndarray:
    """Per label, the number of base columns with that label within ``tol`` rows below."""
    h = lab.shape[0]
    seen = np.zeros((len(cols), n + 1), bool)
    for k in range(1, tol + 1):
        rows = low + k
        ok = rows < h
        seen[np.flatnonzero(ok), lab[rows[ok], cols[ok]]] = True
    return seen.sum(axis=0)


def _rises_beside(other: np.ndarray, cols: np.ndarray, low: np.ndarray, height: float) -> int:
    """On how many sides (0-2) the other outline climbs past this base just beside it. One
    side: it is in front of the base (an occluder); both: this object lies on its face."""
    w = other.shape[1]
    margin = max(3, int(0.25 * len(cols)))
    bottom = int(low.max())
    sides = 0
    for lo, hi in ((max(0, cols.min() - margin), cols.min()), (cols.max() + 1, min(w, cols.max() + 1 + margin))):
        if hi <= lo:
            continue
        band = other[:, lo:hi]
        if band.any() and int(np.argmax(band.any(axis=1))) < bottom - 0.35 * height:
            sides += 1
    return sides


def _surface_hits(s: Surface, cols: np.ndarray, low: np.ndarray, tol: int) -> int:
    a, b = s.segment.a, s.segment.b
    lo, hi = min(a.x, b.x), max(a.x, b.x)
    inside = (cols >= lo - 1) & (cols <= hi + 1)
    if not inside.any() or hi == lo:
        return 0
    y = a.y + (b.y - a.y) * (np.clip(cols[inside], lo, hi) - a.x) / (b.x - a.x)
    d = y - (low[inside] + 1.0)  # the base's lower face is one row below its lowest pixel row
    return int(((d >= -tol) & (d <= tol)).sum())


def _hidden_surface(s: Surface, front: np.ndarray, cols: np.ndarray, low: np.ndarray, height: float,
                    tol: int) -> bool:
    """A surface edge that runs on behind the outline ``front`` under this object's base:
    the edge passes near the base, continues well beyond ``front`` (so it is not
    ``front``'s own top edge) and, under the base, its row is covered by ``front``."""
    a, b = s.segment.a, s.segment.b
    lo, hi = min(a.x, b.x), max(a.x, b.x)
    y = (a.y + b.y) / 2
    bottom = float(low.max())
    if not (bottom - tol <= y <= bottom + 0.6 * height):
        return False
    width = float(cols.max() - cols.min() + 1)
    if hi < cols.min() - max(8.0, 0.5 * width) or lo > cols.max() + max(8.0, 0.5 * width):
        return False
    fcols = np.flatnonzero(front.any(axis=0))
    if not (lo < fcols.min() - 0.5 * width or hi > fcols.max() + 0.5 * width):
        return False
    row = int(round(min(max(y, 0.0), front.shape[0] - 1)))
    return bool(front[row, cols].mean() > 0.5)


def _extend(s: Surface, x0: float, x1: float) -> Surface:
    a, b = s.segment.a, s.segment.b
    if min(a.x, b.x) <= x0 and max(a.x, b.x) >= x1:
        return s
    lo, hi = min(a.x, b.x, x0), max(a.x, b.x, x1)
    y = (a.y + b.y) / 2
    seg = s.segment.model_copy(update={"a": a.model_copy(update={"x": lo, "y": y}),
                                       "b": b.model_copy(update={"x": hi, "y": y})})
    return s.model_copy(update={"segment": seg})


class _UnionFind:
    def __init__(self, ids: list[str]):
        self.p = {i: i for i in ids}

    def find(self, a: str) -> str:
        while self.p[a] != a:
            self.p[a] = self.p[self.p[a]]
            a = self.p[a]
        return a

    def union(self, a: str, b: str) -> None:
        self.p[self.find(a)] = self.find(b)

    def groups(self, ids: list[str]) -> list[list[str]]:
        out: dict[str, list[str]] = {}
        for i in ids:
            out.setdefault(self.find(i), []).append(i)
        return [g for g in out.values() if len(g) > 1]


def _top_view(masks: dict[str, np.ndarray], ids: list[str], tol: int) -> dict[str, list[str]]:
    """Top view: A lies on B when B is larger and either most of A's outline ring belongs to
    B, or most of A lies within B's convex outline (a saucer's mask has a gap where the cup
    stands on it, open where a cup seen at a slant reaches past the rim)."""
    import cv2

    held: dict[str, list[str]] = {i: [] for i in ids}
    k = np.ones((2 * tol + 1, 2 * tol + 1), np.uint8)
    hull = {i: _hull(masks[i]) for i in ids}
    area = {i: int(hull[i].sum()) for i in ids}
    for a in ids:
        ring = cv2.dilate(masks[a].astype(np.uint8), k).astype(bool) & ~masks[a]
        n, own = int(ring.sum()), int(masks[a].sum())
        for b in ids:
            if b == a or area[b] <= area[a]:
                continue
            if (n and (ring & masks[b]).sum() >= 0.4 * n) or (masks[a] & hull[b]).sum() >= 0.5 * own:
                held[a].append(b)
    return held


def _hull(mask: np.ndarray) -> np.ndarray:
    """The convex outline of a mask, filled."""
    import cv2

    pts = cv2.findNonZero(mask.astype(np.uint8))
    out = np.zeros(mask.shape, np.uint8)
    if pts is not None:
        cv2.fillConvexPoly(out, cv2.convexHull(pts), 1)
    return out.astype(bool) | mask


def _touching(masks: dict[str, np.ndarray], ids: list[str], bottoms: dict[str, int], held: dict[str, list[str]],
              depth_of: dict[str, float] | None, tol: int) -> list[tuple[str, str]]:
    """Outlines sharing a side boundary (within 2 px horizontally) at one depth."""
    out = []
    boxes = {}
    for oid in ids:
        ys, xs = np.nonzero(masks[oid].any(axis=1))[0], np.nonzero(masks[oid].any(axis=0))[0]
        boxes[oid] = (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1)
    for i, a in enumerate(ids):
        for b in ids[i + 1:]:
            if b in held[a] or a in held[b]:
                continue
            (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = boxes[a], boxes[b]
            x0, x1, y0, y1 = max(ax0, bx0) - 2, min(ax1, bx1) + 2, max(ay0, by0), min(ay1, by1)
            if x1 <= x0 or y1 <= y0:
                continue  # the boxes, grown by 2 px sideways, do not meet
            x0 = max(0, x0 - 2)
            ma, mb = masks[a][y0:y1, x0:x1 + 2], masks[b][y0:y1, x0:x1 + 2]
            grown = ma.copy()
            for dx in (1, 2):
                grown[:, dx:] |= ma[:, :-dx]
                grown[:, :-dx] |= ma[:, dx:]
            if int((grown & mb).sum()) < 3:
                continue
            same_ground = abs(bottoms[a] - bottoms[b]) <= 2 * tol or bool(set(held[a]) & set(held[b]))
            if depth_of is not None:
                da, db = depth_of[a], depth_of[b]
                same_ground = same_ground and abs(da - db) <= 0.15 * max(da, db)
            if same_ground:
                out.append((a, b))
    return out


@dataclass
class _Ctx:
    masks: dict[str, np.ndarray]
    ids: list[str]
    lab: np.ndarray
    prof: dict[str, tuple[np.ndarray, np.ndarray]]
    bottoms: dict[str, int]
    heights: dict[str, float]
    horizontal: list[Surface]
    measured: dict[str, float] | None
    tol: int
    used: dict[str, Surface] = field(default_factory=dict)


def _crosses_surface_under(c: _Ctx, a: str, b: str) -> bool:
    """``b`` runs on across a surface line that lies right under a's base: in the columns
    where b meets a's base, b continues well below that line. Then b is in front of (or
    behind) the shelf a stands on, not at its depth (a chair back before a shelf, the
    motorcycle before the shelf with the basin): an occlusion, never a support. A real
    support stands on that line or above it (a saucer on the shelf under a cup ends at the
    line), so it does not reach below it."""
    cols, low = c.prof[a]
    need = max(2, int(0.08 * len(cols)))
    h = c.lab.shape[0]
    under = np.zeros(len(cols), bool)
    for k in range(1, c.tol + 1):
        rows = np.minimum(low + k, h - 1)
        under |= c.masks[b][rows, cols]
    if under.sum() < need:
        return False
    for s in c.horizontal:
        if not _surface_holds(c, s, cols, low, need):
            continue
        y = 0.5 * (s.segment.a.y + s.segment.b.y)
        y0 = int(round(y)) + 2 * c.tol
        y1 = min(h, y0 + max(2 * c.tol, int(0.5 * c.heights[a])))
        if y0 >= h:
            continue
        below = c.masks[b][y0:y1, cols[under]].any(axis=0)
        if below.mean() >= 0.5:
            return True
    return False


def _held_by_objects(c: _Ctx, a: str) -> list[str]:
    """Objects under a's base that hold it, or the surface hidden behind one that hides it."""
    cols, low = c.prof[a]
    need = max(2, int(0.08 * len(cols)))
    hits = _hits_below(c.lab, cols, low, c.tol, len(c.ids))
    out: list[str] = []
    for j, b in enumerate(c.ids):
        if b == a or hits[j + 1] < need or c.bottoms[b] < c.bottoms[a]:
            continue
        if _crosses_surface_under(c, a, b):
            continue  # an occluder across the shelf a stands on: the shelf holds a
        nearer = c.measured is not None and c.measured[b] < 0.8 * c.measured[a]
        if not nearer and _rises_beside(c.masks[b], cols, low, c.heights[a]) != 1:
            out.append(b)
            continue
        # An occluder hides the base: what holds it is a surface running on behind it.
        behind = next((s for s in c.horizontal if _hidden_surface(s, c.masks[b], cols, low, c.heights[a], c.tol)), None)
        if behind is not None and behind.id not in out:
            ext = _extend(c.used.get(behind.id, behind), float(cols.min()), float(cols.max() + 1))
            c.used[ext.id] = ext
            out.append(ext.id)
    return out


def _surface_holds(c: _Ctx, s: Surface, cols: np.ndarray, low: np.ndarray, need: int) -> bool:
    """Whether surface ``s``'s top edge runs right under this base (columns ``cols``,
    lowest rows ``low``)."""
    if s.source == "detected":
        lo, hi = sorted((s.segment.a.x, s.segment.b.x))
        if hi - lo < 1.3 * len(cols):
            return False  # as short as the object: its own outline, not a surface under it
        if min(hi, cols.max() + 1) - max(lo, cols.min()) < 0.5 * len(cols):
            return False  # an edge beside the base (wood grain, a wall's texture), not under it
    return _surface_hits(c.used.get(s.id, s), cols, low, c.tol) >= need


def _held_by_surface(c: _Ctx, a: str, already: list[str]) -> str | None:
    """The most trusted surface whose top edge runs right under a's base."""
    cols, low = c.prof[a]
    need = max(2, int(0.08 * len(cols)))
    for s in c.horizontal:
        if s.id not in already and _surface_holds(c, s, cols, low, need):
            c.used.setdefault(s.id, s)
            return s.id
    return None


def _floor_source(bottom: int, h: int, tol: int, floor_row: float | None, horizon: float | None) -> str | None:
    """An object with nothing under it stands on the floor (detected | guessed), or None."""
    if bottom >= h - 1 - tol:
        return "guessed"  # at the image bottom: the guessed floor
    if floor_row is not None:
        return "detected" if bottom > floor_row + tol else None
    if horizon is None or bottom > horizon:
        return "guessed"  # below the horizon: the ground plane the depth assumes
    return None


def _groups(ids: list[str], g: SupportGraph, used: dict[str, Surface]) -> list[list[str]]:
    """Contact groups: holder and held, touching pairs, objects side by side on one surface."""
    uf = _UnionFind(ids)
    by_surface: dict[str, list[str]] = {}
    for a in ids:
        for b in g.held_by[a]:
            if b in g.held_by:
                uf.union(a, b)
            elif b in used:
                by_surface.setdefault(b, []).append(a)
    for a, b in g.touching:
        uf.union(a, b)
    for members in by_surface.values():
        for m in members[1:]:
            uf.union(members[0], m)
    return uf.groups(ids)


def support_graph(masks: dict[str, np.ndarray], candidates: list[Surface], view: str = "side",
                  horizon: float | None = None, measured_depth: dict[str, float] | None = None,
                  floor_row: float | None = None) -> SupportGraph:
    """Who holds whom. ``candidates``: horizontal surfaces that may hold objects (user,
    planner, detected lines), most trusted first; only those that hold something are kept
    (and extended under objects whose base they run under, hidden by an occluder).
    ``measured_depth``: per-object depth from a depth file/model (None: ground plane, where
    depth says nothing about occlusion). ``floor_row``: a detected floor/wall boundary."""
    ids = [i for i in masks if masks[i].any()]
    g = SupportGraph(held_by={i: [] for i in masks})
    if not ids:
        return g
    h = next(iter(masks.values())).shape[0]
    tol = contact_tolerance(h)
    if view == "top":
        g.held_by.update(_top_view(masks, ids, tol))
        g.groups = _groups(ids, g, {})
        return g
    prof = {i: base_profile(masks[i]) for i in ids}
    bottoms = {i: int(prof[i][1].max()) for i in ids}
    c = _Ctx(masks, ids, _labels(masks, ids), prof, bottoms,
             {i: float(bottoms[i] - np.argmax(masks[i].any(axis=1)) + 1) for i in ids},
             [s for s in candidates if s.horizontal], measured_depth, tol)
    for a in ids:
        g.held_by[a] = _held_by_objects(c, a)
        sid = _held_by_surface(c, a, g.held_by[a])
        if sid is not None:
            g.held_by[a].append(sid)
    g.bottoms, g.height, g.edges = bottoms, h, c.horizontal
    g.centres = {i: float(prof[i][0][prof[i][1] >= bottoms[i] - tol].mean()) for i in ids}
    set_floor(g, floor_row, horizon)
    g.surfaces = list(c.used.values())
    g.touching = _touching(masks, ids, bottoms, g.held_by, measured_depth, tol)
    g.groups = _groups(ids, g, c.used)
    return g
