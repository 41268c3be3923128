"""Loopback fake servers that answer in the OpenAI, Anthropic and Gemini API shapes.

For tests and for recording cassettes without a key: the real SDKs talk HTTP to
``127.0.0.1`` and get scripted reply texts back in their own wire format, while every request
the SDK actually sent is kept for assertions. Nothing here listens on anything but loopback.

>>> with FakeLLMServer("openai", ["{}"]) as srv:          # doctest: +SKIP
...     client = openai.OpenAI(base_url=srv.base_url, api_key="x")
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

__all__ = ["FakeLLMServer", "Scripted", "RecordedRequest", "SHAPES"]


@dataclass
class Scripted:
    """One scripted answer: reply text, or an HTTP error status (a transport failure)."""

    text: str = ""
    status: int = 200
    input_tokens: int = 100
    output_tokens: int = 50


@dataclass
class RecordedRequest:
    method: str
    path: str
    headers: dict[str, str]
    body: Any


def _openai(s: Scripted, model: str) -> dict[str, Any]:
    return {
        "id": "chatcmpl-fake", "object": "chat.completion", "created": int(time.time()), "model": model,
        "choices": [{"index": 0, "message": {"role": "assistant", "content": s.text, "refusal": None},
                     "finish_reason": "stop", "logprobs": None}],
        "usage": {"prompt_tokens": s.input_tokens, "completion_tokens": s.output_tokens,
                  "total_tokens": s.input_tokens + s.output_tokens},
    }


def _anthropic(s: Scripted, model: str) -> dict[str, Any]:
    return {
        "id": "msg_fake", "type": "message", "role": "assistant", "model": model,
        "content": [{"type": "text", "text": s.text}], "stop_reason": "end_turn", "stop_sequence": None,
        "usage": {"input_tokens": s.input_tokens, "output_tokens": s.output_tokens},
    }


def _gemini(s: Scripted, model: str) -> dict[str, Any]:
    return {
        "candidates": [{"content": {"role": "model", "parts": [{"text": s.text}]}, "finishReason": "STOP", "index": 0}],
        "usageMetadata": {"promptTokenCount": s.input_tokens, "candidatesTokenCount": s.output_tokens,
                          "totalTokenCount": s.input_tokens + s.output_tokens},
        "modelVersion": model,
    }


def _error(shape: str, status: int) -> dict[str, Any]:
    if shape == "anthropic":
        return {"type": "error", "error": {"type": "overloaded_error" if status >= 500 else "invalid_request_error",
                                           "message": f"fake status {status}"}}
    if shape == "gemini":
        return {"error": {"code": status, "message": f"fake status {status}", "status": "UNAVAILABLE" if status >= 500 else "INVALID_ARGUMENT"}}
    return {"error": {"message": f"fake status {status}", "type": "server_error", "code": None}}


SHAPES: dict[str, Callable[[Scripted, str], dict[str, Any]]] = {"openai": _openai, "anthropic": _anthropic, "gemini": _gemini}


class FakeLLMServer:
    """``with FakeLLMServer(shape, script) as srv``: ``srv.base_url`` for the SDK,
    ``srv.requests`` for what it sent. ``script`` items are texts, :class:`Scripted`, or a
    function of the request body returning either."""

    def __init__(self, shape: str, script: Iterable[Any] | Callable[[Any], Any]):
        if shape not in SHAPES:
            raise ValueError(f"shape must be one of {', '.join(SHAPES)}")
        self.shape = shape
        self.script = script if callable(script) else list(script)
        self.requests: list[RecordedRequest] = []
        self._lock = threading.Lock()
        self._server: ThreadingHTTPServer | None = None
        self._thread: threading.Thread | None = None

    @property
    def base_url(self) -> str:
        assert self._server is not None
        host, port = self._server.server_address[:2]
        root = f"http://{host}:{port}"
        return root + "/v1" if self.shape == "openai" else root

    def _next(self, body: Any) -> Scripted:
        with self._lock:
            if callable(self.script):
                item = self.script(body)
            elif self.script:
                item = self.script.pop(0)
            else:
                item = Scripted("", status=500)
        return item if isinstance(item, Scripted) else Scripted(str(item))

    def __enter__(self) -> FakeLLMServer:
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *a):  # keep test output clean
                pass

            def do_POST(self):
                n = int(self.headers.get("content-length") or 0)
                raw = self.rfile.read(n) if n else b""
                try:
                    body = json.loads(raw or b"null")
                except json.JSONDecodeError:
                    body = raw.decode("utf-8", "replace")
                outer.requests.append(RecordedRequest("POST", self.path, {k.lower(): v for k, v in self.headers.items()}, body))
                s = outer._next(body)
                model = body.get("model", "") if isinstance(body, dict) else ""
                if outer.shape == "gemini":
                    model = self.path.split("/models/")[-1].split(":")[0]
                payload = SHAPES[outer.shape](s, model) if s.status == 200 else _error(outer.shape, s.status)
                data = json.dumps(payload).encode()
                self.send_response(s.status)
                self.send_header("content-type", "application/json")
                self.send_header("content-length", str(len(data)))
                if outer.shape == "openai":
                    self.send_header("x-request-id", "req_fake")
                self.end_headers()
                self.wfile.write(data)

        self._server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._server.daemon_threads = True
        self._thread = threading.Thread(target=self._server.serve_forever, name=f"fake-{self.shape}", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        if self._server is not None:
            self._server.shutdown()
            self._server.server_close()
        if self._thread is not None:
            self._thread.join(timeout=5)
