"""Follow-ups: what "slower", "the other way" or "also drop a ball" ask of the last plan.

A conversation refines the previous plan instead of starting over. This module reads a
follow-up deterministically (the offline path; an LLM gets the previous plan as its own turn,
see ``prompts/followup_v1.txt``) and turns it into one of:

* ``scale``   -- the same plan, every push scaled ("slower", "harder", "a bit further");
* ``reverse`` -- the same plan, every push mirrored ("the other way");
* ``restate`` -- a new instruction, planned on the scene: pronouns resolved ("push it to the
  right"), a target swapped ("not the cup, the saucer"), a new direction ("now to the left");
  ``targets`` then says which ids the words mean, so the plan can be held to them;
* ``add``     -- a second instruction whose task joins the previous plan ("also drop a ball");
* ``undo``    -- back to the turn before.

Distances under friction grow with the square of speed (d = v^2 / 2 mu g), so "twice as far"
is sqrt(2) times the speed; "slower" and "harder" scale speed directly.

>>> from physlayer_agent.schema.scene import Scene
>>> read_followup("a bit slower", "push the cup to the left", ["cup"], None).factor
0.77
>>> read_followup("push it the other way", "push the cup to the left", ["cup"], None).kind
'reverse'
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from typing import Any

from ..errors import UserError
from ..schema.plan import AnimationPlan, TaskType
from ..schema.scene import Scene

__all__ = ["FollowUp", "Keep", "keep_for", "read_followup", "scale_plan", "hold_for_travel", "reverse_plan",
           "merge_plans", "retarget_plan", "mirror_words", "restrength_words"]

SLOWER, FASTER = 0.6, 1.6  # speed factors of one "slower" / "harder"
FURTHER, SHORTER = 2.0, 0.5  # distance factors of one "further" / "not so far"

_UNDO = re.compile(r"\b(undo|go back|revert|back to (?:the )?(?:previous|last|first)|as (?:it was )?before)\b")
_SLOWER = re.compile(r"\b(slower|more slowly|slow(?:er)? (?:it )?down|gentler|more gently|softer|more softly|"
                     r"weaker|less (?:hard|force|strong|fast)|not so (?:hard|fast)|too (?:fast|hard|strong))\b")
_FASTER = re.compile(r"\b(faster|quicker|harder|stronger|more (?:force|power|speed)|with more force|"
                     r"too (?:slow|weak|gentle|soft)|not (?:hard|fast|strong) enough)\b")
_FURTHER = re.compile(r"\b(further|farther|more distance|longer way)\b")
_SHORTER = re.compile(r"\b(not so far|less far|shorter|too far|not as far)\b")
_REVERSE = re.compile(r"\b(the other way|other direction|opposite (?:way|direction)|reverse(?:d)?|"
                      r"the wrong way|backwards?)\b")
_ALSO = re.compile(r"^(?:(?:and|now|then|ok|okay|great|nice|also|too|as well|please|,)\s*)*"
                   r"(?:also|and then|then also|as well as)\b\s*(.+)$")
_TRAILING_ALSO = re.compile(r"^(.+?)\s+(?:too|as well)\s*[.!]?$")
_A_BIT = re.compile(r"\b(a (?:little )?bit|a little|slightly|somewhat|a touch)\b")
_A_LOT = re.compile(r"\b(a lot|much|way|far (?:slower|faster|harder|gentler)|lots|really)\b")
_NOT_X_Y = re.compile(r"\bnot (?:the |that |this )?(?P<old>[a-z0-9 ]+?)\s*[,;]\s*(?:but )?(?:the |that )?"
                      r"(?P<new>[a-z0-9 ]+)$")
_Y_NOT_X = re.compile(r"^(?:the |that )?(?P<new>[a-z0-9 ]+?)\s*[,;]?\s*not (?:the |that )?(?P<old>[a-z0-9 ]+)$")
_INSTEAD = re.compile(r"^(?:(?:do it to|try|use|now|ok|okay)\s+)?(?:the |that )?(?P<new>[a-z0-9 ]+?)\s+instead$")
_DIRECTION = re.compile(r"\b(left|right|up|down|upward|downward|forward|towards? (?:the )?camera|away)\b")
_IT = re.compile(r"\b(it|that one|this one|the same one)\b")
_THEM = re.compile(r"\b(them|both of them|those)\b")
_OTHER = re.compile(r"\bthe other (?:one|ones|(?P<noun>[a-z]+))\b")
_FILLER = re.compile(r"^(?:(?:ok|okay|great|nice|cool|good|hmm|now|then|and|please|can you|could you|let's)\s*,?\s*)+")


@dataclass
class FollowUp:
    kind: str  # scale | reverse | restate | add | undo
    factor: float | None = None  # scale: speed factor
    measure: str = "speed"  # scale: what the words changed, "speed" (slower, harder) or "distance" (further)
    text: str | None = None  # restate / add: the instruction to plan on the scene
    targets: list[str] = field(default_factory=list)  # restate: the ids the words refer to (when resolved here)
    note: str = ""  # how it was read, for the transcript and the CLI

    def describe(self) -> str:
        return self.note or self.kind


def _clean(text: str) -> str:
    t = " ".join(text.lower().replace("\u2019", "'").split())
    return t.strip(" .!?")


def _degree(t: str, factor: float) -> float:
    """'a bit slower' moves half as far (in log) as 'slower'; 'much slower' twice as far."""
    if _A_BIT.search(t):
        return math.sqrt(factor)
    if _A_LOT.search(t.replace("further", "").replace("farther", "")):
        return factor * factor
    return factor


def _object_words(scene: Scene | None) -> dict[str, set[str]]:
    """id -> the words of its id and label, to find which object a follow-up names."""
    if scene is None:
        return {}
    return {o.id: set(re.split(r"[^a-z0-9]+", f"{o.id} {o.label}".lower())) - {""} for o in scene.objects}


def _named(phrase: str, scene: Scene | None) -> list[str]:
    """Scene ids whose words include every content word of ``phrase`` (best matches first)."""
    words = [w for w in re.split(r"[^a-z0-9]+", phrase.lower()) if w and w not in {"the", "a", "an", "one", "that"}]
    if not words or scene is None:
        return []
    table = _object_words(scene)
    hits = [oid for oid, ws in table.items() if all(w in ws or w.rstrip("s") in ws for w in words)]
    return hits or [oid for oid, ws in table.items() if words[-1] in ws or words[-1].rstrip("s") in ws]


def _label(oid: str, scene: Scene | None) -> str:
    if scene is None:
        return oid
    try:
        return scene.object(oid).label
    except KeyError:
        return oid


def _swap_target(previous: str, old_ids: list[str], new_phrase: str, scene: Scene | None) -> str:
    """The previous instruction with the words that named the old target replaced."""
    table = _object_words(scene)
    old_words = set().union(*(table.get(o, {o}) for o in old_ids)) if old_ids else set()
    toks = previous.split()
    hit = [i for i, w in enumerate(toks) if re.sub(r"[^a-z0-9]", "", w.lower()) in old_words]
    if not hit:
        return f"{previous} (the {new_phrase})"
    i, j = hit[0], hit[-1]
    while i > 0 and toks[i - 1].lower() in {"the", "a", "an", "that", "this"}:
        i -= 1
    return " ".join([*toks[:i], f"the {new_phrase}", *toks[j + 1:]])


def _other(prev_targets: list[str], noun: str | None, scene: Scene | None) -> list[str]:
    """'the other one': objects of the previous target's kind that were not the target."""
    if scene is None or not prev_targets:
        return []
    table = _object_words(scene)
    kind = {noun} if noun else table.get(prev_targets[0], set())
    movable = [o.id for o in scene.objects if o.movable and o.id not in prev_targets]
    same = [oid for oid in movable if table.get(oid, set()) & kind - {"object", "the"}]
    return same or (movable if len(movable) == 1 else [])


def _retarget(t: str, previous: str, prev_targets: list[str], scene: Scene | None) -> FollowUp | None:
    for pat in (_NOT_X_Y, _Y_NOT_X, _INSTEAD):
        m = pat.search(t)
        if m:
            new = m.group("new").strip()
            ids = _named(new, scene)
            if not ids and _says_direction(new, scene):  # "to the left instead": a direction, not an object
                return None
            return FollowUp("restate", text=_swap_target(previous, prev_targets, new, scene), targets=ids[:1],
                            note=f"retarget to {ids[0] if ids else new!r}")
    return None


def _pronouns(t: str, prev_targets: list[str], scene: Scene | None) -> tuple[str, list[str]]:
    """Resolve 'it', 'them', 'the other one' against the previous turn's targets."""
    targets: list[str] = []
    m = _OTHER.search(t)
    if m:
        targets = _other(prev_targets, m.group("noun"), scene)
        if targets:
            t = t[:m.start()] + "the " + _label(targets[0], scene) + t[m.end():]
    if _THEM.search(t) and prev_targets:
        targets = list(prev_targets)
        t = _THEM.sub(" and ".join("the " + _label(o, scene) for o in prev_targets), t)
    if _IT.search(t) and prev_targets:
        targets = prev_targets[:1]
        t = _IT.sub("the " + _label(prev_targets[0], scene), t, count=1)
    return t, targets


def _verbless(phrase: str) -> bool:
    """A phrase with no action word ("the saucer", "the other one"): the previous action applies."""
    from .lexicon import VERBS

    words = re.split(r"[^a-z]+", phrase.lower())
    return not any(w in VERBS or w.rstrip("s") in VERBS or w.removesuffix("ed") in VERBS for w in words)


_DO_IT_TO = re.compile(r"^(?:do (?:it|that|the same) (?:to|with|for)|same (?:for|with)|now|and|what about|try)\s+(.+)$")


def _says_direction(phrase: str, scene: Scene | None) -> bool:
    """A direction word outside the objects' own labels ('the left coin' names a coin)."""
    rest = phrase
    for o in scene.objects if scene is not None else []:
        rest = re.sub(rf"\b{re.escape(o.label.lower())}\b", " ", rest)
    return bool(_DIRECTION.search(rest))


def read_followup(text: str, previous: str, prev_targets: list[str], scene: Scene | None) -> FollowUp:
    """How a follow-up changes the previous turn (instruction ``previous`` on ``prev_targets``)."""
    t = _FILLER.sub("", _clean(text))
    if not t:
        raise UserError("follow-up: empty; say what to change, e.g. 'slower' or 'the other way'")
    if _UNDO.search(t):
        return FollowUp("undo", note="undo: back to the turn before")
    m = _ALSO.match(t) or _TRAILING_ALSO.match(t)
    if m:
        rest, targets = _pronouns(m.group(1), prev_targets, scene)
        if _verbless(rest) and _named(rest, scene):  # "the can too": the same action on it as well
            targets = _named(rest, scene)[:1]
            rest = _swap_target(previous, prev_targets, _label(targets[0], scene), scene)
        return FollowUp("add", text=rest, targets=targets, note=f"also: {rest}")
    retarget = _retarget(t, previous, prev_targets, scene)
    if retarget is not None:
        return retarget
    if _REVERSE.search(t):
        return FollowUp("reverse", note="reverse every push")
    for pat, factor, word in ((_SLOWER, SLOWER, "slower"), (_FASTER, FASTER, "harder"),
                              (_SHORTER, math.sqrt(SHORTER), "less far"), (_FURTHER, math.sqrt(FURTHER), "further")):
        if pat.search(t):
            f = round(_degree(t, factor), 2)
            measure = "distance" if word in ("less far", "further") else "speed"
            return FollowUp("scale", factor=f, measure=measure, note=f"{word}: speed x{f:g}")
    m = _DO_IT_TO.match(t)
    resolved, targets = _pronouns(m.group(1) if m else t, prev_targets, scene)
    phrase = resolved
    if _verbless(phrase) and not _says_direction(phrase, scene):
        named = targets or _named(phrase, scene)
        if named and named != prev_targets:  # "now the saucer", "the other one": same action, new object
            new = _swap_target(previous, prev_targets, _label(named[0], scene), scene)
            return FollowUp("restate", text=new, targets=named[:1], note=f"same action on {named[0]!r}: {new}")
    if _says_direction(resolved, scene) and _verbless(resolved):
        # "now to the right": the previous action in a new direction
        new = re.sub(r"\b(to the |towards? the |)(left|right|up|down)\b", "", previous).strip()
        resolved = re.sub(r"\s*\binstead\b", "", resolved).strip()
        return FollowUp("restate", text=f"{new} {resolved}", targets=list(prev_targets),
                        note=f"new direction: {resolved}")
    return FollowUp("restate", text=resolved, targets=targets, note=f"new instruction: {resolved}")


# -- what a repair must not undo ----------------------------------------------------------

@dataclass(frozen=True)
class Keep:
    """What a repair of a follow-up's revised plan must not undo (the offline repair honours
    it). A repair scales the revised plan's motion by a factor; for "slower" that factor stays
    at most ``hi`` and for "harder" at least ``lo``, so the turn stays on the side the user
    asked for (at least half the asked change, in log). For "also", the earlier turn's motion
    -- the merged plan's first ``frozen_actions`` control actions and the initial velocities
    of ``frozen_objects`` -- stays as it was: only what the follow-up added is repaired."""

    lo: float | None = None
    hi: float | None = None
    frozen_actions: int = 0
    frozen_objects: frozenset[str] = frozenset()

    def clamp(self, strength: float) -> float:
        if self.lo is not None:
            strength = max(strength, self.lo)
        if self.hi is not None:
            strength = min(strength, self.hi)
        return strength


def keep_for(fu: FollowUp, previous: AnimationPlan, factor: float | None = None) -> Keep | None:
    """The :class:`Keep` of a follow-up whose revised plan scales ``previous`` by ``factor``
    (scale) or joins a new task to it (add); None when a repair may do anything."""
    if fu.kind == "scale" and factor is not None and factor != 1.0:
        bound = factor ** -0.5  # the repair may take back at most half the asked change
        return Keep(lo=bound) if factor > 1.0 else Keep(hi=bound)
    if fu.kind == "add":
        n = len(previous.control.actions) if previous.control else 0
        moving = {o.object_id for o in previous.objects if o.initial_velocity.norm() > 0 or o.angular_velocity}
        return Keep(frozen_actions=n, frozen_objects=frozenset(moving))
    return None


# -- plan transforms ----------------------------------------------------------------------

def _scaled(vec: dict[str, float], f: float, limit: float) -> dict[str, float]:
    return {k: round(max(-limit, min(limit, v * f)), 4) for k, v in vec.items()}


def scale_plan(plan: AnimationPlan, factor: float, keep: Keep | None = None, *, words: bool = True) -> AnimationPlan:
    """Every commanded motion (actions, initial velocities) times ``factor``, except what
    ``keep`` freezes. ``words``: the instruction's adverbs follow ("hard" goes when it is
    slowed); a repair's scaling leaves them, since the user's words did not change."""
    from ..schema.plan import MAX_SPEED, MAX_SPIN

    keep = keep or Keep()
    d = plan.model_dump(mode="json")
    limits = {"velocity": MAX_SPEED, "impulse": 1000.0, "force": 10000.0}
    for a in ((d.get("control") or {}).get("actions") or [])[keep.frozen_actions:]:
        if a["kind"] in limits:
            a["vector"] = _scaled(a["vector"], factor, limits[a["kind"]])
        else:
            a["amount"] = round(max(-1000.0, min(1000.0, a["amount"] * factor)), 4)
    for o in d["objects"]:
        if o["object_id"] in keep.frozen_objects:
            continue
        o["initial_velocity"] = _scaled(o["initial_velocity"], factor, MAX_SPEED)
        o["angular_velocity"] = round(max(-MAX_SPIN, min(MAX_SPIN, o["angular_velocity"] * factor)), 4)
    if not keep.frozen_actions and not keep.frozen_objects:
        for e in d["expectations"]:
            if e["kind"] == "moves":
                e["min_distance_px"] = round(e["min_distance_px"] * min(1.0, factor * factor), 2)
    d["rationale"] = (d.get("rationale", "") + f" [follow-up: speed x{factor:g}]")[:4000]
    if words:
        d["instruction"] = restrength_words(d.get("instruction", ""), factor)
    return AnimationPlan.model_validate(d)


_STRONG = r"hard|harder|strongly|forcefully|fast|quickly|firmly"
_SOFT = r"gently|softly|slowly|slightly|lightly|carefully"


def restrength_words(instruction: str, factor: float) -> str:
    """The instruction without the adverbs the scaled motion contradicts ("push it hard" then
    "slower" is no longer a hard push), so what the outcome checks read from it matches what
    the plan now does. Nothing is added: "harder" than a push is not yet a "hard" push."""
    pattern = _STRONG if factor < 1.0 else _SOFT if factor > 1.0 else None
    if pattern is None:
        return instruction
    return " ".join(re.sub(rf"\b(?:{pattern})\b", " ", instruction, flags=re.I).split())


def hold_for_travel(plan: AnimationPlan, travel_px: dict[str, float], factor: float, need_px: float) -> AnimationPlan:
    """A slower shove that still shows. A slowed shove travels less: speed squared under the
    friction pymunk applies (a side view), or speed times the braking time the plan's brake
    force keeps (a top view, where the brake is scaled with the speed). Where that falls
    short of ``need_px`` (and of 90% of ``travel_px``, how far it went before: slower does not
    go further), the hand keeps pushing at the slower speed for the time the missing distance
    takes, and the rest of that object's motion (the braking, coming to rest) starts that much
    later."""
    d = plan.model_dump(mode="json")
    actions = (d.get("control") or {}).get("actions") or []
    ppm = plan.simulation.px_per_m or 1.0
    end = plan.simulation.steps * plan.simulation.dt - 3 * plan.simulation.dt
    for oid, before in travel_px.items():
        shove = next((a for a in actions if a["object_id"] == oid and a["kind"] == "velocity" and a["start_s"] == 0
                      and any(a["vector"].values())), None)
        if shove is None:
            continue
        speed_px = math.hypot(shove["vector"]["x"], shove["vector"]["y"]) * ppm
        held = shove["duration_s"]  # an earlier follow-up may already hold it: the held part scales with speed
        later = [a for a in actions if a["object_id"] == oid and a is not shove]
        brake = next((a["duration_s"] for a in later if a["kind"] == "force" and a["start_s"] == 0), None)
        glide_before = max(0.0, before - speed_px / max(factor, 1e-6) * held)
        slowed = speed_px * held + (speed_px * brake / 2 if brake else glide_before * factor * factor)
        missing = min(need_px, 0.9 * before) - slowed
        last = max((a["start_s"] + a["duration_s"] for a in later), default=0.0)
        hold = min(missing / max(speed_px, 1e-6), max(0.0, end - last))
        if hold <= 0:
            continue
        shove["duration_s"] = round(held + hold, 4)
        for a in later:
            a["start_s"] = round(a["start_s"] + hold, 4)
        d["rationale"] = (d.get("rationale", "") + f" [follow-up: {oid} held {hold:.2f} s to stay visible]")[:4000]
    return AnimationPlan.model_validate(d)


def reverse_plan(plan: AnimationPlan) -> AnimationPlan:
    """Every commanded motion mirrored in the picture plane (x and y); spins turn the other way."""
    d = plan.model_dump(mode="json")

    def flip(v: dict[str, float]) -> dict[str, float]:
        # side view: mirror left-right (gravity keeps "down"); top view or a vertical push: both
        if plan.simulation.gravity is False or v["x"] == 0:
            return {**v, "x": -v["x"], "y": -v["y"]}
        return {**v, "x": -v["x"]}

    for a in (d.get("control") or {}).get("actions") or []:
        a["vector"] = flip(a["vector"])
        a["amount"] = -a["amount"]
    for o in d["objects"]:
        o["initial_velocity"] = flip(o["initial_velocity"])
        o["angular_velocity"] = -o["angular_velocity"]
    for e in d["expectations"]:
        if e.get("direction"):
            e["direction"] = flip(e["direction"])
    d["rationale"] = (d.get("rationale", "") + " [follow-up: the other way]")[:4000]
    names = {w for o in plan.objects for w in re.split(r"[^a-z0-9]+", o.object_id.lower()) if w}
    d["instruction"] = mirror_words(d.get("instruction", ""), frozenset(names - set(_MIRROR)))
    return AnimationPlan.model_validate(d)


_MIRROR = {"left": "right", "right": "left", "leftward": "rightward", "rightward": "leftward", "up": "down",
           "down": "up", "upward": "downward", "downward": "upward", "towards": "away from", "toward": "away from",
           "clockwise": "counterclockwise", "counterclockwise": "clockwise", "anticlockwise": "clockwise"}


def mirror_words(instruction: str, names: frozenset[str] | set[str] = frozenset()) -> str:
    """The instruction with its direction words turned round, so what it says (and what the
    outcome checks read from it) matches the reversed motion. A direction word that names which
    object -- before one of ``names`` (the words of the objects' ids), or between a determiner and
    a noun that is not a place ("the left coin") -- stays."""
    pattern = re.compile(r"\b(" + "|".join(sorted(_MIRROR, key=len, reverse=True)) + r")\b(?=(\s+[a-z0-9]+)?)", re.I)

    def turn(m: re.Match[str]) -> str:
        following = (m.group(2) or "").strip().lower()
        before = instruction[:m.start()].split()[-1:]
        if following in names or (before and before[0].lower() in _DETERMINERS
                                   and following and following not in _PLACE_NOUNS):
            return m.group(1)
        return _MIRROR[m.group(1).lower()]

    return pattern.sub(turn, instruction)


_DETERMINERS = {"the", "a", "an", "this", "that"}
_PLACE_NOUNS = {"side", "edge", "end", "of", "and", "then", "corner", "hand", "again", "instead", "now"}


def retarget_plan(plan: AnimationPlan, mapping: dict[str, str]) -> AnimationPlan:
    """The plan with object ids renamed (the words meant another object of the same kind)."""
    if not mapping:
        return plan
    text = plan.model_dump_json()
    for old, new in mapping.items():
        text = text.replace(json.dumps(old), json.dumps(new))
    return AnimationPlan.model_validate_json(text)


def merge_plans(previous: AnimationPlan, added: AnimationPlan) -> AnimationPlan:
    """Both plans in one: the added task leads, the previous task's parts stay (a push keeps
    pushing while the new ball drops). Same-kind tasks join (control actions, removed ids);
    the previous plan's control actions come first (what :class:`Keep` freezes), and an
    object the previous plan set moving keeps its initial motion."""
    prev, new = previous.model_dump(mode="json"), added.model_dump(mode="json")
    out = dict(new)
    out["targets"] = list(dict.fromkeys([*new["targets"], *prev["targets"]]))
    phys = {o["object_id"]: o for o in prev["objects"]}
    for o in new["objects"]:
        old = phys.get(o["object_id"])
        if old is not None and (any(old["initial_velocity"].values()) or old["angular_velocity"]):
            o = {**o, "initial_velocity": old["initial_velocity"], "angular_velocity": old["angular_velocity"]}
        phys[o["object_id"]] = o
    out["objects"] = list(phys.values())
    for key in ("insert", "remove", "control"):
        a, b = prev.get(key), new.get(key)
        if key == "control" and a and b:
            out[key] = {"actions": [*a["actions"], *b["actions"]]}
        elif key == "remove" and a and b:
            out[key] = {"object_ids": list(dict.fromkeys([*b["object_ids"], *a["object_ids"]]))}
        else:
            out[key] = b or a
    if new.get("insert") and prev.get("insert") and prev["insert"]["object_id"] != new["insert"]["object_id"]:
        raise UserError("follow-up: a plan can insert one new object; this turn already inserts "
                        f"{prev['insert']['label']!r}")
    out["expectations"] = [*new["expectations"], *prev["expectations"]]
    sim_p, sim_n = prev["simulation"], new["simulation"]
    out["simulation"] = {**sim_n, "steps": max(sim_p["steps"], sim_n["steps"]),
                         "allow_leave_frame": sim_p["allow_leave_frame"] or sim_n["allow_leave_frame"]}
    out["instruction"] = f"{previous.instruction}; also {added.instruction}".strip("; ")[:2000]
    out["rationale"] = f"{new.get('rationale', '')} [follow-up: also keeps: {previous.task_type}]"[:4000]
    out["task_type"] = TaskType(new["task_type"])
    return AnimationPlan.model_validate(out)


def turn_summary(plan: AnimationPlan | None) -> dict[str, Any]:
    """What a conversation record keeps of a turn's plan."""
    if plan is None:
        return {}
    return {"task_type": str(plan.task_type), "targets": list(plan.targets), "instruction": plan.instruction}
