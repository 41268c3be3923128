"""The offline planner behind the provider interface.

It reads what any model would read -- the rendered messages -- so the agent loop runs the
same way for it as for an LLM: the scene summary and the instruction come out of the first
user message, and on a repair turn it reads the problems and turns the strength of the
previous plan's inputs down for the objects that overshot (left the frame, exploded, gained
energy, sank in) or up for those whose commanded motion fell short (``repair``).
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from typing import Any, ClassVar

from ...schema.wire import WireSchema
from ..prompt import Message
from .base import ProviderError, Reply, Settings, Usage

__all__ = ["OfflineProvider", "read_prompt", "repair"]

_SCENE = re.compile(r"```json\s*\n(.*?)\n```", re.S)
_INSTR = re.compile(r"^Instruction: (.*)$", re.M)
TOO_MUCH = ("left_frame", "explosion", "energy_gain", "penetration", "depth_range", "scale_range", "non_finite",
            "insert_overlap", "stays_visible", "pass_through")
TOO_LITTLE = ("direction", "falls", "collision", "removed", "asked_motion")


def read_prompt(messages: Sequence[Message]) -> tuple[dict[str, Any], str]:
    users = [m for m in messages if m.role == "user"]
    if not users:
        raise ProviderError("offline: no user message to read")
    first = users[0].content
    ms, mi = _SCENE.search(first), _INSTR.search(first)
    if not ms or not mi:
        raise ProviderError("offline: the prompt has no scene summary / instruction (was it rendered by planning.prompt?)")
    return json.loads(ms.group(1)), json.loads(mi.group(1))


LIMITS = {"velocity": 50.0, "impulse": 1000.0, "force": 10000.0}


def repair(previous: dict[str, Any], problems: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The previous plan with the inputs of the objects the problems name turned down
    (overshoot: left the frame, too fast, sank in) or up (the motion fell short). When the
    object named has no input of its own (it was hit), the objects that do are turned down.
    None when nothing here can help (then the planner starts over)."""
    factors: dict[str, float] = {}
    sim = previous.get("simulation") or {}
    actions = (previous.get("control") or {}).get("actions") or []
    driven = {a["object_id"] for a in actions} | {o["object_id"] for o in previous.get("objects", [])
                                                  if any((o.get("initial_velocity") or {}).get(k) for k in "xyz")}
    falls_out = [p for p in problems if _fell_out_of_the_bottom(p) and sim.get("gravity") is not False
                 and re.sub(r"^objects\[(.+)\]$", r"\1", str(p.get("loc", ""))) not in driven]
    if falls_out and not sim.get("allow_leave_frame"):
        # dropped (no push of its own), it bounces off and falls out under the picture: that
        # is what gravity does, not an overshoot to turn down
        plan = json.loads(json.dumps(previous))
        plan.setdefault("simulation", {})["allow_leave_frame"] = True
        plan["rationale"] = (plan.get("rationale", "") + " [repair: falls out of the picture; allowed]")[:4000]
        return plan
    for p in problems:
        m = re.match(r"objects\[(.+)\]$", str(p.get("loc", "")))
        check = str(p.get("msg", "")).split(" ")[0].rstrip(":")
        if not m:
            continue
        oid = m.group(1)
        if check in TOO_MUCH:
            factors[oid] = min(factors.get(oid, 1.0), 0.5)
        elif check in TOO_LITTLE and factors.get(oid, 1.0) >= 1.0:
            factors[oid] = max(factors.get(oid, 1.0), _shortfall(p))
        elif check == "verb_speed":  # the outcome checks give the speed or exit time that fits the verb
            factors[oid] = min(factors.get(oid, 1.0), 0.5) if _too_fast(p) else 1.6
    sinks = any(str(p.get("msg", "")).startswith("penetration") for p in problems)
    if not factors and not sinks:
        return None
    plan = json.loads(json.dumps(previous))
    actions = (plan.get("control") or {}).get("actions") or []
    if sinks:  # the checks' own advice: finer sub-steps stop fast bodies sinking into each other
        sim = plan.setdefault("simulation", {})
        sim["substeps"] = min(64, int(sim.get("substeps") or 8) * 2)
    for oid, f in list(factors.items()):
        if oid not in driven:
            del factors[oid]
            if f < 1.0:
                for d in driven:
                    factors[d] = min(factors.get(d, 1.0), f)
    if not factors and not sinks:
        return None
    for a in actions:
        f = factors.get(a["object_id"])
        if f is None:
            continue
        lim = LIMITS.get(a.get("kind"), 1000.0)
        if a.get("vector"):
            a["vector"] = {k: round(max(-lim, min(lim, v * f)), 4) for k, v in a["vector"].items()}
        if a.get("amount"):
            a["amount"] = round(max(-100.0, min(100.0, a["amount"] * f)), 4)
    for o in plan.get("objects", []):
        f = factors.get(o["object_id"])
        if f is not None and o.get("initial_velocity"):
            o["initial_velocity"] = {k: round(max(-50.0, min(50.0, v * f)), 4) for k, v in o["initial_velocity"].items()}
    note = ", ".join([f"{k} x{v:g}" for k, v in sorted(factors.items())] + ([f"substeps {plan['simulation']['substeps']}"] if sinks else []))
    plan["rationale"] = (plan.get("rationale", "") + f" [repair: {note}]")[:4000]
    return plan


def _shortfall(problem: dict[str, Any]) -> float:
    """Speed factor for a motion that fell short: distance grows with v^2 under friction, so
    sqrt(needed / observed) with a margin; 1.6 when the numbers are missing."""
    try:
        need, got = float(problem["limit"]), float(problem["observed"])
    except (KeyError, TypeError, ValueError):
        return 1.6
    if got <= 0 or need <= got:
        return 1.6
    return min(10.0, max(1.6, 1.3 * (need / got) ** 0.5))


def _too_fast(problem: dict[str, Any]) -> bool:
    try:
        return problem.get("unit") == "s" or float(problem["observed"]) > float(problem["limit"])
    except (KeyError, TypeError, ValueError):
        return True


def _fell_out_of_the_bottom(problem: dict[str, Any]) -> bool:
    """A left_frame violation whose exit point lies below the picture."""
    if not str(problem.get("msg", "")).startswith("left_frame"):
        return False
    m = re.match(r"\(\s*(-?[\d.]+),\s*(-?[\d.]+)\)", str(problem.get("observed", "")))
    h = re.search(r"x 0\.\.(\d+(?:\.\d+)?) px", str(problem.get("allowed", "")))
    return bool(m and h and float(m.group(2)) > float(h.group(1)))


class OfflineProvider:
    name: ClassVar[str] = "offline"
    wire_provider: ClassVar[str] = "json"
    default_model: ClassVar[str] = "offline-lexicon-v1"

    def __init__(self, **_: Any):
        pass

    def complete(self, messages: Sequence[Message], wire: WireSchema, settings: Settings) -> Reply:
        from ..offline import plan_instruction

        summary, instruction = read_prompt(messages)
        if len([m for m in messages if m.role == "user"]) > 1:
            fixed = self._repair(messages)
            if fixed is not None:
                return Reply(json.dumps(fixed), Usage(0, 0), raw=fixed)
        res = plan_instruction(summary, instruction)
        if res.plan is None:
            text = json.dumps({"unsupported": res.unsupported})
        else:
            text = res.plan.model_dump_json()
        return Reply(text, Usage(0, 0), raw=res)

    @staticmethod
    def _repair(messages: Sequence[Message]) -> dict[str, Any] | None:
        last = [m for m in messages if m.role == "assistant"]
        try:
            previous = json.loads(last[-1].content) if last else None
        except json.JSONDecodeError:
            return None
        if not isinstance(previous, dict) or "task_type" not in previous:
            return None
        problems = []
        for line in messages[-1].content.splitlines():
            if line.startswith("{"):
                try:
                    problems.append(json.loads(line))
                except json.JSONDecodeError:
                    pass
        return repair(previous, problems)
