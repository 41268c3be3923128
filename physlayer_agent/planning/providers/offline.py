"""The offline planner behind the provider interface.

The agent loop hands it the Scene object and the earlier attempts (a :class:`Turn`), so it
never parses its own prompt back. A first attempt plans the sentence; a repair reads the
typed violations of the earlier attempts -- ``Violation.check`` and its numbers -- and
re-plans with a speed factor solved from them (``repair``): bisection between the largest
factor that fell short (``direction``, ``falls``, ``collision``) and the smallest that
overshot (``left_frame``, ``explosion``, ...), a step sized from the shortfall when only one
side is known. Sinking in (``penetration``) doubles the sub-steps; a dropped thing that
bounces out under the picture is allowed to.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

from ...schema.checks import CheckName, Violation
from ...schema.plan import AnimationPlan
from ...schema.wire import WireSchema
from ..prompt import Message
from ..solver import solve_speed
from .base import ProviderError, Reply, Settings, Tried, Turn, Usage

__all__ = ["OfflineProvider", "Repair", "repair", "OVERSHOOT", "SHORTFALL"]

OVERSHOOT = {
    CheckName.left_frame,
    CheckName.explosion,
    CheckName.energy_gain,
    CheckName.depth_range,
    CheckName.scale_range,
    CheckName.non_finite,
}
SHORTFALL = {CheckName.direction, CheckName.falls, CheckName.collision}
MAX_GROW = 3.0


@dataclass
class Repair:
    """How an attempt was made: the speed factor and the settings a repair changed."""

    strength: float = 1.0
    substeps: int | None = None
    allow_leave_frame: bool = False


def _point(observed: Any) -> tuple[float, float] | None:
    m = re.match(r"\(\s*(-?[\d.]+),\s*(-?[\d.]+)\)", str(observed or ""))
    return (float(m.group(1)), float(m.group(2))) if m else None


def _wanted(v: Violation) -> float | None:
    m = re.match(r"\s*>=\s*(-?[\d.]+)", v.allowed or "")
    return float(m.group(1)) if m else None


def _driven(plan: AnimationPlan) -> set[str]:
    ids = {a.object_id for a in (plan.control.actions if plan.control else [])}
    return ids | {o.object_id for o in plan.objects if o.initial_velocity.norm() > 0}


def _falls_out_below(v: Violation, plan: AnimationPlan, height: int) -> bool:
    """Dropped (no push of its own), it bounces off and falls out under the picture: that is
    what gravity does, not an overshoot to turn down."""
    p = _point(v.observed)
    return (
        v.check == CheckName.left_frame
        and p is not None
        and p[1] > height
        and v.object_id is not None
        and v.object_id not in _driven(plan)
        and plan.simulation.gravity is not False
    )


def _verdict(tried: Tried, height: int) -> tuple[str | None, float]:
    """('over' | 'under' | None, suggested growth) of one attempt from its violations."""
    over = [v for v in tried.violations if v.check in OVERSHOOT and not _falls_out_below(v, tried.plan, height)]
    if over:
        return "over", 1.0
    under = [v for v in tried.violations if v.check in SHORTFALL]
    if not under:
        return None, 1.0
    grow = 1.8
    for v in under:
        want, got = _wanted(v), v.observed
        if want is not None and isinstance(got, (int, float)) and got > 0.5:
            # a slide covers d ~ v^2: the speed factor for the missing distance, with a margin
            grow = max(min(MAX_GROW, 1.2 * (want / got) ** 0.5), 1.2)
    return "under", grow


def repair(turn: Turn) -> Repair | None:
    """The next attempt's settings from the earlier attempts' typed violations; None when
    nothing here can help (parse or schema problems: the planner starts over)."""
    tried = [t for t in turn.history if isinstance(t.raw, Repair) and t.plan is not None]
    if not tried or not tried[-1].violations:
        return None
    height = turn.scene.image.height
    last, cur = tried[-1], tried[-1].raw
    nxt = Repair(cur.strength, cur.substeps, cur.allow_leave_frame)
    if (
        any(_falls_out_below(v, last.plan, height) for v in last.violations)
        and not last.plan.simulation.allow_leave_frame
    ):
        nxt.allow_leave_frame = True
    if any(v.check == CheckName.penetration for v in last.violations):
        nxt.substeps = min(64, (cur.substeps or last.plan.simulation.substeps) * 2)
    lo = hi = None
    grow = 1.8
    for t in tried:
        verdict, g = _verdict(t, height)
        if verdict == "over":
            hi = t.raw.strength if hi is None else min(hi, t.raw.strength)
        elif verdict == "under":
            lo = t.raw.strength if lo is None else max(lo, t.raw.strength)
            if t is last:
                grow = g
    if lo is not None and hi is not None and lo >= hi:
        lo = None  # contradictory (a bystander overshot at a weaker push): trust the overshoot
    verdict, _ = _verdict(last, height)
    if verdict is not None:
        nxt.strength = solve_speed(lo, hi, cur.strength, grow=grow)
    if (nxt.strength, nxt.substeps, nxt.allow_leave_frame) == (cur.strength, cur.substeps, cur.allow_leave_frame):
        return None
    return nxt


def _apply(plan: AnimationPlan, how: Repair) -> AnimationPlan:
    sim = plan.simulation.model_copy(update={k: v for k, v in (("substeps", how.substeps),) if v is not None})
    if how.allow_leave_frame:
        sim = sim.model_copy(update={"allow_leave_frame": True})
    note = (
        f" [repair: strength x{how.strength:.3g}"
        + (f", substeps {how.substeps}" if how.substeps else "")
        + (", may leave the picture" if how.allow_leave_frame else "")
        + "]"
    )
    return plan.model_copy(update={"simulation": sim, "rationale": (plan.rationale + note)[:4000]})


class OfflineProvider:
    name: ClassVar[str] = "offline"
    wire_provider: ClassVar[str] = "json"
    default_model: ClassVar[str] = "offline-lexicon-v2"
    reads_scene: ClassVar[bool] = True  # the loop passes the Scene object (a Turn)

    def __init__(self, start_strength: float = 1.0, **_: Any):
        # start_strength != 1 seeds a first attempt that is too strong or too weak on purpose
        # (the repair benchmark, tools/bench_repair.py)
        self.start_strength = float(start_strength)

    def complete(
        self, messages: Sequence[Message], wire: WireSchema, settings: Settings, turn: Turn | None = None
    ) -> Reply:
        from ..offline import plan_instruction

        if turn is None:
            raise ProviderError(
                "offline: plans from the Scene object; run it through the agent loop (planning.plan_scene)"
            )
        how = repair(turn) if turn.history else None
        how = how or Repair(self.start_strength)
        res = plan_instruction(turn.scene, turn.instruction, strength=how.strength)
        if res.plan is None:
            return Reply(json.dumps({"unsupported": res.unsupported}), Usage(0, 0), raw=how)
        plan = _apply(res.plan, how) if turn.history else res.plan
        return Reply(plan.model_dump_json(), Usage(0, 0), raw=how)
