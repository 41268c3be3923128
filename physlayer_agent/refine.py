"""A follow-up turn on a run: "slower", "the other way", "also drop a ball", "undo".

The CLI's ``physlayer refine RUN_DIR TEXT`` and the MCP ``refine`` tool are thin shells over
:func:`refine`. It reads the run's latest plan, works out what the follow-up changes (offline:
:mod:`.planning.followup`; an LLM reads the previous plan as its own turn and the follow-up as
the next), simulates and checks the revised plan through the same agent loop as ``animate``,
renders it, and keeps every turn's plan and video (:mod:`.conversation`).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from . import conversation
from .errors import PhysicsCheckFailed, UserError
from .pipeline import AnimateSummary, Progress, _outputs, _quality, _stage
from .rundir import RunDir

__all__ = ["refine"]


def _previous(run: RunDir):
    from .schema.plan import AnimationPlan

    if not run.exists("plan.json"):
        raise UserError(f"{run.path}: this run has no plan yet; a follow-up refines an earlier video "
                        "(start with 'physlayer animate PHOTO \"...\" -o RUN_DIR')")
    return run.read_model("plan.json", AnimationPlan)


VISIBLE_FRAC = 0.06  # of the image size: what was asked must still be seen (the checks want 5%)


def _travels(run: RunDir, prev) -> dict[str, float]:
    """How far each target of the previous turn travelled, px (start to end)."""
    from .schema.trajectory import Trajectory

    if not run.exists("trajectory.json"):
        return {}
    traj = Trajectory.model_validate_json(run.file("trajectory.json").read_text())
    out = {}
    for oid in prev.targets:
        path = traj.path(oid)
        if len(path) >= 2:
            out[oid] = ((path[-1].x - path[0].x) ** 2 + (path[-1].y - path[0].y) ** 2) ** 0.5
    return out


def _scaled(run: RunDir, prev, scene, fu):
    """'slower' scales speed; a slowed shove that would no longer show is held longer
    (``followup.hold_for_travel``), so the turn is slower and still a push that shows.
    'not so far' asks for less travel: its slower shove is not held."""
    from .planning import followup

    factor = fu.factor
    plan = followup.scale_plan(prev, factor)
    if factor >= 1.0 or fu.measure == "distance":
        return plan
    need = VISIBLE_FRAC * max(scene.image.width, scene.image.height)
    return followup.hold_for_travel(plan, _travels(run, prev), factor, need)


def _offline_seed(fu, prev, scene, run: RunDir) -> tuple[str | None, Any]:
    """The revised plan for follow-ups read here, as the loop's first answer (None: plan
    fu.text as it is), and its ``Keep`` (what a repair must not undo). Planned in memory, so
    a follow-up that cannot apply is refused before anything in the run folder changes."""
    from .planning import followup, plan_scene

    if fu.kind == "scale":
        return _scaled(run, prev, scene, fu).model_dump_json(), followup.keep_for(fu, prev, fu.factor)
    if fu.kind == "reverse":
        return followup.reverse_plan(prev).model_dump_json(), None
    out, _, _ = plan_scene(scene, fu.text)  # validated, not simulated
    if out.plan is None:
        raise UserError(f"follow-up read as {fu.text!r}: {out.unsupported or out.reason}")
    if fu.kind == "add":
        return followup.merge_plans(prev, out.plan).model_dump_json(), followup.keep_for(fu, prev)
    return None, None


def _held_to(result, fu, run: RunDir, text: str, kw: dict[str, Any]):
    """A restated instruction must act on the objects its words meant ('it', 'the other
    one'); when the planner picked others, the plan is renamed and run again."""
    from .planning import followup, plan_run

    got = list(result.plan.targets) if result.plan is not None else []
    want = fu.targets
    if not want or not got or got == want or len(got) != len(want):
        return result
    revised = followup.retarget_plan(result.plan, dict(zip(got, want, strict=True)))
    return plan_run(run, text, seed_reply=revised.model_dump_json(), **kw)


def _undo(run: RunDir, conv, back, text: str) -> AnimateSummary:
    conversation.restore_turn(run, back)
    summary = (AnimateSummary.model_validate_json(run.file("summary.json").read_text()) if run.exists("summary.json")
               else AnimateSummary(run_dir=str(run.path), instruction=back.instruction))
    summary.instruction = text
    conversation.archive_turn(run, conv, text, read_as=f"undo: back to turn {back.number}", status="undo",
                              plan_info={"task_type": back.task_type, "targets": back.targets}, restores=back.number)
    return summary


def refine(
    run: RunDir | str | Path,
    instruction: str,
    *,
    provider: str = "offline",
    model: str | None = None,
    max_attempts: int = 3,
    render_options: Any = None,
    progress: Progress | None = None,
    planner_kwargs: dict[str, Any] | None = None,
    make_video: bool = True,
) -> AnimateSummary:
    """One follow-up turn; see the module docstring. ``make_video=False`` plans and simulates
    only (corpus runs); the turn then keeps no video. Raises UserError for bad input (nothing
    changed then), PhysicsCheckFailed when the checks still fail (the best attempt is kept as
    the turn, as ``animate`` does)."""
    from . import planning, synthesis
    from .planning.followup import read_followup, turn_summary
    from .planning.prompt import Message
    from .schema.scene import Scene

    run = run if isinstance(run, RunDir) else RunDir(run, create=False)
    text = planning.check_instruction(instruction)
    scene = run.read_model("scene.json", Scene)
    prev = _previous(run)
    conv = conversation.load(run)
    fu = read_followup(text, prev.instruction, list(prev.targets), scene)
    # Everything that can refuse happens before the folder is touched.
    back = conv.undo_target() if fu.kind == "undo" else None
    if fu.kind == "undo" and back is None:
        raise UserError("undo: there is no earlier turn to go back to (the first turn is shown)")
    seed, keep = _offline_seed(fu, prev, scene, run) if provider == "offline" and fu.kind != "undo" else (None, None)
    if not conv.turns:  # the run's first video becomes turn 1
        conversation.archive_turn(run, conv, prev.instruction, read_as="first instruction",
                                  plan_info=turn_summary(prev))
    if back is not None:
        return _undo(run, conv, back, text)

    kw: dict[str, Any] = {"provider": provider, "model": model, "max_attempts": max_attempts,
                          "progress": _stage(progress, "plan"), **(planner_kwargs or {})}
    summary = AnimateSummary(run_dir=str(run.path), instruction=text)
    t = time.perf_counter()
    if provider == "offline":
        planned = fu.text if seed is None and fu.text else text
        result = planning.plan_run(run, planned, seed_reply=seed, keep=keep, **kw)
        if seed is None:
            result = _held_to(result, fu, run, planned, kw)
    else:  # the model reads its previous plan as its own turn, then the follow-up
        from .planning.prompt import template

        follow = template("followup").substitute(turn=len(conv.turns) + 1, instruction_json=json.dumps(text))
        history = [Message("assistant", prev.model_dump_json()), Message("user", follow)]
        result = planning.plan_run(run, prev.instruction or text, history=history, **kw)
    summary.timings_s["plan+simulate"] = round(time.perf_counter() - t, 3)
    summary.attempts = result.attempts
    if result.plan is None:
        raise UserError(f"follow-up {text!r} ({fu.describe()}): {result.unsupported or result.reason}")
    summary.task_type, summary.targets = str(result.plan.task_type), list(result.plan.targets)
    report = result.report
    summary.checks_passed = bool(report is not None and report.passed)
    summary.violations = [v.feedback() for v in report.violations] if report is not None else []

    if make_video:
        t = time.perf_counter()
        rendered = synthesis.render_run(run, render_options, progress=_stage(progress, "render"))
        summary.timings_s["render"] = round(time.perf_counter() - t, 3)
        summary.outputs = {k: str(run.file(v)) for k, v in _outputs(rendered).items()}
        summary.quality = _quality(rendered)
    else:  # the previous turn's video would disagree with this turn's plan
        for name in ("video.mp4", "preview.gif", "sheet.png", "render.json"):
            run.file(name).unlink(missing_ok=True)
    summary.timings_s["total"] = round(sum(summary.timings_s.values()), 3)
    run.write_json("summary.json", summary, stage="refine")
    conversation.archive_turn(run, conv, text, read_as=fu.describe(),
                              status="ok" if summary.checks_passed else "checks_failed",
                              plan_info=turn_summary(result.plan))
    if not summary.checks_passed:
        raise PhysicsCheckFailed(f"physics checks still fail after {summary.attempts} attempt(s) for the follow-up; "
                                 f"best attempt written to {run.path}", report=summary)
    return summary
