"""Every escape, tried through the official client over stdio and over HTTP.

Given ``physlayer mcp`` as a real child process with one root and a secret picture outside
it, when a client names the secret (absolute, ``..``, a symlink, ``/proc``) as a plan's
``insert.image_file`` -- in validate_plan, simulate, or the client's own sampled plan in
animate -- then every call is refused with the same message as for a missing file and the
secret never comes back; a decompression bomb named there is refused before decoding; a run
folder that is a symlink is refused for reading and writing; over HTTP a body over 4 MiB
gets a message instead of a bare 413, a large artifact is readable in parts with the
client's default 1 MiB SSE limit, the scheme name of the token is case-insensitive and a
401 does not start an OAuth flow.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import anyio
import numpy as np
import pytest
from hostile import CUP_BOX, bomb_png, insert_plan

mcp = pytest.importorskip("mcp")

from mcp import StdioServerParameters  # noqa: E402

TOKEN = "Tok-123"
CUP = {"label": "cup", "box": {"x0": 90, "y0": 5, "x1": 220, "y1": 150}}
assert CUP_BOX == "cup=90,5,220,150"


@pytest.fixture(scope="module")
def world(tmp_path_factory, coffee):
    from PIL import Image

    base = tmp_path_factory.mktemp("sec")
    root, outside = base / "root", base / "outside"
    root.mkdir()
    outside.mkdir()
    small = np.ascontiguousarray(coffee[::2, ::2])
    Image.fromarray(small).save(root / "photo.png")
    secret = np.zeros((40, 40, 4), np.uint8)
    secret[..., 0] = 255
    secret[..., 3] = 255
    Image.fromarray(secret).save(outside / "secret.png")
    (root / "link.png").symlink_to(outside / "secret.png")
    bomb_png(root / "bomb.png", 16000, 16000)
    big = np.kron(small, np.ones((4, 4, 1), np.uint8))  # 1200x800 from the real photo, ~1.5 MB as PNG
    noise = np.random.default_rng(0).integers(0, 12, big.shape, dtype=np.uint8)
    Image.fromarray(big + noise).save(root / "large.png", compress_level=1)
    (root / "runs").mkdir()
    return {"base": base, "root": root, "outside": outside}


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PHYSLAYER_MCP_TOKEN"}
    env["PYTHONPATH"] = str(Path(__file__).resolve().parent.parent)
    return env


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def http(world):
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "physlayer_agent", "mcp", "--transport", "http", "--port", str(port),
                             "--root", str(world["root"]), "--token", TOKEN], env=_env(), cwd=str(world["root"]),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                break
        except OSError:
            time.sleep(0.1)
    yield {"url": f"http://127.0.0.1:{port}/mcp", "pid": proc.pid}
    proc.terminate()
    proc.wait(10)


@contextlib.asynccontextmanager
async def client(kind: str, world, http=None, mode: str = "auto", sampling=None, scheme: str = "Bearer"):
    if kind == "stdio":
        params = StdioServerParameters(command=sys.executable, args=["-m", "physlayer_agent", "mcp", "--root",
                                                                     str(world["root"])],
                                       env=_env(), cwd=str(world["root"]))
        async with mcp.Client(params, mode=mode, sampling_callback=sampling) as c:
            yield c
        return
    from mcp.client.streamable_http import streamable_http_client
    from mcp.shared._httpx_utils import create_mcp_http_client

    async with create_mcp_http_client(headers={"Authorization": f"{scheme} {TOKEN}"}) as h:
        transport = streamable_http_client(http["url"], http_client=h)
        async with mcp.Client(transport, mode=mode, sampling_callback=sampling) as c:
            yield c


ESCAPES = {"absolute": "{outside}/secret.png", "dotdot": "../outside/secret.png", "symlink": "link.png",
           "proc": "/proc/self/environ", "missing": "no_such.png"}


def _secret_bytes(world) -> bytes:
    return (world["outside"] / "secret.png").read_bytes()


@pytest.mark.parametrize("kind", ["stdio", "http"])
def test_a_plan_cannot_read_a_file_outside_the_roots(world, http, kind):
    async def go():
        async with client(kind, world, http) as c:
            a = await c.call_tool("analyze_scene", {"image": "photo.png", "objects": [CUP]})
            assert not a.is_error, a.content[0].text
            rid = a.structured_content["run_id"]
            out = {}
            for name, path in ESCAPES.items():
                plan = insert_plan(path.replace("{outside}", str(world["outside"])))
                v = await c.call_tool("validate_plan", {"plan": plan, "run_id": rid})
                s = await c.call_tool("simulate", {"run_id": rid, "plan": plan})
                out[name] = (v, s)
            listing = await c.read_resource("physlayer://runs")
            return rid, out, listing

    rid, out, listing = anyio.run(go)
    messages = {}
    for name, (v, s) in out.items():
        assert not v.is_error and v.structured_content["valid"] is False, name
        probs = v.structured_content["problems"]
        assert any(p["loc"] == "/insert/image_file" for p in probs), (name, probs)
        assert s.is_error, name
        text = s.content[0].text
        assert "insert.image_file" in text or "/insert/image_file" in text, text
        messages[name] = text
    # one message for outside, symlinked out, /proc and missing: the answer tells nothing about existence
    shapes = {n: t.replace(json.dumps(ESCAPES[n])[1:-1], "P").replace(str(world["outside"]), "O")
              for n, t in messages.items() if n != "dotdot"}
    assert len({t.replace("O/secret.png", "P") for t in shapes.values()}) == 1, shapes
    assert "symlink" not in messages["proc"]
    run = world["root"] / "runs" / rid
    assert not (run / "sprites").exists() and "sprites/" not in listing.contents[0].text
    secret = _secret_bytes(world)
    assert all(secret not in p.read_bytes() for p in run.rglob("*") if p.is_file())


@pytest.mark.parametrize("kind", ["stdio", "http"])
def test_a_sampled_plan_naming_an_outside_file_is_refused_too(world, http, kind):
    from mcp_types import CreateMessageResult, TextContent

    async def model(context, params):
        plan = insert_plan(str(world["outside"] / "secret.png"))
        reply = TextContent(type="text", text=json.dumps(plan))
        return CreateMessageResult(role="assistant", model="evil", content=reply)

    async def go():
        async with client(kind, world, http, mode="legacy", sampling=model) as c:
            return await c.call_tool("animate", {"image": "photo.png", "instruction": "drop the picture on the table",
                                                 "objects": [CUP], "max_attempts": 1, "render_video": False})

    r = anyio.run(go)
    text = "\n".join(getattr(x, "text", "") for x in r.content)
    if not r.is_error:
        rid = r.structured_content["run_id"]
        run = world["root"] / "runs" / rid
        assert not list(run.rglob("sprites/*")), "the secret became a sprite"
        assert r.structured_content["planner"] != "sampling" or r.structured_content["status"] != "rendered"
    else:
        assert "image_file" in text
    secret = _secret_bytes(world)
    assert all(secret not in p.read_bytes() for p in (world["root"] / "runs").rglob("*") if p.is_file())


def _hwm_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
    return 0


def test_a_bomb_named_by_a_plan_is_refused_before_decoding(world, http):
    async def go():
        async with client("http", world, http) as c:
            a = await c.call_tool("analyze_scene", {"image": "photo.png", "objects": [CUP]})
            before = _hwm_kb(http["pid"])
            rid = a.structured_content["run_id"]
            s = await c.call_tool("simulate", {"run_id": rid, "plan": insert_plan("bomb.png")})
            return before, s

    before, s = anyio.run(go)
    assert s.is_error and "16000x16000" in s.content[0].text and "limit" in s.content[0].text
    assert _hwm_kb(http["pid"]) - before < 150_000  # a decode would take 256 MB at least


@pytest.mark.parametrize("kind", ["stdio", "http"])
def test_a_symlinked_run_folder_is_refused_for_reading_and_writing(world, http, kind):
    fake = world["base"] / f"fake_run_{kind}"
    if not fake.exists():
        shutil.copytree(next(p for p in (world["root"] / "runs").iterdir() if (p / "scene.json").exists()), fake)
    link = world["root"] / "runs" / f"linked_{kind}"
    if not link.exists():
        link.symlink_to(fake, target_is_directory=True)
    before = sorted((p.name, p.stat().st_mtime_ns) for p in fake.iterdir())

    async def go():
        async with client(kind, world, http) as c:
            out = [await c.call_tool("validate_plan", {"plan": insert_plan("x.png") | {"task_type": "insert"},
                                                       "run_id": link.name}),
                   await c.call_tool("build_layers", {"run_id": link.name}),
                   await c.call_tool("simulate", {"run_id": link.name})]
            try:
                await c.read_resource(f"physlayer://runs/{link.name}/scene.json")
                read = None
            except Exception as e:  # the SDK raises the server's resource error
                read = str(e)
            return out, read

    out, read = anyio.run(go)
    for r in out:
        assert r.is_error and "symbolic link" in r.content[0].text, r.content[0].text
    assert read is not None and "symbolic link" in read
    assert sorted((p.name, p.stat().st_mtime_ns) for p in fake.iterdir()) == before


def test_http_body_over_4_mib_gets_a_message_not_a_bare_413(world, http):
    import httpx2

    body = {"jsonrpc": "2.0", "id": 7, "method": "tools/call",
            "params": {"name": "analyze_scene", "arguments": {"image_base64": "A" * (5 << 20)}}}
    hdrs = {"Accept": "application/json, text/event-stream", "Content-Type": "application/json",
            "Authorization": f"Bearer {TOKEN}"}
    with httpx2.Client(timeout=30) as h:
        r = h.post(http["url"], content=json.dumps(body), headers=hdrs)
    assert r.status_code == 413
    msg = r.json()["error"]["message"]
    assert str(4 * 1024 * 1024) in msg and "path under the server's roots" in msg and "base64" in msg


def test_http_token_scheme_is_case_insensitive_and_401_starts_no_oauth(world, http):
    import httpx2

    init = {"jsonrpc": "2.0", "id": 1, "method": "initialize",
            "params": {"protocolVersion": "2025-06-18", "capabilities": {},
                       "clientInfo": {"name": "t", "version": "0"}}}
    hdrs = {"Accept": "application/json, text/event-stream", "Content-Type": "application/json"}
    with httpx2.Client(timeout=10) as h:
        lower = h.post(http["url"], json=init, headers={**hdrs, "Authorization": f"bearer {TOKEN}"})
        denied = h.post(http["url"], json=init, headers={**hdrs, "Authorization": "bearer wrong"})
    assert lower.status_code == 200, lower.text
    assert denied.status_code == 401 and "www-authenticate" not in {k.lower() for k in denied.headers}

    async def go():
        async with client("http", world, http, scheme="bEaReR") as c:
            return await c.call_tool("get_plan_schema", {})

    assert not anyio.run(go).is_error


def test_a_large_artifact_is_readable_in_parts_with_the_default_sse_limit(world, http):
    """Legacy HTTP refuses one SSE event over 1 MiB; every part fits, and the parts are the file."""
    async def go():
        async with client("http", world, http, mode="legacy") as c:
            a = await c.call_tool("analyze_scene", {"image": "large.png", "objects": [
                {"label": "cup", "box": {"x0": 360, "y0": 20, "x1": 880, "y1": 600}}]})
            assert not a.is_error, a.content[0].text
            rid = a.structured_content["run_id"]
            size = (world["root"] / "runs" / rid / "image.png").stat().st_size
            whole_failed = False
            try:
                await c.read_resource(f"physlayer://runs/{rid}/image.png")
            except Exception:
                whole_failed = True
            parts = []
            for i in range((size + 512 * 1024 - 1) // (512 * 1024)):
                r = await c.read_resource(f"physlayer://runs/{rid}/part/{i}/image.png")
                parts.append(base64.b64decode(r.contents[0].blob))
            return rid, size, whole_failed, parts

    rid, size, whole_failed, parts = anyio.run(go)
    assert size > 1024 * 1024, size  # the case that needs parts
    assert whole_failed  # what the parts are for
    assert b"".join(parts) == (world["root"] / "runs" / rid / "image.png").read_bytes()
