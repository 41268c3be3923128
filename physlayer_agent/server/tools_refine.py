"""The ``refine`` tool: a follow-up on a run's last video ("slower", "the other way", "undo").

A thin shell over :func:`physlayer_agent.refine.refine`, in a worker thread (progress,
cancellation) and one transaction on the run: every turn's plan and video stay in
``turns/<n>``, and a refused follow-up leaves the run as it was.
"""

from typing import Annotated, Any

from mcp_types import CallToolResult
from pydantic import Field

from ..errors import UserError
from .models import RefineResult
from .resources import run_uri
from .tools_animate import Status
from .tools_common import WRITES, Ctx, RunId, guard, load_scene, stage_fn, state_of, text_part, tool_result
from .tools_render import render_content, render_summary
from .work import run_stage

__all__ = ["register"]


def _follow_up(run: Any, instruction: str, config: Any, max_attempts: int, render_video: bool) -> Any:
    """The refine body for the worker thread -> (summary, PhysicsCheckFailed or None); a
    failing check keeps its turn, as animate keeps its best attempt."""
    from ..errors import PhysicsCheckFailed
    from ..refine import refine as refine_run

    render_options = stage_fn("synthesis", "RenderOptions")(size=None, gif=True, frames_png=False)

    def body(progress: Any) -> Any:
        with run.transaction("refine", wait=0, command="mcp refine"):
            try:
                return refine_run(run, instruction, provider=config.provider, model=config.model,
                                  max_attempts=max_attempts, render_options=render_options, progress=progress,
                                  make_video=render_video), None
            except PhysicsCheckFailed as e:
                return e.report, e

    return body


def _result(run: Any, summary: Any, failed: bool, planner: Any, provider: str, model: str | None,
            render_video: bool) -> RefineResult:
    from .. import conversation
    from ..schema.checks import CheckReport

    conv = conversation.load(run)
    turn = conv.last()
    if turn is None:  # refine always records its turn; a run without one is broken
        raise UserError(f"run {run.id!r}: the follow-up left no turn in conversation.json")
    rep = run.read_model("checks.json", CheckReport) if run.exists("checks.json") else None
    status: Status = "checks_failed" if failed else ("rendered" if render_video or turn.status == "undo" else "planned")
    result = RefineResult(
        run_id=run.id, instruction=turn.instruction, planner=planner, provider=provider, model=model, status=status,
        attempts=summary.attempts, task_type=summary.task_type, targets=list(summary.targets),
        checks_passed=rep.passed if rep is not None else None, violations=list(rep.violations) if rep else [],
        resources={"scene": run_uri(run.id, "scene.json")}, timings_ms={k: round(1000 * v, 1) for k, v in
                                                                       summary.timings_s.items()},
        turn=turn.number, read_as=turn.read_as, turn_folder=turn.folder,
        turns=[{"number": t.number, "instruction": t.instruction, "read_as": t.read_as, "status": t.status}
               for t in conv.turns])
    for key, rel in (("plan", "plan.json"), ("trajectory", "trajectory.json"), ("checks", "checks.json"),
                     ("conversation", "conversation.json")):
        if run.exists(rel):
            result.resources[key] = run_uri(run.id, rel)
    return result


@guard
async def refine(
    ctx: Ctx, run_id: RunId,
    instruction: Annotated[str, Field(min_length=1, max_length=2000, description=(
        "A follow-up on the run's last video: 'slower', 'harder', 'the other way', 'a bit further', "
        "'also drop a ball', 'not the cup, the saucer', 'undo'."))],
    max_attempts: Annotated[int, Field(default=3, ge=1, le=5)] = 3,
    render_video: Annotated[bool, Field(default=True, description="Render this turn's video.")] = True,
) -> Annotated[CallToolResult, RefineResult]:
    state = state_of(ctx)
    state.limits.check_count("max_attempts", max_attempts, state.limits.max_attempts)
    if not instruction.strip():
        raise UserError("instruction is blank; say how to change the last video, e.g. 'slower' or 'the other way'")
    run = state.runs.get(run_id)
    load_scene(run)
    config = state.config
    body = _follow_up(run, instruction, config, max_attempts, render_video)
    summary, failure = await run_stage(ctx, state.limiter(), body)
    planner = "offline" if config.provider == "offline" else "provider"
    result = _result(run, summary, failure is not None, planner, config.provider, config.model, render_video)
    content = []
    if render_video and run.exists("video.mp4") and run.exists("render.json"):
        rs = render_summary(run, run.read_json("render.json"))
        result.video_uri = rs.video_uri
        result.resources.update(rs.resources)
        content = render_content(run, rs)
    head = (f"run {run.id} turn {result.turn} ({result.read_as}): "
            + (f"{result.video_uri}" if result.status == "rendered" else result.status))
    if failure is not None:
        head += f"; {failure}"
    return tool_result(result, [text_part(head), *content])


def register(app: Any) -> None:
    app.tool(annotations=WRITES, description=(
        "Refine a run's last video with a follow-up instruction: 'slower', 'harder', 'the other way', 'a bit "
        "further', 'also drop a ball', 'not the cup, the saucer', 'undo'. The previous plan is revised, not "
        "started over; every turn's plan and video are kept in the run (turns/<n>). Returns the same result as "
        "animate plus the turn number and how the follow-up was read."))(refine)
