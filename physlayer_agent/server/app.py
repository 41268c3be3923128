"""The server facade: configuration, shared state, and the two transports.

``build_server(config)`` returns an ``MCPServer`` with every tool, resource and prompt
registered. Nothing heavy is imported here: stage modules (cv2, pymunk, onnxruntime) load
inside the tools on first use, so a client gets its ``tools/list`` answer fast.
"""

from __future__ import annotations

import hmac
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import __version__
from .runs import RunRegistry
from .safety import Limits, Roots

if TYPE_CHECKING:  # pragma: no cover
    from mcp.server.mcpserver import MCPServer

__all__ = ["ServerConfig", "ServerState", "build_server", "serve_stdio", "serve_http", "http_app", "TOKEN_ENV"]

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

    @classmethod
    def from_config(cls, config: ServerConfig) -> ServerState:
        from mcp.server.subscriptions import InMemorySubscriptionBus

        from .logs import ClientLog
        from .subscriptions import Subscriptions

        roots = Roots(list(config.roots))
        runs_dir = Path(config.runs_dir) if config.runs_dir else roots.folders[0] / "runs"
        runs = RunRegistry(runs_dir)
        return cls(config=config, roots=roots, runs=runs, limits=config.limits, client_log=ClientLog(),
                   subscriptions=Subscriptions(runs, InMemorySubscriptionBus()))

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

    app = MCPServer("physlayer", title="PhysLayer", version=__version__, instructions=INSTRUCTIONS,
                    log_level="WARNING", lifespan=lifespan, subscriptions=state.subscriptions.bus,
                    middleware=[state.subscriptions.watch])
    app.physlayer_state = state  # type: ignore[attr-defined]  # for tests and the CLI banner
    register_tools(app, state)
    register_resources(app, state)
    register_prompts(app)
    register_completions(app, state)
    register_logging(app, state.client_log)
    register_subscriptions(app, state.subscriptions)
    return app


def serve_stdio(config: ServerConfig) -> None:
    build_server(config).run()


class BearerAuth:
    """ASGI middleware: every request needs ``Authorization: Bearer <token>``.

    A shared secret for a local server; compared in constant time. OAuth is the SDK's
    ``auth=`` path and out of scope for a loopback tool.
    """

    def __init__(self, app, token: str):
        self.app = app
        self.expected = f"Bearer {token}".encode()

    async def __call__(self, scope, receive, send):
        if scope["type"] == "http":
            got = dict(scope.get("headers") or []).get(b"authorization", b"")
            if not hmac.compare_digest(got, self.expected):
                body = b'{"error":"unauthorized","error_description":"send Authorization: Bearer <token> (see --token)"}'
                await send({"type": "http.response.start", "status": 401,
                            "headers": [(b"content-type", b"application/json"), (b"www-authenticate", b"Bearer")]})
                await send({"type": "http.response.body", "body": body})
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
    return BearerAuth(asgi, token) if token else asgi


def serve_http(config: ServerConfig, host: str = "127.0.0.1", port: int = 8000, token: str | None = None,
               app: MCPServer | None = None) -> None:
    import uvicorn

    asgi = http_app(config, host=host, token=token, app=app)
    # lifespan "on": the SDK's session manager starts in the Starlette lifespan, which the
    # bearer wrapper passes through untouched.
    uvicorn.run(asgi, host=host, port=port, log_level="warning", lifespan="on")
