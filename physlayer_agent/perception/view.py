"""Side or top view, when the user did not say: try the side view, and look down on the
table only when the side view cannot stand.

Most photos are side views, and gravity down the picture is the safe default (a wrong top
view lets everything float). But a photo that looks down on a table shows a cup lying
*inside* its saucer's outline, with the saucer showing below the cup's base and on both
sides of it. Read as a side view, that cup has nothing under its base and drops through
the saucer when the scene is simulated at rest (the t=0 settle). The two together -- a
supported object that falls far at t=0 and lies inside another object's outline -- are
the evidence for a top view. An airborne object (nothing under it in the support graph)
is meant to fall and is no evidence; neither is one object merely in front of another
(it stays put at t=0: the motorcycle in front of the shelf).
"""

from __future__ import annotations

import numpy as np

from ..schema.scene import Scene

__all__ = ["lies_inside", "top_view_reason"]

FAR = 0.25  # fell at t=0 by at least this share of its own height
INSIDE = 0.5  # share of the thing's mask inside the other's outline (its convex hull)
BELOW = 0.15  # the other shows below the thing's base by this share of the thing's height


def _hull(mask: np.ndarray) -> np.ndarray:
    import cv2

    pts = cv2.findNonZero(mask.astype(np.uint8))
    out = np.zeros(mask.shape, np.uint8)
    if pts is not None:
        cv2.fillConvexPoly(out, cv2.convexHull(pts), 1)
    return out.astype(bool)


def lies_inside(thing: np.ndarray, other: np.ndarray) -> bool:
    """Whether ``thing`` lies inside ``other``'s outline the way a cup lies on a saucer seen
    from above: mostly inside its convex hull, with the hull below its base and on both sides."""
    ys, xs = np.nonzero(thing)
    if len(xs) == 0 or not other.any():
        return False
    hull = _hull(other)
    hy, hx = np.nonzero(hull)
    height = int(ys.max() - ys.min()) + 1
    inside = float(hull[ys, xs].mean())
    below = int(hy.max()) - int(ys.max())
    return inside >= INSIDE and below >= BELOW * height and hx.min() < xs.min() and hx.max() > xs.max()


def top_view_reason(scene: Scene, moved_px: dict[str, float], masks: dict[str, np.ndarray]) -> str | None:
    """Why ``scene``, read as a side view, is a photo seen from above; None when it stands."""
    for o in scene.objects:
        height = o.box.y1 - o.box.y0
        fell = moved_px.get(o.id, 0.0)
        if not o.held_by or fell < FAR * height:
            continue
        for other in scene.objects:
            if other.id != o.id and lies_inside(masks[o.id], masks[other.id]):
                return (f"{o.label or o.id!r} lies inside {other.label or other.id!r}'s outline and, seen from the "
                        f"side, would drop {fell:.0f} px through it at t=0")
    return None
