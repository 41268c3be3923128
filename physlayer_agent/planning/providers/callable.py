"""A provider around any function ``messages -> text`` (the MCP server plugs in the
client's sampling here; tests script conversations with it).

The function gets plain dicts ``{"role", "content"}``; it may return the text, or
``(text, {"input_tokens": n, "output_tokens": m})``. It has no native schema support, so the
schema travels in the prompt (wire flavour ``json``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, ClassVar

from ...schema.wire import WireSchema
from ..prompt import Message
from .base import Reply, Settings, Usage

__all__ = ["CallableProvider"]


class CallableProvider:
    name: ClassVar[str] = "callable"
    wire_provider: ClassVar[str] = "json"
    default_model: ClassVar[str] = "callable"

    def __init__(self, fn: Callable[[list[dict[str, str]]], Any], name: str | None = None):
        self.fn = fn
        self.label = name or getattr(fn, "__name__", "callable")

    def complete(self, messages: Sequence[Message], wire: WireSchema, settings: Settings) -> Reply:
        out = self.fn([m.to_dict() for m in messages])
        usage = Usage()
        if isinstance(out, tuple):
            out, u = out
            usage = Usage(int(u.get("input_tokens", 0)), int(u.get("output_tokens", 0)))
        return Reply(str(out), usage, raw=out)
