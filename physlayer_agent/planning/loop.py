"""The agent loop: render -> call -> parse -> jsonschema -> pydantic/semantic -> simulate ->
physics checks -> feedback -> retry.

What the model sees on a retry is the base prompt, its last reply and that reply's problems
(``{loc, msg, observed, allowed}``), never the whole history: a long history costs tokens
and anchors the model on its oldest mistake. Transport errors (network, 429, 5xx) are a
different thing: they back off and call again with the same messages, are never shown to the
model and do not use up an attempt. Budgets cap attempts, tokens and wall time; every
attempt lands in ``transcript.jsonl``.
"""

from __future__ import annotations

import json
import re
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from ..errors import InputFileError, PhysLayerError
from ..schema.checks import CheckReport
from ..schema.grounding import Grounding
from ..schema.plan import AnimationPlan, SimSettings
from ..schema.scene import ObjectSource, Scene
from ..schema.validate import validate_plan
from ..schema.wire import normalize_reply, wire_schema
from .prompt import PROMPT_VERSION, Message, messages_hash, render_messages, render_repair
from .providers.base import Provider, Settings, TransportError, Tried, Turn, Usage

__all__ = ["Budget", "Attempt", "LoopOutcome", "run_loop", "parse_reply", "Simulate"]

# One simulation of a plan -> its check report (the loop reads the checks, not the motion).
Simulate = Callable[[AnimationPlan], CheckReport]


@dataclass
class Budget:
    max_attempts: int = 3
    max_tokens: int | None = 200_000  # input + output over all attempts
    max_wall_s: float | None = 600.0
    transport_retries: int = 4  # per attempt
    backoff_s: float = 1.0
    backoff_max_s: float = 20.0


@dataclass
class Attempt:
    number: int
    prompt_sha256: str
    stage: str  # parse | schema | physics | ok | unsupported
    reply: str
    problems: list[dict[str, Any]] = field(default_factory=list)
    checks: dict[str, Any] | None = None
    usage: dict[str, int] = field(default_factory=dict)
    elapsed_s: float = 0.0
    feedback_sent: int = 0  # problems of the previous attempt that this prompt carried
    transport_retries: int = 0


@dataclass
class LoopOutcome:
    status: str  # ok | unsupported | failed | budget
    plan: AnimationPlan | None
    unsupported: str | None
    attempts: list[Attempt]
    report: CheckReport | None
    problems: list[dict[str, Any]]
    usage: Usage
    simulated: bool
    reason: str = ""
    grounding: Grounding | None = None  # status "grounded": the objects the reply named, to segment


_FENCE = re.compile(r"^```(?:json)?\s*\n?(.*?)\n?```\s*$", re.S)


def parse_reply(text: str) -> Any:
    """The JSON object in a reply: bare, fenced in ```json, or the outermost {...}."""
    t = text.strip()
    m = _FENCE.match(t)
    if m:
        t = m.group(1).strip()
    try:
        return json.loads(t)
    except json.JSONDecodeError:
        i, j = t.find("{"), t.rfind("}")
        if i >= 0 and j > i:
            return json.loads(t[i : j + 1])
        raise


def _unsupported(data: Any, plan: AnimationPlan | None) -> str | None:
    if isinstance(data, dict) and "unsupported" in data and "task_type" not in data:
        why = str(data.get("unsupported") or "no reason given")
        return why if why.startswith("unsupported") else f"unsupported: {why}"
    if plan is not None and plan.rationale.strip().lower().startswith("unsupported"):
        return plan.rationale.strip()
    return None


def run_loop(
    scene: Scene,
    instruction: str,
    provider: Provider,
    settings: Settings,
    budget: Budget,
    simulate: Simulate | None,
    record: Callable[[dict[str, Any]], None] = lambda event: None,
    sleep: Callable[[float], None] = time.sleep,
    clock: Callable[[], float] = time.monotonic,
    sim_overrides: dict[str, Any] | None = None,
    photo: Any = None,
    history: list[Message] | None = None,
) -> LoopOutcome:
    """``sim_overrides``: simulation settings the user fixed (``--frames 16``); they replace
    whatever the planner chose, so no attempt is spent on them.

    ``photo`` (a path or an RGB array) is sent to providers that see images. When the user
    named no objects, such a provider is also asked to ground them; a reply that does ends
    the loop with status ``grounded`` (the caller segments the grounded objects and plans
    again on the new scene). ``history``: earlier turns of a conversation (the previous plan
    as the assistant's turn, then the follow-up), appended to the base prompt."""
    image = photo_part(provider, settings, photo, record)
    ground = image is not None and needs_grounding(scene)
    wire = wire_schema("grounded_plan" if ground else "plan", provider.wire_provider)
    base = render_messages(scene, instruction, wire, image=image, ground=ground) + list(history or [])
    t0 = clock()
    usage = Usage()
    attempts: list[Attempt] = []
    messages: list[Message] = base
    last_problems: list[dict[str, Any]] = []
    last_report: CheckReport | None = None
    sent = 0
    best: tuple[int, int, AnimationPlan, CheckReport] | None = None  # fewest violations, then latest
    last_simulated = 0
    tried: list[Tried] = []

    def outcome(status: str, plan=None, why=None, reason="", grounding=None) -> LoopOutcome:
        return LoopOutcome(status, plan, why, attempts, last_report, last_problems, usage, simulate is not None, reason,
                           grounding)

    for n in range(1, budget.max_attempts + 1):
        if budget.max_wall_s is not None and clock() - t0 > budget.max_wall_s:
            return outcome("budget", reason=f"wall-time budget of {budget.max_wall_s:g} s used up before attempt {n}")
        started = clock()
        turn = Turn(scene, instruction, n, list(tried))
        reply, tries = _call(provider, messages, wire, settings, budget, n, record, sleep, clock, t0, turn)
        usage = usage + reply.usage
        att = Attempt(
            n,
            messages_hash(messages),
            "parse",
            reply.text,
            usage=reply.usage.to_dict(),
            feedback_sent=sent,
            transport_retries=tries,
        )
        attempts.append(att)
        grounding, g_problems = _grounding(reply.text) if ground else (None, [])
        if grounding is not None and not grounding.empty():
            att.stage, att.elapsed_s = "grounded", round(clock() - started, 4)
            record({"event": "attempt", **asdict(att)})
            record({"event": "grounding", **grounding.model_dump(mode="json")})
            return outcome("grounded", grounding=grounding)
        problems, stage, plan = _check(reply.text, scene)
        problems = g_problems + problems
        if plan is not None and sim_overrides:
            plan = plan.model_copy(update={"simulation": apply_overrides(plan.simulation, sim_overrides)})
        violations: list[Any] = []
        why = _unsupported(_safe_json(reply.text), plan) if stage != "parse" else None
        if why:
            att.stage, att.problems = "unsupported", []
            att.elapsed_s = round(clock() - started, 4)
            record({"event": "attempt", **asdict(att)})
            last_problems = []
            return outcome("unsupported", why=why)
        if plan is not None and not plan.instruction:
            plan.instruction = instruction
        if plan is not None and simulate is not None:
            report, sim_problems = _physics(plan, simulate, n)
            if report is not None:
                last_report, last_simulated = report, n
                best = _closest(best, n, plan, report)
                att.checks = report.model_dump(mode="json")
                violations = list(report.violations) if not report.passed else []
            if sim_problems is not None:
                problems, stage = sim_problems, "physics"
        att.stage, att.problems = (stage if problems else "ok"), problems
        att.elapsed_s = round(clock() - started, 4)
        record({"event": "attempt", **asdict(att)})
        last_problems = problems
        if not problems:
            return outcome("ok", plan=plan)
        tried.append(Tried(plan, violations, problems, reply.raw))
        if budget.max_tokens is not None and usage.total > budget.max_tokens:
            return outcome(
                "budget", reason=f"token budget of {budget.max_tokens} used up ({usage.total}) after attempt {n}"
            )
        messages = render_repair(base, reply.text, problems, n, budget.max_attempts, stage)
        sent = len(problems)
    if best is None:
        return outcome("failed", reason=f"no plan passed after {budget.max_attempts} attempt(s)")
    # The best simulated attempt is the result; simulate it again when a later attempt
    # overwrote its trajectory, so plan, trajectory and checks on disk belong together.
    _, n_best, plan, last_report = best
    if n_best != last_simulated and simulate is not None:
        last_report = simulate(plan)
        last_report.attempt = n_best
    return outcome(
        "failed",
        plan=plan,
        reason=f"no plan passed after {budget.max_attempts} attempt(s); attempt {n_best} came closest",
    )


def _physics(plan: AnimationPlan, simulate: Simulate, n: int) -> tuple[CheckReport | None, list[dict[str, Any]] | None]:
    """Simulate attempt ``n``'s plan: its report (None when physics could not build it) and
    the problems to send back instead of the parse's (the violations' feedback, or why the
    simulation failed; None when the checks passed)."""
    try:
        report = simulate(plan)
    except InputFileError:
        raise  # the run folder is broken (a missing mask): no plan can fix that
    except PhysLayerError as e:  # the plan asked for something physics cannot build
        return None, [{"loc": "/", "msg": f"simulation failed: {e}"}]
    report.attempt = n
    return report, [v.feedback() for v in report.violations] if not report.passed else None


def _closest(best: tuple[int, int, AnimationPlan, CheckReport] | None, n: int, plan: AnimationPlan,
             report: CheckReport) -> tuple[int, int, AnimationPlan, CheckReport]:
    """The attempt with the fewest violations so far; the latest wins a tie."""
    if best is None or len(report.violations) <= best[0]:
        return (len(report.violations), n, plan, report)
    return best


def needs_grounding(scene: Scene) -> bool:
    """The user named no objects: the scene holds automatic proposals at most."""
    return all(o.source == ObjectSource.proposed for o in scene.objects)


def photo_part(provider: Provider, settings: Settings, photo: Any, record: Callable[[dict[str, Any]], None]):
    """The photo encoded for ``provider``'s limits, or None when it sees no images (or the
    caller turned vision off). The size sent goes into the transcript."""
    if photo is None or not settings.vision or not getattr(provider, "vision", False):
        return None
    from .vision import IMAGE_LIMITS, encode_image

    part = encode_image(photo, IMAGE_LIMITS.get(provider.wire_provider, IMAGE_LIMITS["openai"]))
    record({"event": "image", "provider": provider.name, **part.describe()})
    return part


def _grounding(text: str) -> tuple[Grounding | None, list[dict[str, Any]]]:
    """The reply's grounding (None when absent or empty), and its problems when malformed."""
    from pydantic import ValidationError

    data = _safe_json(text)
    if not isinstance(data, dict) or data.get("grounding") is None:
        return None, []
    raw = normalize_reply(data, "grounded_plan").get("grounding")
    try:
        return Grounding.model_validate(raw), []
    except ValidationError as e:
        return None, [{"loc": "/grounding/" + "/".join(str(x) for x in err["loc"]), "msg": err["msg"],
                       "observed": str(err.get("input"))[:80]} for err in e.errors()[:6]]


def apply_overrides(sim: SimSettings, overrides: dict[str, Any]) -> SimSettings:
    """The planner's simulation settings with the user's on top; more frames than the
    planner's steps can show raise the steps (one state a frame)."""
    merged = {**sim.model_dump(), **overrides}
    if "steps" not in overrides and merged.get("frames") and merged["frames"] > merged["steps"] + 1:
        merged["steps"] = merged["frames"] - 1
    return SimSettings.model_validate(merged)


def _safe_json(text: str) -> Any:
    try:
        return parse_reply(text)
    except (json.JSONDecodeError, ValueError):
        return None


def _check(text: str, scene: Scene) -> tuple[list[dict[str, Any]], str, AnimationPlan | None]:
    try:
        data = parse_reply(text)
    except (json.JSONDecodeError, ValueError) as e:
        snippet = text.strip()[:80]
        return (
            [
                {
                    "loc": "/",
                    "msg": f"reply is not JSON ({getattr(e, 'msg', e)})",
                    "observed": snippet,
                    "allowed": "one JSON object matching the schema",
                }
            ],
            "parse",
            None,
        )
    if isinstance(data, dict) and "unsupported" in data and "task_type" not in data:
        return [], "schema", None
    if isinstance(data, dict):  # a grounded reply with nothing grounded is a plain plan
        data.pop("grounding", None)
    data = normalize_reply(data)
    plan, probs = validate_plan(data, scene)
    return [p.to_dict() for p in probs], "schema", plan


def _call(provider, messages, wire, settings, budget, n, record, sleep, clock, t0, turn):
    delay = budget.backoff_s
    # a provider that plans from the Scene itself (offline) gets it typed; LLMs read messages
    kw = {"turn": turn} if getattr(provider, "reads_scene", False) else {}
    for k in range(budget.transport_retries + 1):
        try:
            return provider.complete(messages, wire, settings, **kw), k
        except TransportError as e:
            out_of_time = budget.max_wall_s is not None and clock() - t0 + delay > budget.max_wall_s
            last = k == budget.transport_retries or out_of_time
            record(
                {
                    "event": "transport_error",
                    "attempt": n,
                    "try": k + 1,
                    "error": str(e)[:300],
                    "wait_s": None if last else delay,
                }
            )
            if last:
                raise TransportError(f"{provider.name}: gave up after {k + 1} tries: {e}") from e
            sleep(delay)
            delay = min(delay * 2, budget.backoff_max_s)
    raise AssertionError("unreachable")


def transcript_header(provider: Provider, settings: Settings, instruction: str, budget: Budget) -> dict[str, Any]:
    return {
        "event": "start",
        "provider": provider.name,
        "model": settings.model or provider.default_model,
        "wire": provider.wire_provider,
        "prompt_version": PROMPT_VERSION,
        "instruction": instruction,
        "sampling": settings.sampling(),
        "budget": asdict(budget),
        "time": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
