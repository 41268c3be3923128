"""PhysGen's simulation semantics: what its ``simulation/animate.py`` does to each object at t=0.

Read from PhysGen's ``AnimateUni`` (and checked against it run unmodified, see
``tools/physgen_reference.py``):

- **polygon**: ``pymunk.Poly(Body(), outline)`` with ``density``: the largest outline of the
  mask through its boundary pixels' centres (imantics), which pymunk makes convex; the body
  sits at the image origin, so its *local origin is the image's top-left corner*;
- **circle**: ``cv2.minEnclosingCircle`` of the mask's largest contour -- the enclosing
  radius, not the equal-area one -- with the given ``mass``, on a body at the circle's centre;
- **init_velocity** sets the body's velocity; then **init_acc** is applied once as
  ``body.apply_impulse_at_local_point((ax * m, ay * m), (0, 0))``: a velocity change of
  exactly ``a``, and, at the local origin, a spin ``omega0 = m (r x a) / I`` with ``r`` the
  offset from the centre of mass to that origin (``-cog`` in body coordinates at t=0) and
  ``I`` the moment about the centre of mass. A circle's origin is its centre: no spin.
- one pymunk step of 1/60 s per state; edges of radius 0 added after the objects; shapes that
  overlap at t=0 are left to pymunk.

>>> import numpy as np
>>> m = np.zeros((40, 60), bool); m[10:30, 20:50] = True   # a block, origin far from its centre
>>> b = polygon_body(m, density=1.0)
>>> round(b.mass_g), (b.cog[0], b.cog[1])
(551, (34.5, 19.5))
>>> v, w = push(b, (0.0, 0.0), (-100.0, 0.0))
>>> v, round(w, 3)   # omega0 = m (r x a) / I, r = -cog
((-100.0, 0.0), -19.468)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["StartBody", "polygon_body", "circle_body", "push"]


@dataclass(frozen=True)
class StartBody:
    """An object as PhysGen builds it, in PhysGen's units (px, g, s), at t=0."""

    primitive: str  # circle | polygon
    mass_g: float
    cog: tuple[float, float]  # centre of mass in body-local = image px
    moment: float  # g px^2 about the centre of mass
    radius: float | None = None  # circles: the enclosing radius, px
    hull_area: float = 0.0  # polygons: px^2 of the convex hull (what the density integrates)


def polygon_body(mask: np.ndarray, density: float) -> StartBody:
    """PhysGen's polygon: the convex hull of the mask's largest outline, body at the image origin."""
    import pymunk

    from ..physics.shapes import largest_outline

    space, body = pymunk.Space(), pymunk.Body()
    shape = pymunk.Poly(body, largest_outline(mask))
    shape.density = density
    space.add(body, shape)  # pymunk accumulates the body's mass from its shapes in a space
    cog = body.center_of_gravity
    return StartBody(
        "polygon", float(body.mass), (float(cog.x), float(cog.y)), float(body.moment), hull_area=float(shape.area)
    )


def circle_body(mask: np.ndarray, mass: float) -> StartBody:
    """PhysGen's circle: the minimum enclosing circle of the mask's largest contour."""
    import pymunk

    from ..physics.shapes import primitive_geometry

    geo = primitive_geometry(mask, "circle")
    cx, cy, r = geo.circle  # type: ignore[misc]
    return StartBody("circle", float(mass), (cx, cy), float(pymunk.moment_for_circle(mass, 0, r)), radius=r)


def push(body: StartBody, velocity: tuple[float, float], acc: tuple[float, float]) -> tuple[tuple[float, float], float]:
    """Velocity (px/s) and spin (rad/s, positive clockwise on screen) after PhysGen's
    ``init_velocity`` and its ``init_acc`` impulse ``a * m`` at the body's local origin."""
    ax, ay = acc
    v = (velocity[0] + ax, velocity[1] + ay)
    if body.primitive == "circle" or (ax, ay) == (0.0, 0.0):
        return v, 0.0
    rx, ry = -body.cog[0], -body.cog[1]  # from the centre of mass to the local origin (0, 0)
    return v, body.mass_g * (rx * ay - ry * ax) / body.moment
