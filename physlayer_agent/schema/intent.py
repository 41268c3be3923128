"""Intent: what the user asked for, as the outcome checks judge it.

It comes from the instruction (its verb, adverbs, direction words, "off/out/away") and the
scene (which objects the words name), or from a corpus case that states it; never from the
plan's own expectations, so no plan and no repair can relax what the outcome must show.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from .common import Model, Vec3

__all__ = ["Intent"]


class Intent(Model):
    instruction: str = ""
    task: Literal["insert", "remove", "control", "unsupported"] | None = None
    verb: str | None = Field(default=None, description="Verb sense: push | pull | roll | throw | lift | drop | spin | "
                             "flip | bounce | remove | insert_only (lexicon modes).")
    targets: list[str] = Field(default_factory=list, description="Scene ids it acts on; for insert the new id.")
    direction: Vec3 | None = Field(default=None, description="Asked direction, image axes; None = any direction.")
    toward: str | None = Field(default=None, description="Move toward this object (its t=0 centroid).")
    away_from: str | None = Field(default=None, description="Move away from this object.")
    spin: Literal["cw", "ccw"] | None = None
    strength: float = Field(default=1.0, gt=0, description="Adverb factor: gently 0.4, hard 2.0, none 1.0.")
    leave_ok: bool = Field(default=False, description="The words allow leaving the picture (off, out, away, kick...).")
    off_support: bool = Field(default=False, description="'off the shelf/table/book': the target must leave what "
                              "holds it, so it falls (side view).")
    tips: bool = Field(default=False, description="'knock over', 'tip over', 'push over', 'topple': the target "
                       "must turn over (side view), not only slide.")
    lands_on: str | None = Field(default=None, description="Insert: the object (or surface) it must land on.")
    source: str = Field(default="instruction", description="instruction | corpus")
