"""The three tasks in physics terms: insert a body, remove bodies, control bodies over time.

* **insert**: the new body's shape comes from its sprite mask (a circle for a sphere, a box
  for a box, a traced polygon otherwise), centred on ``insert.position``. Its depth is
  ``insert.depth``, or the depth of what lies under the position (the first object mask
  below it in that column, else the ground plane ``Z = f h_cam / (v - v0)`` at the first
  ground support below, else the median object depth). At t0 it must not overlap anything
  in its layer: :func:`lift_clear` moves it straight up until it is clear (at most
  ``LIFT_MAX`` of its height); what overlap is left is reported by the checks.
* **remove**: the bodies are never added to the space, so whatever rested on them falls.
* **control**: :class:`Schedule` turns the plan's actions into what to do to each body in a
  sub-step: forces and torques while active (``duration_s = 0`` means one step), impulses and
  spins once at ``start_s``, velocities set at ``start_s`` and held for ``duration_s``. Depth
  components act on the depth state (``F_z / M``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from ..schema.plan import Action, AnimationPlan, InsertSpec
from ..schema.scene import Scene
from .shapes import Geometry, box_geometry, circle_geometry, shape_from_mask

__all__ = ["insert_geometry", "insert_depth", "lift_clear", "Schedule", "LIFT_MAX"]

LIFT_MAX = 2.0  # insert lifted at most this many of its own heights to clear an overlap


def insert_geometry(spec: InsertSpec, sprite) -> tuple[Geometry, tuple[float, float]]:
    """Collision geometry of the inserted sprite placed at ``spec.position``; also its top-left."""
    w, h = sprite.size
    x0 = spec.position.x - w / 2 + 0.5  # pixel centres: the sprite's pixel 0 spans [x0-0.5, x0+0.5]
    y0 = spec.position.y - h / 2 + 0.5
    if sprite.shape == "circle":
        return circle_geometry(spec.position.x, spec.position.y, w / 2), (x0, y0)
    if sprite.shape == "box":
        return box_geometry(x0 - 0.5, y0 - 0.5, x0 - 0.5 + w, y0 - 0.5 + h), (x0, y0)
    return shape_from_mask(sprite.mask, offset=(x0, y0), name=f"insert {spec.object_id!r} sprite"), (x0, y0)


def insert_depth(scene: Scene, masks, spec: InsertSpec, bottom: float) -> tuple[float, str | None]:
    """Depth for the inserted object and the id of the object under it (if any)."""
    x = int(round(min(max(spec.position.x, 0), scene.image.width - 1)))
    y_from = int(max(0, math.floor(bottom)))
    best: tuple[int, str] | None = None
    for obj in scene.objects:
        m = masks.get(obj.id)
        if m is None:
            continue
        col = np.nonzero(m[y_from:, x])[0]
        if col.size and (best is None or col[0] < best[0]):
            best = (int(col[0]), obj.id)
    under = best[1] if best else None
    if spec.depth is not None:
        return float(spec.depth), under
    if best is not None:
        return scene.object(best[1]).depth, under
    v0 = scene.camera.horizon_row
    rows = []
    for s in scene.surfaces:
        if s.kind not in ("ground", "floor"):
            continue
        a, b = s.segment.a, s.segment.b
        if min(a.x, b.x) <= spec.position.x <= max(a.x, b.x) and a.x != b.x:
            v = a.y + (b.y - a.y) * (spec.position.x - a.x) / (b.x - a.x)
            if v >= bottom - 1 and v > v0:
                rows.append(v)
    if rows and scene.depth_units == "m":
        return scene.camera.focal_px * scene.camera.height_m / (min(rows) - v0), None
    if scene.objects:
        return float(np.median([o.depth for o in scene.objects])), None
    raise UserError(f"insert.depth: nothing in the scene under {spec.object_id!r} at x={spec.position.x:g} to take "
                    "a depth from; give insert.depth (> 0, scene depth units)")


def lift_clear(overlap, height: float) -> float:
    """Smallest upward shift (px, >= 0) for which ``overlap(dy)`` reports no overlap.

    ``overlap(dy)`` returns the penetration depth (px) of the body shifted by ``-dy``. Steps of
    a quarter pixel up to ``LIFT_MAX * height``; returns the best shift found.
    """
    if overlap(0.0) <= 0.0:
        return 0.0
    step = max(0.25, height / 64)
    best, best_pen = 0.0, overlap(0.0)
    dy = step
    while dy <= LIFT_MAX * height + 1e-9:
        pen = overlap(dy)
        if pen <= 0.0:
            # refine down to a quarter pixel
            lo, hi = dy - step, dy
            while hi - lo > 0.25:
                mid = (lo + hi) / 2
                if overlap(mid) <= 0.0:
                    hi = mid
                else:
                    lo = mid
            return hi
        if pen < best_pen:
            best, best_pen = dy, pen
        dy += step
    return best


@dataclass
class _Act:
    action: Action
    start: float
    end: float
    done: bool = False


class Schedule:
    """The control actions, ready to apply per sub-step (times in seconds)."""

    def __init__(self, plan: AnimationPlan, dt: float):
        acts = plan.control.actions if plan.control else []
        self.items = []
        for a in acts:
            dur = a.duration_s if a.duration_s > 0 else (dt if a.kind in ("force", "torque") else 0.0)
            self.items.append(_Act(a, a.start_s, a.start_s + dur))
        self.last_input_s = max((it.end if it.end > it.start else it.start for it in self.items), default=-1.0)

    def active(self, t: float, h: float):
        """(action, once) pairs to apply in the sub-step starting at ``t`` of length ``h``."""
        eps = 1e-9
        out = []
        for it in self.items:
            a = it.action
            if a.kind == "impulse":
                if not it.done and t + h > it.start + eps:
                    it.done = True
                    out.append((a, True))
            elif a.kind in ("velocity", "spin"):  # set at start_s, and held for duration_s
                if not it.done and t + h > it.start + eps:
                    it.done = True
                    out.append((a, True))
                elif it.done and t < it.end - eps:
                    out.append((a, False))
            elif it.start - eps <= t < it.end - eps:
                out.append((a, False))
        return out

    def pending(self, t: float) -> bool:
        """Whether any action may still act at or after time ``t``."""
        for it in self.items:
            if it.action.kind == "impulse":
                if not it.done:
                    return True
            elif t < it.end or not it.done and it.action.kind in ("velocity", "spin"):
                return True
        return False

    def force_at_start(self, object_id: str) -> tuple[float, float, float]:
        """Sum of forces (N) acting on an object at t=0 (for the initial half-kick)."""
        fx = fy = fz = 0.0
        for it in self.items:
            a = it.action
            if a.kind == "force" and a.object_id == object_id and it.start <= 1e-9 < it.end:
                fx, fy, fz = fx + a.vector.x, fy + a.vector.y, fz + a.vector.z
        return fx, fy, fz
