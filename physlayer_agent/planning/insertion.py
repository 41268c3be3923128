"""Insert plans: a new object from its name, where the sentence puts it.

The object comes from the table of everyday things (``materials.THINGS``: a tennis ball is
6.7 cm and 58 g of felt, a brick 21.5 cm and 2.3 kg of clay), sized in pixels by the scene's
scale at its anchor (the anchor's own height when it is a thing of a known size: a cat is
~0.3 m, a temple ~20 m); an unknown name falls back to its shape and material words. A copy
of a scene object ("add another cup") is a cut-out of it.

Dropped on something seen from the side, it starts inside the picture, under whatever is
above (a shelf), over the target's visible upper surface (its mask's top profile, where no
other object of its layer is higher): flat across the thing's width, with room for a visible
fall, near the middle. Seen from above, it is put on a free spot of the target.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from .. import materials
from ..schema.common import Vec2, Vec3
from ..schema.plan import (
    AnimationPlan,
    Expectation,
    ExpectKind,
    InsertSpec,
    ObjectPhysics,
    Primitive,
    SimSettings,
    SpriteKind,
    TaskType,
)
from ..schema.scene import TOP_CUT
from . import lexicon as L
from .resolver import Obj, names
from .sentence import NP, Unsupported

if TYPE_CHECKING:
    from .rule_planner import OfflineResult, Planner

__all__ = ["build_insert", "ray_box"]

G = 9.81
_ON = ("on", "onto", "on top of", "at", "toward", "towards", "into", "against", "to", "over", "above", "in", "off",
       "off of")  # "bounce a ball off the helmet": thrown at it
_BESIDE = (
    "next to",
    "beside",
    "near",
    "by",
    "left of",
    "right of",
    "to the left of",
    "to the right of",
    "in front of",
    "behind",
)
_THROWN = ("roll", "throw", "toss", "shoot", "fire", "launch")


def ray_box(x: float, y: float, ux: float, uy: float, box) -> float:
    """Distance along (ux, uy) from (x, y) to where the ray enters ``box`` (0 if inside)."""
    t0, t1 = 0.0, math.inf
    for o, u, lo, hi in ((x, ux, box[0], box[2]), (y, uy, box[1], box[3])):
        if abs(u) < 1e-12:
            if not lo <= o <= hi:
                return math.inf
            continue
        a, b = (lo - o) / u, (hi - o) / u
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    return t0 if t0 <= t1 else math.inf


def _lies_on(o: Obj, anchor: Obj) -> bool:
    """Seen from above, whether ``o`` (overlapping ``anchor`` in the picture) lies on it:
    nearer the camera, or at the same depth and smaller (a cup on its saucer)."""
    if abs(o.depth - anchor.depth) > 1e-3:
        return o.depth < anchor.depth
    return o.w * o.h < anchor.w * anchor.h


def _hex(rgb: tuple[int, int, int]) -> str:
    return "#{:02x}{:02x}{:02x}".format(*rgb)


def _flight_under_top(flight: float, dy_m: float, room_m: float) -> float:
    """The flight time (s) of a throw that drops ``dy_m`` (down positive) on the way, shortened
    until the arc's top stays ``room_m`` or less above the start: a slow lob thrown from near the
    picture's top edge would leave through it. With vy0 = dy/T - g T/2 the arc rises
    vy0^2 / 2g above the start when vy0 points up."""
    def rise(t: float) -> float:
        vy0 = dy_m / t - 0.5 * G * t
        return vy0 * vy0 / (2 * G) if vy0 < 0 else 0.0

    while flight > 0.15 and rise(flight) > max(room_m, 0.0):
        flight *= 0.85
    return flight


def build_insert(pl: Planner, stem: str, sense: L.VerbSense, np_: NP, refs: list[NP]) -> OfflineResult:
    return Insertion(pl, stem, sense, np_, refs).plan()


class Insertion:
    def __init__(self, pl: Planner, stem: str, sense: L.VerbSense, np_: NP, refs: list[NP]):
        self.pl, self.sv, self.stem, self.sense, self.np = pl, pl.sv, stem, sense, np_
        target = pl.ref_object(refs, _ON)
        beside = pl.ref_object(refs, _BESIDE)
        self.target = target[1] if target else None
        self.beside = beside
        self.anchor = self.target or (beside[1] if beside else None)
        self.refs = refs
        self.throwing = sense.mode in ("throw", "push", "roll", "bounce") or stem in _THROWN
        self.ppm = pl.ppm(self.anchor)
        self.cutout: Obj | None = None
        self.thing = self._thing()
        self.size = self._size()
        self.new_id = self._new_id(self.thing.name.split()[-1] if self.cutout is None else np_.noun)
        self.exps: list[Expectation] = []
        self.vel = (0.0, 0.0, 0.0)
        self._circle: tuple[float, float] | None = None  # a round target's (centre x, radius)

    # -- what --------------------------------------------------------------------------
    def _thing(self) -> materials.Thing:
        np_, mods = self.np, [m for m in self.np.mods if m not in L.DETERMINERS]
        colour = next((m for m in mods if m in L.COLOURS), None)
        mat = next((L.MATERIAL_ADJ[m] for m in mods if m in L.MATERIAL_ADJ), None)
        found = materials.thing(mods, np_.noun)
        if found is None and np_.noun not in L.INSERTABLE:
            src = [o for t in self.pl.resolver.tiers(np_.noun, self.sv.objects)[:1] for o in t]
            if not src:
                raise Unsupported(
                    f"unsupported: I cannot make a {np_.word!r}; things I can add: "
                    f"{', '.join(sorted(n for n in materials.THINGS))}"
                )
            self.cutout = src[0]
            m = materials.material(src[0].material or materials.guess_material(src[0].label))
            return materials.Thing(np_.noun, "box", src[0].w / self.ppm, m.typical_mass, m.name, (128, 128, 128))
        if found is None:
            prim, mat_default, _ = L.INSERTABLE[np_.noun]
            found = materials.fallback_thing(
                np_.noun if prim != "sphere" else "ball", mat or mat_default, (205, 40, 40)
            )
        if mat is not None and mat != found.material:  # "a steel ball": the table's ball, of steel
            m = materials.material(mat)
            volume = found.width_m**3 * (0.52 if found.primitive == "sphere" else found.aspect)
            found = materials.Thing(
                found.name,
                found.primitive,
                found.width_m,
                m.density * volume * (0.4 if m.name == "rubber" else 1.0),
                m.name,
                found.color,
                found.look,
                found.aspect,
            )
        if colour is not None:
            from ..sprites import COLORS

            found = materials.Thing(
                found.name,
                found.primitive,
                found.width_m,
                found.mass_kg,
                found.material,
                COLORS.get(colour, found.color),
                found.look,
                found.aspect,
                found.elasticity,
            )
        return found

    def _size(self) -> float:
        if self.cutout is not None:
            return self.cutout.w
        size_f = math.prod(L.SIZES.get(m, 1.0) for m in self.np.mods)
        short = min(self.sv.W, self.sv.H)
        return max(6.0, min(0.6 * short, self.thing.width_m * self._size_ppm() * size_f))

    def _size_ppm(self) -> float:
        """Pixels per metre at the anchor to size the new thing by: the anchor's own height
        when it is a thing of a known size (a cat is ~0.3 m, a temple ~20 m), which a guessed
        camera or depth can be far from; else the scene's scale there."""
        a = self.anchor
        true_h = materials.size_height(a.label) if a is not None else None
        if a is None or true_h is None or a.h < 4:
            return self.ppm
        return a.h / true_h

    # -- where -------------------------------------------------------------------------
    def plan(self) -> OfflineResult:
        from .rule_planner import OfflineResult

        sv, anchor = self.sv, self.anchor
        x, y = sv.W / 2, (0.15 * sv.H if sv.side else sv.H / 2)
        depth = anchor.depth if anchor is not None else None
        targets = [self.new_id]
        if anchor is not None and self.target is anchor and self.throwing:
            (x, y), how = self._thrown_at(anchor)
        elif anchor is not None and self.target is anchor:
            (x, y), how = self._dropped_on(anchor)
        elif anchor is not None:
            (x, y), depth, how = self._beside(anchor)
        elif (along := self._along_surface()) is not None:
            (x, y), depth, how = along
        else:
            self._refuse_unknown_place()
            how = self._free(x, y)
        if anchor is not None:
            targets.append(anchor.id)
        return OfflineResult(plan=self._assemble(x, y, depth, targets, how), notes=self.pl.notes)

    def _along_surface(self) -> tuple[tuple[float, float], float | None, str] | None:
        """'roll a ball along the shelf', 'across the table': no object named, a surface is --
        the thing starts on it at one end (the left, or the end the direction words say it
        leaves from) and rolls along it, at the speed its rolling resistance stops about two
        thirds of the way along (past the end it falls, as it would)."""
        from ..physics.world import ROLL_SURFACE

        sv = self.sv
        n = next((r for r in self.refs if r.kind == "support" and r.prep in ("along", "across", "on", "onto", "over")),
                 None)
        if not sv.side or not self.throwing or n is None or sv.scene is None:
            return None
        kind = L.SUPPORT_WORDS.get(n.noun, n.noun)
        named = [s for s in sv.scene.surfaces if s.horizontal and s.kind not in ("wall", "frame")
                 and (str(s.kind) == kind or n.noun in (s.label or "").lower().split())]
        mods = [m for m in n.mods if m not in L.DETERMINERS]
        named = [s for s in named if all(m in (s.label or "").lower() for m in mods)] or named
        if not named:
            return None

        def span(s) -> tuple[float, float]:
            a, b = s.segment.a.x, s.segment.b.x
            return max(min(a, b), 0.0), min(max(a, b), float(sv.W))

        surf = max(named, key=lambda s: span(s)[1] - span(s)[0])
        lo, hi = span(surf)
        r = self.size / 2
        words = self.pl._direction_words()
        sx = -1.0 if words is not None and words[0][0] < 0 else 1.0
        x = lo + r + 2 if sx > 0 else hi - r - 2
        top = surf.y_at(x)
        if top is None or hi - lo < 4 * self.size:
            return None
        y = top - surf.segment.radius - r - 0.5
        probe = Obj(self.new_id, self.thing.name, (x - r, y - r, x + r, y + r), surf.depth or 1.0, 0, True,
                    None, None, None)
        ppm = self.pl.ppm(probe)
        c = materials.rolling_resistance(self.thing.material) + ROLL_SURFACE
        d_m = 0.65 * (hi - lo - self.size) / ppm
        # set down sliding, it first loses a third of its speed to friction as it starts to
        # roll (a disc rolls at 2/3 of a slide's speed): 1.5 x the rolling speed that stops there
        v = 1.5 * math.sqrt(2 * c * G * d_m) * self.pl.adverb() * self.pl.strength
        self.vel = (round(sx * v, 4), 0.0, 0.0)
        # what stands on the surface in its way stops it (a bottle on the shelf): it must get that far
        ahead = [o.box[0] - x - r if sx > 0 else x - o.box[2] - r for o in sv.objects
                 if surf.id in (sv.scene.object(o.id).held_by if o.id in sv.scene.object_ids else [])]
        gap = min([g for g in ahead if g > 0] + [0.65 * (hi - lo)])
        self.exps = [Expectation(kind=ExpectKind.moves, object_id=self.new_id, direction=Vec3(x=sx, y=0.0, z=0.0),
                                 min_distance_px=round(max(3.0, 0.25 * gap), 1))]
        return (x, y), surf.depth, f"rolled along {surf.id} from x={x:.0f}"

    def _refuse_unknown_place(self) -> None:
        """'drop a ball on the astronaut' where no astronaut was found: say so and ask for it,
        rather than drop the ball at an invented spot."""
        places = set(L.SUPPORT_WORDS) | set(L.FRAME_WORDS) | set(L.CAMERA_WORDS) | set(L.SKY_WORDS)
        unknown = [w for w in self.pl.p.unknown_words()
                   if w != self.np.noun and w not in self.np.mods and w not in places]
        if unknown:
            what = " ".join(unknown)
            raise Unsupported(
                f"unsupported: there is no {what!r} among the objects found ({names(self.sv.objects)}); "
                f"give its box or a point (LABEL=x0,y0,x1,y1 or LABEL@x,y in image pixels), or use a vision "
                "provider that names the objects it sees (openai, anthropic or gemini)",
                "missing",
                what,
            )

    def _thrown_at(self, anchor: Obj) -> tuple[tuple[float, float], str]:
        sv, size = self.sv, self.size
        y = anchor.cy - (0.1 * sv.H if sv.side else 0.0)
        x, y = self._free_start(anchor, y, size)
        dx, dy = anchor.cx - x, anchor.cy - y
        dist = math.hypot(dx, dy)
        # side view: a quick throw; top view: nothing slows it, so it arrives mid-animation
        flight = (0.6 if sv.side else 0.5 * SimSettings().steps * SimSettings().dt) / self.pl.adverb()
        if sv.side:
            flight = _flight_under_top(flight, dy / self.ppm, (y - 1.5 * size) / self.ppm)
        v = dist / self.ppm / flight * self.pl.strength
        vx, vy = v * dx / dist, v * dy / dist
        if sv.side:  # aim high enough that gravity brings it onto the target
            vy -= 0.5 * G * flight
        self.vel = (round(vx, 4), round(vy, 4), 0.0)
        gap = max(0.0, ray_box(x, y, dx / dist, dy / dist, anchor.box) - size / 2)
        self.exps.append(
            Expectation(
                kind=ExpectKind.moves,
                object_id=self.new_id,
                direction=Vec3(x=round(dx / dist, 4), y=round(dy / dist, 4), z=0.0),
                min_distance_px=round(max(3.0, 0.5 * gap), 1),
            )
        )
        self.exps.append(Expectation(kind=ExpectKind.collides, object_id=self.new_id, other_id=anchor.id))
        return (x, y), f"thrown from x={x:.0f} at {anchor.id}"

    def _dropped_on(self, anchor: Obj) -> tuple[tuple[float, float], str]:
        sv, size = self.sv, self.size
        if not sv.side:
            return self._clear_spot(anchor, size), f"placed on {anchor.id}"
        x, top = self._drop_column(anchor, size)
        # a visible drop -- at least 1.5 sizes, or 40% of the room above the target -- starting
        # inside the picture and under whatever is above the target there (the shelf over it)
        ceiling = self._ceiling(anchor, x, size, top)
        y = max(ceiling + size / 2 + 1, top - size / 2 - max(1.5 * size, 0.4 * (top - ceiling)))
        if top - ceiling < size:
            # the target's top is at the frame's edge (or right under something) everywhere
            self.pl.notes.append(f"{anchor.id}'s top is at the picture's edge: what lands on it is hardly seen")
        drop = top - (y + size / 2)
        if drop >= 4:
            self.exps.append(
                Expectation(
                    kind=ExpectKind.falls,
                    object_id=self.new_id,
                    min_distance_px=round(min(0.5 * size, 0.5 * drop), 1),
                )
            )
        self.exps.append(Expectation(kind=ExpectKind.collides, object_id=self.new_id, other_id=anchor.id))
        return (x, y), f"dropped onto {anchor.id}"

    def _ceiling(self, anchor: Obj, x: float, size: float, top: float) -> float:
        """The lowest row above ``top`` in the dropped thing's column that holds things: a
        shelf or table edge, or the base of an object there (0: the picture's top)."""
        half, rows = size / 2, [0.0]
        for s in self.sv.scene.surfaces if self.sv.scene is not None else []:
            a, b = s.segment.a, s.segment.b
            if s.kind not in ("wall", "frame") and min(a.x, b.x) - half <= x <= max(a.x, b.x) + half:
                rows.append(max(a.y, b.y) + s.segment.radius)
        rows += [o.box[3] for o in self.sv.objects if o is not anchor and o.box[0] - half < x < o.box[2] + half]
        return max((r for r in rows if r < top - 2), default=0.0)

    def _drop_column(self, anchor: Obj, size: float) -> tuple[float, float]:
        """Where over ``anchor`` to drop: a column of its visible upper surface (the mask's
        top, not its box) where the thing can rest -- flat across its footprint within its
        rolling resistance (:mod:`..physics.rest`), not a peak it would balance on or a notch
        it would wedge in -- with room above it inside the picture, near the middle; and the
        row it lands on there. Where nothing is flat, a column it rolls off from towards the
        picture's middle, off any peak (a drop right on an apex stays balanced only in a
        perfectly symmetric simulation). Columns with another object on top are left out (a
        ball dropped 'on the book' lands on the book, not on the block lying on it)."""
        x_clear = self._clear_column(anchor, size)
        prof = self._profile(anchor)
        if not prof or not self.sv.side:
            return x_clear, anchor.box[1]
        from ..physics.rest import Surface

        x0, x1 = anchor.box[0], anchor.box[2]
        seen = Surface.from_profile(prof, x0, x1)
        felt = self._round_top(anchor) or seen  # what the simulation's outline has there
        r = size / 2
        blocked = self._blocked(anchor, size)
        lo, hi = (x0 + r, x1 - r) if x1 - x0 > size else (x0, x1)
        best: tuple[float, float, float] | None = None
        step = max(1, int(r // 3))  # a third of its radius: finer finds no better spot, a big ball costs less
        for k in range(int(math.floor(lo)), int(math.ceil(hi)) + 1, step):
            x = k + 0.5
            if any(a < x < b for a, b in blocked):
                continue
            seat = felt.seat(x, r)
            if math.isnan(seat) or self._covered(anchor, x, size, seat + r):
                continue
            top = seat + r
            fall = min(top - size, 0.5 * size)  # half a size of fall in the picture is seen; more is no better
            # a landing at the frame's edge is out of sight: any seen one is better; one near the
            # target's top is 'on' it, not one down at its foot
            low = (top - anchor.box[1]) / max(anchor.box[3] - anchor.box[1], 1.0)
            cost = (self._rest_cost(seen, felt, x, r) + abs(x - (x0 + x1) / 2) / max(x1 - x0, 1.0) - fall / size
                    + 0.5 * low + (10.0 if fall < 0 else 0.0))
            if best is None or cost < best[0]:
                best = (cost, x, top)
        if best is None:
            return x_clear, anchor.box[1]
        return best[1], best[2]

    def _rest_cost(self, seen, felt, x: float, r: float) -> float:
        """How badly a thing dropped at ``x`` rests on the target: under 0.5 where it is flat
        under it both as the picture shows its top (``seen``) and as the simulation's outline
        has it (``felt``: a round thing's circle), the flatter the less; more where it rolls
        to a rest, rolls off (less towards the picture's middle than out at its edge) or
        stops balanced or wedged."""
        from ..physics.rest import PEAK, WEDGED, flat_tolerance, flat_under, judge, landing_reach, relief, roll

        rolling = self._rolling()

        circle = self._circle

        def flat(at: float) -> bool:
            if circle is not None:  # on a round thing it is held where its slope is within its rolling
                # resistance, a drop's margin in from there (a marble on a ball's top: nowhere)
                cx, R = circle
                if abs(at - cx) + landing_reach(r) - r > (R + r) * rolling:
                    return False
            return flat_under(felt, at, r, rolling) and flat_under(seen, at, r, rolling)

        if flat(x):
            reach = landing_reach(r)
            return 0.5 * relief(seen, x, reach) / flat_tolerance(reach, rolling)  # the flattest spot first
        kind, end = roll(felt, x, r, rolling, felt.x0, felt.x0 + len(felt.rows))
        if kind == "off":
            # towards the picture's middle, where it has room to stop in sight, not out at the edge
            half = self.sv.W / 2
            edge = 0.5 * (1.0 - min(end, self.sv.W - end, half) / half) + (1.0 if end < 3 * self.size or
                                                                             self.sv.W - end < 3 * self.size else 0.0)
            # landing on a face, clear of the apex: it rolls off at once, not after teetering
            teeter = 1.0 if judge(felt, x, r, rolling).kind == PEAK else 0.0
            return 2.0 + edge + teeter
        if kind in (PEAK, WEDGED) or not flat(end):
            return 4.0  # it would stop perched or wedged where nothing real holds it
        return 1.0 + min(1.0, abs(end - x) / max(4 * r, 1.0))

    def _round_top(self, anchor: Obj):
        """A round target's upper surface as the simulation has it: the circle of its area at
        its centroid (physics/shapes.py makes a round mask one), not the mask's flattened top."""
        from ..physics.rest import Surface

        scene = self.sv.scene
        o = next((o for o in scene.objects if o.id == anchor.id), None) if scene is not None else None
        if o is None or o.shape != "round" or o.area_px <= 0:
            return None
        R, cx, cy = math.sqrt(o.area_px / math.pi), o.centroid.x, o.centroid.y
        self._circle = (cx, R)
        xs = [x0 + 0.5 for x0 in range(int(math.floor(cx - R)), int(math.ceil(cx + R)))]
        rows = [cy - math.sqrt(max(0.0, R * R - (x - cx) ** 2)) for x in xs]
        return Surface.from_profile(rows, xs[0] - 0.5, xs[-1] + 0.5)

    def _rolling(self) -> float:
        """The rolling resistance a landing spot must hold against: a ball's and its target's;
        a flat-bottomed thing holds on what its friction holds."""
        if self._primitive() != "sphere":
            return 0.3
        target = materials.rolling_resistance(self.anchor.material if self.anchor is not None else None)
        return materials.rolling_resistance(self.thing.material) + target

    def _covered(self, anchor: Obj, x: float, size: float, top: float) -> bool:
        """Whether another object of the anchor's layer (the one the dropped thing falls in)
        reaches above the anchor's top under the thing's width there: it would land on that
        object first (a ball dropped 'on the shuttle' beside the astronaut hits her)."""
        scene, lo, hi = self.sv.scene, x - size / 2 - 1, x + size / 2 + 1
        for o in scene.objects if scene is not None else []:
            if o.id == anchor.id or o.layer != anchor.layer or not o.top_profile or o.box.x1 < lo or o.box.x0 > hi:
                continue
            band = o.box.width / len(o.top_profile)
            rows = [t for i, t in enumerate(o.top_profile)
                    if t >= 0 and lo < o.box.x0 + (i + 1) * band and o.box.x0 + i * band < hi]
            if rows and min(rows) < top - 1:
                return True
        return False

    def _profile(self, anchor: Obj) -> list[float]:
        scene = self.sv.scene
        if scene is None:
            return []
        o = next((o for o in scene.objects if o.id == anchor.id), None)
        if o is None:
            return []
        # where the user's box cut the object, its edge is the only top known: drop there (the
        # outcome checks then say the box cut it, and how to give one that takes in its top)
        return [o.box.y0 if t == TOP_CUT else t for t in o.top_profile]

    def _blocked(self, anchor: Obj, size: float) -> list[tuple[float, float]]:
        """x ranges over ``anchor`` where another object lies on top of it (with a margin: a
        thing dropped right by another's edge clips it and tips it)."""
        half = size / 2 + 1.0
        return [
            (o.box[0] - half, o.box[2] + half)
            for o in self.sv.objects
            if o is not anchor
            and o.cy < anchor.cy
            and o.box[3] <= anchor.box[1] + 0.3 * anchor.h
            and o.box[2] > anchor.box[0]
            and o.box[0] < anchor.box[2]
        ]

    def _beside(self, anchor: Obj) -> tuple[tuple[float, float], float, str]:
        sv, size = self.sv, self.size
        prep = self.beside[0].prep if self.beside else "next to"
        gap = 0.6 * (anchor.w + size) + 2
        right_full = anchor.cx + gap + size / 2 > sv.W
        x = (
            anchor.cx - gap
            if prep in ("left of", "to the left of") or (prep not in ("right of", "to the right of") and right_full)
            else anchor.cx + gap
        )
        depth = anchor.depth
        if prep in ("in front of", "behind"):
            x = anchor.cx
            depth = anchor.depth * (0.85 if prep == "in front of" else 1.15)
        y = (self._floor_at(x, anchor.box[3]) - size * self._aspect() / 2 - 1) if sv.side else anchor.cy
        if sv.side:
            self.exps.append(
                Expectation(
                    kind=ExpectKind.stays, object_id=self.new_id, min_distance_px=round(max(5.0, 0.5 * size), 1)
                )
            )
        return (x, y), depth, f"{prep} {anchor.id}"

    def _free(self, x: float, y: float) -> str:
        sv, new_id = self.sv, self.new_id
        how = (
            "placed at the centre"
            if not sv.side and self.sense.mode not in ("throw", "push", "roll")
            else "dropped from the top of the picture"
        )
        if sv.side:
            self.exps.append(
                Expectation(kind=ExpectKind.falls, object_id=new_id, min_distance_px=round(0.5 * self.size, 1))
            )
        probe = Obj(new_id, self.thing.name, (x - 1, y - 1, x + 1, y + 1), 1.0, 0, True, None, None, None)
        d, dh, _ = self.pl.direction(probe, self.refs, (0, 0, 0))
        if any(d) and self.throwing:
            short = min(sv.W, sv.H)
            n = math.hypot(*d) or 1.0
            v = 0.3 * self.pl.adverb() * short / self.ppm * self.pl.strength
            self.vel = (round(v * d[0] / n, 4), round(v * d[1] / n, 4), round(v * d[2] / n, 4))
            self.exps = [
                Expectation(
                    kind=ExpectKind.moves,
                    object_id=new_id,
                    direction=Vec3(x=d[0], y=d[1], z=d[2]),
                    min_distance_px=round(0.1 * short, 1),
                )
            ]
            how = f"thrown {dh}"
        return how

    def _primitive(self) -> str:
        # seen from above, a coin or a can is a disc
        return "sphere" if self.thing.primitive == "cylinder" and not self.sv.side else self.thing.primitive

    def _aspect(self) -> float:
        if self.cutout is not None:
            return self.cutout.h / self.cutout.w
        return 1.0 if self._primitive() == "sphere" else self.thing.aspect

    def _assemble(self, x: float, y: float, depth: float | None, targets: list[str], how: str) -> AnimationPlan:
        sv, th, pl = self.sv, self.thing, self.pl
        x = min(max(x, 1.0), sv.W - 1.0)
        mods = [m for m in self.np.mods if m not in L.DETERMINERS]
        label = (
            " ".join([*(m for m in mods if m not in L.SIZES and m not in th.name.split()), th.name]).strip()
            if self.cutout is None
            else " ".join([*mods, self.np.noun])
        )
        m = materials.material(th.material)
        mass = th.mass_kg * math.prod(L.SIZES.get(w, 1.0) ** 3 for w in mods)
        for w in mods:
            mass *= L.WEIGHT_ADJ.get(w, 1.0)
        elasticity = 0.85 if "bouncy" in mods else (th.elasticity if th.elasticity is not None else m.elasticity)
        cut = self.cutout
        spec = InsertSpec(
            object_id=self.new_id,
            label=label,
            sprite=SpriteKind.cutout if cut else SpriteKind.primitive,
            primitive=None if cut else Primitive(self._primitive()),
            color=None if cut else _hex(th.color),
            size_px=round(self.size, 1),
            aspect=round(self._aspect(), 3),
            source_object_id=cut.id if cut else None,
            position=Vec2(x=round(x, 1), y=round(y, 1)),
            depth=round(depth, 4) if depth else None,
        )
        phys = ObjectPhysics(
            object_id=self.new_id,
            mass_kg=round(materials.clamp_mass(mass), 3),
            friction=m.friction,
            elasticity=round(min(0.9, max(0.1, elasticity)), 3),
            material=m.name,
            initial_velocity=Vec3(x=self.vel[0], y=self.vel[1], z=self.vel[2]),
        )
        leave = self.sense.leaves_frame and self.anchor is None
        return AnimationPlan(
            instruction=pl.text,
            task_type=TaskType.insert,
            targets=targets,
            insert=spec,
            objects=[phys, *pl.all_physics()],
            expectations=self.exps,
            simulation=SimSettings(px_per_m=round(self.ppm, 3), allow_leave_frame=leave),
            rationale=f"offline: insert {label} ({m.name}, {phys.mass_kg} kg, {th.width_m * 100:.1f} cm = "
            f"{self.size:.0f} px), {how}",
        )

    # -- placement helpers -------------------------------------------------------------
    def _clear_column(self, anchor: Obj, size: float) -> float:
        """An x over ``anchor`` with nothing else on top of it there, by boxes alone."""
        blocked = self._blocked(anchor, size)
        if not blocked:
            return anchor.cx
        cands = (
            [anchor.cx] + [anchor.box[0] + size / 2 + k * (anchor.w - size) / 8 for k in range(9)]
            if anchor.w > size
            else [anchor.cx]
        )

        def clearance(x: float) -> float:
            return min(min(abs(x - lo), abs(x - hi)) if lo < x < hi else 1e9 for lo, hi in blocked)

        free = [x for x in cands if not any(lo < x < hi for lo, hi in blocked)]
        if free:
            return min(free, key=lambda x: abs(x - anchor.cx))
        return max(cands, key=clearance)

    def _clear_spot(self, anchor: Obj, size: float) -> tuple[float, float]:
        """Seen from above, a point of ``anchor`` that nothing lying on it covers (a ball
        dropped 'on the saucer' lands on the saucer's rim, not on the cup standing in its
        middle): inside the ellipse the box bounds, the thing's half size in from its edge,
        clear of the boxes of what lies on it; the nearest such point to its centre."""
        half = size / 2
        rx, ry = anchor.w / 2 - half, anchor.h / 2 - half
        others = [o.box for o in self.sv.objects if o is not anchor and _lies_on(o, anchor)
                  and o.box[0] < anchor.box[2] and o.box[2] > anchor.box[0] and o.box[1] < anchor.box[3]
                  and o.box[3] > anchor.box[1]]
        if rx <= 0 or ry <= 0 or not others:
            return anchor.cx, anchor.cy
        n = 12
        spots = [(anchor.cx + rx * i / n, anchor.cy + ry * j / n) for i in range(-n, n + 1) for j in range(-n, n + 1)
                 if (i * i + j * j) <= n * n]
        free = [(x, y) for x, y in spots
                if not any(b[0] - half < x < b[2] + half and b[1] - half < y < b[3] + half for b in others)]
        if not free:
            return anchor.cx, anchor.cy
        return min(free, key=lambda p: (p[0] - anchor.cx) ** 2 + (p[1] - anchor.cy) ** 2)

    def _free_start(self, anchor: Obj, y: float, size: float) -> tuple[float, float]:
        """Where to throw from: the far side of the picture from ``anchor``, moved inward
        until the thrown thing does not start inside another object."""
        W, H, half = self.sv.W, self.sv.H, size / 2 + 1
        far_left = anchor.cx > W / 2
        cands: list[tuple[float, float]] = []
        for left in (far_left, not far_left):
            cands += (
                [(half + k * (anchor.box[0] - half) / 10, y) for k in range(10)]
                if left
                else [(W - half - k * (W - half - anchor.box[2]) / 10, y) for k in range(10)]
            )
        cands.append((anchor.cx, half))  # from the top
        if not self.sv.side:
            cands.append((anchor.cx, H - half))  # from the bottom edge of a table seen from above
        free = [c for c in cands if self._is_free(anchor, c[0], c[1], half)]
        for c in free:
            if self._clear_path(anchor, c[0], c[1], half):
                return c
        if free:
            return free[0]
        return min(max(0.08 * W if far_left else 0.92 * W, half), W - half), y

    def _clear_path(self, anchor: Obj, x: float, y: float, half: float) -> bool:
        """Nothing of the anchor's layer lies between (x, y) and the anchor."""
        dx, dy = anchor.cx - x, anchor.cy - y
        n = math.hypot(dx, dy) or 1.0
        hit = ray_box(x, y, dx / n, dy / n, anchor.box)
        return not any(
            o is not anchor
            and o.layer == anchor.layer
            and ray_box(x, y, dx / n, dy / n, (o.box[0] - half, o.box[1] - half, o.box[2] + half, o.box[3] + half))
            < hit
            for o in self.sv.objects
        )

    def _is_free(self, anchor: Obj, x: float, y: float, half: float) -> bool:
        # only bodies of the anchor's layer can collide with the thrown thing
        return not any(
            o is not anchor
            and o.layer == anchor.layer
            and o.box[0] - half < x < o.box[2] + half
            and o.box[1] - half < y < o.box[3] + half
            for o in self.sv.objects
        ) and not (anchor.box[0] - half < x < anchor.box[2] + half and anchor.box[1] - half < y < anchor.box[3] + half)

    def _floor_at(self, x: float, default: float) -> float:
        """Row of the support under column x (ground/table/shelf), else ``default``."""
        rows = []
        for s in self.sv.scene.surfaces if self.sv.scene is not None else []:
            a, b = s.segment.a, s.segment.b
            if s.kind != "wall" and min(a.x, b.x) <= x <= max(a.x, b.x) and a.x != b.x:
                rows.append(a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x))
        below = [r for r in rows if r >= default - 2]
        return min(below) if below else default

    def _new_id(self, noun: str) -> str:
        ids = {o.id for o in self.sv.objects}
        base = "new_" + "".join(c if c.isalnum() else "_" for c in noun)
        if base not in ids:
            return base
        k = 2
        while f"{base}_{k}" in ids:
            k += 1
        return f"{base}_{k}"
