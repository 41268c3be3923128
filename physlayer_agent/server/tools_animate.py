"""The whole loop in one call: the ``animate`` tool, its resolvers (questions, sampling) and planners."""

from dataclasses import dataclass
from typing import Annotated, Any, Literal

from mcp.server.mcpserver import ElicitationResult, Resolve, Sample
from mcp_types import CallToolResult, CreateMessageResult, SamplingMessage, TextContent
from pydantic import Field

from ..errors import UserError
from .analysis import analyze_photo, ensure_hint, request_key
from .models import AnimateResult, ObjectHint
from .resources import run_uri
from .tools_common import (
    WRITES,
    Ctx,
    Hints,
    ImageB64,
    ImagePath,
    check_plan_limits,
    client_samples,
    guard,
    load_scene,
    stage_fn,
    state_of,
    text_part,
    tool_result,
)
from .tools_render import render_content, render_summary
from .work import Span, log_notes, report, run_stage

__all__ = ["register", "client_samples", "sample_text"]

Status = Literal["rendered", "planned", "checks_failed", "unsupported"]
Planner = Literal["provider", "sampling", "offline"]


def wants_sampling(ctx: Any, planner: str) -> bool:
    if planner == "sampling":
        return True
    return planner == "auto" and state_of(ctx).config.provider == "offline" and client_samples(ctx)


def offline_plans(ctx: Any, planner: str) -> bool:
    auto_offline = planner == "auto" and state_of(ctx).config.provider == "offline" and not client_samples(ctx)
    return planner == "offline" or auto_offline


def first_messages(run: Any, scene: Any, instruction: str) -> Any:
    """What the planning loop sends on its first attempt (the wire schema travels in the prompt).
    With no objects named, the photo goes along and the reply may ground them."""
    from ..planning.loop import needs_grounding
    from ..planning.prompt import render_messages
    from ..schema.wire import wire_schema

    ground = needs_grounding(scene) and run.exists(scene.image.path)
    if not ground:
        return render_messages(scene, instruction, wire_schema("plan", "json"))
    from .grounding import photo_part

    image = photo_part(run.file(scene.image.path))
    return render_messages(scene, instruction, wire_schema("grounded_plan", "json"), image=image, ground=True)


def to_sampling(messages: Any) -> tuple[str | None, list[SamplingMessage]]:
    system = "\n\n".join(m.content for m in messages if m.role == "system") or None
    turns = [SamplingMessage(role=m.role, content=_content(m)) for m in messages if m.role in ("user", "assistant")]
    return system, turns


def _content(message: Any) -> Any:
    """A prompt message as sampling content: its images (ImageContent), then its text."""
    from .grounding import image_content

    text = TextContent(type="text", text=message.content)
    images = list(getattr(message, "images", ()) or ())
    return [*(image_content(i) for i in images), text] if images else text


def sample_text(result: Any) -> str:
    content = result.content
    items = content if isinstance(content, list) else [content]
    return "\n".join(getattr(c, "text", "") for c in items if getattr(c, "type", "") == "text")


async def request_run(
    ctx: Any, instruction: str, image: str | None, image_base64: str | None, run_id: str | None, objects: Any, view: Any
) -> tuple[Any, Any]:
    """(run, scene) a resolver reasons about: the given run, or the photo analyzed once per
    request -- keyed by the request as sent, so the questions, the sampling round, the
    retried rounds of the 2026-07-28 protocol and the tool body share one analysis."""
    if run_id:
        run = state_of(ctx).runs.get(run_id)
        return run, load_scene(run)
    hints = [ObjectHint.model_validate(o) if isinstance(o, dict) else o for o in objects or []]
    key = request_key(image, image_base64, hints, view, instruction)
    return await analyze_photo(ctx, image, image_base64, hints, view, Span(0.0, 0.4), reuse_key=key)


async def ask_user(
    ctx: Ctx,
    instruction: str,
    image: str | None = None,
    image_base64: str | None = None,
    run_id: str | None = None,
    objects: list | None = None,
    view: str | None = None,
    planner: str = "auto",
) -> Any:
    """Resolver: the question a person would ask before animating, when the client can answer."""
    from .elicitation import can_elicit, question_for

    if not can_elicit(ctx):
        return None
    try:
        _, scene = await request_run(ctx, instruction, image, image_base64, run_id, objects, view)
    except Exception:  # the tool body reports the same problem cleanly
        return None
    q = question_for(scene, instruction.strip(), task_questions=offline_plans(ctx, planner))
    return q.elicit() if q is not None else None


async def clarify(
    ctx: Ctx,
    answer: Annotated[ElicitationResult[Any], Resolve(ask_user)],
    instruction: str,
    image: str | None = None,
    image_base64: str | None = None,
    run_id: str | None = None,
    objects: list | None = None,
    view: str | None = None,
    planner: str = "auto",
) -> Any:
    """Resolver: what the answer changes (a Clarification; nothing when nothing was asked)."""
    from .elicitation import Clarification, answer_question, can_elicit, question_for

    text = instruction.strip()
    if not can_elicit(ctx) or getattr(answer, "data", "asked") is None:
        return Clarification(text)
    try:
        _, scene = await request_run(ctx, instruction, image, image_base64, run_id, objects, view)
    except Exception:
        return Clarification(text)
    q = question_for(scene, text, task_questions=offline_plans(ctx, planner))
    return answer_question(q, answer, scene, text)


async def sample_plan(
    ctx: Ctx,
    clarified: Annotated[Any, Resolve(clarify)],
    instruction: str,
    image: str | None = None,
    image_base64: str | None = None,
    run_id: str | None = None,
    objects: list | None = None,
    view: str | None = None,
    planner: str = "auto",
) -> Any:
    """Resolver: ask the client's model for the first plan when that is the planner to use.

    The scene must exist to write the prompt, so an image is analyzed here (with the object
    the user pointed at, if asked); the body and later rounds reuse that run.
    """
    if not wants_sampling(ctx, planner) or not client_samples(ctx):
        return None
    try:
        run, scene = await request_run(ctx, instruction, image, image_base64, run_id, objects, view)
        scene = await ensure_hint(ctx, run, scene, clarified.hint)
        system, turns = to_sampling(first_messages(run, scene, clarified.instruction))
    except Exception:  # the tool body reports the same problem cleanly
        return None
    return Sample(
        turns, system_prompt=system, max_tokens=4096, temperature=0.0, metadata={"purpose": "physlayer animation plan"}
    )


def sampling_provider(ctx: Any, sampled: Any) -> Any:
    """A planning provider whose first reply is the resolver's sample. Later replies
    (retries after a failed check) sample again mid-call where the protocol allows it
    (<= 2025-11-25); on 2026-07-28 there is one sample per call, so it stops there."""
    from mcp_types.version import is_version_at_least

    from ..planning.providers.base import ProviderError
    from ..planning.providers.callable import CallableProvider

    first = [sample_text(sampled)] if sampled is not None else []
    legacy = not is_version_at_least(ctx.protocol_version or "2025-11-25", "2026-07-28")

    def complete(messages: Any) -> str:
        if first:
            return first.pop()
        if not legacy:
            raise ProviderError("client sampling gives one reply per call on this protocol version")
        import anyio.from_thread

        from ..planning.prompt import Message

        system, turns = to_sampling([Message(m["role"], m["content"]) for m in messages])

        async def ask() -> Any:
            import warnings

            from mcp.shared.exceptions import MCPDeprecationWarning

            with warnings.catch_warnings():  # deprecated in 2026-07-28, still the legacy way mid-call
                warnings.simplefilter("ignore", MCPDeprecationWarning)
                return await ctx.session.create_message(turns, max_tokens=4096, system_prompt=system, temperature=0.0)

        return sample_text(anyio.from_thread.run(ask))

    return CallableProvider(complete, name="sampling")


@dataclass
class Request:
    """What one animate call asked for, past its checks."""

    instruction: str
    planner: str
    max_attempts: int
    render_video: bool
    on_checks_failed: str
    options: Any = None  # perception options for re-segmenting grounded objects


@dataclass
class Loop:
    """What the pipeline's loop gave: the planner used, its last PlanResult and summary."""

    used: Planner
    result: Any = None
    summary: Any = None
    settled: Any = None
    note: str | None = None


class SampledPlansFellShort(UserError):
    """The client's plans did not pass: the offline planner takes over (a UserError, so the
    run folder keeps the client's transcript in its history)."""


PLAN_SPAN, RENDER_SPAN = Span(0.4, 0.7), Span(0.7, 1.0)


async def decide(ctx: Any, res: Any, on_checks_failed: str) -> Any:
    """Physics still failing after the retries: the remedy given, the user's answer (asked
    mid-call, where the protocol allows), or the choices listed in the result."""
    from .elicitation import Settled, can_elicit, mid_call_allowed, physics_question

    q = physics_question(res.attempts, list(res.report.violations))
    settled = Settled(question=q, choice=None if on_checks_failed == "ask" else on_checks_failed)
    if settled.choice is not None:
        return settled
    if not (can_elicit(ctx) and mid_call_allowed(ctx)):
        return settled.offer()
    try:
        outcome = await ctx.elicit(q.message, q.schema)
    except ValueError as e:  # an answer outside the form: nothing is simulated from it
        raise UserError(f"the answer to {q.message!r} does not fit its form ({e}); "
                        f"choices: {', '.join(q.options)}") from None
    settled.answered(outcome)
    return settled


def settle_hook(ctx: Any, run: Any, req: Request, loop: Loop, fallback: bool, progress: Any) -> Any:
    """pipeline.animate's ``settle``: runs in the stage's worker thread, between the physics
    and the render. Keeps the result; stops a sampling pass that fell short (the offline
    planner goes next); applies the remedy for failing checks and simulates it again."""
    import anyio.from_thread

    from .elicitation import Settled, apply_failure_choice

    def settle(res: Any) -> Any:
        loop.result, loop.settled = res, Settled()
        if fallback and res.status not in ("ok", "unsupported"):
            raise SampledPlansFellShort(f"the client's plans did not pass ({res.status}: "
                                        f"{res.reason or 'checks failed'})")
        if res.status != "failed" or res.plan is None or res.report is None:
            return res
        loop.settled = anyio.from_thread.run(decide, ctx, res, req.on_checks_failed)
        if loop.settled.choice is None:
            return res
        plan = apply_failure_choice(res.plan, loop.settled.choice)
        check_plan_limits(state_of(ctx).limits, plan)
        run.write_json("plan.json", plan, stage="plan")
        rep = stage_fn("physics", "simulate_run")(run, plan, progress=progress).report
        res.plan, res.report, res.status = plan, rep, ("ok" if rep.passed else "failed")
        return res

    return settle


async def animate_once(ctx: Any, run: Any, req: Request, provider: Any, model: str | None, used: Planner,
                       fallback: bool = False) -> Loop:
    """One pass of :func:`physlayer_agent.pipeline.animate` on the analyzed run, in a worker
    thread (progress, cancellation), with this request's planner and remedies."""
    from ..errors import PhysicsCheckFailed
    from ..pipeline import animate as animate_loop

    loop = Loop(used)
    render_options = stage_fn("synthesis", "RenderOptions")(size=None, gif=True, frames_png=False)

    def body(progress: Any) -> Any:
        def staged(stage: str, fraction: float, message: str = "") -> None:
            progress(stage, (RENDER_SPAN if stage == "render" else PLAN_SPAN).at(fraction), message)

        return animate_loop(None, req.instruction, run, analyze_options=req.options, provider=provider, model=model,
                            max_attempts=req.max_attempts, render_options=render_options, progress=staged,
                            make_video=req.render_video, settle=settle_hook(ctx, run, req, loop, fallback, staged))

    try:
        loop.summary = await run_stage(ctx, state_of(ctx).limiter(), body)
    except PhysicsCheckFailed as e:
        loop.summary = e.report
    except SampledPlansFellShort:
        raise
    except UserError:
        if loop.result is None or loop.result.status != "unsupported":
            raise
    await log_notes(ctx, loop.result)
    return loop


def keep_sampling_transcript(run: Any) -> None:
    """The client's attempts beside the offline ones (a refused pass keeps its transcript in
    the run's history)."""
    kept = (run.history() or [{}])[-1].get("transcript")
    source = run.path / kept if kept else None
    if source is not None and source.is_file():
        with run.transaction("plan", wait=0, command="mcp animate"):
            run.write_bytes("transcript_sampling.jsonl", source.read_bytes(), stage="sampling")


async def plan_with(ctx: Any, run: Any, req: Request, sampled: Any, sampling: bool) -> Loop:
    """The pipeline's loop with the chosen planner: the client's model (its sampled first
    reply, if any) and the offline planner after it when its plans fall short, or the server's."""
    config = state_of(ctx).config
    note = None
    if sampling:
        try:
            return await animate_once(ctx, run, req, sampling_provider(ctx, sampled), None, "sampling", fallback=True)
        except SampledPlansFellShort as e:
            note = f"{e}; the offline planner took over (transcript_sampling.jsonl has the client's attempts)"
        except UserError as e:  # ProviderError: no more samples on this protocol
            note = f"client sampling stopped ({e}); the offline planner took over"
        keep_sampling_transcript(run)
    use_provider = req.planner in ("auto", "provider") and config.provider != "offline" and not sampling
    if use_provider:
        loop = await animate_once(ctx, run, req, config.provider, config.model, "provider")
    else:
        loop = await animate_once(ctx, run, req, "offline", None, "offline")
    loop.note = note
    return loop


def check_request(ctx: Any, instruction: str, planner: str, max_attempts: int) -> None:
    state = state_of(ctx)
    state.limits.check_count("max_attempts", max_attempts, state.limits.max_attempts)
    if not instruction.strip():
        raise UserError("instruction is blank; say what should happen, e.g. 'push the cup to the left'")
    if planner == "provider" and state.config.provider == "offline":
        raise UserError("planner='provider' but this server has no provider configured (start it with --provider)")
    if planner == "sampling" and not client_samples(ctx):
        raise UserError("planner='sampling' but this client does not offer sampling; use planner='auto' or 'offline'")


async def request_scene(ctx: Any, clarified: Any, instruction: str, image: str | None, image_base64: str | None,
                        run_id: str | None, objects: Any, view: Any) -> tuple[Any, Any]:
    """The run this call animates: the given one, or the photo analyzed (once per request)."""
    if run_id:
        if image is not None or image_base64 is not None:
            raise UserError("give run_id or an image, not both")
        run = state_of(ctx).runs.get(run_id)
        scene = load_scene(run)
    else:
        key = request_key(image, image_base64, list(objects or []), view, instruction)  # the request as sent
        run, scene = await analyze_photo(ctx, image, image_base64, objects, view, Span(0.0, 0.4), reuse_key=key)
        state_of(ctx).analyses.forget(key)  # this request has its run; a new request analyzes afresh
    return run, await ensure_hint(ctx, run, scene, clarified.hint)  # the object the user pointed at


def loop_status(loop: Loop, render_video: bool) -> Status:
    res = loop.result
    if res is not None and res.status == "unsupported":
        return "unsupported"
    if res is None or res.status != "ok":
        return "checks_failed"
    return "rendered" if render_video else "planned"


def animate_result(run: Any, instruction: str, loop: Loop, clarified: Any, render_video: bool) -> AnimateResult:
    res, settled = loop.result, loop.settled
    status = loop_status(loop, render_video)
    plan = res.plan if res is not None else None
    rep = res.report if res is not None else None
    unsupported = (res.unsupported or res.reason) if res is not None and status == "unsupported" else None
    result = AnimateResult(
        run_id=run.id, instruction=instruction, planner=loop.used, provider=res.provider if res else loop.used,
        model=res.model if res else None, status=status, attempts=res.attempts if res else 0,
        unsupported=unsupported, note=loop.note, task_type=str(plan.task_type) if plan else None,
        targets=list(plan.targets) if plan else [], rationale=plan.rationale if plan else None,
        checks_passed=rep.passed if rep is not None else None, violations=list(rep.violations) if rep else [],
        resources={"scene": run_uri(run.id, "scene.json")},
        questions=[q for q in (clarified.summary(), settled.summary if settled else None) if q],
        choices=settled.choices if settled else [], choice=settled.choice if settled else None)
    for key, rel in (("plan", "plan.json"), ("trajectory", "trajectory.json"), ("checks", "checks.json")):
        if run.exists(rel):
            result.resources[key] = run_uri(run.id, rel)
    return result


def result_head(run: Any, result: AnimateResult) -> str:
    if result.status == "rendered":
        return f"animated run {run.id} ({result.task_type} {', '.join(result.targets)}): {result.video_uri}"
    if result.status == "planned":
        return f"run {run.id}: planned and simulated (render_video=false)"
    if result.status == "unsupported":
        return f"run {run.id}: cannot animate this: {result.unsupported}"
    then = ("choose one of choices and call animate again with run_id and on_checks_failed" if result.choices
            else "see violations (each hint names the plan field to change)")
    return f"run {run.id}: physics checks still fail after {result.attempts} attempt(s); {then}"


def video_parts(run: Any, result: AnimateResult) -> list:
    """The video's link, parts and keyframe picture, when this call rendered one."""
    if result.status == "unsupported" or not run.exists("video.mp4") or not run.exists("render.json"):
        return []
    rs = render_summary(run, run.read_json("render.json"))
    result.video_uri = rs.video_uri
    result.resources.update(rs.resources)
    return render_content(run, rs)


async def apply_grounding(ctx: Any, run: Any, scene: Any, sampled: Any) -> tuple[Any, Any, Any, list[str]]:
    """The client's first reply named the objects (no objects were given): segment its boxes
    like user boxes (its surfaces as ``planner`` surfaces); the plan is then asked for again
    on that scene. -> (run, scene, the
    sampled reply still to use as a plan or None, the grounded labels)."""
    from ..perception.grounded import GroundedHints, grounded_hints
    from ..planning.loop import needs_grounding
    from .analysis import reanalyze
    from .grounding import parse_grounding

    if sampled is None or not needs_grounding(scene):
        return run, scene, sampled, []
    grounding = parse_grounding(sample_text(sampled))
    found = grounded_hints(grounding, scene.image.width, scene.image.height) if grounding else GroundedHints()
    if not found.objects:
        return run, scene, sampled, []
    labels = [h.label for h in found.objects]
    await report(ctx, 0.3, f"analyze: segmenting what your model named ({', '.join(labels)})")
    scene = await reanalyze(ctx, run, scene, found.objects, span=Span(0.3, 0.4), surfaces=found.surfaces)
    return run, scene, None, labels


@guard
async def animate(
    ctx: Ctx,
    instruction: Annotated[str, Field(min_length=1, max_length=2000, description=(
        "What should happen, e.g. 'push the cup off the table'."))],
    sampled: Annotated[CreateMessageResult | None, Resolve(sample_plan)],
    clarified: Annotated[Any, Resolve(clarify)],
    image: ImagePath = None,
    image_base64: ImageB64 = None,
    run_id: Annotated[str | None, Field(default=None, max_length=64, description=(
        "Reuse an analyzed run instead of an image."))] = None,
    objects: Hints = None,
    view: Annotated[Literal["side", "top"] | None, Field(default=None)] = None,
    planner: Annotated[Literal["auto", "provider", "sampling", "offline"], Field(default="auto", description=(
        "auto: the server's provider if configured, else your model via sampling if you support it, "
        "else offline."))] = "auto",
    max_attempts: Annotated[int, Field(default=3, ge=1, le=5)] = 3,
    render_video: Annotated[bool, Field(default=True, description="Render the video when a plan exists.")] = True,
    on_checks_failed: Annotated[Literal["ask", "keep", "leave_frame", "slower"], Field(default="ask", description=(
        "When the physics checks still fail after the retries: ask the user (where the client and protocol allow; "
        "else the result lists the choices), keep the best attempt, let objects leave the frame, or try slower."
    ))] = "ask",
) -> Annotated[CallToolResult, AnimateResult]:
    import time

    from .analysis import analyze_options
    from .elicitation import record_dialogue

    check_request(ctx, instruction, planner, max_attempts)
    t0 = time.perf_counter()
    asked = clarified.events()
    run, scene = await request_scene(ctx, clarified, instruction, image, image_base64, run_id, objects, view)
    text = (clarified.instruction or instruction).strip()
    timings = {"analyze": round(1000 * (time.perf_counter() - t0), 1)}
    await report(ctx, 0.4, "plan: starting")
    req = Request(text, planner, max_attempts, render_video, on_checks_failed,
                  analyze_options(state_of(ctx).limits, [], str(scene.view)))
    sampling = sampled is not None
    run, scene, sampled, grounded = await apply_grounding(ctx, run, scene, sampled)
    loop = await plan_with(ctx, run, req, sampled, sampling)
    steps = loop.summary.timings_s if loop.summary is not None else {}
    timings["plan_and_simulate"] = round(1000 * steps.get("plan+simulate", 0.0), 1)
    if "render" in steps:
        timings["render"] = round(1000 * steps["render"], 1)
    record_dialogue(run, asked, loop.settled.events if loop.settled else [])
    result = animate_result(run, clarified.instruction or instruction, loop, clarified, render_video)
    content = video_parts(run, result) if render_video else []
    result.timings_ms = timings
    result.grounded = grounded
    await report(ctx, 1.0, "animate: done")
    return tool_result(result, [text_part(result_head(run, result)), *content])


def register(app: Any) -> None:
    app.tool(annotations=WRITES, description=(
        "The whole loop in one call: photo (path or base64, or an existing run_id) + one sentence -> analysis, a plan "
        "(from the server's provider, your model through sampling, or the offline planner), physics with checks and "
        "retries, and the rendered video (a resource link) with a keyframe picture."))(animate)
