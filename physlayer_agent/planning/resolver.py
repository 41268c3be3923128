"""Reference resolution: a noun phrase -> the scene objects it means.

Candidates come in tiers, best first: the label's head noun or a phrase of the label
("cue ball", "8 ball", "domino 3"), another word of the label ("toy", "piggy" for "pig"), a
synonym ("mug" for a cup), and a material word used as a noun ("the stone", "the glass").
A synonym never beats an exact label: "the cup" is the object labelled cup even beside a mug.
Then:

* label numbers must match ("the 8 ball"); other words of the phrase (colour, shape,
  material, label words such as "striped") are soft evidence: they narrow the candidates
  when some match and are ignored (with a note) when none does -- "the pink ball" is the
  only ball even when its mask's colour came out grey;
* ordinals and counts ("the third", "the last", "second from the left", "the leftmost two"),
  superlatives ("biggest", "tallest", "nearest") and positions, combined ("top right" is the
  one nearest that corner) pick among them;
* plurals and all/both/every keep them all.

Ambiguity is reported only when two or more candidates really remain, and the message
offers phrases that tell them apart.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from ..materials import THING_WORDS
from ..schema.scene import Scene
from . import lexicon as L
from .sentence import NP, NUMBER_WORDS, ORDINALS, Unsupported, singular, tokens

__all__ = ["Obj", "SceneView", "view_of", "Resolver"]

_GRAMMAR = {"in", "with", "of", "on", "at", "from", "near", "a", "an", "the", "and"}
_CUTS = ("in", "with", "of", "on", "at", "from", "near")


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
    rests_on: str | None = None
    head: str = ""  # the label's head noun, singular
    words: list[str] = field(default_factory=list)  # the label's words (singular), in order
    id_words: set[str] = field(default_factory=set)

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

    @property
    def numbers(self) -> set[str]:
        return {w for w in self.words if w.isdigit()}

    @property
    def nouns(self) -> set[str]:
        """Words a phrase can name it by (head, label words, id words)."""
        return {self.head, *self.words, *self.id_words} - _GRAMMAR

    def has_word(self, w: str) -> bool:
        return w in self.words or w in self.id_words


@dataclass
class SceneView:
    W: int
    H: int
    view: str
    focal: float
    depth_units: str
    objects: list[Obj]
    scene: Scene | None = None

    @property
    def side(self) -> bool:
        return self.view == "side"

    def is_noun(self, w: str) -> bool:
        """Whether ``w`` names something here or something the planner can insert."""
        if w in L.INSERTABLE or w in THING_WORDS:
            return True
        if w in L.CATEGORIES and any(o.head in L.CATEGORIES[w] for o in self.objects):
            return True
        for o in self.objects:
            if w in o.nouns - L.COLOURS - L.SHAPES - set(L.SIZES) - set(L.POSITIONS) or w == o.head:
                return True
            if _stem_match(w, o) or w in _synonyms(o.head) or (o.material and L.MATERIAL_NOUNS.get(w) == o.material):
                return True
        return False


def _label_parts(label: str, oid: str) -> tuple[str, list[str], set[str]]:
    toks = [singular(w) for w in tokens(label)]
    cut = next((i for i, w in enumerate(toks) if w in _CUTS and i > 0), len(toks))
    content = [w for w in toks[:cut] if w not in _GRAMMAR and not w.isdigit() and w not in L.COLOURS]
    head = content[-1] if content else (toks[0] if toks else oid)
    ids = {singular(p) for p in re.split(r"[_.\-\d]+", oid.lower()) if p}
    return head, toks, ids


def view_of(scene: Scene) -> SceneView:
    objs = []
    for o in scene.objects:
        head, words, ids = _label_parts(o.label, o.id)
        objs.append(
            Obj(
                o.id,
                o.label,
                (o.box.x0, o.box.y0, o.box.x1, o.box.y1),
                float(o.depth),
                int(o.layer),
                bool(o.movable),
                o.material,
                (o.color or "").lower() or None,
                (o.shape or "").lower() or None,
                o.rests_on,
                head,
                words,
                ids,
            )
        )
    return SceneView(
        scene.image.width,
        scene.image.height,
        str(scene.view),
        float(scene.camera.focal_px),
        str(getattr(scene, "depth_units", "m")),
        objs,
        scene,
    )


def _synonyms(w: str) -> set[str]:
    return {x for group in L.SYNONYM_GROUPS if w in group for x in group} - {w}


def _stem_match(w: str, o: Obj) -> bool:
    """'pig' names a 'piggy bank': a label word that starts with it (4+ letters shared)."""
    return len(w) >= 3 and any(x != w and x.startswith(w) and len(x) - len(w) <= 3 for x in o.words if not x.isdigit())


def _number(w: str) -> str | None:
    if w.isdigit():
        return w
    return str(NUMBER_WORDS[w]) if w in NUMBER_WORDS else None


def names(objs: list[Obj]) -> str:
    return ", ".join(f"{o.id} ({o.label})" for o in objs) or "none"


class Resolver:
    def __init__(self, sv: SceneView):
        self.sv = sv
        self.notes: list[str] = []

    # -- candidates ----------------------------------------------------------------------
    def tiers(self, noun: str, pool: list[Obj]) -> list[list[Obj]]:
        if noun == "*":
            return [list(pool)]
        exact = [o for o in pool if o.head == noun or noun in o.id_words and o.head in (noun, *_synonyms(noun))]
        label = [o for o in pool if o not in exact and (o.has_word(noun) or _stem_match(noun, o))]
        syn = [o for o in pool if o not in exact + label and o.head in _synonyms(noun)]
        syn_word = [o for o in pool if o not in exact + label + syn and any(w in _synonyms(noun) for w in o.words)]
        seen = exact + label + syn + syn_word
        mat = L.MATERIAL_NOUNS.get(noun)
        material = [o for o in pool if o not in seen and mat is not None and o.material == mat]
        category = [o for o in pool if o not in seen + material and o.head in L.CATEGORIES.get(noun, ())]
        return [t for t in (exact, label, syn, syn_word, material, category) if t]

    def resolve(self, np_: NP, pool: list[Obj] | None = None) -> list[Obj]:
        pool = list(pool if pool is not None else self.sv.objects)
        tiers = self.tiers(np_.noun, pool)
        if not tiers:
            raise Unsupported(
                f"unsupported: there is no {np_.word!r} in the scene; its objects are: {names(self.sv.objects)}",
                "missing",
                np_.word,
            )
        union = [o for t in tiers for o in t]
        quals = [q for q in np_.quals if q not in L.DETERMINERS or q in ("one", "two")]
        post = {_number(q) for q in np_.post} - {None}
        numbers = [n for q in quals if (n := _number(q)) is not None]
        label_numbers = {n for o in union for n in o.numbers}
        count = None
        for n in numbers:
            if n in label_numbers:
                union = [o for o in union if n in o.numbers]
            elif n not in post and (np_.plural or int(n) > 1):
                count = int(n)  # "the leftmost two balls"
            else:
                raise Unsupported(
                    f"unsupported: no {np_.word} {n} in the scene; the {np_.word}s are: {names(union)}",
                    "missing",
                    f"{np_.word} {n}",
                )
        union, quals = self._labelled(union, quals)
        union = self._soft(np_, union, quals)
        picked = self._qualified(np_, union, quals, count)
        if picked is not None:
            return picked
        if np_.many or count or np_.noun in L.MASS_NOUNS:
            return union
        best = next(([o for o in t if o in union] for t in tiers if any(o in union for o in t)), union)
        if len(best) > 1:
            raise Unsupported(self._ambiguous(np_, best), "ambiguous", np_.word, tuple(o.id for o in best))
        return best

    @staticmethod
    def _labelled(objs: list[Obj], quals: list[str]) -> tuple[list[Obj], list[str]]:
        """A size or position word that is part of a label names that object ("the small
        coin" is the one labelled so, not the smallest coin): full labels first."""
        words = [q for q in quals if q in L.SIZES or q in L.POSITIONS or q in L.SUPERLATIVES]
        hit = [o for o in objs if words and all(o.has_word(q) for q in words)]
        if not hit:
            return objs, quals
        return hit, [q for q in quals if q not in words]

    def _soft(self, np_: NP, objs: list[Obj], quals: list[str]) -> list[Obj]:
        """Colour, shape, material and label words narrow the candidates when some match."""
        for m in quals:
            if m in L.POSITIONS or m in ORDINALS or _number(m) is not None or m in L.INTENSIFIERS or m in L.SIZES:
                continue
            if m in L.COLOURS:
                hit = [
                    o
                    for o in objs
                    if o.color == m or o.has_word(m) or (m in ("grey", "gray") and o.color in ("grey", "gray"))
                ]
            elif m in L.SHAPES:
                hit = [
                    o
                    for o in objs
                    if o.shape == m
                    or o.has_word(m)
                    or (not o.shape and m == "tall" and o.h > 1.5 * o.w)
                    or (not o.shape and m == "flat" and o.w > 2.5 * o.h)
                ]
            elif m in L.OPPOSITE_WORDS:  # "the solid balls": the numbered ones that are not striped
                numbered = any(o.numbers for o in objs)
                hit = [o for o in objs if not o.has_word(L.OPPOSITE_WORDS[m]) and (o.numbers or not numbered)]
            elif m in L.MATERIAL_ADJ:
                hit = [o for o in objs if o.material == L.MATERIAL_ADJ[m] or o.has_word(m)]
            else:
                hit = [o for o in objs if o.has_word(singular(m)) or o.has_word(m) or _stem_match(m, o)]
                if not hit:
                    continue  # a word no label has ("the coffee cup"): no evidence either way
            if hit:
                objs = hit
            elif m in L.COLOURS | L.SHAPES | set(L.MATERIAL_ADJ):
                if len(objs) > 1:
                    raise Unsupported(
                        f"unsupported: no {m} {np_.word} in the scene; the {np_.word}s are: {names(objs)}"
                    )
                self.notes.append(
                    f"'{m} {np_.word}': {objs[0].id} is the only {np_.word}; its colour here is not '{m}'"
                )
        return objs

    # -- ordinals, superlatives, positions ------------------------------------------------
    def _qualified(self, np_: NP, objs: list[Obj], quals: list[str], count: int | None) -> list[Obj] | None:
        ords = [ORDINALS[q] for q in quals if q in ORDINALS]
        froms = [q.split("-")[1] for q in quals if q.startswith("from-")]
        places = [q for q in quals if q in L.POSITIONS or q in L.SUPERLATIVES]
        sizes = [q for q in quals if q in L.SIZES and q != "medium"]
        if not (ords or places or sizes):
            return None
        if ords:
            return self._ordinal(np_, objs, ords[0], froms[0] if froms else None, places, count)
        if places:
            k = count or 1
            ranked = self._rank(objs, places)
            if len(ranked) > k and self._tied(ranked, places, k):
                raise Unsupported(
                    self._ambiguous(np_, ranked[: k + 1]), "ambiguous", np_.word, tuple(o.id for o in ranked[: k + 1])
                )
            return ranked[:k] if (k > 1 or not np_.many) else ranked[: max(1, len(ranked) // 2)]
        big = L.SIZES[sizes[0]] > 1
        if len(objs) < 2 or np_.many:
            return objs
        ranked = sorted(objs, key=lambda o: -o.area if big else o.area)
        if ranked[0].area == ranked[1].area:
            raise Unsupported(self._ambiguous(np_, ranked[:2]), "ambiguous", np_.word, tuple(o.id for o in ranked[:2]))
        return ranked[: count or 1]

    def _axis(self, objs: list[Obj]) -> str:
        xs, ys = [o.cx for o in objs], [o.cy for o in objs]
        return "x" if max(xs) - min(xs) >= max(ys) - min(ys) else "y"

    def _ordinal(
        self, np_: NP, objs: list[Obj], n: int, frm: str | None, places: list[str], count: int | None
    ) -> list[Obj]:
        axis = {"left": "x", "right": "x", "top": "y", "bottom": "y"}.get(frm or "", self._axis(objs))
        rev = frm in ("right", "bottom") or any(
            L.POSITIONS.get(p, ("", 0))[1] > 0 and L.POSITIONS[p][0] == axis for p in places
        )
        order = sorted(objs, key=lambda o: (o.cx if axis == "x" else o.cy) * (-1 if rev else 1))
        k = count or 1
        idx = n - 1 if n > 0 else len(order) + n - (k - 1)
        if not 0 <= idx <= len(order) - k:
            raise Unsupported(
                f"unsupported: there are {len(order)} {np_.word}s, so no {np_.quals[0]} one: {names(order)}"
            )
        return order[idx : idx + k]

    def _score(self, o: Obj, places: list[str]) -> float:
        sv, s = self.sv, 0.0
        for p in places:
            axis, sign = L.SUPERLATIVES.get(p) or L.POSITIONS[p]
            val = {
                "x": o.cx / sv.W,
                "y": o.cy / sv.H,
                "z": self._nearness(o),
                "area": o.area / (sv.W * sv.H),
                "h": o.h / sv.H,
                "w": o.w / sv.W,
                "mid": -abs(o.cx - sv.W / 2) / sv.W,
            }.get(axis, 0.0)
            s += sign * val
        return s

    def _nearness(self, o: Obj) -> float:
        """Farther = larger: depth, and in a side view the lower base row breaks ties (nearer)."""
        return o.depth + (-1e-4 * o.box[3] if self.sv.side else 0.0)

    def _rank(self, objs: list[Obj], places: list[str]) -> list[Obj]:
        if places == ["middle"] or places == ["center"] or places == ["centre"]:
            axis = self._axis(objs)
            key = (lambda o: o.cx) if axis == "x" else (lambda o: o.cy)
            order = sorted(objs, key=key)
            if len(order) % 2 == 0 and len(order) > 1:
                return [order[len(order) // 2 - 1], order[len(order) // 2], *order[: len(order) // 2 - 1]]
            return [order[len(order) // 2], *[o for o in order if o is not order[len(order) // 2]]]
        return sorted(objs, key=lambda o: -self._score(o, places))

    def _tied(self, ranked: list[Obj], places: list[str], k: int) -> bool:
        if places in (["middle"], ["center"], ["centre"]):
            return len(ranked) % 2 == 0
        a, b = self._score(ranked[k - 1], places), self._score(ranked[k], places)
        return abs(a - b) < 1e-3

    # -- messages ---------------------------------------------------------------------------
    def _ambiguous(self, np_: NP, objs: list[Obj]) -> str:
        hints = [f"'{self.phrase_for(o, objs, np_.word)}' ({o.id})" for o in objs[:6]]
        return f"unsupported: {np_.word!r} is ambiguous: {names(objs)}; say which, e.g. " + " or ".join(hints)

    def phrase_for(self, o: Obj, among: list[Obj], noun: str) -> str:
        """A short phrase that picks ``o`` out of ``among``."""
        others = [x for x in among if x is not o]
        for n in sorted(o.numbers):
            if all(n not in x.numbers for x in others):
                return f"the {n} {noun}" if o.words and o.words[-1] == singular(noun) else f"{noun} {n}"
        if o.color and all(x.color != o.color for x in others):
            return f"the {o.color} {noun}"
        for w in o.words:
            if w not in _GRAMMAR and w != o.head and not w.isdigit() and all(not x.has_word(w) for x in others):
                return f"the {w} {noun}"
        axis = self._axis(among)
        order = sorted(among, key=(lambda x: x.cx) if axis == "x" else (lambda x: x.cy))
        ends = ("left", "right") if axis == "x" else ("top", "bottom")
        if o is order[0]:
            return f"the {ends[0]} {noun}" if len(order) == 2 else f"the {ends[0]}most {noun}"
        if o is order[-1]:
            return f"the {ends[1]} {noun}" if len(order) == 2 else f"the {ends[1]}most {noun}"
        i = order.index(o) + 1
        word = next((k for k, v in ORDINALS.items() if v == i and not k[0].isdigit()), f"{i}th")
        return f"the {word} {noun} from the {ends[0]}"


def distance(a: Obj, b: Obj) -> float:
    return math.hypot(a.cx - b.cx, a.cy - b.cy)
