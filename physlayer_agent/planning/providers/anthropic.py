"""Anthropic's Messages API through the official ``anthropic`` SDK.

The system prompt is a separate parameter; the schema goes in
``output_config={"format": {"type": "json_schema", "schema": ...}}`` (structured outputs),
so the first text block of the reply is the plan. This SDK's ``messages.create`` takes no
sampling temperature (current models fix it), so none is sent.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

from ...schema.wire import WireSchema
from ..prompt import Message
from .base import ProviderError, Reply, SDKProvider, Settings, TransportError, Usage, credentials, split_system

__all__ = ["AnthropicProvider"]


class AnthropicProvider(SDKProvider):
    name: ClassVar[str] = "anthropic"
    wire_provider: ClassVar[str] = "anthropic"
    default_model: ClassVar[str] = "claude-sonnet-4-5"
    extra: ClassVar[str] = "anthropic"
    vision: ClassVar[bool] = True

    def connect(self, settings: Settings):
        import anthropic

        key, base_url = credentials(settings, ["ANTHROPIC_API_KEY"], "ANTHROPIC_BASE_URL",
                                    "--provider anthropic needs ANTHROPIC_API_KEY (or --base-url for a compatible server)")
        return anthropic.Anthropic(api_key=key, base_url=base_url, max_retries=0, timeout=settings.timeout_s)
    def complete(self, messages: Sequence[Message], wire: WireSchema, settings: Settings) -> Reply:
        import anthropic

        system, turns = split_system(messages)
        try:
            resp = self.client(settings).messages.create(
                model=settings.model or self.default_model,
                max_tokens=settings.max_tokens,
                system=system,
                messages=[_message(m) for m in turns],
                output_config={"format": {"type": "json_schema", "schema": wire.schema}},
            )
        except (anthropic.APIConnectionError, anthropic.RateLimitError, anthropic.InternalServerError) as e:
            raise TransportError(f"anthropic: {e.__class__.__name__}: {e}") from e
        except anthropic.APIStatusError as e:
            if e.status_code >= 500:  # 529 overloaded and friends
                raise TransportError(f"anthropic: HTTP {e.status_code}") from e
            raise ProviderError(f"anthropic: HTTP {e.status_code}: {e.message}") from e
        text = "".join(getattr(b, "text", "") for b in resp.content if getattr(b, "type", "") == "text")
        u = resp.usage
        return Reply(text, Usage(u.input_tokens or 0, u.output_tokens or 0) if u else Usage(), raw=resp)


def _message(m: Message) -> dict:
    """Messages-API form: base64 image blocks first (Anthropic's advice), then the text."""
    if not m.images:
        return {"role": m.role, "content": m.content}
    blocks: list[dict] = [{"type": "image", "source": {"type": "base64", "media_type": i.mime, "data": i.b64()}}
                          for i in m.images]
    return {"role": m.role, "content": [*blocks, {"type": "text", "text": m.content}]}
