"""Google Gemini through the official ``google-genai`` SDK.

The schema goes in ``response_json_schema`` with ``response_mime_type="application/json"``;
the wire schema for Gemini has every ``$ref`` inlined. Roles are ``user``/``model`` and the
system prompt is ``system_instruction``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

from ...schema.wire import WireSchema
from ..prompt import Message
from .base import ProviderError, Reply, SDKProvider, Settings, TransportError, Usage, credentials, split_system

__all__ = ["GeminiProvider"]


class GeminiProvider(SDKProvider):
    name: ClassVar[str] = "gemini"
    wire_provider: ClassVar[str] = "gemini"
    default_model: ClassVar[str] = "gemini-2.5-flash"
    extra: ClassVar[str] = "gemini"
    vision: ClassVar[bool] = True

    def connect(self, settings: Settings):
        from google import genai
        from google.genai import types

        key, base_url = credentials(settings, ["GEMINI_API_KEY", "GOOGLE_API_KEY"], "GEMINI_BASE_URL",
                                    "--provider gemini needs GEMINI_API_KEY (or GOOGLE_API_KEY)")
        timeout_ms = int(settings.timeout_s * 1000)
        opts = types.HttpOptions(base_url=base_url, timeout=timeout_ms) if base_url else types.HttpOptions(timeout=timeout_ms)
        return genai.Client(api_key=key, http_options=opts)
    def complete(self, messages: Sequence[Message], wire: WireSchema, settings: Settings) -> Reply:
        import httpx
        from google.genai import errors, types

        system, turns = split_system(messages)
        contents = [types.Content(role="model" if m.role == "assistant" else "user", parts=_parts(m, types)) for m in turns]
        config = types.GenerateContentConfig(
            system_instruction=system,
            temperature=settings.temperature,
            max_output_tokens=settings.max_tokens,
            seed=settings.seed,
            response_mime_type="application/json",
            response_json_schema=wire.schema,
        )
        try:
            resp = self.client(settings).models.generate_content(model=settings.model or self.default_model, contents=contents, config=config)
        except errors.APIError as e:
            if e.code == 429 or (e.code or 0) >= 500:
                raise TransportError(f"gemini: HTTP {e.code}") from e
            raise ProviderError(f"gemini: HTTP {e.code}: {e.message}") from e
        except httpx.TransportError as e:
            raise TransportError(f"gemini: {e.__class__.__name__}: {e}") from e
        text = resp.text or ""
        u = resp.usage_metadata
        usage = Usage(u.prompt_token_count or 0, u.candidates_token_count or 0) if u else Usage()
        return Reply(text, usage, raw=resp)


def _parts(m: Message, types) -> list:
    """Inline image bytes (the SDK base64-encodes them on the wire), then the text."""
    return [*(types.Part.from_bytes(data=i.data, mime_type=i.mime) for i in m.images), types.Part(text=m.content)]
