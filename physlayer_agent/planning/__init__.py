"""Planning: one sentence + a scene -> a validated AnimationPlan, retried on physics failures.

>>> from physlayer_agent.planning import plan_run            # doctest: +SKIP
>>> result = plan_run(RunDir("runs/cup"), "push the cup off the table")  # doctest: +SKIP
>>> result.plan.task_type, result.attempts                     # doctest: +SKIP
('control', 1)

``plan_run`` reads ``scene.json`` from the run folder, runs the agent loop (``loop.py``) with
the chosen provider (``providers/``; ``offline`` needs no key) and writes ``plan.json`` (the
plan that passed, or the best simulated attempt when none did) and ``transcript.jsonl``
(always).
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..rundir import RunDir
from ..schema.checks import CheckReport
from ..schema.grounding import Grounding
from ..schema.plan import AnimationPlan
from ..schema.scene import Scene
from .loop import Budget, LoopOutcome, run_loop, transcript_header
from .providers import PROVIDERS, Provider, Settings, Usage, get_provider

__all__ = ["plan_run", "plan_scene", "check_instruction", "PlanResult", "Budget", "Settings", "physics_simulate_run", "PROVIDERS"]

MAX_INSTRUCTION = 2000


@dataclass
class PlanResult:
    status: str  # ok | unsupported | failed | budget | grounded
    plan: AnimationPlan | None  # ok: the plan; failed: the best simulated attempt
    attempts: int
    unsupported: str | None = None
    report: CheckReport | None = None
    problems: list[dict[str, Any]] = field(default_factory=list)
    usage: Usage = field(default_factory=Usage)
    provider: str = "offline"
    model: str = ""
    simulated: bool = False
    reason: str = ""
    transcript: Path | None = None
    plan_path: Path | None = None
    grounding: Grounding | None = None  # status "grounded": what the vision model named

    @property
    def ok(self) -> bool:
        return self.status == "ok" and self.plan is not None

    def to_dict(self) -> dict[str, Any]:
        return {
            "status": self.status, "attempts": self.attempts, "provider": self.provider, "model": self.model,
            "simulated": self.simulated, "unsupported": self.unsupported, "reason": self.reason,
            "task_type": self.plan.task_type if self.plan else None, "targets": self.plan.targets if self.plan else [],
            "checks_passed": self.report.passed if self.report else None, "problems": self.problems,
            "usage": self.usage.to_dict(), "plan": str(self.plan_path) if self.plan_path else None,
            "transcript": str(self.transcript) if self.transcript else None,
            "grounding": self.grounding.model_dump(mode="json") if self.grounding else None,
        }


def physics_simulate_run() -> Callable[[RunDir, AnimationPlan], Any] | None:
    """``physlayer_agent.physics.simulate_run`` (run, plan) -> SimulationResult when the physics
    stage is installed, else None."""
    try:
        mod = importlib.import_module("physlayer_agent.physics")
    except ImportError:
        return None
    return getattr(mod, "simulate_run", None)


def check_instruction(instruction: str) -> str:
    if not isinstance(instruction, str):
        raise UserError(f"instruction must be text, got {type(instruction).__name__}")
    text = " ".join(instruction.split())
    if not text:
        raise UserError("instruction is empty; say what should happen, e.g. \"push the cup to the left\"")
    if len(text) > MAX_INSTRUCTION:
        raise UserError(f"instruction is {len(text)} characters; allowed: at most {MAX_INSTRUCTION}")
    return text


def _check_overrides(overrides: dict[str, Any]) -> None:
    """Simulation settings given by the user, checked against SimSettings' ranges."""
    from pydantic import ValidationError

    from ..schema.plan import SimSettings

    unknown = sorted(set(overrides) - set(SimSettings.model_fields))
    if unknown:
        raise UserError(f"simulation setting(s) {unknown} unknown; known: {', '.join(SimSettings.model_fields)}")
    try:  # as the loop will apply them: more frames than the default steps raise the steps
        from .loop import apply_overrides

        apply_overrides(SimSettings(), overrides)
    except ValidationError as e:
        err = e.errors()[0]
        if err["loc"] and err["loc"][0] == "steps" and "steps" not in overrides:  # raised for the frames
            raise UserError(f"simulation.frames={overrides.get('frames')!r}: needs as many steps, and steps are "
                            f"at most {SimSettings.model_fields['steps'].metadata[-1].le}") from None
        where = f"simulation.{err['loc'][0]}={err.get('input')!r}" if err["loc"] else "simulation"
        raise UserError(f"{where}: {err['msg'].removeprefix('Value error, ')}") from None


def _provider(provider: str | Provider) -> Provider:
    return get_provider(provider) if isinstance(provider, str) else provider


def plan_scene(
    scene: Scene,
    instruction: str,
    provider: str | Provider = "offline",
    model: str | None = None,
    max_attempts: int = 3,
    *,
    base_url: str | None = None,
    settings: Settings | None = None,
    budget: Budget | None = None,
    simulate: Callable[[AnimationPlan], CheckReport] | None = None,
    record: Callable[[dict[str, Any]], None] = lambda e: None,
    sleep: Callable[[float], None] | None = None,
    sim_overrides: dict[str, Any] | None = None,
    photo: Any = None,
    history: list[Any] | None = None,
) -> tuple[LoopOutcome, Provider, Settings]:
    """The loop on a Scene in memory (no files); ``plan_run`` is the run-folder wrapper.
    ``photo`` (path or RGB array) goes to providers that see images."""
    text = check_instruction(instruction)
    if sim_overrides:
        _check_overrides(sim_overrides)
    if not 1 <= int(max_attempts) <= 20:
        raise UserError(f"--max-attempts {max_attempts} is outside 1 to 20")
    prov = _provider(provider)
    chosen: dict[str, Any] = {k: v for k, v in (("model", model), ("base_url", base_url)) if v}
    settings = replace(settings or Settings(), **chosen)
    budget = replace(budget or Budget(), max_attempts=int(max_attempts))
    record(transcript_header(prov, settings, text, budget))
    kw: dict[str, Any] = {"sleep": sleep} if sleep is not None else {}
    if sim_overrides:
        kw["sim_overrides"] = sim_overrides
    out = run_loop(scene, text, prov, settings, budget, simulate, record=record, photo=photo, history=history, **kw)
    record({"event": "end", "status": out.status, "attempts": len(out.attempts), "usage": out.usage.to_dict(),
            "simulated": out.simulated, "reason": out.reason, "unsupported": out.unsupported})
    return out, prov, settings


def plan_run(
    run: RunDir | str | Path,
    instruction: str,
    provider: str | Provider = "offline",
    model: str | None = None,
    max_attempts: int = 3,
    *,
    base_url: str | None = None,
    simulate: bool | Callable[[RunDir, AnimationPlan], Any] = True,
    settings: Settings | None = None,
    budget: Budget | None = None,
    sleep: Callable[[float], None] | None = None,
    progress: Callable[[str, float, str], None] | None = None,
    sim_overrides: dict[str, Any] | None = None,
    seed_reply: str | None = None,
    keep: Any = None,
    history: list[Any] | None = None,
) -> PlanResult:
    """Plan ``instruction`` for the scene in ``run``; see the module docstring.

    ``simulate``: True uses ``physics.simulate_run`` when installed (skipped, and said so in
    the transcript, when not); False validates without simulating; a callable
    ``(run, plan) -> result`` with a ``.report`` (a CheckReport), as ``simulate_run``'s
    SimulationResult, replaces the physics step (tests).
    ``seed_reply``: the first attempt's answer is given (a follow-up's revised plan); repairs
    go to the provider, within ``keep`` (a follow-up's ``followup.Keep``: what a repair must not
    undo). ``history``: a conversation's earlier turns for the provider to read.
    """
    run = run if isinstance(run, RunDir) else RunDir(run, create=False)
    scene = run.read_model("scene.json", Scene)
    text = check_instruction(instruction)
    sim_fn = None
    note = None
    if callable(simulate):
        sim_fn = simulate
    elif simulate:
        sim_fn = physics_simulate_run()
        if sim_fn is None:
            note = "physics stage not installed: plans are validated but not simulated"
    lines: list[str] = []

    def record(event: dict[str, Any]) -> None:
        lines.append(json.dumps(event, default=str, ensure_ascii=False))
        run.write_text("transcript.jsonl", "\n".join(lines) + "\n", stage="plan")
        if progress and event.get("event") == "attempt":
            progress("plan", min(1.0, event["number"] / max(1, max_attempts)), f"attempt {event['number']}: {event['stage']}")

    if note:
        lines.append(json.dumps({"event": "note", "msg": note}))
    if seed_reply is not None:
        from .providers.seeded import SeededProvider

        provider = SeededProvider(seed_reply, _provider(provider), keep)
    try:
        out, prov, settings = plan_scene(
            scene, text, provider, model, max_attempts, base_url=base_url, settings=settings, budget=budget,
            simulate=(lambda plan: sim_fn(run, plan).report) if sim_fn else None, record=record, sleep=sleep,
            sim_overrides=sim_overrides, photo=_photo(run, scene), history=history,
        )
    except Exception as e:
        record({"event": "error", "error": f"{e.__class__.__name__}: {e}"[:500]})
        raise
    plan_path = None
    if out.status in ("ok", "failed") and out.plan is not None:
        # a failed loop still leaves its best attempt beside its trajectory and checks
        plan_path = run.write_json("plan.json", out.plan, stage="plan")
    return PlanResult(
        status=out.status, plan=out.plan if out.status in ("ok", "failed") else None, attempts=len(out.attempts),
        unsupported=out.unsupported, report=out.report, problems=out.problems, usage=out.usage,
        provider=prov.name, model=settings.model or prov.default_model, simulated=out.simulated, reason=out.reason,
        transcript=run.file("transcript.jsonl"), plan_path=plan_path, grounding=out.grounding,
    )


def _photo(run: RunDir, scene: Scene) -> Path | None:
    """The photo analyze copied into the run folder (what a vision provider is shown)."""
    p = run.file(scene.image.path)
    return p if p.is_file() else None
