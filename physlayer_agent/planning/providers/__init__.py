"""Providers behind one interface, looked up in a table (no ``if provider == ...`` chains).

Each entry names the module and class; the SDK is imported only when that provider is used,
so the CLI and the MCP server start without openai/anthropic/google-genai installed.
"""

from __future__ import annotations

import importlib
from typing import Any

from .base import Provider, ProviderError, Reply, Settings, TransportError, Usage

__all__ = ["PROVIDERS", "get_provider", "Provider", "ProviderError", "Reply", "Settings", "TransportError", "Usage"]

PROVIDERS: dict[str, tuple[str, str]] = {
    "offline": (".offline", "OfflineProvider"),
    "openai": (".openai_compat", "OpenAIProvider"),
    "anthropic": (".anthropic", "AnthropicProvider"),
    "gemini": (".gemini", "GeminiProvider"),
    "replay": (".replay", "ReplayProvider"),
    "callable": (".callable", "CallableProvider"),
}


def provider_class(name: str) -> type:
    try:
        module, cls = PROVIDERS[name]
    except KeyError:
        raise ProviderError(f"--provider {name!r} is not known; choose one of {', '.join(PROVIDERS)}") from None
    return getattr(importlib.import_module(module, __package__), cls)


def get_provider(name: str, **options: Any) -> Provider:
    """A provider instance by name; ``options`` go to its constructor."""
    return provider_class(name)(**options)
