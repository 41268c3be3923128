"""CheckReport: what the physics checks found (``checks.json``).

Each violation is written for a model to act on: which check, which object, when, what was
observed, what is allowed, and a hint naming the plan field to change.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Any

from pydantic import Field

from .common import SCHEMA_VERSION, Model, Vec3

__all__ = ["CheckName", "Violation", "CheckReport"]


class CheckName(StrEnum):
    non_finite = "non_finite"
    explosion = "explosion"
    penetration = "penetration"
    energy_gain = "energy_gain"
    left_frame = "left_frame"
    depth_range = "depth_range"
    scale_range = "scale_range"
    insert_overlap = "insert_overlap"
    direction = "direction"  # instruction predicate: moved the commanded way
    removed = "removed"  # instruction predicate: the removed object is gone
    collision = "collision"  # instruction predicate: the asked-for contact happened
    stays = "stays"
    falls = "falls"
    # outcome checks (physics/outcome.py): from the instruction and the support graph, never
    # from the plan, so no plan or repair can relax them
    bystander = "bystander"  # a non-target that nothing moving touched moved
    pass_through = "pass_through"  # crossed a surface, or an object it touched at t=0
    asked_motion = "asked_motion"  # the asked move / spin / fall did not happen
    stays_visible = "stays_visible"  # left the picture before 1 s without off/out/away
    removed_support = "removed_support"  # the removed object is still seen, or what it held did not fall
    lands_on = "lands_on"  # the inserted object missed its target, or left the picture unasked
    verb_speed = "verb_speed"  # a speed that does not fit the verb and its adverb


class Violation(Model):
    check: CheckName
    object_id: str | None = None
    frame: int | None = None
    observed: float | str | None = None
    allowed: str = ""
    hint: str = ""
    time_s: float | None = Field(default=None, description="When it happened, s (frame times vary with --frames).")
    limit: float | None = Field(default=None, description="The numeric bound of `allowed`, in `unit`.")
    unit: str | None = Field(default=None, description="Unit of observed and limit: px | s | px/s | deg.")
    needed: Vec3 | None = Field(default=None, description="The direction the outcome needs (x right, y down, z away).")

    def feedback(self) -> dict:
        """Compact form fed back to a planner: {loc, msg, observed, allowed} (+ the numbers)."""
        loc = f"objects[{self.object_id}]" if self.object_id else "plan"
        msg = f"{self.check}" + (f" at frame {self.frame}" if self.frame is not None else "")
        if self.hint:
            msg += f": {self.hint}"
        out: dict[str, Any] = {"loc": loc, "msg": msg, "observed": self.observed, "allowed": self.allowed,
                               "check": str(self.check)}
        for k in ("time_s", "limit", "unit"):
            if getattr(self, k) is not None:
                out[k] = getattr(self, k)
        if self.needed is not None:
            out["needed"] = [self.needed.x, self.needed.y, self.needed.z]
        return out


class CheckReport(Model):
    version: str = SCHEMA_VERSION
    passed: bool
    violations: list[Violation] = Field(default_factory=list)
    checks_run: list[CheckName] = Field(default_factory=list)
    attempt: int | None = Field(default=None, ge=1)
