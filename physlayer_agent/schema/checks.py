"""CheckReport: what the physics checks found (``checks.json``).

Each violation is written for a model to act on: which check, which object, when, what was
observed, what is allowed, and a hint naming the plan field to change.
"""

from __future__ import annotations

from enum import StrEnum

from pydantic import Field

from .common import SCHEMA_VERSION, Model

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


class Violation(Model):
    check: CheckName
    object_id: str | None = None
    frame: int | None = None
    observed: float | str | None = None
    allowed: str = ""
    hint: str = ""

    def feedback(self) -> dict:
        """Compact form fed back to a planner: {loc, msg, observed, allowed}."""
        loc = f"objects[{self.object_id}]" if self.object_id else "plan"
        msg = f"{self.check}" + (f" at frame {self.frame}" if self.frame is not None else "")
        if self.hint:
            msg += f": {self.hint}"
        return {"loc": loc, "msg": msg, "observed": self.observed, "allowed": self.allowed, "check": str(self.check)}


class CheckReport(Model):
    version: str = SCHEMA_VERSION
    passed: bool
    violations: list[Violation] = Field(default_factory=list)
    checks_run: list[CheckName] = Field(default_factory=list)
    attempt: int | None = Field(default=None, ge=1)
