"""Top-view friction: what lies on the table (or on another object) is slowed by it.

Seen from above, gravity points into the picture, so pymunk's contacts give no friction with
what a body lies on. Each dynamic body gets the classic top-down pair of constraints to it
(pymunk's tank example): a ``PivotJoint`` and a ``GearJoint`` with ``max_bias = 0`` -- they
only cancel relative velocity, never pull positions back -- whose ``max_force`` is the
Coulomb limit: ``mu N`` for sliding and ``mu N r`` for turning (``r`` the mean distance of the
footprint from the centre of gravity: a uniform pressure's torque). A body at rest stays put
(static friction); a sliding one decelerates at ``mu g`` and stops after ``v^2 / (2 mu g)``; a
spinning disc of radius R decelerates at ``(4/3) mu g / R``.

What a body lies on is the support graph's (``held_by``): the objects under it, else the
table. It stays on an object while its centre is over that object's outline (or no farther
outside it than at t0); once it slides off, it lies on the table. ``N`` is its weight plus
what lies on it (shared equally among several supports), so a saucer with a cup and a spoon
on it holds them and is held by the table with their weight. ``mu`` follows pymunk's rule,
the product of the two coefficients; the table is wood unless the scene names its surface
(:func:`table_friction`). Round things that roll (a ball, by its name) meet rolling
resistance instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .. import materials

if TYPE_CHECKING:
    from .shapes import Geometry
    from .world import SimBody, World

__all__ = ["Planar", "table_friction", "contact_friction", "mean_radius", "applies", "TABLE_KINDS"]

TABLE_KINDS = ("table", "floor")
OFF_MARGIN_PX = 2.0  # a body is off an object once its centre is this much farther out than at t0


def applies(world: World) -> bool:
    """Friction with the table acts in a top view without gravity in the picture, except
    under PhysGen's semantics (PhysGen's top views have none)."""
    return str(world.setup.scene.view) == "top" and world.setup.gravity_px_s2 == 0 and not world.physgen


def table_friction(scene) -> float:
    """The friction coefficient of the table a top view shows: its surface's when the scene
    names one, else wood's."""
    for s in getattr(scene, "surfaces", []):
        if str(s.kind) in TABLE_KINDS:
            return float(s.friction)
    return materials.material(materials.TABLE_TOP_MATERIAL).friction


def contact_friction(mu_body: float, mu_under: float, label: str = "") -> float:
    """Friction of a body lying on something: pymunk's product of the two coefficients, or
    rolling resistance for a thing that rolls."""
    if materials.rolls(label):
        return materials.ROLL_RESISTANCE
    return mu_body * mu_under


def mean_radius(geo: Geometry, about: tuple[float, float], step: float = 2.0) -> float:
    """Mean distance (px) of the footprint from ``about``: the lever arm of friction under a
    uniform pressure (2R/3 for a disc of radius R)."""
    import numpy as np

    if geo.kind == "circle" and geo.circle is not None:
        cx, cy, r = geo.circle
        d = math.hypot(cx - about[0], cy - about[1])
        return math.sqrt(d * d + 4 * r * r / 9) if d else 2 * r / 3
    pts = [p for poly in geo.polygons for p in poly]
    if not pts:
        return 0.0
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    step = max(step, max(max(xs) - min(xs), max(ys) - min(ys)) / 64)
    gx, gy = np.meshgrid(np.arange(min(xs) + step / 2, max(xs), step), np.arange(min(ys) + step / 2, max(ys), step))
    inside = np.zeros(gx.shape, bool)
    for poly in geo.polygons:
        inside |= _in_convex(poly, gx, gy)
    if not inside.any():
        return math.sqrt(max(geo.area, 1.0) / math.pi) * 2 / 3
    return float(np.hypot(gx[inside] - about[0], gy[inside] - about[1]).mean())


def _in_convex(poly, gx, gy):
    """Grid points inside a convex polygon (either winding)."""
    import numpy as np

    n = len(poly)
    pos = np.ones(gx.shape, bool)
    neg = np.ones(gx.shape, bool)
    for i in range(n):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % n]
        cross = (x1 - x0) * (gy - y0) - (y1 - y0) * (gx - x0)
        pos &= cross >= 0
        neg &= cross <= 0
    return pos | neg


@dataclass
class _Link:
    under: str | None  # an object id, or None: the table
    pivot: Any
    gear: Any
    d0: float = 0.0  # how far outside the support's outline the centre was at t0 (px)


class Planar:
    """The friction links of every dynamic body of a top view, kept up to date each step."""

    def __init__(self, world: World):
        self.world = world
        self.g = world.setup.plan.simulation.gravity_m_s2 * world.ppm  # px/s^2 into the picture
        self.mu_table = table_friction(world.setup.scene)
        self.links: dict[str, list[_Link]] = {}
        self.arm: dict[str, float] = {}
        self.labels = {o.id: o.label for o in world.setup.scene.objects}
        ins = world.setup.plan.insert
        if ins is not None:
            self.labels[ins.object_id] = ins.label
        for sb in world.bodies.values():
            if self._free(sb):
                self.attach(sb)
        self.update_forces()

    def _free(self, sb: SimBody) -> bool:
        return sb.alive and not sb.spec.static and sb.spec.id not in self.world.held

    def _cog(self, sb: SimBody) -> tuple[float, float]:
        return self.world.com(sb)

    def attach(self, sb: SimBody) -> None:
        """Link a body to what it lies on (a body the settle held is linked once let go)."""
        oid = sb.spec.id
        if oid in self.links or not self._free(sb):
            return
        self.arm[oid] = mean_radius(sb.geometry, sb.origin)
        unders = [h for h in sb.spec.held_by if h in self.world.bodies and self.world.bodies[h].alive]
        links = [lk for lk in (self._on_object(sb, u) for u in unders) if lk is not None]
        self.links[oid] = links or [self._link(sb, None)]

    def _on_object(self, sb: SimBody, under: str) -> _Link | None:
        """The link to an object the support graph puts under ``sb`` (None when its centre
        lies far off that object's outline: held by it in the photo, but not lying on it)."""
        d0 = max(0.0, self._outside(self.world.bodies[under], self._cog(sb)))
        if d0 > 2 * max(OFF_MARGIN_PX, 0.5 * math.sqrt(max(sb.geometry.area, 1.0) / math.pi)):
            return None
        return self._link(sb, under, d0)

    def _link(self, sb: SimBody, under: str | None, d0: float = 0.0) -> _Link:
        import pymunk

        w = self.world
        other = w.space.static_body if under is None else w.bodies[under].body
        cog = sb.body.center_of_gravity
        p = sb.body.local_to_world(cog)
        pivot = pymunk.PivotJoint(other, sb.body, other.world_to_local(p), cog)
        gear = pymunk.GearJoint(other, sb.body, 0.0, 1.0)
        pivot.max_bias = gear.max_bias = 0.0
        w.space.add(pivot, gear)
        return _Link(under, pivot, gear, d0)

    def _outside(self, under: SimBody, p: tuple[float, float]) -> float:
        """Signed distance (px) of a point from the outline of ``under`` (< 0 inside)."""
        return min((shp.point_query(p).distance for shp in under.shapes), default=math.inf)

    def detach(self, oid: str) -> None:
        for lk in self.links.pop(oid, []):
            self.world.space.remove(lk.pivot, lk.gear)

    def forget(self, oid: str) -> None:
        """A body leaves the simulation: its links go, and what lay on it lies on the table
        (or its other supports)."""
        self.detach(oid)
        for top, links in list(self.links.items()):
            gone = [lk for lk in links if lk.under == oid]
            for lk in gone:
                self.world.space.remove(lk.pivot, lk.gear)
            if gone:
                keep = [lk for lk in links if lk.under != oid]
                self.links[top] = keep or [self._link(self.world.bodies[top], None)]
        self.update_forces()

    def recentre(self, sb: SimBody) -> None:
        """The body's pieces were rebuilt (a rescale): its centre of gravity may have moved."""
        for lk in self.links.get(sb.spec.id, []):
            lk.pivot.anchor_b = sb.body.center_of_gravity

    def update_forces(self) -> None:
        """Coulomb limits from each body's load: its weight plus what lies on it."""
        bodies = self.world.bodies
        load: dict[str, float] = {}

        def weight(oid: str, seen: frozenset = frozenset()) -> float:
            if oid in load:
                return load[oid]
            total = bodies[oid].spec.mass
            for top, links in self.links.items():
                if top not in seen and any(lk.under == oid for lk in links):
                    total += weight(top, seen | {oid}) / len(links)
            load[oid] = total
            return total

        for oid, links in self.links.items():
            sb = bodies[oid]
            n = weight(oid) * self.g / len(links)
            for lk in links:
                mu_under = self.mu_table if lk.under is None else bodies[lk.under].spec.friction
                mu = contact_friction(sb.spec.friction, mu_under, self.labels.get(oid, ""))
                lk.pivot.max_force = mu * n
                arm = self.arm[oid] if not materials.rolls(self.labels.get(oid, "")) else 0.1 * self.arm[oid]
                lk.gear.max_force = mu * n * arm

    def step(self) -> None:
        """After a step: follow each body's place on what it lies on; one that slid off an
        object lies on the table (or on its other supports) from now on."""
        changed = False
        for oid in list(self.links):
            changed |= self._follow(self.world.bodies[oid])
        for sb in self.world.bodies.values():
            if sb.spec.id not in self.links and self._free(sb):
                self.attach(sb)
                changed = True
        if changed:
            self.update_forces()

    def _follow(self, sb: SimBody) -> bool:
        links = self.links[sb.spec.id]
        if all(lk.under is None for lk in links):
            return False
        p = self._cog(sb)
        keep, off = [], []
        for lk in links:
            under = self.world.bodies[lk.under] if lk.under is not None else None
            if under is None:
                keep.append(lk)
            elif self._outside(under, p) > lk.d0 + OFF_MARGIN_PX:
                off.append(lk)
            else:
                # the pivot holds the two at the point where it lies on the support now
                lk.pivot.anchor_a = under.body.world_to_local(p)
                keep.append(lk)
        if not off:
            return False
        for lk in off:
            self.world.space.remove(lk.pivot, lk.gear)
        self.links[sb.spec.id] = keep or [self._link(sb, None)]
        return True
