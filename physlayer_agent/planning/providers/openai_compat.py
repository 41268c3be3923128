"""OpenAI and every server that speaks its chat-completions API (vLLM, llama.cpp, Ollama,
LM Studio) through the official ``openai`` SDK.

The plan schema goes in ``response_format={"type": "json_schema", "strict": true}``; a local
server without a key gets a placeholder key (the SDK insists on one). The SDK's own retries
are off: the agent loop owns back-off, so a test or a user sees one policy, not two.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

from ...schema.wire import WireSchema
from ..prompt import Message
from .base import ProviderError, Reply, SDKProvider, Settings, TransportError, Usage, credentials, env_first

__all__ = ["OpenAIProvider"]


class OpenAIProvider(SDKProvider):
    name: ClassVar[str] = "openai"
    wire_provider: ClassVar[str] = "openai"
    default_model: ClassVar[str] = "gpt-4.1-mini"
    extra: ClassVar[str] = "openai"
    vision: ClassVar[bool] = True  # vision models take image parts; vLLM/Ollama VLMs too

    def connect(self, settings: Settings):
        import openai

        key, base_url = credentials(settings, ["OPENAI_API_KEY"], "OPENAI_BASE_URL",
                                    "--provider openai needs OPENAI_API_KEY, or --base-url for a local server "
                                    "(vLLM, llama.cpp, Ollama, LM Studio)")
        return openai.OpenAI(api_key=key, base_url=base_url, max_retries=0, timeout=settings.timeout_s)
    def complete(self, messages: Sequence[Message], wire: WireSchema, settings: Settings) -> Reply:
        import openai

        kwargs = dict(
            model=settings.model or self.default_model,
            messages=[_message(m) for m in messages],
            response_format={"type": "json_schema", "json_schema": {"name": wire.name, "schema": wire.schema, "strict": True}},
            temperature=settings.temperature,
        )
        # OpenAI itself wants max_completion_tokens (newer models refuse max_tokens); the
        # compatible servers (vLLM, llama.cpp, Ollama, LM Studio) know max_tokens.
        official = not (settings.base_url or env_first("OPENAI_BASE_URL"))
        kwargs["max_completion_tokens" if official else "max_tokens"] = settings.max_tokens
        if settings.seed is not None:
            kwargs["seed"] = settings.seed
        try:
            resp = self.client(settings).chat.completions.create(**kwargs)
        except (openai.APIConnectionError, openai.RateLimitError, openai.InternalServerError) as e:
            raise TransportError(f"openai: {e.__class__.__name__}: {e}") from e
        except openai.APIStatusError as e:
            if e.status_code >= 500:
                raise TransportError(f"openai: HTTP {e.status_code}") from e
            raise ProviderError(f"openai: HTTP {e.status_code} from {self.client(settings).base_url}: {e.message}") from e
        choice = resp.choices[0] if resp.choices else None
        if choice is None:
            raise TransportError("openai: the reply had no choices")
        msg = choice.message
        text = msg.content or ""
        if not text and getattr(msg, "refusal", None):
            text = f'{{"unsupported": {json_str(msg.refusal)}}}'
        u = resp.usage
        usage = Usage(u.prompt_tokens or 0, u.completion_tokens or 0) if u else Usage()
        return Reply(text, usage, raw=resp)


def _message(m: Message) -> dict:
    """Chat-completions form: plain text, or content parts with the images as data URLs."""
    if not m.images:
        return {"role": m.role, "content": m.content}
    parts: list[dict] = [{"type": "text", "text": m.content}]
    parts += [{"type": "image_url", "image_url": {"url": i.data_url(), "detail": "high"}} for i in m.images]
    return {"role": m.role, "content": parts}


def json_str(s: str) -> str:
    import json

    return json.dumps("model refused: " + s)
