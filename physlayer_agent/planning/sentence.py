"""The offline planner's parser: a sentence -> tokens, the verb, and noun phrases.

It knows words, not objects: which words are nouns comes from a ``Vocabulary`` (the scene's
label words plus the lexicon's insertable things), so "the 8 ball" and "domino 3" become one
phrase whose head is ``ball``/``domino`` with the number kept as a modifier. Resolving a
phrase to object ids is ``resolver.py``'s job.

>>> tokens("Spin it counter-clockwise, please!")
['spin', 'it', 'counterclockwise', 'please']
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

from . import lexicon as L

__all__ = ["tokens", "singular", "verb_stem", "NP", "Parser", "Unsupported", "NUMBER_WORDS", "ORDINALS"]


class Unsupported(Exception):
    """A refusal; the message says why. ``kind`` says what a person would ask back:
    ``ambiguous`` (which of ``candidates``, object ids, is meant by ``subject``), ``missing``
    (no ``subject`` in the scene), ``task`` (no supported action) or ``other``."""

    def __init__(self, message: str, kind: str = "other", subject: str = "", candidates: tuple[str, ...] = ()):
        super().__init__(message)
        self.kind, self.subject, self.candidates = kind, subject, tuple(candidates)


NUMBER_WORDS = {
    "one": 1,
    "two": 2,
    "three": 3,
    "four": 4,
    "five": 5,
    "six": 6,
    "seven": 7,
    "eight": 8,
    "nine": 9,
    "ten": 10,
    "eleven": 11,
    "twelve": 12,
    "thirteen": 13,
    "fourteen": 14,
    "fifteen": 15,
}
ORDINALS = {
    "first": 1,
    "second": 2,
    "third": 3,
    "fourth": 4,
    "fifth": 5,
    "sixth": 6,
    "seventh": 7,
    "eighth": 8,
    "ninth": 9,
    "tenth": 10,
    "1st": 1,
    "2nd": 2,
    "3rd": 3,
    "4th": 4,
    "5th": 5,
    "6th": 6,
    "last": -1,
    "secondlast": -2,
    "thirdlast": -3,
    "penultimate": -2,
}


def tokens(text: str) -> list[str]:
    t = text.lower()
    t = re.sub(r"(counter|anti)[\s-]+clockwise", r"\1clockwise", t)
    t = re.sub(r"'s\b", "", t)
    t = re.sub(r"#\s*(\d)", r"\1", t)  # "ball #8"
    t = re.sub(r"\b(second|third)[\s-]+(?:to|from)[\s-]+(?:the\s+)?last\b", r"\1last", t)  # "second to last"
    t = re.sub(r"\b(second|third)-last\b", r"\1last", t)
    t = re.sub(r"[^a-z0-9]+", " ", t)
    return t.split()


def singular(w: str) -> str:
    if w.endswith("ies") and len(w) > 4:
        return w[:-3] + "y"
    if w.endswith(("ches", "shes", "xes", "sses", "oes")):
        return w[:-2]
    if w.endswith("s") and not w.endswith("ss") and len(w) > 3:
        return w[:-1]
    return w


def verb_stem(w: str) -> str | None:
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
    return next((c for c in cands if c in table), None)


@dataclass
class NP:
    start: int
    end: int  # index of the head noun
    noun: str  # the head as written, singular ("*" for "thing", "one", "object")
    word: str  # as written
    plural: bool
    det: str | None
    mods: list[str]
    prep: str | None
    post: list[str] = field(default_factory=list)  # "left" from "the cup on the left", "3" from "domino 3"
    kind: str = "thing"  # thing | support | camera | frame | sky

    @property
    def quals(self) -> list[str]:
        return [*self.mods, *self.post]

    @property
    def many(self) -> bool:
        return self.plural or self.det in ("both", "all", "every", "each", "these", "those")


# phrases after a head noun that qualify it ("the cup on the left", "the second ball from the left")
_POST = {
    ("on", "the", "left"): "left",
    ("on", "the", "right"): "right",
    ("in", "front"): "front",
    ("in", "the", "front"): "front",
    ("at", "the", "back"): "back",
    ("in", "the", "back"): "back",
    ("in", "the", "middle"): "middle",
    ("in", "the", "background"): "back",
    ("in", "the", "foreground"): "front",
    ("at", "the", "front"): "front",
    ("on", "top"): "top",
    ("at", "the", "top"): "top",
    ("at", "the", "bottom"): "bottom",
    ("from", "the", "left"): "from-left",
    ("from", "the", "right"): "from-right",
    ("from", "the", "top"): "from-top",
    ("from", "the", "bottom"): "from-bottom",
    ("from", "the", "end"): "from-right",
    ("to", "the", "left"): "left-dir",
    ("to", "the", "right"): "right-dir",
}
_ADJ_NOUN = L.COLOURS | set(L.MATERIAL_ADJ) | {"light"}  # words that are adjectives when a noun follows
ADJECTIVES = L.COLOURS | L.SHAPES | set(L.SIZES) | set(L.MATERIAL_ADJ) | set(L.WEIGHT_ADJ)
_PLACE = ("back", "front", "top", "bottom", "left", "right", "middle")
_PREP_WORDS = {p for q in L.PREPOSITIONS for p in q.split()}


class Parser:
    """Noun phrases of a sentence; ``is_noun(word)`` says which words name things here."""

    def __init__(self, text: str, is_noun: Callable[[str], bool]):
        self.t = tokens(text)
        self.is_noun = is_noun
        self.consumed: set[int] = set()

    def _noun(self, w: str) -> bool:
        return self.is_noun(w) or self.is_noun(singular(w)) or w in L.GENERIC

    def noun_kind(self, i: int) -> tuple[str, str, bool] | None:
        """(singular noun, kind, plural) when token i is a noun the planner can use."""
        t, w = self.t, self.t[i]
        nxt = t[i + 1] if i + 1 < len(t) else None
        prev = t[i - 1] if i > 0 else None
        if w in _ADJ_NOUN:
            j = i + 1
            while j < len(t) and (t[j] in ADJECTIVES or t[j].isdigit()):
                j += 1
            if j < len(t) and self._noun(t[j]):
                return None  # "orange round object", "stone block": an adjective here
        if w == "can" and prev not in (L.DETERMINERS | L.COLOURS | set(L.SIZES) | set(L.MATERIAL_ADJ)):
            return None
        if w in _PLACE or w in ORDINALS or w in L.POSITIONS or w.isdigit():
            return None
        if (
            verb_stem(w) in L.VERBS
            and all(x in L.POLITE or x in L.CAUSATIVE for x in t[:i])
            and (nxt is None or not self._noun(nxt))
        ):
            return None  # "launch the rocket" beside a "launch tower": the sentence's verb
        for cand, plural in ((w, False), (singular(w), w != singular(w))):
            if cand in L.GENERIC:
                if cand == "one" and nxt is not None and self._noun(nxt):
                    return None  # "one ball": a number
                return "*", "thing", plural
            if self.is_noun(cand):
                return cand, "thing", plural
            if cand in L.SUPPORT_WORDS:
                return L.SUPPORT_WORDS[cand], "support", plural
            if cand in L.CAMERA_WORDS:
                return "camera", "camera", False
            if cand in L.FRAME_WORDS:
                return "frame", "frame", False
            if cand in L.SKY_WORDS:
                return "sky", "sky", False
        return None

    def _thing_at(self, i: int) -> bool:
        if i >= len(self.t):
            return False
        nk = self.noun_kind(i)
        return nk is not None and nk[1] == "thing"

    def phrases(self) -> list[NP]:
        t, out = self.t, []
        i = 0
        while i < len(t):
            nk = self.noun_kind(i)
            if nk is None:
                i += 1
                continue
            if nk[1] == "thing" and (
                self._thing_at(i + 1) or (i + 2 < len(t) and t[i + 1].isdigit() and self._thing_at(i + 2))
            ):
                i += 1  # "coffee cup", "cue ball": the first noun modifies the second
                continue
            out.append(self._phrase(i, nk))
            i += 1
        return out

    def _phrase(self, i: int, nk: tuple[str, str, bool]) -> NP:
        t = self.t
        noun, kind, plural = nk
        j, mods, det = i - 1, [], None
        while j >= 0:
            w = t[j]
            if w.isdigit() or (w in NUMBER_WORDS and w != "one"):
                mods.append(w)  # "the 8 ball", "the leftmost two balls": a label number or a count
                j -= 1
                continue
            if w in L.DETERMINERS or (w == "of" and det is not None):
                det = w if w != "of" else det
                j -= 1
                of_all = j > 0 and t[j] == "of" and t[j - 1] in ("all", "both", "each", "any")
                if w in ("all", "both") or j < 0 or not (t[j] in ("all", "both") or of_all):
                    break
                continue  # "all of the balls", "both the cups"
            if w in L.VERBS or w in L.UNSUPPORTED_VERBS or w in ("and", "or", "then", "of") or self._prep_ending(j):
                break
            nk_j = self.noun_kind(j)
            if nk_j is not None and nk_j[1] != "thing":
                break
            if verb_stem(w) is not None and w not in ADJECTIVES and not self._noun(w):
                break
            mods.append(w)
            j -= 1
            if len(mods) > 5:
                break
        prep = self._prep_ending(j)
        if prep in L.PARTICLES and j >= 1 and verb_stem(t[j - 1]) in L.VERBS:
            prep = None  # "tip over the motorcycle": over belongs to the verb
        post = self._post(i)
        self.consumed.update(range(j + 1, i + 1))
        return NP(j + 1, i, noun, t[i], plural, det, list(reversed(mods)), prep, post, kind)

    def _post(self, i: int) -> list[str]:
        """Qualifiers after the head: a number ("domino 3"), a place ("on the left")."""
        t, post, k = self.t, [], i + 1
        if k < len(t) and (t[k].isdigit() or (t[k] in NUMBER_WORDS and t[k] != "one")):
            post.append(t[k])
            self.consumed.add(k)
            k += 1
        for pat, q in _POST.items():
            if tuple(t[k : k + len(pat)]) == pat and not (q.endswith("-dir")):
                post.append(q)
                self.consumed.update(range(k, k + len(pat)))
                break
        return post

    def _prep_ending(self, j: int) -> str | None:
        if j < 0:
            return None
        for p in L.PREPOSITIONS:
            words = p.split()
            if j - len(words) + 1 >= 0 and self.t[j - len(words) + 1 : j + 1] == words:
                return p
        return None

    def has(self, *phrases: str) -> bool:
        s = " " + " ".join(self.t) + " "
        return any(f" {p} " in s for p in phrases)

    def verb(self) -> tuple[str, L.VerbSense, int]:
        """(stem, sense, token index) of the action; Unsupported when there is none."""
        t = self.t
        joined = " ".join(t)
        if self.has("take off", "takes off", "blast off", "lift off", "lifts off") and not re.search(
            r"\b(take|takes) off (the|a|an|this|that|its|his|her|my)\b", joined
        ):
            i = next(k for k, w in enumerate(t) if w in ("take", "takes", "blast", "lift", "lifts"))
            return "launch", L.VERBS["launch"], i  # "the rocket takes off": a launch, not a removal
        if (
            self.has("rid of")
            or self.has("take away", "take out", "take off")
            or re.search(r"\btake\b.*\b(away|out)\b", joined)
        ):
            return "remove", L.VERBS["remove"], t.index("take") if "take" in t else t.index("rid")
        if self.has("let go of", "let go"):
            return "release", L.VERBS["release"], t.index("let")
        if self.has("turn on", "turn off", "switch on", "switch off"):
            raise Unsupported("unsupported: switching things on or off is not a physical motion")
        for i, w in enumerate(t):
            stem = verb_stem(w)
            if stem is None:
                continue
            if stem in L.UNSUPPORTED_VERBS and i not in self.consumed:
                raise Unsupported(f"unsupported: '{w}': {L.UNSUPPORTED_VERBS[stem]}", "task", w)
            if stem in L.VERBS and (i not in self.consumed or stem in ("drop", "push", "roll", "spin", "fall")):
                if self._thing_at(i) and i > 0 and t[i - 1] in L.DETERMINERS:
                    continue  # "the drop": a noun here
                return stem, L.VERBS[stem], i
        if t and (
            t[-1] == "?" or t[0] in ("what", "why", "how", "who", "where", "when", "which", "is", "are", "does", "do")
        ):
            raise Unsupported("unsupported: this is a question, not an instruction to animate")
        raise Unsupported(
            "unsupported: no action I know in this sentence; try push/pull/throw/lift/drop/spin/roll "
            "an object, add or drop a new object ('drop a ball on the book'), or remove an object",
            "task",
        )

    def adverb(self) -> float:
        """The product of the sentence's adverbs ("gently" 0.4, "really hard" 2.8), 0.1 to 4."""
        f, t = 1.0, self.t
        for i, w in enumerate(t):
            if w in L.ADVERBS and i not in self.consumed:
                if w in ("little", "bit") and not (i > 0 and t[i - 1] == "a"):
                    continue
                k = L.ADVERBS[w]
                if i > 0 and t[i - 1] in L.INTENSIFIERS:
                    k = k**1.5
                f *= k
        return min(max(f, 0.1), 4.0)

    def unknown_words(self) -> list[str]:
        """Words that are not grammar, verbs, directions or adjectives: names the scene lacks."""
        return [
            w
            for w in self.t
            if w not in L.DETERMINERS
            and w not in L.POLITE
            and w not in L.STOPWORDS
            and verb_stem(w) is None
            and w not in L.DIRECTIONS
            and w not in L.ADVERBS
            and w not in ADJECTIVES
            and w not in L.PARTICLES
            and w not in L.CAUSATIVE
            and w not in _PREP_WORDS
        ]
