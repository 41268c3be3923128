"""The server over its real transports: a stdio subprocess and streamable HTTP.

Given ``physlayer mcp`` started as a child process, when the SDK client connects over
stdio or HTTP, then it lists and calls tools; the HTTP server refuses requests without
the bearer token and requests whose Host header is not loopback (DNS rebinding).
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import anyio
import pytest

mcp = pytest.importorskip("mcp")

from mcp import StdioServerParameters  # noqa: E402

MODES = ["auto", "legacy"]


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PHYSLAYER_MCP_TOKEN", None)
    return env


@pytest.mark.parametrize("mode", MODES)
def test_stdio_subprocess_lists_and_calls_tools(tmp_path, mode):
    params = StdioServerParameters(command=sys.executable, args=["-m", "physlayer_agent", "mcp", "--root", str(tmp_path)],
                                   env=_env(), cwd=str(tmp_path))

    async def go():
        async with mcp.Client(params, mode=mode) as c:
            tools = (await c.list_tools()).tools
            schema = await c.call_tool("get_plan_schema", {"form": "anthropic"})
            bad = await c.call_tool("analyze_scene", {"image": "../../etc/passwd"})
            after = await c.call_tool("validate_plan", {"plan": {}})
            return tools, schema, bad, after

    tools, schema, bad, after = anyio.run(go)
    assert "animate" in {t.name for t in tools}
    assert not schema.is_error and schema.structured_content["form"] == "anthropic"
    assert bad.is_error and "'..'" in bad.content[0].text
    assert not after.is_error and after.structured_content["valid"] is False
    assert (tmp_path / "runs").is_dir()  # default runs folder under the first root


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class HttpServer:
    """``physlayer mcp --transport http`` as a child process serving ``root``."""

    def __init__(self, root, token: str = "s3cret-token"):
        self.root, self.token, self.port = root, token, _free_port()
        self.url = f"http://127.0.0.1:{self.port}/mcp"

    def __enter__(self) -> HttpServer:
        self.proc = subprocess.Popen([sys.executable, "-m", "physlayer_agent", "mcp", "--transport", "http", "--port",
                                      str(self.port), "--root", str(self.root), "--token", self.token],
                                     env=_env(), cwd=str(self.root), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited: {self.proc.stderr.read().decode()[-2000:]}")
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=0.2):
                    return self
            except OSError:
                time.sleep(0.1)
        self.proc.kill()  # pragma: no cover
        raise RuntimeError("HTTP server did not start in 30 s")  # pragma: no cover

    def __exit__(self, *exc) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:  # pragma: no cover
            self.proc.kill()

    def client(self, **kw):
        """An ``mcp.Client`` over streamable HTTP with the bearer token (an async context manager)."""
        from contextlib import asynccontextmanager

        from mcp.client.streamable_http import streamable_http_client
        from mcp.shared._httpx_utils import create_mcp_http_client

        @asynccontextmanager
        async def connect():
            auth = {"Authorization": f"Bearer {self.token}"}
            async with create_mcp_http_client(headers=auth) as http, \
                    mcp.Client(streamable_http_client(self.url, http_client=http), **kw) as c:
                yield c

        return connect()


@pytest.fixture
def http_server(tmp_path):
    with HttpServer(tmp_path) as server:
        yield server.url, server.token


@pytest.mark.parametrize("mode", MODES)
def test_http_with_token_serves_tools(http_server, mode):
    from mcp.client.streamable_http import streamable_http_client
    from mcp.shared._httpx_utils import create_mcp_http_client

    url, token = http_server

    async def go():
        async with create_mcp_http_client(headers={"Authorization": f"Bearer {token}"}) as http:
            async with mcp.Client(streamable_http_client(url, http_client=http), mode=mode) as c:
                tools = (await c.list_tools()).tools
                r = await c.call_tool("get_plan_schema", {})
                return tools, r

    tools, r = anyio.run(go)
    assert len(tools) >= 9
    assert not r.is_error


def test_http_refuses_missing_token_and_foreign_host(http_server):
    import httpx2

    url, token = http_server
    init = {"jsonrpc": "2.0", "id": 1, "method": "initialize",
            "params": {"protocolVersion": "2025-06-18", "capabilities": {}, "clientInfo": {"name": "t", "version": "0"}}}
    hdrs = {"Accept": "application/json, text/event-stream", "Content-Type": "application/json"}
    with httpx2.Client(timeout=10) as http:
        no_token = http.post(url, json=init, headers=hdrs)
        wrong = http.post(url, json=init, headers={**hdrs, "Authorization": "Bearer nope"})
        rebinding = http.post(url, json=init, headers={**hdrs, "Authorization": f"Bearer {token}", "Host": "evil.example:80"})
        origin = http.post(url, json=init, headers={**hdrs, "Authorization": f"Bearer {token}", "Origin": "http://evil.example"})
        good = http.post(url, json=init, headers={**hdrs, "Authorization": f"Bearer {token}"})
    assert no_token.status_code == 401 and "Bearer" in no_token.text
    assert wrong.status_code == 401
    assert rebinding.status_code in (403, 421), rebinding.status_code
    assert origin.status_code in (403, 421), origin.status_code
    assert good.status_code == 200, good.text


def test_cli_rejects_token_on_stdio(tmp_path):
    from physlayer_agent.cli import main

    assert main(["mcp", "--token", "x", "--root", str(tmp_path)]) == 2


def test_token_from_the_environment_guards_http_but_not_stdio(tmp_path, monkeypatch):
    from physlayer_agent.server.app import TOKEN_ENV, ServerConfig, http_app

    monkeypatch.setenv(TOKEN_ENV, "from-env")
    assert http_app(ServerConfig(roots=[tmp_path])).token == b"from-env"
    monkeypatch.delenv(TOKEN_ENV)
    assert http_app(ServerConfig(roots=[tmp_path])).token is None


def test_cli_refuses_a_missing_root(tmp_path):
    from physlayer_agent.cli import main

    assert main(["mcp", "--root", str(tmp_path / "nope")]) == 2
