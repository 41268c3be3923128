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
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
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
    # the outcome checks (physics/outcome.py) that a slower push fixes
    CheckName.stays_visible,
    CheckName.pass_through,
    CheckName.verb_speed,
    CheckName.bystander,
}
SHORTFALL = {CheckName.direction, CheckName.falls, CheckName.collision, CheckName.asked_motion}
MAX_GROW = 8.0


@dataclass
class Repair:
    """How an attempt was made: the speed factor, the settings a repair changed, and the
    travel (px) the planner meant for each driven object."""

    strength: float = 1.0
    substeps: int | None = None
    allow_leave_frame: bool = False
    hold: bool = False  # push steadily: something is in the way
    travel: dict[str, float] = field(default_factory=dict)
    blocked: set[str] = field(default_factory=set)


def _point(observed: Any) -> tuple[float, float] | None:
    m = re.match(r"\(\s*(-?[\d.]+),\s*(-?[\d.]+)\)", str(observed or ""))
    return (float(m.group(1)), float(m.group(2))) if m else None


def _wanted(v: Violation) -> float | None:
    m = re.match(r"\s*>=\s*(-?[\d.]+)", v.allowed or "")
    return float(m.group(1)) if m else None


def _driven(plan: AnimationPlan) -> set[str]:
    ids = {a.object_id for a in (plan.control.actions if plan.control else [])}
    return ids | {o.object_id for o in plan.objects if o.initial_velocity.norm() > 0}


def _speed(plan: AnimationPlan, oid: str) -> float:
    for a in plan.control.actions if plan.control else []:
        if a.object_id == oid and a.kind == "velocity" and a.start_s == 0:
            return math.hypot(a.vector.x, a.vector.y)
    return 0.0


def _frame_time(plan: AnimationPlan, frame: int) -> float:
    sim = plan.simulation
    per = 1.0 if not sim.frames else sim.steps / max(1, sim.frames - 1)
    return frame * per * sim.dt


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


def _overshoot(v: Violation, t: Tried, scene: Any) -> float | None:
    """The speed factor that stops a driven object where the planner meant, from where and
    when it left the picture: it covered D in t_e from speed u, so it decelerated at
    a = 2(u t_e - D)/t_e^2 and would have gone u^2/2a; distance goes as speed squared."""
    p, oid = _point(v.observed), v.object_id
    if v.check != CheckName.left_frame or p is None or v.frame is None or oid is None or oid not in scene.object_ids:
        return None
    u, ppm, travel = _speed(t.plan, oid), t.plan.simulation.px_per_m or 1.0, t.raw.travel.get(oid)
    te = _frame_time(t.plan, v.frame)
    c = scene.object(oid).centroid
    if u <= 0 or te <= 0 or not travel:
        return None
    a = 2 * (u * te - math.hypot(p[0] - c.x, p[1] - c.y) / ppm) / te**2
    if a < 0.05:
        return None
    return t.raw.strength * 0.9 * math.sqrt(travel / ppm / (u * u / (2 * a)))


def _shortfall(v: Violation, strength: float) -> float | None:
    """The speed factor for the missing distance of a direction shortfall (d ~ v^2), with a
    margin; None when it hardly moved (the numbers say nothing then)."""
    want, got = _wanted(v), v.observed
    if _too_slow(v) and want is not None and isinstance(got, (int, float)) and got > 0.5:
        return strength * min(MAX_GROW, max(1.1, 1.15 * want / got))  # speed goes as the factor
    shortfalls = (CheckName.direction, CheckName.asked_motion)
    if v.check not in shortfalls or want is None or not isinstance(got, (int, float)) or got <= 0.5:
        return None
    return strength * min(MAX_GROW, max(1.2, 1.2 * (want / got) ** 0.5))


def _too_slow(v: Violation) -> bool:
    """A verb's speed check that wants more speed ("too slow for a hard push")."""
    return v.check == CheckName.verb_speed and (v.allowed or "").lstrip().startswith(">=")


def _verdict(t: Tried, scene: Any) -> tuple[str | None, float | None]:
    """('over' | 'under' | None, the speed factor its numbers suggest) of one attempt."""
    height = scene.image.height
    over = [v for v in t.violations if v.check in OVERSHOOT and not _falls_out_below(v, t.plan, height)
            and not _too_slow(v)]
    if over:
        ests = [e for v in over if (e := _overshoot(v, t, scene)) is not None]
        return "over", min(ests) if ests else None
    under = [v for v in t.violations if v.check in SHORTFALL or _too_slow(v)]
    if not under:
        return None, None
    ests = [e for v in under if (e := _shortfall(v, t.raw.strength)) is not None]
    return "under", max(ests) if ests else None


def _blocked(tried: list[Tried], scene: Any) -> bool:
    """Two shortfalls in a row where the stronger push got no farther than speed^2 predicts
    by 40%: something is in the way (a shove cannot move it; a steady push can)."""
    if len(tried) < 2:
        return False
    (a, b), (va, _), (vb, _) = tried[-2:], _verdict(tried[-2], scene), _verdict(tried[-1], scene)
    if va != "under" or vb != "under" or b.raw.strength <= a.raw.strength:
        return False

    if not any(v.check in (CheckName.direction, CheckName.asked_motion) for v in b.violations):
        return False  # it went far enough; what is short is something else (a verb's speed)

    def got(t: Tried) -> float:
        return max(
            [
                float(v.observed)
                for v in t.violations
                if v.check in (CheckName.direction, CheckName.asked_motion) and isinstance(v.observed, (int, float))
            ]
            or [0.0]
        )

    return got(b) < 0.6 * max(got(a), 0.5) * (b.raw.strength / a.raw.strength) ** 2


def _short_where_blocked(t: Tried, verdict: str | None) -> bool:
    """A shortfall of an object the planner saw something touching on the side it pushes
    towards -- or one that bounced back off it, whatever else overshot: a shove cannot
    move the pile, a steady push can."""
    short = {v.object_id for v in t.violations if v.check in SHORTFALL
             and (verdict == "under" or isinstance(v.observed, (int, float)) and v.observed < 0)}
    return bool(short & t.raw.blocked)


def _next_strength(tried: list[Tried], scene: Any, cur: float) -> float:
    lo = hi = None
    for t in tried:
        verdict, _ = _verdict(t, scene)
        if verdict == "over":
            hi = t.raw.strength if hi is None else min(hi, t.raw.strength)
        elif verdict == "under":
            lo = t.raw.strength if lo is None else max(lo, t.raw.strength)
    if lo is not None and hi is not None and lo >= hi:
        lo = None  # contradictory (a bystander overshot at a weaker push): trust the overshoot
    verdict, est = _verdict(tried[-1], scene)
    if est is not None and (lo is None or est > lo) and (hi is None or est < hi):
        # solved from the violation's numbers, inside the known bracket; the planner's own
        # physics estimate (factor 1) is at least as good a guess when it lies that way
        if verdict == "under" and cur < 1.0 and hi is None:
            return max(est, 1.0)
        if verdict == "over" and cur > 1.0 and lo is None:
            return min(est, 1.0)
        return est
    if verdict == "under" and hi is None and cur < 1.0:
        return max(1.0, cur * 1.8)  # it hardly moved: back to the physics estimate first
    if verdict == "over" and lo is None and cur > 1.0:
        return min(1.0, cur * 0.55)
    return solve_speed(lo, hi, cur)


def repair(turn: Turn) -> Repair | None:
    """The next attempt's settings from the earlier attempts' typed violations; None when
    nothing here can help (parse or schema problems: the planner starts over)."""
    tried = [t for t in turn.history if isinstance(t.raw, Repair) and t.plan is not None]
    if not tried or not tried[-1].violations:
        return None
    scene, last = turn.scene, tried[-1]
    cur = last.raw
    nxt = Repair(cur.strength, cur.substeps, cur.allow_leave_frame, cur.hold)
    if any(_falls_out_below(v, last.plan, scene.image.height) for v in last.violations):
        nxt.allow_leave_frame = True
    if any(v.check == CheckName.penetration for v in last.violations):
        nxt.substeps = min(64, (cur.substeps or last.plan.simulation.substeps) * 2)
    verdict = _verdict(last, scene)[0]
    if verdict is not None:
        if not cur.hold and (_blocked(tried, scene) or _short_where_blocked(last, verdict)):
            nxt.hold, nxt.strength = True, 1.0
        else:
            nxt.strength = _next_strength(tried, scene, cur.strength)
    if (nxt.strength, nxt.substeps, nxt.allow_leave_frame, nxt.hold) == (
        cur.strength,
        cur.substeps,
        cur.allow_leave_frame,
        cur.hold,
    ):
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


def _foreign_repair(turn: Turn) -> tuple[AnimationPlan, Repair] | None:
    """A plan this planner did not make (a follow-up's revision, a merge) that broke the
    checks is repaired in place -- its motion scaled by the factor the violations' numbers
    solve for, sub-steps and leaving the picture as for its own -- so the revision ("slower",
    "the other way", "also drop a ball") survives every repair turn. The turn's ``keep`` bounds
    that factor and freezes the earlier turn's motion; the user's words stay as they were."""
    base = next((t.plan for t in turn.history if not isinstance(t.raw, Repair) and t.plan is not None), None)
    if base is None:
        return None
    from ..followup import scale_plan

    tried = [
        Tried(t.plan, t.violations, t.problems, t.raw if isinstance(t.raw, Repair) else Repair(1.0))
        for t in turn.history
        if t.plan is not None
    ]
    last = tried[-1].raw
    how = repair(Turn(turn.scene, turn.instruction, turn.attempt, tried)) or Repair(
        last.strength, last.substeps, last.allow_leave_frame
    )
    if turn.keep is not None:  # the follow-up's own change stays (slower stays slower, "also" keeps the old push)
        how.strength = turn.keep.clamp(how.strength)
    plan = scale_plan(base, how.strength, turn.keep, words=False) if how.strength != 1.0 else base
    return _apply(plan, how), how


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
        from ..rule_planner import plan_instruction

        if turn is None:
            raise ProviderError(
                "offline: plans from the Scene object; run it through the agent loop (planning.plan_scene)"
            )
        foreign = _foreign_repair(turn)
        if foreign is not None:
            return Reply(foreign[0].model_dump_json(), Usage(0, 0), raw=foreign[1])
        how = repair(turn) if turn.history else None
        how = how or Repair(self.start_strength)
        res = plan_instruction(turn.scene, turn.instruction, strength=how.strength, hold=how.hold)
        how.travel, how.blocked = res.travel, res.blocked
        if res.plan is None:
            return Reply(json.dumps({"unsupported": res.unsupported}), Usage(0, 0), raw=how)
        plan = _apply(res.plan, how) if turn.history else res.plan
        return Reply(plan.model_dump_json(), Usage(0, 0), raw=how)
