"""The layered world: one pymunk space, a collision filter per depth layer, static supports.

Coordinates are image pixels (x right, y down), masses kg, time s; so a force of F newtons is
``F * px_per_m`` in the space's units and a torque ``tau * px_per_m**2``. Gravity points down
the image (+y). pymunk's positive angle turns +x towards +y, which in y-down coordinates is
clockwise on screen -- the trajectory's convention, so no sign flips anywhere.

Body-local coordinates are image coordinates of the photo at t0 (``body.position`` starts at
(0, 0)); pymunk derives the centre of gravity from the pieces' masses, and that is the
cut-out's origin. Each piece gets ``mass * area_i / sum(area)``, so the plan's mass sets the
density and pymunk derives the moment and the centre of gravity.

Objects cut from one photo overlap at t0. A few pixels (a cup's mask reaching into the book
it stands on) is a resting contact: the body starts lifted clear and the lift is added back
on output (:meth:`World.settle_initial_overlaps`). A deeper overlap is an occlusion (one in
front of the other at a similar depth): the pair is *ghosted* -- pymunk ignores their contact
until it first separates (``begin`` rejects it, ``separate`` ends the ghosting), so they do
not explode apart. Supports are never ghosted, an inserted body never.

Collision events are recorded at the start of each contact (``begin``, cheap: a
``post_solve`` handler costs a Python call per contact per sub-step); their impulse is the
impact estimate ``(1 + e) * m_red * |v_rel . n|`` in N*s.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field
from typing import Any

from ..schema.trajectory import CollisionEvent
from .collision_filters import layer_filter, layer_of, stack_groups, support_filter
from .depth import DepthState
from .inputs import BodySpec, Setup
from .planar import TABLE_KINDS, Planar
from .planar import applies as planar_applies
from .shapes import Geometry

__all__ = ["SimBody", "World"]

GHOST_MIN_PX = 0.5  # touching (or a sliver of overlap) is a contact, not an occlusion
EDGE_KINDS = ("shelf", "table")  # surfaces that may run behind (or in front of) a photographed object
SIDE_CONTACT_PX = 5.0  # a side-by-side overlap up to this is a contact with overlapping outlines, deeper an occlusion
LAND_DROP_PX = 8.0  # a fall from higher than this onto a held body is a landing, not a settling
CLEAR_PX = 0.1  # pymunk's collision slop: pieces that meet this close are touching, not overlapping
FLOOR_HALF_THICKNESS_PX = 8.0
HELD_WAKE_PX_S = 20.0  # a held body is let go when something faster than this touches it
# ... and at least this heavy relative to it: what holds it unseen (a stem, a stand, a pad)
# still holds it against a light thing bouncing off (a small ball does not topple a rocket)
HELD_WAKE_MASS_RATIO = 0.5
SUPPORT_CHANGE_S = 0.2  # a held body's support off its place this long has changed (shorter: a jolt)
ROLL_SURFACE = 0.004  # rolling resistance of a hard floor, table or shelf top


def settle_limit(geo: Geometry) -> float:
    """Deepest t0 overlap treated as a resting contact (px); deeper ones are occlusions."""
    return max(4.0, 0.3 * math.sqrt(max(geo.area, 1.0) / math.pi))


@dataclass
class SimBody:
    spec: BodySpec
    body: Any  # pymunk.Body
    shapes: list
    geometry: Geometry  # at scale 1, image coordinates of t0
    depth: DepthState
    layer: int
    origin: tuple[float, float]  # centre of gravity at t0, image px (= local coordinates)
    moment0: float = 0.0  # kg px^2 at scale 1
    alive: bool = True
    depth_active: bool = False
    last: tuple | None = None  # last finite state, for frozen (non-finite) bodies
    read: tuple | None = None  # (px, py, vx, vy, angle, omega) read after this step


@dataclass
class Contacts:
    events: list[CollisionEvent] = field(default_factory=list)
    touched: set = field(default_factory=set)  # frozenset({a, b}) of ids that touched


class World:
    def __init__(self, setup: Setup, dt: float, substeps: int, iterations: int = 10):
        import pymunk

        self.setup = setup
        self.dt = dt
        self.h = dt / substeps
        self.substeps = substeps
        self.ppm = setup.px_per_m
        self.space = pymunk.Space()
        self.space.iterations = iterations
        self.space.gravity = (0.0, setup.gravity_px_s2)
        self.owner: dict = {}  # shape -> id (object or support)
        self.static_ids: set[str] = set()
        self.held: set[str] = set()  # held still by the t=0 settle, not yet let go
        # landing on a held body lets it go from the speed of a fall of LAND_DROP_PX on
        self.land_px_s = math.sqrt(2.0 * max(setup.gravity_px_s2, 0.0) * LAND_DROP_PX)
        self.woken: set[str] = set()  # held bodies a moving body hit during this step
        self.support_moved: dict[str, int] = {}  # held id -> steps its support has been off its place
        # what the action sets moving, and what that touches: only these let a held body go (a
        # neighbour that drifts out of a t0 overlap by itself does not)
        from .inputs import acted_on

        removed = set(setup.removed)
        self.agitated: set[str] = acted_on(setup.plan) | ({setup.inserted} if setup.inserted else set()) | {
            b.id for b in setup.bodies if set(b.held_by) & removed}
        self.bodies: dict[str, SimBody] = {}
        self.ghost: set = set()  # frozenset({shape, shape}) ignored until they separate
        self.offset: dict[str, float] = {}  # id -> px a body was lifted at t0 (added back on output)
        self.contacts = Contacts()
        self.step_index = 0
        self._event_pairs_this_step: set = set()
        # PhysGen's semantics: its edges are added after its objects (the solver visits
        # contacts in insertion order, which a break of touching balls depends on).
        self.physgen = setup.plan.simulation.semantics == "physgen"
        self.groups = stack_groups(setup.scene)
        if not self.physgen:
            self._add_supports()
        for spec in setup.bodies:
            self._add_body(spec)
        if self.physgen:
            self._add_supports()
        self.space.on_collision(None, None, begin=self._begin, separate=self._separate)
        self.planar: Planar | None = Planar(self) if planar_applies(self) else None

    # -- building ----------------------------------------------------------------------
    def _add_supports(self) -> None:
        import pymunk

        sb = self.space.static_body
        bounds = self.setup.plan.simulation.bounds
        top_table = planar_applies(self)
        for s in self.setup.scene.surfaces:
            if top_table and str(s.kind) in TABLE_KINDS:
                continue  # a top view's table lies under everything: it acts by friction (planar.py)
            if s.kind == "frame":
                # The picture's border closes the world only when the plan asks for it
                # (simulation.bounds), and then as the thick walls below, which nothing tunnels.
                continue
            # Half a pixel of thickness at least, against tunnelling; PhysGen's edges have none.
            r = s.segment.radius if self.physgen else max(s.segment.radius, 0.5)
            # A floor's segment is its top face: the floor is solid below it (thick, so a fast
            # thin thing does not tunnel through), and what stands on the row above it does
            # not start inside it.
            if s.kind == "floor" and not self.physgen:
                r = max(r, FLOOR_HALF_THICKNESS_PX)
            dy = r if s.kind == "floor" and not self.physgen else 0.0
            seg = pymunk.Segment(sb, (s.segment.a.x, s.segment.a.y + dy), (s.segment.b.x, s.segment.b.y + dy), r)
            seg.friction, seg.elasticity = s.friction, s.elasticity
            seg.filter = support_filter(s.layers)
            self.owner[seg] = s.id
            self.static_ids.add(s.id)
            self.space.add(seg)
        if bounds:
            # Walls as thick as the picture, so a fast body that ends a sub-step inside one is
            # still nearer its inner face and is pushed back in. Boxes, not fat segments: their
            # bounding boxes stay outside the picture and cost nothing in the broad phase.
            W, H = self.setup.scene.image.width, self.setup.scene.image.height
            R = float(max(W, H))
            top = -10.0 * H
            walls = {"frame_left": [(-R, top), (0.0, top), (0.0, H + R), (-R, H + R)],
                     "frame_right": [(W, top), (W + R, top), (W + R, H + R), (W, H + R)],
                     "frame_bottom": [(-R, H), (W + R, H), (W + R, H + R), (-R, H + R)]}
            for wid, pts in walls.items():
                wall = pymunk.Poly(sb, pts)
                wall.friction, wall.elasticity = 0.6, 0.3
                wall.filter = support_filter([])
                self.owner[wall] = wid
                self.static_ids.add(wid)
                self.space.add(wall)

    def _make_shapes(self, sb: SimBody, geo: Geometry) -> list:
        import pymunk

        areas = geo.piece_areas()
        total = sum(areas) or 1.0
        body = sb.body
        if geo.kind == "circle":
            cx, cy, r = geo.circle  # type: ignore[misc]
            shapes = [pymunk.Circle(body, r, (cx, cy))]
        else:
            shapes = [pymunk.Poly(body, p, radius=geo.skin) for p in geo.polygons]
        for shp, a in zip(shapes, areas):
            if not sb.spec.static:
                shp.mass = sb.spec.mass * a / total
            shp.friction, shp.elasticity = sb.spec.friction, sb.spec.elasticity
            shp.filter = layer_filter(sb.layer, self.groups.get(sb.spec.id, 0))
            self.owner[shp] = sb.spec.id
        return shapes

    def _add_body(self, spec: BodySpec) -> None:
        import pymunk

        if spec.static:
            body = pymunk.Body(body_type=pymunk.Body.STATIC)
            self.static_ids.add(spec.id)
        else:
            body = pymunk.Body()
        sb = SimBody(spec, body, [], spec.geometry, DepthState(spec.z0, 0.0, self.setup.units_per_m), spec.layer, (0.0, 0.0))
        sb.shapes = self._make_shapes(sb, spec.geometry)
        self.space.add(body, *sb.shapes)
        if spec.held:
            # Kinematic with zero velocity: it holds still and others collide with it; the
            # loop makes it dynamic (mass from its pieces) once it is touched or let go.
            body.body_type = pymunk.Body.KINEMATIC
            self.held.add(spec.id)
        if spec.static:
            xs = spec.geometry.centroid
            sb.origin = (float(xs[0]), float(xs[1]))
        else:
            cog = body.center_of_gravity
            sb.origin = (float(cog.x), float(cog.y))
            sb.moment0 = float(body.moment)
        self.bodies[spec.id] = sb

    def start(self, schedule) -> None:
        """Initial velocities with the half-kick that makes the integrator exact for constant
        acceleration. Chipmunk moves positions with the velocity of the previous sub-step and
        then adds ``a h`` to it, so after n sub-steps ``x = v0 t + 1/2 a t^2 - a h t / 2``;
        starting from ``v0 + a h / 2`` (the velocity at t = h/2: leapfrog) removes the bias,
        so free fall and projectiles follow 1/2 a t^2 at every sub-step. PhysGen's semantics
        start from ``v0`` itself, as PhysGen does."""
        g = self.setup.gravity_px_s2
        half = 0.0 if self.physgen else self.h / 2
        for sb in self.bodies.values():
            if sb.spec.static or sb.spec.id in self.held:
                continue
            vx, vy, vz = sb.spec.velocity
            fx, fy, fz = schedule.force_at_start(sb.spec.id)
            m = sb.spec.mass
            ax, ay = fx * self.ppm / m, g + fy * self.ppm / m
            sb.body.velocity = (vx * self.ppm + ax * half, vy * self.ppm + ay * half)
            sb.body.angular_velocity = sb.spec.omega
            sb.depth.set_velocity(vz - fz / m * half)
            sb.depth_active = vz != 0.0 or fz != 0.0

    def settle_initial_overlaps(self) -> None:
        """Lift movable scene bodies out of small t0 overlaps (side view, lowest first).

        Masks of a stack (a cup on a book, a box on the ground line) overlap by a few pixels;
        pymunk would correct that by pushing, which shows as a jump. Instead the body starts
        clear, ``lift`` px higher, and the trajectory adds the lift back (``offset``), so the
        cut-out is drawn exactly where the photo has it. Overlaps deeper than
        ``settle_limit`` are occlusions, not contacts: they are ghosted instead.
        """
        if self.setup.gravity_px_s2 <= 0:
            return
        movable = [sb for sb in self.bodies.values() if sb.spec.source == "scene" and not sb.spec.static]
        for sb in sorted(movable, key=lambda b: -b.geometry.bottom):
            # Only what is below counts: a block on two blocks is lifted off them, then the
            # block on top of it is lifted off it in turn (lowest first).
            above = {o.spec.id for o in movable if o.geometry.bottom < sb.geometry.bottom - 1.0}
            pen, _ = self.penetration(sb, ignore_ghosts=False, skip=above)
            limit = settle_limit(sb.geometry)
            if pen <= CLEAR_PX or pen > limit:
                continue
            k = self._lowest_clear_lift(sb, math.ceil((limit + 1.0) / 0.25), above)
            if k is None:
                sb.body.position = (0.0, 0.0)
                self.space.reindex_shapes_for_body(sb.body)
            else:
                sb.body.position = (0.0, -0.25 * k)
                self.space.reindex_shapes_for_body(sb.body)
                self.offset[sb.spec.id] = 0.25 * k

    def _lowest_clear_lift(self, sb: SimBody, top: int, skip: set[str]) -> int | None:
        """Smallest k in 1..top such that lifting by k/4 px clears what is below (bisection:
        the overlap with what is below only shrinks as the body rises)."""

        def clear(k: int) -> bool:
            sb.body.position = (0.0, -0.25 * k)
            self.space.reindex_shapes_for_body(sb.body)
            return self.penetration(sb, ignore_ghosts=False, skip=skip)[0] <= CLEAR_PX

        if not clear(top):
            return None
        lo, hi = 0, top  # clear(hi) holds; clear(lo) does not (the body overlaps at rest)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if clear(mid):
                hi = mid
            else:
                lo = mid
        return hi

    def ghost_initial_overlaps(self) -> None:
        """Ghost every pair of scene bodies' pieces that (still) overlap at t0 -- except, in a
        side view, two bodies side by side whose pieces overlap by at most
        :data:`SIDE_CONTACT_PX` anywhere: that is a contact whose outlines overlap, not one in
        front of the other, and they push apart (the t=0 settle then separates their
        outlines). One deeper overlap makes the whole pair an occlusion."""
        side = self.setup.gravity_px_s2 > 0
        pairs: dict[frozenset, list] = {}  # body pair -> [(piece pair, depth, side by side)]
        for sb in self.bodies.values():
            if sb.spec.source != "scene":
                continue
            for shp in sb.shapes:
                for info in self.space.shape_query(shp):
                    other = self.owner.get(info.shape)
                    if other is None or other == sb.spec.id or other not in self.bodies:
                        continue
                    if self.bodies[other].spec.source != "scene":
                        continue
                    deep = max((abs(p.distance) for p in info.contact_point_set.points), default=0.0)
                    if deep > GHOST_MIN_PX:
                        pairs.setdefault(frozenset((sb.spec.id, other)), []).append(
                            (frozenset((shp, info.shape)), deep, _side_by_side(info.contact_point_set.normal)))
        for found in pairs.values():
            if side and all(d <= SIDE_CONTACT_PX and beside for _, d, beside in found):
                continue
            self.ghost.update(pp for pp, _, _ in found)
        self._ghost_crossed_surfaces()

    def _ghost_crossed_surfaces(self) -> None:
        """A photographed object whose outline crosses a surface it does not stand on, deeper
        than a contact (a shelf edge running behind the motorcycle), is in front of or behind
        that surface: the pair is an occlusion, ghosted like two overlapping objects. Only the
        edges of furniture (shelves, tables) run behind things; a floor or ground line through
        an object is a perception error the checks must see. What stands on a surface is never
        ghosted from it."""
        edges = {s.id for s in self.setup.scene.surfaces if str(s.kind) in EDGE_KINDS}
        for sb in self.bodies.values():
            if sb.spec.source != "scene" or sb.spec.static:
                continue
            for shp in sb.shapes:
                for info in self.space.shape_query(shp):
                    other = self.owner.get(info.shape)
                    if other not in edges or other in sb.spec.held_by:
                        continue
                    deep = max((abs(p.distance) for p in info.contact_point_set.points), default=0.0)
                    if deep > SIDE_CONTACT_PX:
                        self.ghost.add(frozenset((shp, info.shape)))

    def ghost_overlaps_of(self, sb: SimBody) -> None:
        """Ghost the pieces of ``sb`` that overlap any body at t0 (seen from above, a thing
        placed on the saucer lies on top of it: the picture shows it on the saucer, not in it)."""
        for shp in sb.shapes:
            for info in self.space.shape_query(shp):
                other = self.owner.get(info.shape)
                if other is not None and other != sb.spec.id:
                    self.ghost.add(frozenset((shp, info.shape)))

    # -- queries -----------------------------------------------------------------------
    def penetration(self, sb: SimBody, ignore_ghosts: bool = True,
                    skip: set[str] | None = None) -> tuple[float, str | None]:
        """Deepest overlap (px) of a body's pieces with anything it can collide with now
        (``skip``: ids not to count)."""
        deepest, with_id = 0.0, None
        for shp in sb.shapes:
            for info in self.space.shape_query(shp):
                other = self.owner.get(info.shape)
                if other is None or other == sb.spec.id or (skip and other in skip):
                    continue
                if ignore_ghosts and frozenset((shp, info.shape)) in self.ghost:
                    continue
                # pymunk's shape_query reports the depth with either sign depending on the
                # pair's order; only overlapping pairs are reported, so the size is the depth.
                for p in info.contact_point_set.points:
                    if abs(p.distance) > deepest:
                        deepest, with_id = abs(p.distance), other
        return deepest, with_id

    def com(self, sb: SimBody) -> tuple[float, float]:
        if sb.spec.static:
            return sb.origin
        b = sb.body
        p, a = b.position, b.angle
        cx, cy = sb.origin  # the centre of gravity in body-local (t0 image) coordinates
        c, s = math.cos(a), math.sin(a)
        return p.x + c * cx - s * cy, p.y + s * cx + c * cy

    def support_friction(self, sb: SimBody) -> float:
        """Friction coefficient of the contact a body rests on (0 if it rests on nothing)."""
        out = [0.0]

        def visit(arb) -> None:
            n = arb.normal
            a_is_me = arb.shapes[0].body is sb.body
            ny = n.y if a_is_me else -n.y  # normal from me to the other
            if ny > 0.5:  # the other is below me
                out[0] = max(out[0], arb.friction)

        sb.body.each_arbiter(visit)
        return out[0]

    def resting(self, sb: SimBody) -> bool:
        """Whether the body touches something below it (a support or another body)."""
        out = [False]

        def visit(arb) -> None:
            ny = arb.normal.y if arb.shapes[0].body is sb.body else -arb.normal.y
            if ny > 0.5:
                out[0] = True

        sb.body.each_arbiter(visit)
        return out[0]

    def roll_resist(self, sb: SimBody, g_px_s2: float, dt: float) -> None:
        """Rolling resistance on a round body resting on something: it slows by ``c g`` per
        second, with ``c`` the body's and its support's coefficients together, so a ball that
        lands on a flat top comes to rest instead of rolling forever (pymunk has none). A
        contact on a corner of the support (a book's end) is no face the ball presses into:
        it gives none, so a ball whose centre is past the edge rolls off it."""
        me, c = sb.body, [0.0]

        def visit(arb) -> None:
            first = arb.shapes[0].body is me
            shape = arb.shapes[1] if first else arb.shapes[0]
            if (arb.normal.y if first else -arb.normal.y) > 0.5 and not _on_corner(arb, shape, first):
                other = self.bodies.get(self.owner.get(shape, ""))
                c[0] = max(c[0], sb.spec.rolling + (other.spec.rolling if other is not None else ROLL_SURFACE))

        me.each_arbiter(visit)
        if c[0] <= 0.0:
            return
        dv = c[0] * g_px_s2 * dt
        v, w, r = me.velocity, me.angular_velocity, max(sb.shapes[0].radius, 1e-6)
        speed = v.length
        me.velocity = v * max(0.0, 1.0 - dv / speed) if speed > 0 else v
        me.angular_velocity = w * max(0.0, 1.0 - dv / (abs(w) * r)) if w else w

    def release_held(self, start: dict[str, tuple[float, float]], speed_px_s: float = HELD_WAKE_PX_S) -> list[str]:
        """Let go of held bodies that a moving body touches or whose support moved or went.

        ``start``: t0 centre of each body, to tell that a support has moved (over 2 px: less is
        the settling of a resting stack, not a change)."""
        out = []
        down = self.setup.gravity_px_s2 > 0
        for oid in list(self.held):
            sb = self.bodies[oid]
            hit = [False]

            def visit(arb, me=sb.body, flag=hit, heavy=HELD_WAKE_MASS_RATIO * sb.spec.mass, spec=sb.spec) -> None:
                first = arb.shapes[0].body is me
                other = arb.shapes[1].body if first else arb.shapes[0].body
                # what holds it lets it go by moving (below), not by a jolt under it
                oid = self.owner.get(arb.shapes[1] if first else arb.shapes[0])
                if oid in spec.held_by or oid not in self.agitated:
                    return
                if down and _pressing(arb.normal, first, other.velocity, self.land_px_s):
                    return  # resting or sliding on its top presses it onto what holds it
                if other.body_type == other.DYNAMIC and other.velocity.length > speed_px_s and other.mass >= heavy:
                    flag[0] = True

            sb.body.each_arbiter(visit)
            now = {h: self.com(self.bodies[h]) for h in sb.spec.held_by if h in self.bodies}
            moved = any(_moved(p, start.get(h)) for h, p in now.items())
            slid = any(h in start and abs(p[0] - start[h][0]) > 2.0 for h, p in now.items())
            # a support that slid away, or that stays off its place, has changed; one that a
            # landing bounced (up and back) has not
            self.support_moved[oid] = self.support_moved.get(oid, 0) + 1 if moved else 0
            gone = slid or any(not self.bodies[h].alive for h in now) or \
                self.support_moved[oid] * self.dt >= SUPPORT_CHANGE_S
            removed = any(h not in self.bodies and h in self.setup.removed for h in sb.spec.held_by)
            if hit[0] or gone or removed or oid in self.woken:
                self.release(sb)
                out.append(oid)
        self.woken.clear()
        return out

    def _note_held_touch(self, a: str, ba, b: str, bb, normal) -> None:
        """A held body hit by a moving one is let go after this step -- not by one resting or
        sliding on top of it: that presses it onto what holds it (a side view)."""
        down = self.setup.gravity_px_s2 > 0
        for held, oid, other, mine in ((a, b, bb, True), (b, a, ba, False)):
            if held in self.held and other.body_type == other.DYNAMIC and other.velocity.length > HELD_WAKE_PX_S \
                    and other.mass >= HELD_WAKE_MASS_RATIO * self.bodies[held].spec.mass \
                    and oid not in self.bodies[held].spec.held_by and oid in self.agitated \
                    and not (down and _pressing(normal, mine, other.velocity, self.land_px_s)):
                self.woken.add(held)

    def release(self, sb: SimBody) -> None:
        import pymunk

        self.held.discard(sb.spec.id)
        self.agitated.add(sb.spec.id)  # let go, it moves for what was done
        sb.body.body_type = pymunk.Body.DYNAMIC
        sb.moment0 = float(sb.body.moment)

    # -- changes -----------------------------------------------------------------------
    def translate(self, sb: SimBody, dx: float, dy: float) -> None:
        p = sb.body.position
        sb.body.position = (p.x + dx, p.y + dy)
        self.space.reindex_shapes_for_body(sb.body)

    def rescale(self, sb: SimBody, s: float, keep_bottom: bool) -> None:
        """Rebuild the collision pieces at scale ``s`` about the t0 centre of gravity."""
        if keep_bottom:
            before = max(shp.bb.top for shp in sb.shapes)
        geo = sb.geometry.scaled(s, sb.origin)
        v, w = sb.body.velocity, sb.body.angular_velocity
        new = self._make_shapes(sb, geo)
        self.space.add(*new)
        self.space.remove(*sb.shapes)
        remap = dict(zip(sb.shapes, new)) if len(new) == len(sb.shapes) else {}
        for pair in [p for p in self.ghost if p & set(sb.shapes)]:
            self.ghost.discard(pair)
            a, b = tuple(pair)
            if a in remap or b in remap:
                self.ghost.add(frozenset((remap.get(a, a), remap.get(b, b))))
        for shp in sb.shapes:
            self.owner.pop(shp, None)
        sb.shapes = new
        sb.body.velocity, sb.body.angular_velocity = v, w
        sb.depth.shape_scale = s
        if self.planar is not None:
            self.planar.recentre(sb)
        if keep_bottom:
            for shp in new:
                shp.cache_bb()
            after = max(shp.bb.top for shp in new)
            if after != before:
                self.translate(sb, 0.0, before - after)

    def rebuild(self, sb: SimBody, geo: Geometry) -> None:
        """Replace a body's pieces by new t0 geometry (the insert, lifted clear)."""
        new = self._make_shapes(sb, geo)
        self.space.add(*new)
        self.space.remove(*sb.shapes)
        for shp in sb.shapes:
            self.owner.pop(shp, None)
        sb.shapes, sb.geometry = new, geo
        cog = sb.body.center_of_gravity
        sb.origin = (float(cog.x), float(cog.y))
        sb.moment0 = float(sb.body.moment)
        if self.planar is not None:
            self.planar.recentre(sb)

    def set_layer(self, sb: SimBody, layer: int) -> None:
        sb.layer = layer
        f = layer_filter(layer, self.groups.get(sb.spec.id, 0))
        for shp in sb.shapes:
            shp.filter = f

    def update_layer(self, sb: SimBody) -> None:
        layers = self.setup.scene.layers
        if layers and sb.depth.z > 0:
            new = layer_of(sb.depth.z, layers)
            if new != sb.layer:
                self.set_layer(sb, new)

    def kill(self, sb: SimBody) -> None:
        """Take a body out of the simulation (non-finite state); it stays where it last was."""
        if sb.alive:
            sb.alive = False
            if self.planar is not None:
                self.planar.forget(sb.spec.id)
            self.space.remove(sb.body, *sb.shapes)

    # -- collision callbacks -------------------------------------------------------------
    def _begin(self, arb, space, data) -> None:
        sa, sb_ = arb.shapes
        if self.ghost and frozenset((sa, sb_)) in self.ghost:
            arb.process_collision = False
            return
        a, b = self.owner.get(sa), self.owner.get(sb_)
        if a is None or b is None or a == b:
            return
        if (a in self.agitated) != (b in self.agitated) and (a in self.bodies and b in self.bodies):
            self.agitated.add(b if a in self.agitated else a)
        if self.held and (a in self.held or b in self.held):
            self._note_held_touch(a, sa.body, b, sb_.body, arb.normal)
        key = frozenset((a, b))
        self.contacts.touched.add(key)
        if (key, self.step_index) in self._event_pairs_this_step:
            return
        self._event_pairs_this_step.add((key, self.step_index))
        ba, bb = sa.body, sb_.body
        n = arb.normal
        rel = (bb.velocity - ba.velocity).dot(n)
        ma = ba.mass if ba.body_type == ba.DYNAMIC else math.inf
        mb = bb.mass if bb.body_type == bb.DYNAMIC else math.inf
        m_red = ma * mb / (ma + mb) if math.isfinite(ma) and math.isfinite(mb) else (ma if math.isfinite(ma) else mb)
        if not math.isfinite(m_red):
            return
        e = sa.elasticity * sb_.elasticity
        pts = arb.contact_point_set.points
        pt = None
        if pts:
            p = pts[0].point_a
            pt = {"x": float(p.x), "y": float(p.y)}
        self.contacts.events.append(CollisionEvent.model_construct(
            step=self.step_index, time_s=self.step_index * self.dt, a=a, b=b,
            impulse=float((1 + e) * m_red * abs(rel) / self.ppm), point=None if pt is None else _vec2(pt)))

    def _separate(self, arb, space, data) -> None:
        if self.ghost:
            self.ghost.discard(frozenset(arb.shapes))

    def new_step(self, index: int) -> None:
        self.step_index = index
        self._event_pairs_this_step.clear()


_VERTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # polygon -> its vertices (body frame)


def _on_corner(arb, shape, first: bool) -> bool:
    """Whether the contact lies on a corner of polygon ``shape``: at one of its vertices, with
    a normal along neither edge's normal there."""
    import pymunk

    body = shape.body if isinstance(shape, pymunk.Poly) else None
    pts = arb.contact_point_set.points
    if body is None or not pts:
        return False
    # in the shape's own frame: its vertices are fixed there (read once), the contact moves
    p = body.world_to_local(pts[0].point_b if first else pts[0].point_a)
    n = (arb.normal if first else -arb.normal).rotated(-body.angle)
    verts = _VERTS.get(shape)
    if verts is None:
        verts = _VERTS[shape] = list(shape.get_vertices())
    k = len(verts)
    for i, v in enumerate(verts):
        if (p - v).length > shape.radius + 0.75:
            continue
        edges = (verts[i] - verts[i - 1], verts[(i + 1) % k] - verts[i])
        # the outward normal of an edge is perpendicular to it; a face contact's normal is one of them
        return all(e.length > 0 and abs(n.dot(e.normalized())) > 0.09 for e in edges)
    return False


def _pressing(normal, first: bool, velocity, speed: float) -> bool:
    """The other body lies on top of this one (the arbiter's normal runs from its first shape
    to its second; ``first``: this body owns the first; image y points down) and does not come
    down on it faster than ``speed``: it rests or slides there, it does not land."""
    nx, ny = (normal.x, normal.y) if first else (-normal.x, -normal.y)  # from this body towards the other
    return ny < -0.5 and -(velocity.x * nx + velocity.y * ny) <= speed


def _side_by_side(normal) -> bool:
    """A contact normal closer to horizontal than to vertical: the two meet at their sides."""
    return abs(normal.x) > abs(normal.y)


def _moved(now: tuple[float, float], then: tuple[float, float] | None, px: float = 2.0) -> bool:
    return then is not None and math.hypot(now[0] - then[0], now[1] - then[1]) > px


def _vec2(p):
    from ..schema.common import Vec2

    return Vec2.model_construct(x=p["x"], y=p["y"])
