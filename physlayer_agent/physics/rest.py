"""Where a round thing can rest on a photographed upper surface (an object's top profile).

Seen from the side, a ball of radius ``r`` lowered at column ``x`` onto an upper surface
``P`` (rows, y down) stops with its centre at its *seat*
``C(x) = min over its footprint of P(x') - sqrt(r^2 - (x' - x)^2)``. Where it stays:

* ``flat`` -- moving it by its radius either way lowers its seat by no more than its rolling
  resistance holds (``tan(theta) = c``, the ball's and the support's coefficients) plus one
  pixel, what a mask resolves: it rests;
* ``slope`` -- one way lowers it: it rolls down (the slope is ``atan(drop / r)``);
* ``peak`` -- both ways lower it: it is balanced on a peak (a rounded nose, a ball's top),
  an equilibrium only a perfectly symmetric simulation keeps;
* ``wedged`` -- it touches nothing right under its centre, held only by two steep faces (a
  notch in the outline between a tank and a booster, the gap between two balls). The
  outline is a slice of things that are round in depth as well: in 3-D the ball rolls out
  around them, so that is no rest either.

A landing spot should be better than a rest: :func:`flat_under` asks the surface to be flat
across the footprint and a little beyond (what a planner drops onto: a drop a little off
still rests), where a ball near a box's edge still rests (what the checks accept).

>>> flat = Surface.from_profile([20.0] * 10, 0.0, 40.0)   # a flat top at row 20
>>> judge(flat, 20.0, 3.0, 0.01).kind, flat_under(flat, 20.0, 3.0, 0.01)
('flat', True)
>>> peak = Surface.from_profile([20.0 + abs(i - 20) for i in range(41)], 0.0, 41.0)  # 45 deg sides
>>> judge(peak, 20.5, 3.0, 0.01).kind, judge(peak, 23.5, 3.0, 0.01).kind
('peak', 'slope')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Surface", "Rest", "judge", "flat_under", "relief", "flat_tolerance", "landing_reach", "nearest_flat",
           "roll", "allowed_deg", "FLAT", "SLOPE", "PEAK", "WEDGED", "RESOLUTION_PX"]

FLAT, SLOPE, PEAK, WEDGED = "flat", "slope", "peak", "wedged"
RESOLUTION_PX = 1.0  # a mask's top row is good to a pixel
MIN_STEP_PX = 3.0  # smallest displacement the seat is compared over (pixels resolve no finer slope)


@dataclass(frozen=True)
class Surface:
    """An upper surface sampled once a pixel: ``rows[i]`` is the top row at x = ``x0 + i``
    (NaN where there is nothing)."""

    x0: int
    rows: np.ndarray

    @staticmethod
    def from_profile(profile: list[float], bx0: float, bx1: float, dx: float = 0.0, dy: float = 0.0) -> Surface:
        """A scene object's ``top_profile`` (n bands across its box, -1 = empty) moved by
        (dx, dy): each pixel column takes the row of the band it lies in."""
        n = len(profile)
        x0, x1 = int(math.floor(bx0 + dx)), int(math.ceil(bx1 + dx))
        xs = np.arange(x0, max(x0 + 1, x1)) + 0.5 - dx
        band = np.clip(((xs - bx0) / max(bx1 - bx0, 1e-9) * n).astype(int), 0, max(n - 1, 0))
        vals = np.asarray(profile, float)[band] if n else np.full(len(xs), -1.0)
        rows = np.where((vals >= 0) & (xs >= bx0) & (xs <= bx1), vals + dy, np.nan)
        return Surface(x0, rows)

    def under(self, others: list[Surface]) -> Surface:
        """This surface with ``others`` laid over it: per column the highest (smallest) row."""
        parts = [self, *others]
        x0 = min(p.x0 for p in parts)
        x1 = max(p.x0 + len(p.rows) for p in parts)
        rows = np.full(x1 - x0, np.nan)
        for p in parts:
            seg = rows[p.x0 - x0:p.x0 - x0 + len(p.rows)]
            with np.errstate(invalid="ignore"):
                rows[p.x0 - x0:p.x0 - x0 + len(p.rows)] = np.fmin(seg, p.rows)
        return Surface(x0, rows)

    def row_at(self, x: float) -> float:
        i = int(math.floor(x)) - self.x0
        return float(self.rows[i]) if 0 <= i < len(self.rows) else math.nan

    def seat(self, x: float, r: float) -> float:
        """Centre row of a ball of radius ``r`` lowered at ``x`` (NaN: nothing under it)."""
        lo, hi = int(math.floor(x - r)) - self.x0, int(math.ceil(x + r)) - self.x0
        lo, hi = max(lo, 0), min(hi, len(self.rows) - 1)
        if hi < lo:
            return math.nan
        cols = np.arange(lo, hi + 1)
        d = (cols + self.x0 + 0.5) - x
        inside = np.abs(d) < r
        rows = self.rows[cols][inside]
        if not rows.size or np.isnan(rows).all():
            return math.nan
        return float(np.nanmin(rows - np.sqrt(r * r - d[inside] ** 2)))


@dataclass(frozen=True)
class Rest:
    """How a ball sits at ``x``: its ``kind``, the slope under it and the steepest one it
    holds on (degrees), and its seat (centre row)."""

    kind: str
    x: float
    seat: float
    slope_deg: float
    allowed_deg: float

    @property
    def ok(self) -> bool:
        return self.kind == FLAT


def _step(r: float) -> float:
    return max(r, MIN_STEP_PX)


def allowed_deg(r: float, rolling: float) -> float:
    """The steepest slope a ball of radius ``r`` is seen to rest on: what its rolling
    resistance holds, or what a pixel resolves over its radius, whichever is more."""
    d = _step(r)
    return math.degrees(math.atan(rolling + RESOLUTION_PX / d))


def judge(s: Surface, x: float, r: float, rolling: float) -> Rest:
    """How a ball of radius ``r`` (rolling-resistance coefficient ``rolling``, its own and
    its support's) sits when lowered at ``x`` onto ``s``."""
    c0 = s.seat(x, r)
    limit = allowed_deg(r, rolling)
    if math.isnan(c0):
        return Rest(SLOPE, x, c0, 90.0, limit)
    d = _step(r)
    hold = rolling * d + RESOLUTION_PX
    # how much lower its seat is a radius to either side (off the end: it falls)
    lower = [math.inf if math.isnan(c) else c - c0 for c in (s.seat(x - d, r), s.seat(x + d, r))]
    worst = max(lower)
    if min(lower) > 0.25 * RESOLUTION_PX and sum(lower) > hold:
        return Rest(PEAK, x, c0, _deg(worst, d), limit)
    if worst > hold:
        return Rest(SLOPE, x, c0, _deg(worst, d), limit)
    if _balanced(s, x, r, hold):
        return Rest(PEAK, x, c0, _deg(max(max(lower), 0.0), d), limit)
    gap = s.row_at(x) - (c0 + r)  # nothing right under its centre: held by two faces
    if not math.isnan(gap) and gap > max(RESOLUTION_PX, 0.2 * r):
        return Rest(WEDGED, x, c0, math.degrees(math.acos(min(1.0, r / (r + gap)))), limit)
    return Rest(FLAT, x, c0, _deg(max(worst, 0.0), d), limit)


def _balanced(s: Surface, x: float, r: float, hold: float) -> bool:
    """Whether what carries the ball is narrower than it and falls away on both sides
    within its footprint (a booster's nose, a post): balanced, not resting."""
    lo, hi = int(math.floor(x - r)) - s.x0, int(math.ceil(x + r)) - s.x0
    if lo < 0 or hi > len(s.rows) or hi - lo < 3:
        return False
    rows = s.rows[lo:hi]
    top = np.nanmin(rows) if not np.isnan(rows).all() else math.nan
    if math.isnan(top):
        return False
    ends = [math.inf if math.isnan(v) else v - top for v in (rows[0], rows[-1])]
    carried = np.flatnonzero(rows <= top + RESOLUTION_PX)
    return min(ends) > hold and carried[-1] - carried[0] + 1 < 2 * r - 1


def landing_reach(r: float) -> float:
    """Half the width a landing spot must be flat across: the footprint and a radius more
    (6 px at most), so that a drop a little off, or a bounce, still rests there, and the top
    is seen to be flat (a plateau just the ball's width on a rocket's nose is no landing)."""
    return _step(r) + min(r, 6.0)


def relief(s: Surface, x: float, reach: float) -> float:
    """How far the surface within ``reach`` of ``x`` rises and falls (px; inf where it has
    an end there)."""
    lo, hi = int(math.floor(x - reach)) - s.x0, int(math.ceil(x + reach)) - s.x0
    if lo < 0 or hi > len(s.rows):
        return math.inf
    rows = s.rows[lo:hi]
    if not rows.size or np.isnan(rows).any():
        return math.inf
    return float(rows.max() - rows.min())


def flat_tolerance(reach: float, rolling: float) -> float:
    """The relief (px) a span of half-width ``reach`` may have and still be flat: a pixel,
    and the rise its rolling resistance holds across it."""
    return RESOLUTION_PX + rolling * 2 * reach


def flat_under(s: Surface, x: float, r: float, rolling: float) -> bool:
    """Whether the surface is flat around the ball at ``x`` (across :func:`landing_reach`,
    within its rolling resistance and a pixel) and it rests there: a landing spot."""
    reach = landing_reach(r)
    return relief(s, x, reach) <= flat_tolerance(reach, rolling) and judge(s, x, r, rolling).ok


def _deg(drop: float, d: float) -> float:
    return 90.0 if math.isinf(drop) else round(math.degrees(math.atan(drop / d)), 1)


def nearest_flat(s: Surface, x: float, r: float, rolling: float, lo: float, hi: float,
                 top_row: float = 0.0) -> float | None:
    """The nearest column to ``x`` within [lo, hi] that is flat under the ball, with the ball
    below ``top_row`` there (inside the picture: not on a top the frame cuts); None: none."""
    cols = [c + 0.5 for c in range(int(math.floor(lo)), int(math.ceil(hi)))]
    for c in sorted(cols, key=lambda c: abs(c - x)):
        if flat_under(s, c, r, rolling) and s.seat(c, r) - r >= top_row:
            return c
    return None


def roll(s: Surface, x: float, r: float, rolling: float, lo: float, hi: float) -> tuple[str, float]:
    """Where a ball lowered at ``x`` ends, following its seat downhill a pixel at a time:
    (kind, x) with kind flat or wedged (it stops there), peak (dropped right on a symmetric
    one), or ``off`` (it leaves [lo, hi]: it rolls off the thing)."""
    for _ in range(int(hi - lo) + 2):
        if not lo <= x <= hi:
            return "off", x
        rest = judge(s, x, r, rolling)
        if rest.kind in (FLAT, WEDGED):
            return rest.kind, x
        left, right = (math.inf if math.isnan(c) else c for c in (s.seat(x - 1, r), s.seat(x + 1, r)))
        if left == right:
            return rest.kind, x  # balanced: only a symmetric simulation keeps it there
        x += -1.0 if left > right else 1.0
    return "off", x
