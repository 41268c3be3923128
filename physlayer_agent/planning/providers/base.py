"""The provider interface: ``complete(messages, wire, settings) -> Reply``.

A provider turns rendered messages into reply text; it knows its API's quirks and nothing
about plans, scenes or retries. Errors come in two kinds the agent loop treats differently:
:class:`TransportError` (network, timeouts, 429/5xx: back off and call again, never shown to
the model) and :class:`ProviderError` (bad key, unknown model, missing SDK: stop at once).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, runtime_checkable

from ...errors import PhysLayerError, UserError
from ...schema.wire import WireSchema
from ..prompt import Message

__all__ = ["Usage", "Reply", "Settings", "Provider", "TransportError", "ProviderError", "env_first", "credentials", "SDKProvider",
           "Turn", "Tried"]


@dataclass
class Usage:
    input_tokens: int = 0
    output_tokens: int = 0

    @property
    def total(self) -> int:
        return self.input_tokens + self.output_tokens

    def __add__(self, other: Usage) -> Usage:
        return Usage(self.input_tokens + other.input_tokens, self.output_tokens + other.output_tokens)

    def to_dict(self) -> dict[str, int]:
        return {"input_tokens": self.input_tokens, "output_tokens": self.output_tokens}


@dataclass
class Reply:
    text: str
    usage: Usage = field(default_factory=Usage)
    raw: Any = None  # the provider's own response object (or dict), for debugging only


@dataclass
class Settings:
    """What the caller chose; ``sampling()`` is the part that changes a reply."""

    model: str | None = None
    base_url: str | None = None
    api_key: str | None = None
    temperature: float = 0.0
    max_tokens: int = 4096
    seed: int | None = 0
    timeout_s: float = 120.0
    vision: bool = True  # send the photo to providers that see images (False: the text summary only)

    def sampling(self) -> dict[str, Any]:
        return {"temperature": self.temperature, "max_tokens": self.max_tokens, "seed": self.seed}


@dataclass
class Tried:
    """One earlier attempt as the loop saw it: the plan (None when it did not parse or
    validate), the physics violations (typed, with their numbers), the problem dicts the
    model was shown, and the provider's own ``Reply.raw``."""

    plan: Any
    violations: list[Any] = field(default_factory=list)
    problems: list[dict[str, Any]] = field(default_factory=list)
    raw: Any = None


@dataclass
class Turn:
    """What a provider that plans from structured input (``reads_scene = True``, the offline
    planner) gets beside the rendered messages: the Scene object itself, the instruction and
    the earlier attempts. LLM providers read the messages only."""

    scene: Any
    instruction: str
    attempt: int
    history: list[Tried] = field(default_factory=list)
    keep: Any = None  # a follow-up's planning.followup.Keep: what a repair must not undo


class TransportError(PhysLayerError):
    """The call did not get through (or the service is busy); worth retrying later."""


class ProviderError(UserError):
    """The provider cannot be used as configured; the message says what to set."""


@runtime_checkable
class Provider(Protocol):
    name: ClassVar[str]
    wire_provider: ClassVar[str]  # which wire-schema flavour its API takes
    default_model: ClassVar[str]

    def complete(self, messages: Sequence[Message], wire: WireSchema, settings: Settings) -> Reply: ...


def env_first(*names: str) -> str | None:
    for n in names:
        v = os.environ.get(n)
        if v:
            return v
    return None


def credentials(settings: Settings, key_envs: Sequence[str], base_env: str, missing: str) -> tuple[str, str | None]:
    """(api key, base url) for an SDK client: flags first, then the environment.

    A compatible local server (``base_url``) needs no key, but the SDKs refuse ``None``, so it
    gets a placeholder; with neither a key nor a server, ``missing`` says what to set.
    """
    base_url = settings.base_url or env_first(base_env)
    key = settings.api_key or env_first(*key_envs)
    if not key:
        if not base_url:
            raise ProviderError(missing)
        key = "not-needed"
    return key, base_url


class SDKProvider:
    """A provider that wraps an official SDK: one client, made on first use (or injected)."""

    name: ClassVar[str]
    wire_provider: ClassVar[str]
    default_model: ClassVar[str]
    extra: ClassVar[str]  # the pip extra that brings the SDK
    vision: ClassVar[bool] = False  # True: its API takes images in messages (see planning.vision)

    def __init__(self, client=None):
        self._client = client

    def client(self, settings: Settings):
        if self._client is None:
            try:
                self._client = self.connect(settings)
            except ImportError:
                raise ProviderError(f"--provider {self.name} needs its SDK: pip install 'physlayer-agent[{self.extra}]'") from None
        return self._client

    def connect(self, settings: Settings):
        """Import the SDK and build its client (ImportError when it is not installed)."""
        raise NotImplementedError


def split_system(messages: Sequence[Message]) -> tuple[str, list[Message]]:
    """APIs that take the system prompt apart from the turns (Anthropic, Gemini)."""
    system = "\n\n".join(m.content for m in messages if m.role == "system")
    return system, [m for m in messages if m.role != "system"]
