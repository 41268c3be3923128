"""The server facade: configuration, shared state, and the two transports.

``build_server(config)`` returns an ``MCPServer`` with every tool, resource and prompt
registered. Nothing heavy is imported here: stage modules (cv2, pymunk, onnxruntime) load
inside the tools on first use, so a client gets its ``tools/list`` answer fast.
"""

from __future__ import annotations

import hmac
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import __version__
from ..retention import Retention
from .runs import RunRegistry
from .safety import Limits, Roots

if TYPE_CHECKING:  # pragma: no cover
    from mcp.server.mcpserver import MCPServer

__all__ = ["ServerConfig", "ServerState", "Guard", "build_server", "serve_stdio", "serve_http", "http_app", "TOKEN_ENV"]

TOKEN_ENV = "PHYSLAYER_MCP_TOKEN"

INSTRUCTIONS = """\
PhysLayer animates a still photo with real physics from one sentence.
Tools pass run ids: analyze_scene (photo -> run id, objects, depths, layers) ->
validate_plan (an AnimationPlan; get_plan_schema has its schema) -> simulate -> render
(video as a physlayer:// resource link). animate does the whole loop in one call.
Image paths must lie under the server's roots; coordinates are image px, x right, y down.
The prompt 'animate-photo' walks through the steps."""


@dataclass
class ServerConfig:
    roots: list[Path] = field(default_factory=lambda: [Path.cwd()])
    runs_dir: Path | None = None  # default: <first root>/runs
    provider: str = "offline"  # planner for animate; "offline" lets client sampling go first
    model: str | None = None
    limits: Limits = field(default_factory=Limits)
    heavy_concurrency: int = 2  # stage calls at once; more wait, so a flood cannot exhaust memory
    # Disk: the oldest runs go first once there are more than 200 or 5 GiB; 1 GiB at most per run.
    retention: Retention = field(default_factory=lambda: Retention(max_runs=200, max_bytes=5 << 30))
    max_run_bytes: int = 1 << 30


@dataclass
class ServerState:
    config: ServerConfig
    roots: Roots
    runs: RunRegistry
    limits: Limits
    heavy: Any = None  # anyio.CapacityLimiter, made lazily inside the event loop
    heavy_loop: Any = None  # the event loop it belongs to (tests run many loops)
    client_log: Any = None  # logs.ClientLog: log thresholds per connection
    subscriptions: Any = None  # subscriptions.Subscriptions: who listens to which run
    analyses: Any = None  # analysis.Analyses: one analysis per animate request, across its rounds

    @classmethod
    def from_config(cls, config: ServerConfig) -> ServerState:
        from mcp.server.subscriptions import InMemorySubscriptionBus

        from .analysis import Analyses
        from .logs import ClientLog
        from .subscriptions import Subscriptions

        roots = Roots(list(config.roots))
        roots.max_pixels = config.limits.max_image_pixels
        runs_dir = Path(config.runs_dir) if config.runs_dir else roots.folders[0] / "runs"
        runs = RunRegistry(runs_dir, config.retention, config.max_run_bytes)
        return cls(config=config, roots=roots, runs=runs, limits=config.limits, client_log=ClientLog(),
                   subscriptions=Subscriptions(runs, InMemorySubscriptionBus()), analyses=Analyses())

    def limiter(self):
        import anyio
        import anyio.lowlevel

        loop = anyio.lowlevel.current_token()
        if self.heavy is None or self.heavy_loop != loop:
            self.heavy = anyio.CapacityLimiter(max(1, self.config.heavy_concurrency))
            self.heavy_loop = loop
        return self.heavy


def build_server(config: ServerConfig | None = None) -> MCPServer:
    from contextlib import asynccontextmanager

    from mcp.server.mcpserver import MCPServer

    from .completions import register_completions
    from .logs import register_logging
    from .prompts import register_prompts
    from .resources import register_resources
    from .subscriptions import register_subscriptions
    from .tools import register_tools

    state = ServerState.from_config(config or ServerConfig())

    @asynccontextmanager
    async def lifespan(_app):  # handlers reach the state as ctx.request_context.lifespan_context
        yield state

    class PhysLayerServer(MCPServer):
        physlayer_state: ServerState  # the lifespan's state, for tests and the CLI banner

    app = PhysLayerServer("physlayer", title="PhysLayer", version=__version__, instructions=INSTRUCTIONS,
                          log_level="WARNING", lifespan=lifespan, subscriptions=state.subscriptions.bus,
                          middleware=[state.subscriptions.watch])
    app.physlayer_state = state
    register_tools(app)
    register_resources(app, state)
    register_prompts(app)
    register_completions(app, state)
    register_logging(app, state.client_log)
    register_subscriptions(app, state.subscriptions)
    return app


def serve_stdio(config: ServerConfig) -> None:
    build_server(config).run()


class Guard:
    """ASGI middleware in front of the MCP endpoint: an optional bearer token and a body cap.

    The token is a shared secret for a local server, compared in constant time; the scheme
    name is case-insensitive (RFC 9110). A 401 carries no ``WWW-Authenticate: Bearer``: that
    header sends clients such as the Inspector into an OAuth flow a static-token server can't
    complete. A body over the transport's 4 MiB cap gets a JSON-RPC error that says so
    instead of the SDK's bare 413.
    """

    def __init__(self, app, token: str | None, max_body: int):
        self.app = app
        self.token = token.encode() if token else None
        self.max_body = max_body

    async def _send_json(self, send, status: int, body: dict) -> None:
        data = json.dumps(body).encode()
        await send({"type": "http.response.start", "status": status,
                    "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(data)).encode())]})
        await send({"type": "http.response.body", "body": data})

    def _authorized(self, headers: dict) -> bool:
        if self.token is None:
            return True
        scheme, _, value = headers.get(b"authorization", b"").partition(b" ")
        return scheme.lower() == b"bearer" and hmac.compare_digest(value.strip(), self.token)

    async def __call__(self, scope, receive, send):
        if scope["type"] == "http":
            headers = dict(scope.get("headers") or [])
            if not self._authorized(headers):
                await self._send_json(send, 401, {"error": "unauthorized", "error_description":
                                                  "send the header 'Authorization: Bearer <token>' with this server's token"})
                return
            length = headers.get(b"content-length", b"0")
            if length.isdigit() and int(length) > self.max_body:
                await self._send_json(send, 413, {"jsonrpc": "2.0", "id": None, "error": {
                    "code": -32600, "message": f"request body is {int(length)} bytes, over this server's limit of "
                    f"{self.max_body} bytes; send images as a path under the server's roots, or base64 of at most "
                    f"{self.max_body * 3 // 4 - 200_000} bytes"}})
                return
        await self.app(scope, receive, send)


def http_app(config: ServerConfig, host: str = "127.0.0.1", token: str | None = None, allowed_hosts: list[str] | None = None,
             app: MCPServer | None = None):
    """The streamable HTTP ASGI app at ``/mcp``, DNS-rebinding protection always on.
    ``app``: serve this server instead of a fresh ``build_server(config)`` (test fixtures)."""
    from mcp.server.transport_security import TransportSecuritySettings

    app = app or build_server(config)
    hosts = list(allowed_hosts or [])
    if host in ("127.0.0.1", "localhost", "::1", "0.0.0.0", "::"):
        hosts += ["127.0.0.1:*", "localhost:*", "[::1]:*"]
    else:
        hosts += [host, f"{host}:*"]
    origins = [f"http://{h}" for h in hosts] + [f"https://{h}" for h in hosts]
    security = TransportSecuritySettings(enable_dns_rebinding_protection=True, allowed_hosts=hosts, allowed_origins=origins)
    asgi = app.streamable_http_app(transport_security=security, host=host)
    token = token or os.environ.get(TOKEN_ENV) or None
    return Guard(asgi, token, config.limits.max_request_bytes)


def serve_http(config: ServerConfig, host: str = "127.0.0.1", port: int = 8000, token: str | None = None,
               app: MCPServer | None = None) -> None:
    import uvicorn

    asgi = http_app(config, host=host, token=token, app=app)
    # lifespan "on": the SDK's session manager starts in the Starlette lifespan, which the
    # bearer wrapper passes through untouched.
    uvicorn.run(asgi, host=host, port=port, log_level="warning", lifespan="on")
