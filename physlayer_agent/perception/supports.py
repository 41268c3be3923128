"""Static support geometry for physics: ground lines, table/shelf edges, walls, the frame.

Side view: every object rests on something at its contact row (its lowest mask row). A
long, nearly horizontal image edge right at that row that runs well beyond the object is a
table top or shelf edge (a ``table`` support spanning that edge); otherwise the object
stands on the floor, and each layer gets a ``ground`` line at the lowest contact row of its
floor-standing objects. The image borders are ``frame`` walls (left, right) and a frame
floor, so nothing leaves the picture sideways by accident. Top view: only the frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..schema.common import Segment, Vec2
from ..schema.scene import Support, SupportKind

__all__ = ["ObjectFootprint", "estimate_supports", "horizontal_edges", "depth_walls"]


@dataclass
class ObjectFootprint:
    id: str
    x0: float
    x1: float
    contact_row: float
    layer: int


def horizontal_edges(rgb: np.ndarray, segments: np.ndarray | None = None, max_slope_deg: float = 4.0) -> np.ndarray:
    """Nearly horizontal line segments (N x 4: x0, y0, x1, y1 in image px), long ones first."""
    from .lines import line_segments

    seg = (line_segments(rgb) if segments is None else segments).copy()
    if len(seg) == 0:
        return np.zeros((0, 4))
    d = seg[:, 2:] - seg[:, :2]
    ang = np.degrees(np.arctan2(np.abs(d[:, 1]), np.abs(d[:, 0]) + 1e-9))
    seg = seg[ang < max_slope_deg]
    # Left-to-right endpoints.
    flip = seg[:, 0] > seg[:, 2]
    seg[flip] = seg[flip][:, [2, 3, 0, 1]]
    length = seg[:, 2] - seg[:, 0]
    return seg[np.argsort(-length)]


def _seg(x0, y0, x1, y1, r=1.0) -> Segment:
    return Segment(a=Vec2(x=float(x0), y=float(y0)), b=Vec2(x=float(x1), y=float(y1)), radius=r)


def estimate_supports(rgb: np.ndarray, footprints: list[ObjectFootprint], view: str = "side",
                      segments: np.ndarray | None = None, depth: np.ndarray | None = None,
                      exclude: np.ndarray | None = None, layers=None) -> list[Support]:
    """Frame walls always; side view: a table edge or a per-layer ground line per object,
    and walls at depth discontinuities of a measured ``depth`` (objects' ``exclude`` mask).

    ``segments``: precomputed :func:`~.lines.line_segments` of ``rgb`` (detected if None).
    ``layers``: the scene's layers, to say which layers a wall bounds.
    """
    h, w = rgb.shape[:2]
    out: list[Support] = [
        Support(id="frame_left", kind=SupportKind.frame, segment=_seg(0, 0, 0, h), source="frame", friction=0.5),
        Support(id="frame_right", kind=SupportKind.frame, segment=_seg(w, 0, w, h), source="frame", friction=0.5),
    ]
    if view == "top":
        out += [
            Support(id="frame_top", kind=SupportKind.frame, segment=_seg(0, 0, w, 0), source="frame", friction=0.5),
            Support(id="frame_bottom", kind=SupportKind.frame, segment=_seg(0, h, w, h), source="frame", friction=0.5),
        ]
        return out
    out.append(Support(id="frame_floor", kind=SupportKind.frame, segment=_seg(0, h, w, h), source="frame"))
    edges = horizontal_edges(rgb, segments) if footprints else np.zeros((0, 4))
    tol = max(4.0, 0.02 * h)
    tables: list[dict] = []
    ground: dict[int, list[ObjectFootprint]] = {}
    for fp in footprints:
        width = max(1.0, fp.x1 - fp.x0)
        cx = (fp.x0 + fp.x1) / 2
        found = None
        for x0, y0, x1, y1 in edges:
            if x1 - x0 < 1.3 * width or not (x0 <= cx <= x1):
                continue
            y_at = y0 + (y1 - y0) * (cx - x0) / max(x1 - x0, 1e-9)
            # The edge must be at the contact row and not the image bottom (that is the frame).
            if abs(y_at - fp.contact_row) <= tol and y_at < h - tol:
                found = (x0, y0, x1, y1)
                break
        if found is None:
            ground.setdefault(fp.layer, []).append(fp)
            continue
        for t in tables:  # objects on the same edge share one table support
            if abs(t["seg"][1] - found[1]) < tol and abs(t["seg"][0] - found[0]) < tol:
                t["layers"].add(fp.layer)
                break
        else:
            tables.append({"seg": found, "layers": {fp.layer}})
    for i, t in enumerate(tables):
        x0, y0, x1, y1 = t["seg"]
        out.append(Support(id=f"table_{i + 1}" if len(tables) > 1 else "table", kind=SupportKind.table,
                           segment=_seg(x0, y0, x1, y1, 2.0), layers=sorted(t["layers"]), friction=0.5, elasticity=0.2))
    if depth is not None:
        from ..layering import layer_of

        for i, (x, y0, y1, near, _far) in enumerate(depth_walls(depth, exclude)):
            # A wall stops whatever is at or behind its near face.
            bounded = sorted({l.index for l in layers if l.depth_max > near}) if layers else []
            out.append(Support(id=f"wall_{i + 1}", kind=SupportKind.wall, segment=_seg(x, y0, x, y1, 2.0),
                               layers=bounded or ([layer_of(near, layers)] if layers else []), friction=0.5,
                               elasticity=0.3))
    for layer in sorted(ground):
        y = max(fp.contact_row for fp in ground[layer]) + 1.0
        y = min(y, float(h))
        out.append(Support(id=f"ground_{layer}", kind=SupportKind.ground, segment=_seg(0, y, w, y, 2.0), layers=[layer],
                           friction=0.7, elasticity=0.2))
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
