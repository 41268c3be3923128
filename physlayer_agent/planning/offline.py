"""The deterministic offline planner: one sentence + a scene -> an AnimationPlan, no model.

It reads the sentence the way the prompt asks an LLM to: a verb gives the task type and the
kind of motion, noun phrases ("the left cup", "a red rubber ball") give object ids through
the scene's labels, colours, shapes and positions, direction words and adverbs ("toward the
camera", "gently") give vectors and magnitudes, and the material table gives properties
inside the allowed ranges. It also writes the instruction's predicates as
``plan.expectations`` so the physics checks can verify that the motion happened.

When it cannot tell what is meant (an unknown verb, an object the scene lacks, "the cup"
with two cups) it returns ``unsupported`` with the reason instead of guessing.

>>> from physlayer_agent.planning.offline import plan_instruction
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

from .. import materials
from ..schema.plan import (
    Action,
    AnimationPlan,
    ControlSpec,
    Expectation,
    InsertSpec,
    ObjectPhysics,
    RemoveSpec,
    SimSettings,
)
from ..schema.scene import Scene
from . import lexicon as L

__all__ = ["OfflineResult", "plan_instruction", "tokens"]

G = 9.81
MOVE_TIME_S = 1.0  # a push should read as "travelled this far in about a second"


@dataclass
class OfflineResult:
    plan: AnimationPlan | None = None
    unsupported: str | None = None
    notes: list[str] = field(default_factory=list)
    refusal: Unsupported | None = None  # the typed refusal behind ``unsupported``

    @property
    def ok(self) -> bool:
        return self.plan is not None


class Unsupported(Exception):
    """A refusal. ``kind`` says what a person would ask back: ``ambiguous`` (which of
    ``candidates``, object ids, is meant by ``subject``), ``missing`` (no ``subject`` in the
    scene), ``task`` (no supported action) or ``other``."""

    def __init__(self, message: str, kind: str = "other", subject: str = "", candidates: tuple[str, ...] = ()):
        super().__init__(message)
        self.kind, self.subject, self.candidates = kind, subject, tuple(candidates)


# -- the scene as the planner sees it ---------------------------------------------------
@dataclass
class Obj:
    id: str
    label: str
    box: tuple[float, float, float, float]
    depth: float
    layer: int
    movable: bool
    material: str | None
    color: str | None
    shape: str | None
    nouns: set[str] = field(default_factory=set)
    words: set[str] = field(default_factory=set)

    @property
    def cx(self) -> float:
        return (self.box[0] + self.box[2]) / 2

    @property
    def cy(self) -> float:
        return (self.box[1] + self.box[3]) / 2

    @property
    def w(self) -> float:
        return self.box[2] - self.box[0]

    @property
    def h(self) -> float:
        return self.box[3] - self.box[1]

    @property
    def area(self) -> float:
        return self.w * self.h


@dataclass
class SceneView:
    W: int
    H: int
    view: str
    focal: float
    depth_units: str
    objects: list[Obj]
    supports: list[dict[str, Any]]

    @property
    def side(self) -> bool:
        return self.view == "side"

    def nouns(self) -> set[str]:
        return set().union(*(o.nouns for o in self.objects)) if self.objects else set()


_MODIFIERS = L.COLOURS | L.SHAPES | set(L.SIZES) | set(L.MATERIAL_ADJ) | set(L.WEIGHT_ADJ) | L.DETERMINERS | {"of", "with", "and", "on", "in", "a"}


def _canon_word(w: str) -> str:
    return L.SYNONYMS.get(w, w)


def _label_nouns(label: str, oid: str) -> tuple[set[str], set[str]]:
    """The label's head noun (last content word before a preposition: 'astronaut in a suit'
    -> astronaut, 'launch tower' -> tower) and the id's word; every word for qualifiers."""
    toks = tokens(label)
    cut = next((i for i, w in enumerate(toks) if w in ("in", "with", "of", "on", "at", "from", "near") and i > 0), len(toks))
    content = [w for w in toks[:cut] if w not in _MODIFIERS and not w.isdigit()]
    nouns = {_canon_word(_singular(content[-1]))} if content else set()
    for part in re.split(r"[_.\-\d]+", oid.lower()):
        if part and part not in _MODIFIERS:
            nouns.add(_canon_word(part))
    words = set(toks)
    return nouns, words | {_canon_word(w) for w in words}


def _singular(w: str) -> str:
    if w.endswith("ies") and len(w) > 4:
        return w[:-3] + "y"
    if w.endswith(("ches", "shes", "xes", "sses")):
        return w[:-2]
    if w.endswith("s") and not w.endswith("ss") and len(w) > 3:
        return w[:-1]
    return w


def view_of(scene: Scene | dict[str, Any]) -> SceneView:
    """From a Scene, or from the summary the prompt carries (what the offline provider sees)."""
    if isinstance(scene, Scene):
        from .prompt import scene_summary

        scene = scene_summary(scene)
    objs = []
    for o in scene["objects"]:
        nouns, words = _label_nouns(o["label"], o["id"])
        objs.append(Obj(o["id"], o["label"], tuple(float(v) for v in o["box"]), float(o["depth"]), int(o.get("layer", 0)),
                        bool(o.get("movable", True)), o.get("material"), o.get("color"), o.get("shape"), nouns, words))
    return SceneView(int(scene["image"]["width"]), int(scene["image"]["height"]), str(scene.get("view", "side")),
                     float(scene.get("camera", {}).get("focal_px", max(scene["image"]["width"], scene["image"]["height"]))),
                     str(scene.get("depth_units", "m")), objs, list(scene.get("supports", [])))


# -- sentence -> tokens -> phrases --------------------------------------------------------
def tokens(text: str) -> list[str]:
    t = text.lower()
    t = re.sub(r"(counter|anti)[\s-]+clockwise", r"\1clockwise", t)
    t = re.sub(r"'s\b", "", t)
    t = re.sub(r"[^a-z0-9]+", " ", t)
    return t.split()


@dataclass
class NP:
    start: int
    end: int  # index of the head noun
    noun: str  # canonical
    word: str  # as written
    plural: bool
    det: str | None
    mods: list[str]
    prep: str | None
    post: str | None = None  # "left" from "the cup on the left"
    kind: str = "thing"  # thing | support | camera | frame | sky


_POST = {
    ("on", "the", "left"): "left", ("on", "the", "right"): "right", ("in", "front"): "front",
    ("in", "the", "front"): "front", ("at", "the", "back"): "back", ("in", "the", "back"): "back",
    ("in", "the", "middle"): "middle", ("in", "the", "background"): "back", ("in", "the", "foreground"): "front",
    ("at", "the", "front"): "front", ("on", "top"): "top", ("at", "the", "top"): "top", ("at", "the", "bottom"): "bottom",
}
_ADJ_NOUN = L.COLOURS | set(L.MATERIAL_ADJ) | {"light"}  # words that are adjectives when a noun follows
_ADJECTIVES = L.COLOURS | L.SHAPES | set(L.SIZES) | set(L.MATERIAL_ADJ) | set(L.WEIGHT_ADJ)


class Parser:
    def __init__(self, sv: SceneView, text: str):
        self.sv = sv
        self.t = tokens(text)
        self.scene_nouns = sv.nouns()
        self.consumed: set[int] = set()

    def noun_kind(self, i: int) -> tuple[str, str, bool] | None:
        """(canonical noun, kind, plural) when token i is a noun the planner can use."""
        w = self.t[i]
        nxt = self.t[i + 1] if i + 1 < len(self.t) else None
        prev = self.t[i - 1] if i > 0 else None
        if w in _ADJ_NOUN:
            j = i + 1
            while j < len(self.t) and self.t[j] in _ADJECTIVES:
                j += 1
            if j < len(self.t) and self._is_noun_word(self.t[j]):
                return None  # "orange round object", "stone block": an adjective here
        if w == "can" and prev not in (L.DETERMINERS | L.COLOURS | set(L.SIZES) | set(L.MATERIAL_ADJ)):
            return None
        if w in ("back", "front", "top", "bottom", "left", "right", "middle") :
            return None
        for cand, plural in ((w, False), (_singular(w), w != _singular(w))):
            c = _canon_word(cand)
            if cand in L.GENERIC:
                if cand == "one" and nxt is not None and self._is_noun_word(nxt):
                    return None  # "one ball": a number
                return "*", "thing", plural
            if c in self.scene_nouns or cand in self.scene_nouns:
                return (c if c in self.scene_nouns else cand), "thing", plural
            if cand in L.INSERTABLE or c in L.INSERTABLE:
                return (cand if cand in L.INSERTABLE else c), "thing", plural
            if cand in L.SUPPORT_WORDS:
                return L.SUPPORT_WORDS[cand], "support", plural
            if cand in L.CAMERA_WORDS:
                return "camera", "camera", False
            if cand in L.FRAME_WORDS:
                return "frame", "frame", False
            if cand in L.SKY_WORDS:
                return "sky", "sky", False
        return None

    def _is_noun_word(self, w: str) -> bool:
        s = _singular(w)
        return any(x in self.scene_nouns or x in L.INSERTABLE or x in L.GENERIC for x in (w, s, _canon_word(w), _canon_word(s)))

    def phrases(self) -> list[NP]:
        t, out = self.t, []
        i = 0
        while i < len(t):
            nk = self.noun_kind(i)
            if nk is None or (i + 1 < len(t) and nk[1] == "thing" and self.noun_kind(i + 1) is not None
                              and self.noun_kind(i + 1)[1] == "thing"):
                i += 1  # "coffee cup": the first noun modifies the second
                continue
            noun, kind, plural = nk
            j, mods, det = i - 1, [], None
            while j >= 0:
                w = t[j]
                if w in L.DETERMINERS:
                    det = w
                    j -= 1
                    break
                if w in L.VERBS or w in L.UNSUPPORTED_VERBS or w in ("and", "or", "then", "of") or self._prep_ending(j):
                    break
                if self.noun_kind(j) is not None and self.noun_kind(j)[1] != "thing":
                    break
                mods.append(w)
                j -= 1
                if len(mods) > 4:
                    break
            prep = self._prep_ending(j)
            if prep in L.PARTICLES and j >= 1 and _verb_stem(t[j - 1]) in L.VERBS:
                prep = None  # "tip over the motorcycle": over belongs to the verb
            post = None
            for pat, q in _POST.items():
                if tuple(t[i + 1 : i + 1 + len(pat)]) == pat:
                    post = q
                    self.consumed.update(range(i + 1, i + 1 + len(pat)))
                    break
            start = j + 1
            self.consumed.update(range(start, i + 1))
            out.append(NP(start, i, noun, t[i], plural, det, list(reversed(mods)), prep, post, kind))
            i += 1
        return out

    def _prep_ending(self, j: int) -> str | None:
        if j < 0:
            return None
        for p in L.PREPOSITIONS:
            words = p.split()
            if j - len(words) + 1 >= 0 and self.t[j - len(words) + 1 : j + 1] == words:
                return p
        return None


def _verb_stem(w: str) -> str | None:
    table = L.VERBS.keys() | L.UNSUPPORTED_VERBS.keys()
    cands = [w]
    if w.endswith("ing"):
        cands += [w[:-3], w[:-3] + "e", w[:-4]]
    if w.endswith("ed"):
        cands += [w[:-2], w[:-1], w[:-3]]
    if w.endswith("es"):
        cands += [w[:-2], w[:-1]]
    elif w.endswith("s"):
        cands += [w[:-1]]
    for c in cands:
        if c in table:
            return c
    return None


def _ray_box(x: float, y: float, ux: float, uy: float, box) -> float:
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


# -- the planner ------------------------------------------------------------------------
def plan_instruction(scene: Scene | dict[str, Any], instruction: str, strength: float = 1.0) -> OfflineResult:
    """Plan one instruction. ``strength`` scales every speed (the repair loop turns it)."""
    try:
        return _Planner(view_of(scene), instruction, strength).run()
    except Unsupported as e:
        return OfflineResult(unsupported=str(e), refusal=e)


class _Planner:
    def __init__(self, sv: SceneView, instruction: str, strength: float):
        self.sv = sv
        self.text = instruction.strip()
        self.strength = strength
        self.p = Parser(sv, self.text)
        self.t = self.p.t
        self.notes: list[str] = []

    # helpers ------------------------------------------------------------------------
    def has(self, *phrases: str) -> bool:
        s = " " + " ".join(self.t) + " "
        return any(f" {p} " in s for p in phrases)

    def adverb(self) -> float:
        f, t = 1.0, self.t
        for i, w in enumerate(t):
            if w in L.ADVERBS and i not in self.p.consumed:
                if w == "little" and not (i > 0 and t[i - 1] == "a"):
                    continue
                if w == "bit" and not (i > 0 and t[i - 1] == "a"):
                    continue
                k = L.ADVERBS[w]
                if i > 0 and t[i - 1] in L.INTENSIFIERS:
                    k = k**1.5
                f *= k
        return min(max(f, 0.1), 4.0)

    def ppm(self, o: Obj | None) -> float:
        sv = self.sv
        if sv.depth_units == "m" and o is not None:
            return sv.focal / max(o.depth, 1e-3)
        return min(sv.W, sv.H) / 2.0  # relative depth: assume the picture spans about 2 m

    def resolve(self, np_: NP, pool: list[Obj] | None = None) -> list[Obj]:
        objs = [o for o in (pool or self.sv.objects) if np_.noun == "*" or np_.noun in o.nouns]
        if not objs:
            names = ", ".join(f"{o.id} ({o.label})" for o in self.sv.objects) or "none"
            raise Unsupported(f"unsupported: there is no {np_.word!r} in the scene; its objects are: {names}",
                              "missing", np_.word)
        for m in np_.mods:
            attr = None
            if m in L.COLOURS:
                attr = [o for o in objs if (o.color or "").lower() == m or m in o.words]
            elif m in L.SHAPES:
                attr = [o for o in objs if (o.shape or "").lower() == m or m in o.words]
            elif m in L.MATERIAL_ADJ:
                attr = [o for o in objs if (o.material or "") == L.MATERIAL_ADJ[m] or m in o.words]
            if attr is not None:
                if not attr:
                    have = ", ".join(f"{o.id} ({o.label})" for o in objs)
                    raise Unsupported(f"unsupported: no {m} {np_.word} in the scene; the {np_.word}s are: {have}")
                objs = attr
        quals = [m for m in np_.mods if m in L.POSITIONS] + ([np_.post] if np_.post else [])
        if np_.plural or np_.det in ("both", "all", "every", "each", "these", "those", "two"):
            return objs
        for q in quals:
            axis, sign = L.POSITIONS[q]
            if len(objs) <= 1:
                break
            key = {"x": lambda o: o.cx, "y": lambda o: o.cy, "z": lambda o: o.depth, "area": lambda o: o.area}.get(axis)
            if key is None:  # middle: closest to the median x
                mid = sorted(o.cx for o in objs)[len(objs) // 2]
                objs = [min(objs, key=lambda o: abs(o.cx - mid))]
            else:
                objs = [max(objs, key=key) if sign > 0 else min(objs, key=key)]
        if len(objs) > 1:
            which = " or ".join(f"{o.id} ({o.label}, x={o.cx:.0f})" for o in objs)
            raise Unsupported(f"unsupported: {np_.word!r} is ambiguous: {which}; "
                              f"say which (e.g. 'the left {np_.word}')", "ambiguous", np_.word, tuple(o.id for o in objs))
        return objs

    def verb(self) -> tuple[str, L.VerbSense, int]:
        t = self.t
        if self.has("take off", "takes off", "blast off", "lift off", "lifts off") and not re.search(
                r"\b(take|takes) off (the|a|an|this|that|its|his|her|my)\b", " ".join(t)):
            i = next(k for k, w in enumerate(t) if w in ("take", "takes", "blast", "lift", "lifts"))
            return "launch", L.VERBS["launch"], i  # "the rocket takes off": a launch, not a removal
        if self.has("rid of") or self.has("take away", "take out", "take off") or re.search(r"\btake\b.*\baway\b", " ".join(t)):
            return "remove", L.VERBS["remove"], t.index("take") if "take" in t else t.index("rid")
        if self.has("let go of", "let go"):
            return "release", L.VERBS["release"], t.index("let")
        if self.has("turn on", "turn off", "switch on", "switch off"):
            raise Unsupported("unsupported: switching things on or off is not a physical motion")
        for i, w in enumerate(t):
            stem = _verb_stem(w)
            if stem is None:
                continue
            if stem in L.UNSUPPORTED_VERBS and i not in self.p.consumed:
                raise Unsupported(f"unsupported: '{w}': {L.UNSUPPORTED_VERBS[stem]}", "task", w)
            if stem in L.VERBS and (i not in self.p.consumed or stem in ("drop", "push", "roll", "spin", "fall")):
                if self.p.noun_kind(i) is not None and self.p.noun_kind(i)[1] == "thing" and i > 0 and t[i - 1] in L.DETERMINERS:
                    continue  # "the drop": a noun here
                return stem, L.VERBS[stem], i
        if self.text.endswith("?") or (t and t[0] in ("what", "why", "how", "who", "where", "when", "which", "is", "are", "does", "do")):
            raise Unsupported("unsupported: this is a question, not an instruction to animate")
        raise Unsupported("unsupported: no action I know in this sentence; try push/pull/throw/lift/drop/spin/roll "
                          "an object, add or drop a new object ('drop a ball on the book'), or remove an object",
                          "task")

    # the run ------------------------------------------------------------------------
    def run(self) -> OfflineResult:
        if not self.t:
            raise Unsupported("unsupported: the instruction is empty")
        nps = self.p.phrases()
        stem, sense, vi = self.verb()
        things = [n for n in nps if n.kind == "thing"]
        direct = [n for n in things if n.prep is None and n.start > vi] or [n for n in things if n.prep is None]
        refs = [n for n in nps if n.prep is not None]
        if sense.mode == "remove":
            return self.remove(direct or things)
        if direct and sense.insert and (direct[0].det in L.INDEFINITE or
                                        (direct[0].noun not in self.p.scene_nouns and direct[0].noun in L.INSERTABLE)):
            return self.insert(stem, sense, direct[0], refs)
        patients = self.patients(direct)
        return self.control(stem, sense, patients, refs)

    def patients(self, direct: list[NP]) -> list[Obj]:
        if not direct:
            if self.has("everything", "all objects", "all the objects", "every object"):
                return [o for o in self.sv.objects if o.movable]
            movable = [o for o in self.sv.objects if o.movable]
            if len(movable) == 1 and self.has("it", "this", "that"):
                return movable
            names = ", ".join(f"{o.id} ({o.label})" for o in self.sv.objects) or "none"
            unknown = [w for w in self.t if w not in L.DETERMINERS and w not in L.POLITE and w not in L.STOPWORDS
                       and _verb_stem(w) is None and w not in L.DIRECTIONS and w not in L.ADVERBS and w not in _ADJECTIVES
                       and w not in L.PARTICLES and w not in L.CAUSATIVE and w not in {p for q in L.PREPOSITIONS for p in q.split()}]
            if unknown:
                what = " ".join(unknown)
                raise Unsupported(f"unsupported: there is no {what!r} in the scene; its objects are: {names}",
                                  "missing", what)
            raise Unsupported(f"unsupported: which object? name one of the scene's objects: {names}")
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
    def direction(self, patient: Obj, refs: list[NP], default: tuple[float, float, float]) -> tuple[tuple[float, float, float], str, Obj | None]:
        """(direction, how it was found, object aimed at)."""
        t = self.t
        for n in refs:
            if n.kind == "camera":
                if n.prep in ("away from",) or self.has("away from"):
                    return (0, 0, 1), "away from the camera", None
                return (0, 0, -1), "toward the camera", None
        aim = self.ref_object(refs, ("toward", "towards", "at", "into", "against", "to", "onto"))
        if aim and aim[1] is not None and aim[1] is not patient:
            o = aim[1]
            dx, dy = o.cx - patient.cx, o.cy - patient.cy
            n = math.hypot(dx, dy) or 1.0
            return (dx / n, dy / n, 0.0), f"toward {o.id}", o
        away = self.ref_object(refs, ("away from",))
        if away and away[1] is not None:
            o = away[1]
            dx, dy = patient.cx - o.cx, patient.cy - o.cy
            n = math.hypot(dx, dy) or 1.0
            return (dx / n, dy / n, 0.0), f"away from {o.id}", None
        if aim and aim[0].kind == "sky":
            return (0, -1, 0), "into the air", None
        m = re.search(r"\b(?:to|toward|towards|into) the (top|bottom|upper|lower)(?: (left|right))?\b", " ".join(t))
        if m:  # "toward the top right": a corner of the picture
            return (1.0 if m.group(2) == "right" else -1.0 if m.group(2) == "left" else 0.0,
                    -1.0 if m.group(1) in ("top", "upper") else 1.0, 0.0), m.group(0), None
        vec = [0.0, 0.0, 0.0]
        found = []
        for i, w in enumerate(t):
            if i in self.p.consumed or w not in L.DIRECTIONS:
                continue
            if w == "back" and i > 0 and t[i - 1] in ("the",):
                continue
            if w == "away" and i + 1 < len(t) and t[i + 1] == "from":
                continue
            d = L.DIRECTIONS[w]
            if w in found:
                continue
            found.append(w)
            vec = [a + b for a, b in zip(vec, d)]
        if self.has("to the front", "toward the front", "towards the front", "into the foreground"):
            vec[2] -= 1
            found.append("front")
        if self.has("into the background", "into the distance", "into the scene"):
            vec[2] += 1
            found.append("background")
        if found and any(vec):
            return tuple(vec), " ".join(found), None  # type: ignore[return-value]
        off = self.ref_object(refs, ("off", "off of", "out of", "from"))
        if off is not None:
            n, o = off
            if n.kind == "frame":
                return self._to_nearest_edge(patient), "out of the picture", None
            if o is not None and o is not patient:
                if self.sv.side:
                    sx = 1.0 if patient.cx >= o.cx else -1.0
                    return (sx, 0, 0), f"off {o.id}", None
                dx, dy = patient.cx - o.cx, patient.cy - o.cy
                nn = math.hypot(dx, dy)
                if nn < 1e-6:
                    dx, dy, nn = 1.0, 0.0, 1.0
                return (dx / nn, dy / nn, 0.0), f"off {o.id}", None
            if n.kind == "support":
                seg = self._support(n.noun)
                if seg is not None:
                    (ax, _), (bx, _) = seg
                    left, right = min(ax, bx), max(ax, bx)
                    sx = -1.0 if patient.cx - left < right - patient.cx else 1.0
                    return (sx, 0, 0), f"off the {n.noun} (nearer end)", None
                return self._to_nearest_edge(patient), f"off the {n.noun}", None
        return default, "default for the verb", None

    def _support(self, kind: str):
        for s in self.sv.supports:
            if s.get("kind") == kind:
                return tuple(s["from"]), tuple(s["to"])
        return None

    def _to_nearest_edge(self, o: Obj) -> tuple[float, float, float]:
        return (-1.0, 0.0, 0.0) if o.cx < self.sv.W / 2 else (1.0, 0.0, 0.0)

    def _to_centre(self, o: Obj) -> tuple[float, float, float]:
        return (1.0, 0.0, 0.0) if o.cx < self.sv.W / 2 else (-1.0, 0.0, 0.0)

    # -- properties --------------------------------------------------------------------
    def physics(self, o: Obj, mods: list[str] | None = None, material_name: str | None = None) -> ObjectPhysics:
        name = material_name or o.material or materials.guess_material(o.label)
        m = materials.material(name)
        mass = m.typical_mass
        elasticity = m.elasticity
        for w in (mods or []):
            mass *= L.WEIGHT_ADJ.get(w, 1.0)
            if w == "bouncy":
                elasticity = 0.85
        return ObjectPhysics(object_id=o.id, mass_kg=round(materials.clamp_mass(mass), 3), friction=m.friction,
                             elasticity=elasticity, material=m.name)

    def all_physics(self, extra_mods: dict[str, list[str]]) -> list[ObjectPhysics]:
        return [self.physics(o, extra_mods.get(o.id)) for o in self.sv.objects if o.movable]

    # -- task builders -----------------------------------------------------------------
    def remove(self, nps: list[NP]) -> OfflineResult:
        if not nps and self.has("everything", "all objects", "all the objects", "every object"):
            nps = [NP(0, 0, "*", "everything", True, "all", [], None)]
        if not nps:
            raise Unsupported("unsupported: remove what? name an object of the scene: " + ", ".join(o.id for o in self.sv.objects))
        gone: list[Obj] = []
        for n in nps:
            for o in self.resolve(n):
                if o not in gone:
                    gone.append(o)
        exps = [Expectation(kind="gone", object_id=o.id) for o in gone]
        fallers = []
        if self.sv.side:
            for r in gone:
                for o in self.sv.objects:
                    if o in gone or not o.movable or o.cy >= r.cy:
                        continue
                    overlap = min(o.box[2], r.box[2]) - max(o.box[0], r.box[0])
                    if overlap > 0.3 * o.w and r.box[1] - 0.05 * self.sv.H <= o.box[3] <= r.box[1] + 0.3 * r.h:
                        fallers.append(o)
                        exps.append(Expectation(kind="falls", object_id=o.id, min_distance_px=round(max(3.0, 0.3 * r.h), 1)))
        ids = [o.id for o in gone]
        why = f"offline: remove {', '.join(ids)}" + (f"; {', '.join(o.id for o in fallers)} lose their support and fall" if fallers else "")
        plan = AnimationPlan(instruction=self.text, task_type="remove", targets=ids, remove=RemoveSpec(object_ids=ids),
                             objects=[p for p in self.all_physics({}) if p.object_id not in ids], expectations=exps,
                             simulation=SimSettings(px_per_m=round(self.ppm(gone[0]), 3)), rationale=why)
        return OfflineResult(plan=plan, notes=self.notes)

    def speeds(self, o: Obj, direction: tuple[float, float, float], travel_px: float, mu: float) -> tuple[float, float, float]:
        """m/s so that ``o`` covers about ``travel_px`` along the planar part of ``direction``
        (sliding friction taken into account on a side view) and moves a fraction of its depth
        along z."""
        sv, ppm = self.sv, self.ppm(o)
        dx, dy, dz = direction
        n = math.hypot(dx, dy)
        vx = vy = vz = 0.0
        if n > 1e-9:
            d_m = travel_px / ppm
            # in a top view nothing slows a body down: cover the travel over the whole animation
            v = d_m / (MOVE_TIME_S if sv.side else SimSettings().steps * SimSettings().dt)
            if sv.side and abs(dy) / n < 0.5:  # sliding on a support: friction eats speed
                v = max(v, math.sqrt(2 * max(mu, 0.05) * G * d_m))
            vx, vy = v * dx / n, v * dy / n
            if sv.side and dy < 0:  # going up against gravity: rise by the planar share of travel
                vy = -math.sqrt(2 * G * d_m * abs(dy) / n) - 0.0
        if dz:
            frac = min(0.6, 0.35 * self.adverb() * self.strength)
            total_s = SimSettings().steps * SimSettings().dt
            vz = math.copysign(frac * o.depth / total_s, dz)
        vx, vy, vz = (max(-50.0, min(50.0, v * (self.strength if k < 2 else 1.0))) for k, v in enumerate((vx, vy, vz)))
        return round(vx, 4), round(vy, 4), round(vz, 4)

    def control(self, stem: str, sense: L.VerbSense, patients: list[Obj], refs: list[NP]) -> OfflineResult:
        sv = self.sv
        fixed = [o for o in patients if not o.movable]
        if fixed:
            raise Unsupported(f"unsupported: {fixed[0].id} ({fixed[0].label}) is fixed in place (movable=false); "
                              "it can be removed, or something can be thrown at it")
        mode = sense.mode
        if stem == "knock" and self.has("knock over", "knock down") or self.has("tip over", "push over", "fall over"):
            mode = "topple"
        if mode == "drop" and stem in ("place", "put", "add", "insert", "spawn", "dump"):
            raise Unsupported(f"unsupported: '{stem} the {patients[0].id}' moves an object somewhere without a physical cause; "
                              "push, throw or drop it instead")
        if mode == "drop" and not sv.side:
            raise Unsupported("unsupported: the photo is a top view (gravity points into the picture), so nothing can fall "
                              "across it; push or slide the object instead")
        f = self.adverb()
        short = min(sv.W, sv.H)
        actions: list[Action] = []
        exps: list[Expectation] = []
        leave = sense.leaves_frame or self.has("out of the picture", "out of the frame", "out of the image", "off the screen", "out of view")
        mods = {o.id: [] for o in patients}
        phys = self.all_physics(mods)
        by_id = {p.object_id: p for p in phys}
        what = []
        for o in patients:
            p = by_id[o.id]
            mu = p.friction * 0.6
            if mode in ("push", "roll", "topple", "bounce", "flip"):
                # a bounce starts with a hop: a resting object cannot be sent down into its support
                default = ((0, -1, 0) if sv.side else (0, 0, -1)) if mode == "bounce" else self._to_centre(o)
                if mode == "flip":
                    default = (0, -1, 0) if sv.side else (0, 0, -1)
            elif mode == "pull":
                default = (0, 0, -1)
            elif mode == "throw":
                default = self._to_centre(o)
            elif mode == "lift":
                default = (0, -1, 0) if sv.side else (0, 0, -1)
            else:
                default = (0, 0, 0)
            d, how, aim = self.direction(o, refs, default)
            travel = sense.frac * f * short
            if "off" in how:  # must reach the edge first
                travel = max(travel, 1.3 * self._edge_distance(o, d)) if sv.side else max(travel, 1.2 * max(o.w, o.h))
                leave = leave or sv.side
            if aim is not None:
                travel = max(travel, 1.1 * math.hypot(aim.cx - o.cx, aim.cy - o.cy))
            # a named thing (a cup) is what its noun says; only an unnamed one ("red round object")
            # is judged by its outline
            rolls = "ball" in o.nouns or (o.shape == "round" and set(o.nouns) <= {"object", "thing", "shape"})
            if sv.side and rolls and abs(d[0]) > 0.5 and mode in ("push", "roll", "throw"):
                leave = True  # nothing stops a rolling ball on a flat support: it may roll out of the picture
            if mode == "bounce":
                p.elasticity = max(p.elasticity, 0.8)
            if mode == "topple":
                travel = 0.05 * short * f
            if not leave and not sv.side and math.hypot(d[0], d[1]) > 0:
                travel = min(travel, 0.9 * self._to_edge(o, d))
            v = self.speeds(o, d, travel, mu) if mode not in ("spin", "drop") else (0.0, 0.0, 0.0)
            if aim is not None and abs(aim.depth - o.depth) > 1e-6 and any(v[:2]):
                # aimed at something at another depth: travel in depth too, to meet it
                planar_v = math.hypot(v[0], v[1]) or 1.0
                t_hit = math.hypot(aim.cx - o.cx, aim.cy - o.cy) / self.ppm(o) / planar_v
                v = (v[0], v[1], round(max(-50.0, min(50.0, (aim.depth - o.depth) / max(t_hit, 0.05))), 4))
            if mode == "throw" and sv.side:
                up = math.sqrt(2 * G * (0.5 * travel / self.ppm(o))) * self.strength
                v = (v[0], round(max(-50.0, v[1] - up), 4), v[2])
            if any(v):
                actions.append(Action(object_id=o.id, kind="velocity", vector={"x": v[0], "y": v[1], "z": v[2]}))
            spin = 0.0
            if mode == "spin":
                sign = -1.0 if any(w in L.SPIN_CCW for w in self.t) else 1.0
                spin = sign * 2 * math.pi * f * self.strength
            elif mode == "roll":
                r = max(2.0, min(o.w, o.h) / 2)
                spin = v[0] * self.ppm(o) / r
            elif mode == "flip":
                spin = 2 * math.pi * f * self.strength
            elif mode == "topple":
                spin = (1.0 if d[0] >= 0 else -1.0) * 3.0 * f * self.strength
            if spin:
                actions.append(Action(object_id=o.id, kind="spin", amount=round(max(-100.0, min(100.0, spin)), 4)))
            planar = math.hypot(d[0], d[1])
            if mode == "drop":
                exps.append(Expectation(kind="falls", object_id=o.id, min_distance_px=round(max(3.0, 0.15 * o.h), 1)))
            elif mode not in ("spin", "topple") and (planar > 0 or d[2]):
                dist = max(3.0, 0.3 * travel) if planar > 0 else 1.0
                exps.append(Expectation(kind="moves", object_id=o.id, direction={"x": round(d[0], 4), "y": round(d[1], 4), "z": d[2]},
                                        min_distance_px=round(dist, 1)))
            if aim is not None:
                exps.append(Expectation(kind="collides", object_id=o.id, other_id=aim.id))
            what.append(f"{o.id} {mode} {how}" + (f" at {math.hypot(*v):.2f} m/s" if any(v) else "") + (f", spin {spin:.1f} rad/s" if spin else ""))
        sim = SimSettings(px_per_m=round(self.ppm(patients[0]), 3), allow_leave_frame=leave)
        plan = AnimationPlan(instruction=self.text, task_type="control", targets=[o.id for o in patients], objects=phys,
                             control=ControlSpec(actions=actions), expectations=exps, simulation=sim,
                             rationale=f"offline: {stem} -> " + "; ".join(what) + f" (adverb x{f:.2f}, strength x{self.strength:.2f})")
        return OfflineResult(plan=plan, notes=self.notes)

    def _to_edge(self, o: Obj, d) -> float:
        """Distance (px) the centre can travel along d before the body reaches the frame."""
        n = math.hypot(d[0], d[1])
        ux, uy = d[0] / n, d[1] / n
        lim = []
        if ux > 1e-9:
            lim.append((self.sv.W - o.box[2]) / ux)
        if ux < -1e-9:
            lim.append(o.box[0] / -ux)
        if uy > 1e-9:
            lim.append((self.sv.H - o.box[3]) / uy)
        if uy < -1e-9:
            lim.append(o.box[1] / -uy)
        return max(0.0, min(lim)) if lim else 0.0

    def _edge_distance(self, o: Obj, d) -> float:
        seg = self._support("table") or self._support("shelf")
        if seg is not None:
            (ax, _), (bx, _) = seg
            return (max(ax, bx) - o.cx) if d[0] > 0 else (o.cx - min(ax, bx))
        return (self.sv.W - o.cx) if d[0] > 0 else o.cx

    def insert(self, stem: str, sense: L.VerbSense, np_: NP, refs: list[NP]) -> OfflineResult:
        sv = self.sv
        noun = np_.noun
        cutout_src = None
        if noun in L.INSERTABLE:
            prim, mat_default, size_k = L.INSERTABLE[noun]
        elif noun in self.p.scene_nouns:
            src = [o for o in sv.objects if noun in o.nouns]
            cutout_src = src[0]
            prim, mat_default, size_k = "box", (src[0].material or materials.guess_material(src[0].label) or "plastic"), 1.0
        else:
            raise Unsupported(f"unsupported: I cannot make a {np_.word!r}; insertable things: {', '.join(sorted(L.INSERTABLE))}")
        mat = next((L.MATERIAL_ADJ[m] for m in np_.mods if m in L.MATERIAL_ADJ), None) or mat_default
        colour = next((m for m in np_.mods if m in L.COLOURS), None)
        size_f = math.prod(L.SIZES.get(m, 1.0) for m in np_.mods)
        target_ref = self.ref_object(refs, ("on", "onto", "on top of", "at", "toward", "towards", "into", "against", "to", "over", "above"))
        beside = self.ref_object(refs, ("next to", "beside", "near", "by", "left of", "right of", "to the left of", "to the right of", "in front of", "behind"))
        anchor = (target_ref[1] if target_ref else None) or (beside[1] if beside else None)
        short = min(sv.W, sv.H)
        base = 0.5 * min(anchor.w, anchor.h) if anchor is not None else 0.1 * short
        throwing = sense.mode in ("throw", "push", "roll", "bounce") or stem in ("roll", "throw", "toss", "shoot", "fire", "launch")
        if cutout_src is not None:
            size = cutout_src.w
        else:
            cap = (0.12 if throwing else 0.35) * short  # a thrown thing is small beside its target
            size = max(8.0, min(cap * max(1.0, size_f), max(0.06 * short, base) * size_k * size_f))
        enters_from_above = False
        new_id = self._new_id(noun)
        f = self.adverb()
        x, y = sv.W / 2, (0.15 * sv.H if sv.side else sv.H / 2)
        vel = (0.0, 0.0, 0.0)
        exps: list[Expectation] = []
        depth = anchor.depth if anchor is not None else None
        targets = [new_id]
        ppm = self.ppm(anchor) if anchor is not None else self.ppm(None)
        how = ""
        if anchor is not None and target_ref is not None and target_ref[1] is anchor and throwing:
            # start at the far side of the picture, aimed at the anchor
            y = anchor.cy - (0.1 * sv.H if sv.side else 0.0)
            x, y = self._free_start(anchor, y, size)
            dx, dy = anchor.cx - x, anchor.cy - y
            dist = math.hypot(dx, dy)
            # side view: a quick throw; top view: nothing slows it, so it arrives mid-animation
            flight = (0.6 if sv.side else 0.5 * SimSettings().steps * SimSettings().dt) / f
            v = dist / ppm / flight * self.strength
            vx, vy = v * dx / dist, v * dy / dist
            if sv.side:  # aim high enough that gravity brings it onto the target
                vy -= 0.5 * G * flight
            vel = (round(vx, 4), round(vy, 4), 0.0)
            gap = max(0.0, _ray_box(x, y, dx / dist, dy / dist, anchor.box) - size / 2)
            exps.append(Expectation(kind="moves", object_id=new_id, direction={"x": round(dx / dist, 4), "y": round(dy / dist, 4), "z": 0.0},
                                    min_distance_px=round(max(3.0, 0.5 * gap), 1)))
            exps.append(Expectation(kind="collides", object_id=new_id, other_id=anchor.id))
            targets.append(anchor.id)
            how = f"thrown from x={x:.0f} at {anchor.id}"
        elif anchor is not None and target_ref is not None and target_ref[1] is anchor:
            x = self._clear_column(anchor, size)
            # side view: a visible drop -- at least 1.5 sizes, or 40% of the room above the target
            y = (anchor.box[1] - max(1.5 * size, 0.4 * anchor.box[1])) if sv.side else anchor.cy
            if sv.side and y < size / 2:
                # no room above the target inside the picture: it drops in from above the frame,
                # and a bounce may carry it out again the same way
                y = max(y, -sv.H + size)
                enters_from_above = True
            if sv.side:
                drop = anchor.box[1] - (y + size / 2)
                if drop >= 4:
                    exps.append(Expectation(kind="falls", object_id=new_id, min_distance_px=round(min(0.5 * size, 0.5 * drop), 1)))
                exps.append(Expectation(kind="collides", object_id=new_id, other_id=anchor.id))
            targets.append(anchor.id)
            how = f"dropped onto {anchor.id}" if sv.side else f"placed on {anchor.id}"
        elif anchor is not None:
            prep = beside[0].prep if beside else "next to"
            gap = 0.6 * (anchor.w + size) + 2
            if prep in ("left of", "to the left of") or (prep not in ("right of", "to the right of") and anchor.cx + gap + size / 2 > sv.W):
                x = anchor.cx - gap
            else:
                x = anchor.cx + gap
            if prep in ("in front of", "behind"):
                x = anchor.cx
                depth = anchor.depth * (0.85 if prep == "in front of" else 1.15)
            y = (self._floor_at(x, anchor.box[3]) - size / 2 - 1) if sv.side else anchor.cy
            targets.append(anchor.id)
            how = f"{prep} {anchor.id}"
            if sv.side:
                exps.append(Expectation(kind="stays", object_id=new_id, min_distance_px=round(max(5.0, 0.5 * size), 1)))
        else:
            if not sv.side and sense.mode not in ("throw", "push", "roll"):
                how = "placed at the centre"
            else:
                how = "dropped from the top of the picture"
                if sv.side:
                    exps.append(Expectation(kind="falls", object_id=new_id, min_distance_px=round(0.5 * size, 1)))
            d, dh, _ = self.direction(Obj(new_id, noun, (x - 1, y - 1, x + 1, y + 1), 1.0, 0, True, None, None, None), refs, (0, 0, 0))
            if any(d) and throwing:
                v = self.speeds(Obj(new_id, noun, (x - 1, y - 1, x + 1, y + 1), 1.0, 0, True, None, None, None), d, 0.3 * f * short, 0.3)
                vel = v
                exps = [Expectation(kind="moves", object_id=new_id, direction={"x": d[0], "y": d[1], "z": d[2]}, min_distance_px=round(0.1 * short, 1))]
                how = f"thrown {dh}"
        x = min(max(x, 1.0), sv.W - 1.0)
        label = " ".join([*(m for m in np_.mods if m not in L.DETERMINERS), noun]).strip()
        m = materials.material(mat)
        mass = m.typical_mass * (size_f**3 if size_f != 1 else 1.0)
        elasticity = 0.85 if "bouncy" in np_.mods else m.elasticity
        for w in np_.mods:
            mass *= L.WEIGHT_ADJ.get(w, 1.0)
        spec = InsertSpec(object_id=new_id, label=label, sprite="cutout" if cutout_src else "primitive",
                          primitive=None if cutout_src else prim, color=colour, size_px=round(size, 1),
                          aspect=(round(cutout_src.h / cutout_src.w, 3) if cutout_src else (1.0 if prim == "sphere" else 0.8 if prim == "box" else 1.4)),
                          source_object_id=cutout_src.id if cutout_src else None,
                          position={"x": round(x, 1), "y": round(y, 1)}, depth=round(depth, 4) if depth else None)
        new_phys = ObjectPhysics(object_id=new_id, mass_kg=round(materials.clamp_mass(mass), 3), friction=m.friction,
                                 elasticity=elasticity, material=m.name, initial_velocity={"x": vel[0], "y": vel[1], "z": vel[2]})
        leave = (sense.leaves_frame and anchor is None) or enters_from_above
        plan = AnimationPlan(instruction=self.text, task_type="insert", targets=targets, insert=spec,
                             objects=[new_phys, *self.all_physics({})], expectations=exps,
                             simulation=SimSettings(px_per_m=round(ppm, 3), allow_leave_frame=leave),
                             rationale=f"offline: insert {label} ({m.name}, {new_phys.mass_kg} kg, size {size:.0f} px), {how}")
        return OfflineResult(plan=plan, notes=self.notes)

    def _clear_column(self, anchor: Obj, size: float) -> float:
        """An x over ``anchor`` with nothing else on top of it there (a ball dropped 'on the
        book' should land on the book, not on the block lying on it)."""
        above = [o for o in self.sv.objects if o is not anchor and o.cy < anchor.cy and o.box[3] <= anchor.box[1] + 0.3 * anchor.h
                 and o.box[2] > anchor.box[0] and o.box[0] < anchor.box[2]]
        if not above:
            return anchor.cx
        half = size / 2
        cands = [anchor.cx] + [anchor.box[0] + half + k * (anchor.w - size) / 8 for k in range(9)] if anchor.w > size else [anchor.cx]
        def clearance(x: float) -> float:
            return min(min(abs(x - o.box[0]), abs(x - o.box[2])) if o.box[0] - half < x < o.box[2] + half else 1e9 for o in above)
        free = [x for x in cands if all(not (o.box[0] - half < x < o.box[2] + half) for o in above)]
        if free:
            return min(free, key=lambda x: abs(x - anchor.cx))
        return max(cands, key=clearance)

    def _free_start(self, anchor: Obj, y: float, size: float) -> tuple[float, float]:
        """Where to throw from: the far side of the picture from ``anchor``, moved inward
        until the thrown thing does not start inside another object."""
        W, H, half = self.sv.W, self.sv.H, size / 2 + 1
        far_left = anchor.cx > W / 2
        cands: list[tuple[float, float]] = []
        for left in (far_left, not far_left):
            cands += [(half + k * (anchor.box[0] - half) / 10, y) for k in range(10)] if left else \
                     [(W - half - k * (W - half - anchor.box[2]) / 10, y) for k in range(10)]
        cands.append((anchor.cx, half))  # from the top
        if not self.sv.side:
            cands.append((anchor.cx, H - half))  # from the bottom edge of a table seen from above
        free = [c for c in cands if self._free(anchor, c[0], c[1], half)]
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
        hit = _ray_box(x, y, dx / n, dy / n, anchor.box)
        return not any(o is not anchor and o.layer == anchor.layer and
                       _ray_box(x, y, dx / n, dy / n, (o.box[0] - half, o.box[1] - half, o.box[2] + half, o.box[3] + half)) < hit
                       for o in self.sv.objects)

    def _free(self, anchor: Obj, x: float, y: float, half: float) -> bool:
        # only bodies of the anchor's layer can collide with the thrown thing
        return not any(o is not anchor and o.layer == anchor.layer and o.box[0] - half < x < o.box[2] + half
                       and o.box[1] - half < y < o.box[3] + half for o in self.sv.objects) \
            and not (anchor.box[0] - half < x < anchor.box[2] + half and anchor.box[1] - half < y < anchor.box[3] + half)

    def _floor_at(self, x: float, default: float) -> float:
        """Row of the support under column x (ground/table/shelf), else ``default``."""
        rows = []
        for s in self.sv.supports:
            (ax, ay), (bx, by) = s["from"], s["to"]
            if s.get("kind") != "wall" and min(ax, bx) <= x <= max(ax, bx) and ax != bx:
                rows.append(ay + (by - ay) * (x - ax) / (bx - ax))
        below = [r for r in rows if r >= default - 2]
        return min(below) if below else default

    def _new_id(self, noun: str) -> str:
        ids = {o.id for o in self.sv.objects}
        base = f"new_{noun}"
        if base not in ids:
            return base
        k = 2
        while f"{base}_{k}" in ids:
            k += 1
        return f"{base}_{k}"
