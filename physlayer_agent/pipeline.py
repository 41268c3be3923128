"""The whole loop, photo + sentence -> video: analyze -> plan (simulate, check, retry) -> render.

The CLI's ``animate``/``demo`` and the MCP ``animate`` tool are thin shells over
:func:`animate`. Each stage is imported when it runs, so importing this module is cheap.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import Field

from .errors import PhysicsCheckFailed, UserError
from .rundir import RunDir
from .schema.common import Model

__all__ = ["AnimateSummary", "animate", "Progress"]

Progress = Callable[[str, float, str], None]


class AnimateSummary(Model):
    """What ``physlayer animate`` reports at the end (``summary.json``)."""

    run_dir: str
    instruction: str
    task_type: str | None = None
    targets: list[str] = Field(default_factory=list)
    attempts: int = 0
    checks_passed: bool = False
    violations: list[dict[str, Any]] = Field(default_factory=list)
    unsupported: str | None = None
    timings_s: dict[str, float] = Field(default_factory=dict)
    outputs: dict[str, str] = Field(default_factory=dict)
    quality: dict[str, Any] = Field(default_factory=dict)
    grounded: list[str] = Field(default_factory=list, description="Objects a vision planner named (no --object given).")
    status: str | None = Field(default=None, description="The planning loop's end: ok, failed, unsupported, budget.")
    provider: str | None = None
    model: str | None = None
    reason: str | None = Field(default=None, description="Why no plan came out, when none did.")


def _stage(progress: Progress | None, name: str) -> Progress | None:
    if progress is None:
        return None
    return lambda stage, fraction, message="": progress(name if stage in (None, "") else stage, fraction, message)


def animate(
    image: Any,
    instruction: str,
    out: RunDir | str | Path,
    *,
    analyze_options: Any = None,
    provider: Any = "offline",
    model: str | None = None,
    max_attempts: int = 3,
    render_options: Any = None,
    progress: Progress | None = None,
    planner_kwargs: dict[str, Any] | None = None,
    wait: float | None = 0,
    make_video: bool = True,
    settle: Callable[[Any], Any] | None = None,
) -> AnimateSummary:
    """Run every stage into ``out``. Raises UserError for bad input or an unsupported
    instruction, PhysicsCheckFailed (with the summary) when the checks still fail after the
    retries -- the best attempt is rendered and every report is written in that case too.

    The run is one transaction on ``out`` (its lock, ``wait`` seconds for a busy folder):
    a refused run leaves the folder's results as they were.

    Hooks for shells that do more around the loop (the MCP server): ``image=None`` plans on
    the scene already in ``out`` (analyzed before, to ask the user about it); ``provider``
    may be a provider object (the client's model through sampling); ``progress`` raising
    stops the run at its next step (cancellation); ``settle(plan_result)`` sees the planning
    result before anything is rendered and returns it, possibly revised (a remedy the user
    chose for failing checks); ``make_video=False`` stops after the physics."""
    if not instruction or not instruction.strip():
        raise UserError("instruction: empty; say what should happen, e.g. 'push the cup to the left'")
    run = out if isinstance(out, RunDir) else RunDir(out)
    steps = _Steps(image, analyze_options, progress, make_video, settle,
                   {"provider": provider, "model": model, "max_attempts": max_attempts, **(planner_kwargs or {})})
    with run.transaction("animate", wait=wait, command="animate"):
        summary, failure = _animate_in(run, instruction, steps, render_options)
    if failure is not None:  # exit 3: the best attempt is committed, then reported
        raise failure
    return summary


@dataclass
class _Steps:
    """How one animate call runs its stages (see animate's hooks)."""

    image: Any
    analyze_options: Any
    progress: Progress | None
    make_video: bool
    settle: Callable[[Any], Any] | None
    plan_kw: dict[str, Any]

    def analyze(self, run: RunDir, options: Any) -> None:
        from . import perception

        image = self.image
        if image is None:  # planned on the run's own photo (already analyzed)
            from .schema.scene import Scene

            image = str(run.file(run.read_model("scene.json", Scene).image.path))
        perception.analyze(image, run, options, progress=_stage(self.progress, "analyze"))

    def plan(self, run: RunDir, instruction: str, summary: AnimateSummary) -> Any:
        from . import planning

        result = planning.plan_run(run, instruction, progress=_stage(self.progress, "plan"), **self.plan_kw)
        if result.status == "grounded" and result.grounding is not None:
            # The vision model named the objects (the user gave none): segment them like user
            # boxes and plan again on that scene; the grounding turn's transcript is kept.
            summary.grounded = [o.label for o in result.grounding.objects]
            run.write_text("transcript-grounding.jsonl", run.file("transcript.jsonl").read_text(), stage="plan")
            from .perception.grounded import with_grounding
            from .schema.scene import Scene

            size = run.read_model("scene.json", Scene).image
            self.analyze(run, with_grounding(self.analyze_options, result.grounding, size.width, size.height))
            result = planning.plan_run(run, instruction, progress=_stage(self.progress, "plan"), **self.plan_kw)
        return self.settle(result) if self.settle is not None else result


def _animate_in(run: RunDir, instruction: str, steps: _Steps,
                render_options: Any) -> tuple[AnimateSummary, PhysicsCheckFailed | None]:
    """The stages inside the run's transaction. A UserError leaves the results untouched."""
    from . import synthesis

    summary = AnimateSummary(run_dir=str(run.path), instruction=instruction)
    t = time.perf_counter()
    if steps.image is not None:
        steps.analyze(run, steps.analyze_options)
        summary.timings_s["analyze"] = round(time.perf_counter() - t, 3)

    t = time.perf_counter()
    result = steps.plan(run, instruction, summary)
    summary.timings_s["plan+simulate"] = round(time.perf_counter() - t, 3)
    summary.attempts = result.attempts
    summary.provider, summary.model, summary.status = result.provider, result.model, result.status
    if result.status == "grounded":  # grounded twice: the model keeps naming instead of planning
        run.write_json("summary.json", summary, stage="animate")
        return summary, PhysicsCheckFailed("the planner named objects twice without planning; see "
                                           f"{run.path / 'transcript.jsonl'}", report=summary)
    if result.status == "unsupported":
        raise UserError(f"instruction {instruction!r} is not supported: {result.unsupported}")
    if result.plan is None:  # no attempt produced a valid plan (an LLM kept breaking the schema)
        summary.violations = list(result.problems)
        summary.reason = result.reason
        run.write_json("summary.json", summary, stage="animate")
        return summary, PhysicsCheckFailed(f"no valid plan after {result.attempts} attempt(s): {result.reason}; "
                                           f"see {run.path / 'transcript.jsonl'}", report=summary)
    summary.task_type = str(result.plan.task_type)
    summary.targets = list(result.plan.targets)
    report = result.report
    summary.checks_passed = bool(report is not None and report.passed)
    if report is not None:
        summary.violations = [v.feedback() for v in report.violations]

    if steps.make_video:
        t = time.perf_counter()
        rendered = synthesis.render_run(run, render_options, progress=_stage(steps.progress, "render"))
        summary.timings_s["render"] = round(time.perf_counter() - t, 3)
        summary.outputs = {k: str(run.path / v) for k, v in _outputs(rendered).items()}
        summary.quality = _quality(rendered)
    summary.timings_s["total"] = round(sum(summary.timings_s.values()), 3)
    run.write_json("summary.json", summary, stage="animate")
    if not summary.checks_passed:
        return summary, PhysicsCheckFailed(
            f"physics checks still fail after {summary.attempts} attempt(s); best attempt written to {run.path}",
            report=summary)
    return summary, None


def _outputs(rendered: Any) -> dict[str, str]:
    outputs = getattr(rendered, "outputs", None) or {}
    if hasattr(outputs, "model_dump"):
        outputs = outputs.model_dump()
    return {k: v for k, v in dict(outputs).items() if isinstance(v, str)}


def _quality(rendered: Any) -> dict[str, Any]:
    q = getattr(rendered, "quality", None)
    if q is None:
        return {}
    return q.model_dump() if hasattr(q, "model_dump") else dict(q)
