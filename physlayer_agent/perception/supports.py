"""Surfaces for a scene: candidates from every source, the floor, walls; per-layer support.

:func:`surface_candidates` lists the horizontal surfaces that may hold objects, most trusted
first (user, planner, detected edges); :mod:`.support_graph` decides which really hold
which object. :func:`finish_surfaces` then gives each used surface the layers of the objects
it holds (and only those: a shelf line must not catch a ball dropped in front of the shelf),
adds one floor per layer where that layer's depth meets the ground (a back shelf's things
fall to a floor behind what stands in front, not to the image bottom), the guessed floor at
the image bottom, walls at depth jumps and the frame.

No line is ever invented at an object's base when nothing is there: an object with nothing
under it is airborne.
"""

from __future__ import annotations

import numpy as np

from ..schema.common import Segment, Vec2
from ..schema.scene import Layer, SupportKind, Surface, SurfaceSource

__all__ = ["surface_candidates", "floor_boundary", "finish_surfaces", "wall_surfaces", "depth_walls"]


def _seg(x0, y0, x1, y1, r=2.0) -> Segment:
    return Segment(a=Vec2(x=float(x0), y=float(y0)), b=Vec2(x=float(x1), y=float(y1)), radius=r)


def surface_candidates(lines: np.ndarray, union: np.ndarray, given: list[Surface]) -> list[Surface]:
    """Given surfaces first, then detected edges: at least 6% of the width long, not at the
    image bottom, with a surface below them -- not an object (its own top edge)."""
    from .surfaces import level_segment

    h, w = union.shape
    out = list(given)
    tol = max(3.0, 0.012 * h)
    for i, (x0, y0, x1, y1) in enumerate(lines):
        if x1 - x0 < 0.06 * w or max(y0, y1) >= h - tol:
            continue
        xs = np.linspace(x0, x1 - 1, 24).astype(int).clip(0, w - 1)
        ys = np.linspace(y0, y1, 24).round().astype(int)
        below = np.zeros(len(xs), bool)
        for k in range(1, max(3, round(0.02 * h)) + 1):  # a band: masks may stop short of an edge
            below |= union[(ys + k).clip(0, h - 1), xs]
        if below.mean() > 0.5:
            continue  # an object right below it: that object's own top edge, not a surface
        kind = SupportKind.table if (x0 <= 0.02 * w and x1 >= 0.98 * w) else SupportKind.shelf
        out.append(Surface(id=f"edge_{i + 1}", kind=kind, segment=_seg(*level_segment(x0, y0, x1, y1)),
                           source=SurfaceSource.detected, friction=0.5, elasticity=0.2))
    return out


def floor_boundary(candidates: list[Surface], used: set[str], horizon: float, width: int) -> float | None:
    """The floor/wall boundary: the lowest detected edge spanning half the picture below the
    horizon that holds nothing itself (below it, objects stand on the floor)."""
    rows = [(s.segment.a.y + s.segment.b.y) / 2 for s in candidates
            if s.source == "detected" and s.id not in used and abs(s.segment.b.x - s.segment.a.x) >= 0.5 * width
            and (s.segment.a.y + s.segment.b.y) / 2 > horizon]
    return max(rows) if rows else None


def _clear_span(y: float, start: int, blockers: list[np.ndarray], w: int) -> tuple[float, float] | None:
    """The widest run of columns around ``start`` (under the object's lowest point) where no
    other object of the layer reaches the line's row (3 px either side): a floor line must not
    run through a neighbour standing lower, nor through one the object overlaps in the photo.
    None when such a neighbour is right under the object: the floor is not what holds it."""
    row = int(round(y))
    busy = np.zeros(w, bool)
    for m in blockers:
        busy |= m[max(0, row - 3):max(0, min(m.shape[0], row + 3))].any(axis=0)
    lo = hi = min(max(start, 0), w - 1)
    if busy[lo]:
        return None
    while lo > 0 and not busy[lo - 1]:
        lo -= 1
    while hi < w and not busy[hi]:
        hi += 1
    gap = 4  # keep the line's rounded end clear of the neighbour's side
    return float(lo + gap if lo > 0 else lo), float(hi - gap if hi < w else hi)


TRUSTED_FILL = 0.25  # a mask filling less of its box than this is a failed segmentation: its base says nothing


def _trusted(mask: np.ndarray, box: tuple) -> bool:
    x0, y0, x1, y1 = box
    return float(mask.sum()) >= TRUSTED_FILL * max(1.0, float((x1 - x0) * (y1 - y0)))


def _local_floor(oid: str, sid: str, bottoms: dict[str, float], boxes: dict[str, tuple], members: list[str],
                 masks: dict[str, np.ndarray], w: int, lay: int) -> Surface | None:
    """A guessed floor under one object's base only: its base's width plus a margin either
    side, cut short of any other object of its layer at that row."""
    y = bottoms[oid] + 1.0
    b = int(bottoms[oid])
    base = np.flatnonzero(masks[oid][max(0, b - 5):b + 1].any(axis=0))  # the foot, not its last row
    x0, x1 = (float(base.min()), float(base.max() + 1)) if base.size else (float(boxes[oid][0]), float(boxes[oid][2]))
    span = _clear_span(y, int((x0 + x1) / 2), [masks[m] for m in members if m != oid], w)
    if span is None:
        return None
    margin = max(0.5 * (x1 - x0), 0.06 * w)
    lo, hi = max(span[0], x0 - margin), min(span[1], x1 + margin)
    return Surface(id=sid, kind=SupportKind.floor, label="floor plane (guessed under it)", segment=_seg(lo, y, hi, y),
                   source=SurfaceSource.guessed, layers=[lay], friction=0.7, elasticity=0.2)


def _floor_lines(on_floor: dict[str, str], bottoms: dict[str, float], boxes: dict[str, tuple], layer: dict[str, int],
                 masks: dict[str, np.ndarray], surface_rows: dict[int, float], shape: tuple[int, int],
                 tol: float) -> tuple[list[Surface], dict[str, str]]:
    """One guessed floor per layer, where that layer's depth meets the ground: at the base of
    the layer's lowest floor-standing object (the ground plane gave it its depth from that
    row). A layer with no such object (things on a back shelf) stands on the floor of the
    layer in front of it -- it is farther, so its floor is no lower in the picture -- or on
    the image bottom. A floor is never above anything of its layer (object bases, the
    shelves that hold them). A floor-standing object well above its layer's floor gets a
    local guess at its base, no wider than its base and a margin (never a full-width line
    in mid-air; a mask too sparse for its box gets none: it is airborne). ``surface_rows``:
    per layer, the lowest row of a surface that holds one of its objects."""
    h, w = shape
    out: list[Surface] = []
    holder: dict[str, str] = {}
    front: float | None = None
    for lay in sorted(set(layer.values())):  # nearest first
        members = [o for o in layer if layer[o] == lay and o in bottoms]
        standing = [o for o in on_floor if layer.get(o) == lay and _trusted(masks[o], boxes[o])]
        lowest = max([bottoms[o] + 1.0 for o in members] + [surface_rows.get(lay, 0.0) + tol])
        row = max(bottoms[o] for o in standing) + 1.0 if standing else (front if front is not None else float(h))
        row = min(max(row, lowest), float(h))
        front = row
        on = [o for o in on_floor if layer.get(o) == lay and row - (bottoms[o] + 1.0) <= tol]
        for o in standing:
            if o not in on:
                local = _local_floor(o, f"floor_L{lay}_{o}", bottoms, boxes, members, masks, w, lay)
                if local is not None:
                    out.append(local)
                    holder[o] = local.id
        if row >= h - 1 - tol:
            holder.update({o: "floor" for o in on})  # the image bottom: the guessed floor covers it
            continue
        sid = f"floor_L{lay}"
        guessed = not any(on_floor[o] == "detected" for o in on)
        out.append(Surface(id=sid, kind=SupportKind.floor, label="floor plane", segment=_seg(0, row, w, row),
                           source=SurfaceSource.guessed if guessed else SurfaceSource.detected, layers=[lay],
                           friction=0.7, elasticity=0.2))
        holder.update({o: sid for o in on})
    return out, holder


def finish_surfaces(used: list[Surface], held_by: dict[str, list[str]], on_floor: dict[str, str],
                    bottoms: dict[str, float], boxes: dict[str, tuple], layer: dict[str, int], depth: dict[str, float],
                    masks: dict[str, np.ndarray], shape: tuple[int, int], view: str,
                    walls: list[Surface]) -> list[Surface]:
    """The scene's surfaces: the frame, the used ones with the layers they hold, the floor."""
    from .surfaces import frame_surfaces, guessed_floor

    h, w = shape
    out = frame_surfaces(w, h, view)
    if view == "top":
        return out
    tol = max(3.0, 0.012 * h)
    for s in used:
        on = [oid for oid, hb in held_by.items() if s.id in hb]
        layers = sorted({layer[o] for o in on}) if on else list(s.layers)
        d = float(np.median([depth[o] for o in on])) if on else s.depth
        out.append(_at_bases(s, [bottoms[o] for o in on]).model_copy(update={"layers": layers, "depth": d}))
    rows: dict[int, float] = {}
    for s_ in used:
        for oid, hb in held_by.items():
            if s_.id in hb and oid in layer and s_.horizontal:
                rows[layer[oid]] = max(rows.get(layer[oid], 0.0), max(s_.segment.a.y, s_.segment.b.y))
    lines, holder = _floor_lines(on_floor, bottoms, boxes, layer, masks, rows, shape, tol)
    out += lines
    for oid in on_floor:
        held_by[oid] = [holder[oid]] if oid in holder else []  # not on its layer's floor: airborne
    out.append(guessed_floor(w, h))
    return out + walls


def _at_bases(s: Surface, bottoms: list[float]) -> Surface:
    """A level surface's row where the objects on it stand: at the highest base among them
    (+1 row), so none floats above it; the others start a few px into it and physics lifts
    them clear without a visible move. Things on a shelf stand behind its front edge, which
    is what the detector finds, a few px lower."""
    seg = s.segment
    if not bottoms or seg.a.y != seg.b.y or not s.horizontal:
        return s
    y = min(bottoms) + 1.0
    return s.model_copy(update={"segment": seg.model_copy(update={"a": seg.a.model_copy(update={"y": y}),
                                                                   "b": seg.b.model_copy(update={"y": y})})})


def wall_surfaces(depth: np.ndarray, exclude: np.ndarray, layers: list[Layer]) -> list[Surface]:
    """Walls at vertical depth jumps of a measured depth map."""
    from ..layering import layer_of

    out = []
    for i, (x, y0, y1, near, _far) in enumerate(depth_walls(depth, exclude)):
        # A wall stops whatever is at or behind its near face.
        bounded = sorted({l.index for l in layers if l.depth_max > near}) if layers else []
        out.append(Surface(id=f"wall_{i + 1}", kind=SupportKind.wall, segment=_seg(x, y0, x, y1, 2.0),
                           layers=bounded or ([layer_of(near, layers)] if layers else []), friction=0.5,
                           elasticity=0.3, source=SurfaceSource.detected, depth=max(near, 1e-6)))
    return out


def depth_walls(depth: np.ndarray, exclude: np.ndarray | None = None, jump: float = 0.2,
                min_run: float = 0.35, work_side: int = 256) -> list[tuple[float, float, float, float, float]]:
    """Vertical depth discontinuities: ``(x, y_top, y_bottom, near_depth, far_depth)`` each.

    A pixel is a jump when neighbouring columns differ by more than ``jump`` (relative);
    a column whose jumps run (gaps closed) over ``min_run`` of the image height is a wall.
    """
    import cv2

    h, w = depth.shape
    s = min(1.0, work_side / max(h, w))
    sw, sh = max(4, round(w * s)), max(4, round(h * s))
    d = cv2.resize(depth.astype(np.float32), (sw, sh), interpolation=cv2.INTER_NEAREST)
    a, b = d[:, :-1], d[:, 1:]
    rel = np.abs(a - b) / np.maximum(np.minimum(a, b), 1e-6)
    edge = (rel > jump).astype(np.uint8)
    if exclude is not None and exclude.any():
        ex = cv2.resize(exclude.astype(np.uint8), (sw, sh), interpolation=cv2.INTER_NEAREST)
        ex = cv2.dilate(ex, np.ones((5, 5), np.uint8))[:, :-1]
        edge[ex > 0] = 0
    # Close small vertical gaps, allow one column of wobble.
    edge = cv2.morphologyEx(edge, cv2.MORPH_CLOSE, np.ones((max(3, sh // 40), 1), np.uint8))
    edge = cv2.dilate(edge, np.ones((1, 3), np.uint8))
    walls = []
    used = np.zeros(edge.shape[1], bool)
    # Longest vertical run of jumps per column: run[y] = (run[y-1] + 1) * edge[y], row by row.
    run = np.zeros(edge.shape, np.int32)
    run[0] = edge[0]
    for y in range(1, sh):
        run[y] = (run[y - 1] + 1) * edge[y]
    best_len = run.max(axis=0)
    best_end = run.argmax(axis=0)
    runs = [(int(best_len[x]), (int(best_end[x] - best_len[x] + 1), int(best_end[x] + 1))) for x in range(edge.shape[1])]
    for x in np.argsort([-r[0] for r in runs]):
        length, (y0, y1) = runs[x]
        if length < min_run * sh or used[max(0, x - 3):x + 4].any():
            continue
        used[max(0, x - 3):x + 4] = True
        left = float(np.median(d[y0:y1, max(0, x - 2):x + 1]))
        right = float(np.median(d[y0:y1, x + 1:x + 4]))
        walls.append(((x + 1) / s, y0 / s, y1 / s, min(left, right), max(left, right)))
    return walls
