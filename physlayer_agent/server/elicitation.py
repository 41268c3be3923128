"""Asking back instead of refusing: the questions ``animate`` puts to the user (elicitation).

Where a person would ask, and the client declared the ``elicitation`` capability:

- **ambiguous** reference ("push the ball" with three balls): which one -- a titled enum of
  the candidates, each with its label, position and depth;
- **missing** object ("push the cup" where analysis found none): where is it -- a point, or
  a box (``x1``/``y1`` too);
- **task** outside what PhysLayer animates ("paint the cup red"): the nearest supported
  instructions for this scene;
- **physics** still failing after the retries: keep the best attempt, let it leave the
  frame, or try slower.

The first three come from the offline resolver's typed refusal (``Unsupported.kind``,
``.subject``, ``.candidates``) and are asked *before* the tool body runs, through a
``Resolve`` dependency, so they work in both protocol eras: mid-call
``elicitation/create`` up to 2025-11-25, a resolve round (``InputRequiredResult``) on
2026-07-28. The physics question comes after the retries, inside the body: it is asked
mid-call where the protocol allows it (handshake era) and otherwise returned in the result
as ``choices`` (``on_checks_failed`` on the next call picks one).

Without elicitation support nothing is asked and the tool answers as before, with its clear
message. Every question and answer goes into the run's ``transcript.jsonl``.
"""

from __future__ import annotations

import difflib
import json
import time
from dataclasses import dataclass, field
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, Field, WithJsonSchema, create_model

__all__ = ["Question", "Clarification", "can_elicit", "mid_call_allowed", "question_for", "answer_question",
           "physics_question", "FAILURE_CHOICES", "apply_failure_choice", "record_dialogue"]

FAILURE_CHOICES = {
    "keep": "Keep the best attempt (render it, violations and all)",
    "leave_frame": "Let it leave the frame (allow objects to exit the picture)",
    "slower": "Try slower (halve every speed, push and force)",
}
MAX_OPTIONS = 8


@dataclass
class Question:
    kind: str  # ambiguous | missing | task | physics
    message: str
    schema: type[BaseModel]
    subject: str = ""
    options: dict[str, str] = field(default_factory=dict)  # value -> what the user sees

    def elicit(self):
        from mcp.server.mcpserver import Elicit

        return Elicit(self.message, self.schema)

    def event(self) -> dict[str, Any]:
        return {"event": "question", "kind": self.kind, "message": self.message, "subject": self.subject,
                "options": self.options, "time": time.strftime("%Y-%m-%dT%H:%M:%S%z")}


@dataclass
class Clarification:
    """What the answer changes: the instruction to plan, and an object to add."""

    instruction: str
    question: Question | None = None
    action: str | None = None  # accept | decline | cancel
    answer: dict[str, Any] | None = None
    hint: Any = None  # models.ObjectHint for a missing object

    def events(self) -> list[dict[str, Any]]:
        if self.question is None:
            return []
        return [self.question.event(), {"event": "answer", "kind": self.question.kind, "action": self.action,
                                        "content": self.answer, "instruction": self.instruction}]

    def summary(self) -> dict[str, Any] | None:
        if self.question is None:
            return None
        return {"kind": self.question.kind, "question": self.question.message, "action": self.action,
                "answer": self.answer, "instruction": self.instruction}


def can_elicit(ctx: Any) -> bool:
    """The client declared form elicitation (a bare ``elicitation: {}`` counts)."""
    try:
        caps = ctx.client_capabilities
    except (AttributeError, ValueError):
        return False
    el = caps.elicitation if caps is not None else None
    return el is not None and (el.form is not None or el.url is None)


def mid_call_allowed(ctx: Any) -> bool:
    """Whether the tool body may send ``elicitation/create`` itself (<= 2025-11-25 only)."""
    from mcp_types.version import MODERN_PROTOCOL_VERSIONS

    return ctx.protocol_version not in MODERN_PROTOCOL_VERSIONS and ctx.session.can_send_request


# -- forms ---------------------------------------------------------------------------------

def _choice_model(name: str, field_name: str, title: str, options: dict[str, str]) -> type[BaseModel]:
    """A one-field form: a titled single-select enum (SEP-1330 ``oneOf`` of const/title)."""
    allowed = list(options)

    def check(v: str) -> str:
        if v not in options:
            raise ValueError(f"{field_name}={v!r} is not one of {', '.join(allowed)}")
        return v

    schema = {"type": "string", "title": title, "oneOf": [{"const": k, "title": t} for k, t in options.items()]}
    annotated = Annotated[str, AfterValidator(check), WithJsonSchema(schema)]
    fields: dict[str, Any] = {field_name: (annotated, Field())}
    model: type[BaseModel] = create_model(name, **fields)
    return model


def _where_model(subject: str, width: int, height: int) -> type[BaseModel]:
    def coord(what: str, hi: int, default_none: bool):
        kw: dict[str, Any] = {"ge": 0, "le": hi, "description": what}
        return (float | None, Field(default=None, **kw)) if default_none else (float, Field(**kw))

    model: type[BaseModel] = create_model(
        "WhereIsIt",
        x0=coord(f"x of a point on the {subject} (or its box's left edge), image px", width, False),
        y0=coord("y of that point (or the box's top edge), image px", height, False),
        x1=coord("the box's right edge (leave empty for a point)", width, True),
        y1=coord("the box's bottom edge (leave empty for a point)", height, True),
    )
    return model


def _describe(o: Any) -> str:
    b = o.box
    return f"{o.id}: {o.label} at x {b.x0:.0f}-{b.x1:.0f}, y {b.y0:.0f}-{b.y1:.0f}, depth {o.depth:.3g}"


# -- which question ------------------------------------------------------------------------

def _refusal(scene: Any, instruction: str) -> Any:
    from ..planning.rule_planner import plan_instruction

    try:
        return plan_instruction(scene, instruction).refusal
    except Exception:  # the planner reports its own problems later
        return None


def question_for(scene: Any, instruction: str, task_questions: bool = True) -> Question | None:
    """The question a person would ask before animating ``instruction`` in ``scene``, if any.
    ``task_questions``: also offer supported tasks (only when the offline planner plans)."""
    ref = _refusal(scene, instruction)
    if ref is None:
        return None
    if ref.kind == "ambiguous" and ref.candidates:
        by_id = {o.id: o for o in scene.objects}
        options = {c: _describe(by_id[c]) for c in ref.candidates if c in by_id}
        return Question("ambiguous", f"Which {ref.subject} do you mean?",
                        _choice_model("WhichObject", "object", f"The {ref.subject}", options), ref.subject, options)
    if ref.kind == "missing" and ref.subject:
        w, h = scene.image.width, scene.image.height
        return Question("missing", f"Where is the {ref.subject}? Give a point on it, or its box "
                                   f"(image px, x right, y down; the photo is {w}x{h}).",
                        _where_model(ref.subject, w, h), ref.subject)
    if ref.kind == "task" and task_questions:
        options = nearest_tasks(scene, instruction)
        if options:
            return Question("task", f"PhysLayer cannot animate \"{instruction}\" ({ref}). Did you mean one of these?",
                            _choice_model("WhichTask", "instruction", "Instruction", options), ref.subject, options)
    return None


def nearest_tasks(scene: Any, instruction: str) -> dict[str, str]:
    """Supported instructions for this scene, nearest to ``instruction`` first (each one plans)."""
    words = set(instruction.lower().split())
    movable = [o for o in scene.objects if o.movable] or list(scene.objects)
    named = [o for o in movable if words & set(o.label.lower().split())] or movable[:2]
    side = str(scene.view) != "top"
    candidates = []
    for o in named:
        the = name_for(scene, o)
        candidates += [f"push the {the} to the left", f"push the {the} to the right", f"spin the {the}",
                       f"remove the {the}"]
        if side:
            candidates += [f"drop a ball on the {the}", f"throw the {the} up"]
    ranked = sorted(candidates, key=lambda c: -difflib.SequenceMatcher(None, instruction.lower(), c).ratio())
    out: dict[str, str] = {}
    for c in ranked:
        if _refusal(scene, c) is None:
            out[c] = c
        if len(out) >= MAX_OPTIONS:
            break
    return out


def name_for(scene: Any, obj: Any) -> str:
    """A phrase that names ``obj`` alone ('right ball' when two are labelled 'ball')."""
    from ..planning.rule_planner import plan_instruction

    noun = obj.label.split()[-1] if obj.label.split() else obj.id
    for phrase in _phrases(scene, obj, noun):
        res = plan_instruction(scene, f"push the {phrase} to the left")
        if res.plan is not None and list(res.plan.targets) == [obj.id]:
            return phrase
    return obj.label


# -- what the answer changes ---------------------------------------------------------------

def _phrases(scene: Any, chosen: Any, subject: str) -> list[str]:
    """Ways to name ``chosen`` the resolver understands, most natural first."""
    out = [chosen.label, chosen.id.replace("_", " ")]
    others = [o for o in scene.objects if o.id != chosen.id]
    peers = [o for o in others if subject.lower() in o.label.lower().split()] or others  # the same kind first
    for word, key, pick in (("left", lambda o: o.centroid.x, min), ("right", lambda o: o.centroid.x, max),
                            ("top", lambda o: o.centroid.y, min), ("bottom", lambda o: o.centroid.y, max),
                            ("nearest", lambda o: o.depth, min), ("farthest", lambda o: o.depth, max)):
        if pick([chosen, *peers], key=key) is chosen:
            out.append(f"{word} {subject}")
    return out


def rewrite_for(scene: Any, instruction: str, subject: str, chosen_id: str) -> str:
    """``instruction`` with ``subject`` replaced by a phrase that resolves to ``chosen_id``."""
    from ..planning.rule_planner import plan_instruction

    chosen = next((o for o in scene.objects if o.id == chosen_id), None)
    if chosen is None or subject not in instruction:
        return instruction
    for phrase in _phrases(scene, chosen, subject):
        text = instruction.replace(subject, phrase, 1)
        res = plan_instruction(scene, text)
        if res.plan is not None and chosen_id in res.plan.targets:
            return text
    return instruction.replace(subject, chosen.label, 1)


def answer_question(q: Question | None, outcome: Any, scene: Any, instruction: str) -> Clarification:
    """Turn the user's answer (an ElicitationResult) into what the tool does next."""
    from .models import ObjectHint

    if q is None:
        return Clarification(instruction)
    action = getattr(outcome, "action", "cancel")
    c = Clarification(instruction, q, action)
    data = getattr(outcome, "data", None)
    if action != "accept" or data is None:
        return c
    c.answer = data.model_dump(mode="json")
    if q.kind == "ambiguous":
        c.instruction = rewrite_for(scene, instruction, q.subject, data.object)
    elif q.kind == "task":
        c.instruction = data.instruction
    elif q.kind == "missing":
        if data.x1 is not None and data.y1 is not None:
            box = {"x0": min(data.x0, data.x1), "y0": min(data.y0, data.y1),
                   "x1": max(data.x0, data.x1), "y1": max(data.y0, data.y1)}
            c.hint = ObjectHint.model_validate({"label": q.subject, "box": box})
        else:
            c.hint = ObjectHint.model_validate({"label": q.subject, "point": {"x": data.x0, "y": data.y0}})
    return c


# -- after the retries ---------------------------------------------------------------------

def physics_question(attempts: int, violations: list[Any]) -> Question:
    worst = "; ".join(f"{v.check} {v.object_id or ''}".strip() for v in violations[:3]) or "checks failed"
    return Question("physics", f"The physics checks still fail after {attempts} attempt(s) ({worst}). What now?",
                    _choice_model("WhatNow", "choice", "What now", FAILURE_CHOICES), "", dict(FAILURE_CHOICES))


def apply_failure_choice(plan: Any, choice: str) -> Any:
    """The plan to simulate again for ``choice`` (keep: unchanged)."""
    data = plan.model_dump(mode="json")
    if choice == "leave_frame":
        data["simulation"]["allow_leave_frame"] = True
    elif choice == "slower":
        for o in data.get("objects", []):
            o["initial_velocity"] = {k: v / 2 for k, v in o["initial_velocity"].items()}
            o["angular_velocity"] = o["angular_velocity"] / 2
        for a in (data.get("control") or {}).get("actions", []):
            a["vector"] = {k: v / 2 for k, v in a["vector"].items()}
    return type(plan).model_validate(data)


def record_dialogue(run: Any, before: list[dict[str, Any]], after: list[dict[str, Any]]) -> None:
    """Put the questions and answers into ``transcript.jsonl``: the ones asked before planning
    ahead of the planner's lines (which it rewrites each call), the later ones after them."""
    if not before and not after:
        return
    lines = []
    if run.exists("transcript.jsonl"):
        lines = [ln for ln in run.file("transcript.jsonl").read_text().splitlines() if ln.strip()]
    events = [json.dumps(e, default=str, ensure_ascii=False) for e in before]
    lines = [*events, *[ln for ln in lines if ln not in events], *(json.dumps(e, default=str, ensure_ascii=False)
                                                                    for e in after)]
    run.write_text("transcript.jsonl", "\n".join(lines) + "\n", stage="plan")


@dataclass
class Settled:
    """What happened after the retries: the question, the choice, or the choices offered."""

    question: Question | None = None
    choice: str | None = None  # keep | leave_frame | slower
    action: str | None = None  # the user's action when asked
    choices: list[dict[str, str]] = field(default_factory=list)

    def offer(self) -> Settled:
        self.choices = [{"value": k, "title": t} for k, t in FAILURE_CHOICES.items()]
        return self

    def answered(self, outcome: Any) -> None:
        self.action = getattr(outcome, "action", "cancel")
        data = getattr(outcome, "data", None)
        self.choice = data.choice if self.action == "accept" and data is not None else None

    @property
    def events(self) -> list[dict[str, Any]]:
        if self.question is None:
            return []
        if self.action is None and self.choice is None:
            return [self.question.event(), {"event": "choices", "kind": "physics", "choices": self.choices}]
        content = {"choice": self.choice}
        return [self.question.event(), {"event": "answer", "kind": "physics", "action": self.action or "given",
                                         "content": content}]

    @property
    def summary(self) -> dict[str, Any] | None:
        if self.question is None:
            return None
        action = self.action or ("given" if self.choice else "offered")
        return {"kind": "physics", "question": self.question.message, "action": action,
                "answer": {"choice": self.choice} if self.choice else None}
