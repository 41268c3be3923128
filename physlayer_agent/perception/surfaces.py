"""Surfaces a scene stands on: user-given, planner-named, detected, and the guessed floor.

Sources in order of trust (a surface from a more trusted source wins where two describe the
same edge):

- **user**: ``--surface LABEL=x0,y0,x1,y1`` (a box: its top edge is the surface, its
  x-range the extent) or ``LABEL=mask.png`` (the mask's top outline), or ``surfaces`` in
  the MCP ``analyze_scene`` tool;
- **planner**: a list of :class:`SurfaceHint` with ``source="planner"``;
- **detected**: long near-horizontal image edges (opencv-contrib's fast line detector) that
  run well beyond an object standing on them -- a table or shelf top, with the extent the
  edge really has, so things roll off its end and fall; the floor/wall boundary (the long
  edge below which objects stand on the floor);
- **guessed**: the image bottom, only as a last resort.

Edges within :data:`LEVEL_DEG` of horizontal are made exactly level: a 1.4 px tilt over a
shelf is detector noise, and a ball on it would roll away by itself.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..schema.common import Segment, Vec2
from ..schema.scene import SupportKind, Surface, SurfaceSource

__all__ = ["LEVEL_DEG", "SurfaceHint", "parse_surface_hint", "hint_surface", "horizontal_lines", "level_segment",
           "frame_surfaces", "guessed_floor"]

LEVEL_DEG = 4.0  # edges flatter than this are made exactly level (perspective tilts a level shelf a few degrees)
MAX_SLOPE_DEG = 6.0  # steeper edges are not surfaces things stand on

_KIND_WORDS = {"floor": SupportKind.floor, "ground": SupportKind.floor, "table": SupportKind.table,
               "desk": SupportKind.table, "counter": SupportKind.table, "shelf": SupportKind.shelf,
               "wall": SupportKind.wall}


@dataclass(frozen=True)
class SurfaceHint:
    """A surface someone named: a label plus a box (x0, y0, x1, y1) or a mask (HxW bool / a file)."""

    label: str
    box: tuple[float, float, float, float] | None = None
    mask_file: str | None = None
    source: str = "user"

    def __post_init__(self) -> None:
        if not self.label or not self.label.strip():
            raise UserError("--surface: the label is empty; write LABEL=x0,y0,x1,y1 or LABEL=mask.png")
        if (self.box is None) == (self.mask_file is None):
            raise UserError(f"--surface {self.label!r}: give exactly one of a box or a mask file")
        if self.source not in ("user", "planner"):
            raise UserError(f"surface {self.label!r}: source {self.source!r}; allowed user, planner")
        if self.box is not None:
            x0, y0, x1, y1 = self.box
            if not all(math.isfinite(v) for v in self.box) or not (x1 > x0 and y1 >= y0):
                raise UserError(f"--surface {self.label!r}: box ({x0:g},{y0:g},{x1:g},{y1:g}) needs finite values, "
                                "x1 > x0 and y1 >= y0")

    @property
    def kind(self) -> SupportKind:
        words = re.findall(r"[a-z]+", self.label.lower())
        for w in reversed(words):
            if w in _KIND_WORDS:
                return _KIND_WORDS[w]
        if self.box is not None and (self.box[3] - self.box[1]) > 3 * (self.box[2] - self.box[0]):
            return SupportKind.wall
        return SupportKind.shelf


_NUM = r"[-+]?\d+(?:\.\d*)?"


def parse_surface_hint(text: str, source: str = "user") -> SurfaceHint:
    """``"shelf=0,200,300,210"`` (a box) or ``"table=table_mask.png"`` (a mask file).

    >>> parse_surface_hint("shelf=0,200,300,210").box
    (0.0, 200.0, 300.0, 210.0)
    >>> parse_surface_hint("table=masks/t.png").mask_file
    'masks/t.png'
    """
    t = text.strip()
    m = re.fullmatch(rf"(.+?)=\s*({_NUM})\s*,\s*({_NUM})\s*,\s*({_NUM})\s*,\s*({_NUM})", t)
    if m:
        x0, y0, x1, y1 = (float(m.group(i)) for i in range(2, 6))
        return SurfaceHint(label=m.group(1).strip(), box=(x0, y0, x1, y1), source=source)
    m = re.fullmatch(r"(.+?)=\s*(\S.*\.(?:png|jpg|jpeg|bmp|tif|tiff))", t, flags=re.IGNORECASE)
    if m:
        return SurfaceHint(label=m.group(1).strip(), mask_file=m.group(2).strip(), source=source)
    raise UserError(f"--surface {text!r}: expected LABEL=x0,y0,x1,y1 (a box) or LABEL=mask.png, in image pixels")


def _seg(x0: float, y0: float, x1: float, y1: float, r: float = 2.0) -> Segment:
    return Segment(a=Vec2(x=float(x0), y=float(y0)), b=Vec2(x=float(x1), y=float(y1)), radius=r)


def level_segment(x0: float, y0: float, x1: float, y1: float) -> tuple[float, float, float, float]:
    """Exactly level when within :data:`LEVEL_DEG` of horizontal (at the mean row)."""
    if abs(math.degrees(math.atan2(y1 - y0, max(abs(x1 - x0), 1e-9)))) <= LEVEL_DEG:
        y = (y0 + y1) / 2
        return x0, y, x1, y
    return x0, y0, x1, y1


def load_surface_mask(path: str | Path, shape: tuple[int, int]) -> np.ndarray:
    from ..errors import InputFileError
    from ..imageio import read_image

    p = Path(path)
    if not p.is_file():
        raise InputFileError(p, "surface mask not found")
    m = read_image(p, "gray", what="surface mask")
    if m.shape != shape:
        raise InputFileError(p, f"surface mask is {m.shape[1]}x{m.shape[0]}; the photo is {shape[1]}x{shape[0]}")
    if not (m > 127).any():
        raise InputFileError(p, "surface mask is empty (no pixel > 127)")
    return m > 127


def hint_surface(hint: SurfaceHint, sid: str, shape: tuple[int, int], mask: np.ndarray | None = None) -> Surface:
    """A Surface from a user/planner hint. A mask's surface is the top outline of its pixels,
    fitted by a line (level if nearly so); a box's is its top edge (a wall: its inner side)."""
    h, w = shape
    kind = hint.kind
    if hint.box is not None:
        x0, y0, x1, y1 = hint.box
        x0, x1 = max(0.0, x0), min(float(w), x1)
        if kind == SupportKind.wall:
            x = x1 if (x0 + x1) / 2 < w / 2 else x0  # the face towards the picture's middle
            seg = _seg(x, y0, x, y1)
        else:
            seg = _seg(x0, y0, x1, y0)
    else:
        m = mask if mask is not None else load_surface_mask(hint.mask_file or "", shape)
        cols = np.flatnonzero(m.any(axis=0))
        top = np.argmax(m[:, cols], axis=0).astype(np.float64)
        if kind == SupportKind.wall:
            rows = np.flatnonzero(m.any(axis=1))
            xs = cols.astype(np.float64)
            x = float(xs.max() + 1) if xs.mean() < w / 2 else float(xs.min())
            seg = _seg(x, float(rows.min()), x, float(rows.max() + 1))
        else:
            slope, icpt = np.polyfit(cols.astype(np.float64), top, 1) if len(cols) > 1 else (0.0, float(top[0]))
            xa, xb = float(cols.min()), float(cols.max() + 1)
            seg = _seg(*level_segment(xa, icpt + slope * xa, xb, icpt + slope * xb))
    return Surface(id=sid, kind=kind, label=hint.label[:200], segment=seg, source=SurfaceSource(hint.source),
                   mask=f"masks/surface_{sid}.png" if hint.mask_file else None, friction=0.5, elasticity=0.2)


def horizontal_lines(rgb: np.ndarray, max_side: int = 512) -> np.ndarray:
    """Near-horizontal straight edges (N x 4: x0, y0, x1, y1, left to right), collinear pieces
    merged, longest first. opencv-contrib's fast line detector on a working resolution."""
    import cv2

    h, w = rgb.shape[:2]
    s = min(1.0, max_side / max(h, w))
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    if s < 1:
        grey = cv2.resize(grey, (max(1, round(w * s)), max(1, round(h * s))), interpolation=cv2.INTER_AREA)
    fld = cv2.ximgproc.createFastLineDetector(length_threshold=max(8, int(0.03 * max(grey.shape))))
    found = fld.detect(grey)
    if found is None:
        return np.zeros((0, 4))
    seg = found.reshape(-1, 4).astype(np.float64) / s
    d = seg[:, 2:] - seg[:, :2]
    ang = np.degrees(np.arctan2(np.abs(d[:, 1]), np.abs(d[:, 0]) + 1e-9))
    seg = seg[ang < MAX_SLOPE_DEG]
    flip = seg[:, 0] > seg[:, 2]
    seg[flip] = seg[flip][:, [2, 3, 0, 1]]
    return _merge_collinear(seg, tol=max(2.0, 0.006 * h), gap=max(12.0, 0.04 * w))


def _merge_collinear(seg: np.ndarray, tol: float, gap: float) -> np.ndarray:
    """Join pieces of one edge: rows within ``tol`` at their meeting ends, gaps up to ``gap``."""
    out: list[list[float]] = []
    for x0, y0, x1, y1 in seg[np.argsort(seg[:, 0])]:
        for m in out:
            if x0 <= m[2] + gap and abs(y0 - m[3]) <= tol and x1 > m[2]:
                m[2], m[3] = x1, y1
                break
            if m[0] - gap <= x0 and x1 <= m[2] + gap and abs((y0 + y1) / 2 - (m[1] + m[3]) / 2) <= tol:
                break  # a piece inside an edge already found
        else:
            out.append([x0, y0, x1, y1])
    arr = np.array(out, np.float64).reshape(-1, 4)
    return arr[np.argsort(-(arr[:, 2] - arr[:, 0]))]


def frame_surfaces(w: int, h: int, view: str) -> list[Surface]:
    """The picture's border (physics closes the world with it only when a plan asks)."""
    out = [Surface(id="frame_left", kind=SupportKind.frame, segment=_seg(0, 0, 0, h, 1.0), source=SurfaceSource.frame,
                   friction=0.5),
           Surface(id="frame_right", kind=SupportKind.frame, segment=_seg(w, 0, w, h, 1.0), source=SurfaceSource.frame,
                   friction=0.5)]
    if view == "top":
        out += [Surface(id="frame_top", kind=SupportKind.frame, segment=_seg(0, 0, w, 0, 1.0),
                        source=SurfaceSource.frame, friction=0.5),
                Surface(id="frame_bottom", kind=SupportKind.frame, segment=_seg(0, h, w, h, 1.0),
                        source=SurfaceSource.frame, friction=0.5)]
    return out


def guessed_floor(w: int, h: int) -> Surface:
    """The image bottom as the floor: the last resort, marked ``guessed``."""
    return Surface(id="floor", kind=SupportKind.floor, label="image bottom", segment=_seg(-w, h, 2 * w, h),
                   source=SurfaceSource.guessed, friction=0.7, elasticity=0.2)
