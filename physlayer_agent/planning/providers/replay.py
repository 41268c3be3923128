"""Recorded replies, for tests and demos without a key or a network.

A cassette is a JSON file of replies keyed by the sha256 of everything that shapes a reply:
provider, model, the rendered messages, the wire schema, the sampling parameters and the
prompt version. A key miss means the prompt (or schema, or settings) changed since the
recording; it fails loudly rather than replaying a stale answer. With ``PHYSLAYER_RECORD=1``
(or ``record=True``) misses go to the real provider and the cassette is rewritten.
Recordings that no call used are reported by :meth:`ReplayProvider.unused`.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, ClassVar

from ...errors import InputFileError
from ...schema.wire import WireSchema
from ..prompt import PROMPT_VERSION, Message
from .base import Provider, ProviderError, Reply, Settings, Usage

__all__ = ["ReplayProvider", "ReplayMiss", "replay_key"]


class ReplayMiss(ProviderError):
    pass


def replay_key(provider: str, model: str, messages: Sequence[Message], wire: WireSchema, settings: Settings) -> str:
    doc = {
        "provider": provider,
        "model": model,
        "messages": [m.to_dict() for m in messages],
        "wire": wire.schema,
        "sampling": settings.sampling(),
        "prompt_version": PROMPT_VERSION,
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True, ensure_ascii=False).encode("utf-8")).hexdigest()


class ReplayProvider:
    """Replays ``cassette`` as if it were provider ``stands_for``.

    ``live`` is the real provider used when recording (required only then).
    """

    name: ClassVar[str] = "replay"
    default_model: ClassVar[str] = "recorded"

    def __init__(self, cassette: str | Path | None = None, stands_for: str | None = None, live: Provider | None = None,
                 record: bool | None = None, note: str | None = None):
        from . import provider_class

        cassette = cassette or os.environ.get("PHYSLAYER_CASSETTE")
        if not cassette:
            raise ProviderError("--provider replay needs a cassette: --cassette FILE or PHYSLAYER_CASSETTE")
        stands_for = stands_for or os.environ.get("PHYSLAYER_REPLAY_AS", "openai")
        self.path = Path(cassette)
        self.stands_for = stands_for
        self.inner_cls = provider_class(stands_for)
        self.live = live
        self.record = (os.environ.get("PHYSLAYER_RECORD") == "1") if record is None else record
        self.note = note
        self.used: set[str] = set()
        self.data = self._load()

    @property
    def wire_provider(self) -> str:  # type: ignore[override]
        return self.inner_cls.wire_provider

    @property
    def vision(self) -> bool:
        """As the provider it stands for: a recorded vision call replays with the same image."""
        return bool(getattr(self.inner_cls, "vision", False))

    def _load(self) -> dict[str, Any]:
        if not self.path.exists():
            if self.record:
                return {"note": self.note or "", "provider": self.stands_for, "entries": {}}
            raise InputFileError(self.path, "no such cassette; record one with PHYSLAYER_RECORD=1")
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as e:
            raise InputFileError(self.path, f"is not valid JSON: {e.msg} at line {e.lineno}") from None
        if not isinstance(data, dict) or not isinstance(data.get("entries"), dict):
            raise InputFileError(self.path, "is not a cassette (needs an 'entries' object)")
        if self.record:
            data["entries"] = {}  # a re-recording replaces every entry, so nothing stale survives
            if self.note:
                data["note"] = self.note
        return data

    def complete(self, messages: Sequence[Message], wire: WireSchema, settings: Settings) -> Reply:
        model = settings.model or self.inner_cls.default_model
        key = replay_key(self.stands_for, model, messages, wire, settings)
        entry = self.data["entries"].get(key)
        if entry is None:
            if not self.record:
                raise ReplayMiss(f"{self.path}: no recording for this request (key {key[:12]}...): "
                                 "prompt changed; re-record with PHYSLAYER_RECORD=1")
            if self.live is None:
                raise ProviderError("recording needs a live provider (ReplayProvider(live=...))")
            reply = self.live.complete(messages, wire, settings)
            entry = {
                "provider": self.stands_for, "model": model, "text": reply.text, "usage": reply.usage.to_dict(),
                "last_user": messages[-1].content[:200],
            }
            self.data["entries"][key] = entry
            self.save()
        self.used.add(key)
        u = entry.get("usage", {})
        return Reply(entry["text"], Usage(u.get("input_tokens", 0), u.get("output_tokens", 0)), raw=entry)

    def unused(self) -> list[str]:
        """Keys recorded but never asked for: stale recordings to delete or re-record."""
        return sorted(set(self.data["entries"]) - self.used)

    def save(self) -> None:
        from ...rundir import atomic_path

        with atomic_path(self.path) as tmp:
            tmp.write_text(json.dumps(self.data, indent=1, sort_keys=True) + "\n", encoding="utf-8")
            os.chmod(tmp, 0o644)  # a cassette is committed and shared, not private like a temp file
