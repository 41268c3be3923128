"""A provider whose first answer is given: a follow-up's revised plan, then the loop as usual.

The offline reading of "slower" or "the other way" already yields the revised plan; it still
goes through the same loop (validation, physics, checks), and when the checks fail the repair
turns go to the wrapped provider, which repairs the revised plan like any other -- within the
follow-up's :class:`~physlayer_agent.planning.followup.Keep` (a repair of "slower" stays
slower, one of "also ..." leaves the earlier action alone).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any, ClassVar

from ...schema.wire import WireSchema
from ..prompt import Message
from .base import Provider, Reply, Settings, Usage

__all__ = ["SeededProvider"]


class SeededProvider:
    name: ClassVar[str] = "offline"
    wire_provider: ClassVar[str] = "json"  # it stands in for the offline planner only
    default_model: ClassVar[str] = "offline-followup"
    vision: ClassVar[bool] = False  # the seed is the answer; the photo would change nothing

    def __init__(self, first_reply: str, inner: Provider, keep: Any = None):
        self.first_reply = first_reply
        self.inner = inner
        self.keep = keep
        self.reads_scene = getattr(inner, "reads_scene", False)  # the offline planner gets the Scene

    def complete(self, messages: Sequence[Message], wire: WireSchema, settings: Settings, turn: Any = None) -> Reply:
        if sum(m.role == "user" for m in messages) == 1:  # the first attempt of the loop
            return Reply(self.first_reply, Usage(0, 0))
        if turn is not None:
            inner: Any = self.inner  # a provider that reads the Scene takes the turn too
            return inner.complete(messages, wire, settings, turn=replace(turn, keep=self.keep))
        return self.inner.complete(messages, wire, settings)
