"""A run's conversation: each turn's instruction, how it was read, and its plan and video.

The top level of a run folder always holds the latest turn's results (``plan.json``,
``video.mp4``...), so every tool that reads a run keeps working. Each finished turn is also
kept in ``turns/<n>/`` (hard links where the file system allows, so a turn costs no disk until
a later turn replaces the top-level file), and ``conversation.json`` lists the turns in order.
``undo`` puts an earlier turn's files back at the top.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import time
from pathlib import Path
from typing import Any

from pydantic import Field

from .rundir import RunDir
from .schema.common import Model

__all__ = ["Turn", "Conversation", "TURN_FILES", "load", "save", "archive_turn", "restore_turn"]

CONVERSATION = "conversation.json"
# What a turn produced; the scene, masks and background belong to the run, not to a turn.
TURN_FILES = ("plan.json", "trajectory.json", "checks.json", "transcript.jsonl", "video.mp4", "preview.gif",
              "sheet.png", "render.json", "summary.json")


class Turn(Model):
    number: int = Field(ge=1)
    instruction: str
    read_as: str = Field(default="", description="How the follow-up was understood, e.g. 'slower: speed x0.6'.")
    status: str = Field(default="ok", description="ok | checks_failed | undo")
    task_type: str | None = None
    targets: list[str] = Field(default_factory=list)
    folder: str = Field(description="turns/<n>: this turn's plan, video and reports.")
    restores: int | None = Field(default=None, ge=1, description="undo: the turn whose results it put back.")
    time: str = ""


class Conversation(Model):
    turns: list[Turn] = Field(default_factory=list)

    def last(self) -> Turn | None:
        return self.turns[-1] if self.turns else None

    def state_of(self, number: int) -> int:
        """The turn whose results turn ``number`` shows (an undo shows an earlier one's)."""
        turn = self.turns[number - 1]
        while turn.restores is not None:
            turn = self.turns[turn.restores - 1]
        return turn.number

    def undo_target(self) -> Turn | None:
        """What 'undo' goes back to: the state before the one shown now (None at the first)."""
        if not self.turns:
            return None
        shown = self.state_of(self.turns[-1].number)
        return self.turns[self.state_of(shown - 1) - 1] if shown > 1 else None


def load(run: RunDir) -> Conversation:
    if not run.exists(CONVERSATION):
        return Conversation()
    return run.read_model(CONVERSATION, Conversation)


def save(run: RunDir, conv: Conversation) -> None:
    run.write_json(CONVERSATION, conv, stage="refine")


def _link_or_copy(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    with contextlib.suppress(FileNotFoundError):
        dst.unlink()
    try:
        os.link(src, dst)  # writes replace files by rename, so the link keeps this turn's bytes
    except OSError:
        shutil.copy2(src, dst)


def archive_turn(run: RunDir, conv: Conversation, instruction: str, *, read_as: str = "", status: str = "ok",
                 plan_info: dict[str, Any] | None = None, restores: int | None = None) -> Turn:
    """Keep the top-level results as the next turn and record it in the conversation."""
    n = len(conv.turns) + 1
    folder = f"turns/{n:03d}"
    for name in TURN_FILES:
        if run.exists(name):
            _link_or_copy(run.file(name), run.file(f"{folder}/{name}"))
    info = plan_info or {}
    turn = Turn(number=n, instruction=instruction, read_as=read_as, status=status, task_type=info.get("task_type"),
                targets=list(info.get("targets") or []), folder=folder, restores=restores,
                time=time.strftime("%Y-%m-%dT%H:%M:%S%z"))
    conv.turns.append(turn)
    save(run, conv)
    return turn


def restore_turn(run: RunDir, turn: Turn) -> None:
    """Put ``turn``'s files back at the top level (undo); files it lacks are removed there."""
    for name in TURN_FILES:
        src = run.file(f"{turn.folder}/{name}")
        if src.exists():
            with run.writing(name, stage="refine") as tmp:
                shutil.copy2(src, tmp)
        else:
            with contextlib.suppress(FileNotFoundError):
                run.file(name).unlink()
