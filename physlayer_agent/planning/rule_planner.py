"""The deterministic offline planner: one sentence + a Scene -> an AnimationPlan, no model.

Three parts, each in its own module, data flowing one way:

* ``sentence.py`` parses: the verb, noun phrases with their modifiers, adverbs;
* ``resolver.py`` resolves the phrases to object ids (labels, ordinals, superlatives...);
* ``solver.py`` chooses speeds and forces from the intended outcome and the real scale;

and the task builders (``motion.py`` for control, ``insertion.py`` for insert, the removal
here) put them into a plan, with the instruction's predicates as ``plan.expectations`` so the
physics checks can verify that the motion happened.

When it cannot tell what is meant (an unknown verb, an object the scene lacks, "the cup"
with two cups) it returns ``unsupported`` with the reason instead of guessing.

>>> from physlayer_agent.planning.rule_planner import plan_instruction
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from .. import materials
from ..schema.plan import AnimationPlan, Expectation, ExpectKind, ObjectPhysics, RemoveSpec, SimSettings, TaskType
from ..schema.scene import Scene
from . import lexicon as L
from .resolver import Obj, Resolver, SceneView, names, view_of
from .sentence import NP, Parser, Unsupported, tokens

__all__ = ["OfflineResult", "plan_instruction", "tokens", "Planner"]


@dataclass
class OfflineResult:
    plan: AnimationPlan | None = None
    unsupported: str | None = None
    notes: list[str] = field(default_factory=list)
    travel: dict[str, float] = field(default_factory=dict)  # px each driven object should travel
    refusal: Unsupported | None = None  # the typed refusal behind ``unsupported``
    blocked: set[str] = field(default_factory=set)  # driven objects with something right in their way

    @property
    def ok(self) -> bool:
        return self.plan is not None


def plan_instruction(scene: Scene, instruction: str, strength: float = 1.0, hold: bool = False) -> OfflineResult:
    """Plan one instruction. ``strength`` scales every speed and force; ``hold`` pushes
    steadily instead of with one shove (the repair turns both)."""
    try:
        pl = Planner(view_of(scene), instruction, strength, hold)
        res = pl.run()
        res.travel, res.blocked = dict(pl.travel), set(pl.blocked)
        return res
    except Unsupported as e:
        return OfflineResult(unsupported=str(e), refusal=e)


Vec3 = tuple[float, float, float]


class Planner:
    def __init__(self, sv: SceneView, instruction: str, strength: float = 1.0, hold: bool = False):
        self.sv = sv
        self.text = instruction.strip()
        self.strength = strength
        self.hold = hold
        self.travel: dict[str, float] = {}
        self.blocked: set[str] = set()  # driven objects with something right in their way
        self.p = Parser(self.text, sv.is_noun)
        self.t = self.p.t
        self.resolver = Resolver(sv)
        self.notes = self.resolver.notes

    def has(self, *phrases: str) -> bool:
        return self.p.has(*phrases)

    def adverb(self) -> float:
        return self.p.adverb()

    def ppm(self, o: Obj | None) -> float:
        sv = self.sv
        if sv.depth_units == "m" and o is not None:
            return sv.focal / max(o.depth, 1e-3)
        return min(sv.W, sv.H) / 2.0  # relative depth: assume the picture spans about 2 m

    def resolve(self, np_: NP, pool: list[Obj] | None = None) -> list[Obj]:
        return self.resolver.resolve(np_, pool)

    # the run ------------------------------------------------------------------------
    def run(self) -> OfflineResult:
        from .insertion import build_insert
        from .motion import build_control

        if not self.t:
            raise Unsupported("unsupported: the instruction is empty")
        nps = self.p.phrases()
        stem, sense, vi = self.p.verb()
        things = [n for n in nps if n.kind == "thing"]
        things = self._subject_first(things, vi)
        direct = [n for n in things if n.prep is None and n.start > vi] or [n for n in things if n.prep is None]
        if not direct and sense.mode not in ("remove", "insert_only", "throw"):
            # "blow on the spoon", "press against the box": what the action is on is what moves
            on = [n for n in things if n.prep in ("on", "at", "against", "onto", "upon")]
            if on:
                direct = [dataclasses.replace(on[0], prep=None)]
                things = [n for n in things if n is not on[0]] + direct
        refs = [n for n in nps if n.prep is not None and n.kind != "thing"] + [n for n in things if n.prep is not None]
        if sense.mode == "remove":
            return self.remove(direct or things)
        if direct and sense.insert and self._inserts(direct[0]):
            return build_insert(self, stem, sense, direct[0], refs)
        return build_control(self, stem, sense, self.patients(direct), refs)

    def _subject_first(self, things: list[NP], vi: int) -> list[NP]:
        """'the cup slides off the saucer', 'make the cup slide off the saucer': the thing
        before the verb does it, and one right after its particle ('off', 'out of') is where
        it goes from -- not, as in 'knock off the spoon', the thing acted on."""
        t = self.t
        before = [n for n in things if n.prep is None and n.start < vi]
        if not before or not (before[0].start <= 1 or t[0] in L.CAUSATIVE):
            return things
        out = []
        for n in things:
            lead = t[n.start - 1] if n.start > 0 else ""
            lead = t[n.start - 2] if lead in L.DETERMINERS and n.start > 1 else lead
            if n.prep is None and n.start > vi and lead in ("off", "out", "from"):
                n = dataclasses.replace(n, prep="off")
            out.append(n)
        return out

    def _inserts(self, np_: NP) -> bool:
        """'drop a ball on the book' makes a new ball; 'drop the ball' moves the scene's ball."""
        if np_.det in L.INDEFINITE:
            return True
        known = self.resolver.tiers(np_.noun, self.sv.objects) if np_.noun != "*" else [self.sv.objects]
        return not known and (np_.noun in L.INSERTABLE or np_.noun in materials.THING_WORDS)

    def patients(self, direct: list[NP]) -> list[Obj]:
        if not direct:
            if self.has("everything", "all objects", "all the objects", "every object"):
                return [o for o in self.sv.objects if o.movable]
            movable = [o for o in self.sv.objects if o.movable]
            if len(movable) == 1 and self.has("it", "this", "that"):
                return movable
            unknown = self.p.unknown_words()
            if unknown and all(self.sv.is_noun(w) for w in unknown):  # named, but not as what moves
                raise Unsupported(f"unsupported: what should move? name it after the verb, e.g. '{self.t[0]} the "
                                  f"{unknown[0]} ...' or 'throw a ball at the {unknown[0]}'", "missing", unknown[0])
            if unknown:
                what = " ".join(unknown)
                raise Unsupported(
                    f"unsupported: there is no {what!r} in the scene; its objects are: {names(self.sv.objects)}",
                    "missing",
                    what,
                )
            raise Unsupported(f"unsupported: which object? name one of the scene's objects: {names(self.sv.objects)}")
        out: list[Obj] = []
        for n in direct:
            for o in self.resolve(n):
                if o not in out:
                    out.append(o)
        return out

    def ref_object(self, refs: list[NP], preps: tuple[str, ...]) -> tuple[NP, Obj | None] | None:
        for n in refs:
            if n.prep in preps:
                if n.kind == "thing":
                    return n, self.resolve(n)[0]
                return n, None
        return None

    # -- direction ---------------------------------------------------------------------
    def direction(self, patient: Obj, refs: list[NP], default: Vec3) -> tuple[Vec3, str, Obj | None]:
        """(direction, how it was found, object aimed at)."""
        for n in refs:
            if n.kind == "camera":
                if n.prep in ("away from",) or self.has("away from"):
                    return (0, 0, 1), "away from the camera", None
                return (0, 0, -1), "toward the camera", None
        aim = self.ref_object(refs, ("toward", "towards", "at", "into", "against", "to", "onto"))
        if aim and aim[1] is not None and aim[1] is not patient:
            return self._unit_to(patient, aim[1]), f"toward {aim[1].id}", aim[1]
        away = self.ref_object(refs, ("away from",))
        if away and away[1] is not None:
            d = self._unit_to(away[1], patient)
            return d, f"away from {away[1].id}", None
        if aim and aim[0].kind == "sky":
            return (0, -1, 0), "into the air", None
        corner = self._corner()
        if corner is not None:
            return corner
        words = self._direction_words()
        if words is not None:
            return words
        off = self.ref_object(refs, ("off", "off of", "out of", "from"))
        if off is not None:
            found = self._off(patient, *off)
            if found is not None:
                return found
        return default, "default for the verb", None

    @staticmethod
    def _unit_to(a: Obj, b: Obj) -> Vec3:
        dx, dy = b.cx - a.cx, b.cy - a.cy
        n = math.hypot(dx, dy)
        return (dx / n, dy / n, 0.0) if n > 1e-6 else (1.0, 0.0, 0.0)

    def _corner(self) -> tuple[Vec3, str, None] | None:
        import re

        m = re.search(
            r"\b(?:to|toward|towards|into) the (top|bottom|upper|lower)(?: (left|right))?\b", " ".join(self.t)
        )
        if not m:
            return None
        return (
            (
                1.0 if m.group(2) == "right" else -1.0 if m.group(2) == "left" else 0.0,
                -1.0 if m.group(1) in ("top", "upper") else 1.0,
                0.0,
            ),
            m.group(0),
            None,
        )

    def _direction_words(self) -> tuple[Vec3, str, None] | None:
        t = self.t
        vec = [0.0, 0.0, 0.0]
        found: list[str] = []
        for i, w in enumerate(t):
            if i in self.p.consumed or w not in L.DIRECTIONS or w in found:
                continue
            if (w == "back" and i > 0 and t[i - 1] == "the") or (w == "away" and i + 1 < len(t) and t[i + 1] == "from"):
                continue
            found.append(w)
            vec = [a + b for a, b in zip(vec, L.DIRECTIONS[w])]
        if self.has("to the front", "toward the front", "towards the front", "into the foreground"):
            vec[2] -= 1
            found.append("front")
        if self.has("into the background", "into the distance", "into the scene"):
            vec[2] += 1
            found.append("background")
        if found and any(vec):
            return L.on_the_table((vec[0], vec[1], vec[2]), self.sv.side), " ".join(found), None
        return None

    def _off(self, patient: Obj, n: NP, o: Obj | None) -> tuple[Vec3, str, None] | None:
        from .solver import support_of

        if n.kind == "frame":
            return self._to_nearest_edge(patient), "out of the picture", None
        if o is not None and o is not patient:
            if self.sv.side:
                return (1.0 if patient.cx >= o.cx else -1.0, 0, 0), f"off {o.id}", None
            return self._unit_to(o, patient), f"off {o.id}", None
        if n.kind == "support":
            sup = support_of(self.sv, patient)
            if sup is not None and sup.kind != "object":
                sx = -1.0 if patient.cx - sup.x0 < sup.x1 - patient.cx else 1.0
                return (sx, 0, 0), f"off the {n.noun} (nearer end)", None
            return self._to_nearest_edge(patient), f"off the {n.noun}", None
        return None

    def _to_nearest_edge(self, o: Obj) -> Vec3:
        return (-1.0, 0.0, 0.0) if o.cx < self.sv.W / 2 else (1.0, 0.0, 0.0)

    def to_centre(self, o: Obj) -> Vec3:
        return (1.0, 0.0, 0.0) if o.cx < self.sv.W / 2 else (-1.0, 0.0, 0.0)

    # -- properties --------------------------------------------------------------------
    def physics(self, o: Obj, mods: list[str] | None = None) -> ObjectPhysics:
        m = materials.material(o.material or materials.guess_material(o.label))
        mass = materials.typical_mass(o.label) or m.typical_mass
        elasticity = m.elasticity
        for w in mods or []:
            mass *= L.WEIGHT_ADJ.get(w, 1.0)
            if w == "bouncy":
                elasticity = 0.85
        return ObjectPhysics(
            object_id=o.id,
            mass_kg=round(materials.clamp_mass(mass), 3),
            friction=m.friction,
            elasticity=elasticity,
            material=m.name,
        )

    def all_physics(self) -> list[ObjectPhysics]:
        return [self.physics(o) for o in self.sv.objects if o.movable]

    # -- removal -----------------------------------------------------------------------
    def remove(self, nps: list[NP]) -> OfflineResult:
        if not nps and self.has("everything", "all objects", "all the objects", "every object"):
            nps = [NP(0, 0, "*", "everything", True, "all", [], None)]
        if not nps:
            raise Unsupported(
                "unsupported: remove what? name an object of the scene: " + ", ".join(o.id for o in self.sv.objects)
            )
        gone: list[Obj] = []
        for n in nps:
            for o in self.resolve(n):
                if o not in gone:
                    gone.append(o)
        exps = [Expectation(kind=ExpectKind.gone, object_id=o.id) for o in gone]
        fallers = self._fallers(gone) if self.sv.side else []
        for o, r in fallers:
            exps.append(
                Expectation(kind=ExpectKind.falls, object_id=o.id, min_distance_px=round(max(3.0, 0.3 * r.h), 1))
            )
        ids = [o.id for o in gone]
        why = f"offline: remove {', '.join(ids)}" + (
            f"; {', '.join(o.id for o, _ in fallers)} lose their support and fall" if fallers else ""
        )
        plan = AnimationPlan(
            instruction=self.text,
            task_type=TaskType.remove,
            targets=ids,
            remove=RemoveSpec(object_ids=ids),
            objects=[p for p in self.all_physics() if p.object_id not in ids],
            expectations=exps,
            simulation=SimSettings(px_per_m=round(self.ppm(gone[0]), 3)),
            rationale=why,
        )
        return OfflineResult(plan=plan, notes=self.notes)

    def _fallers(self, gone: list[Obj]) -> list[tuple[Obj, Obj]]:
        """Objects resting on a removed one (and on nothing that stays)."""
        out: list[tuple[Obj, Obj]] = []
        for r in gone:
            for o in self.sv.objects:
                if o in gone or not o.movable or o.cy >= r.cy or any(o is f for f, _ in out):
                    continue
                overlap = min(o.box[2], r.box[2]) - max(o.box[0], r.box[0])
                if overlap > 0.3 * o.w and r.box[1] - 0.05 * self.sv.H <= o.box[3] <= r.box[1] + 0.3 * r.h:
                    out.append((o, r))
        return out
