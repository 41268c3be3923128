"""Real third-party clients against the real server: the MCP Inspector CLI and the official
conformance suite (both npm packages, installed by ``tools/node_tools.sh``).

Given the stdio server confined to a folder holding a real photo (scikit-image's coffee),
when the Inspector lists tools and calls analyze_scene and animate, then each exits 0 with a
result that is not an error; and the conformance suite passes every scenario that applies
to this server over streamable HTTP (``tools/conformance_baseline.yml`` lists the rest).
"""

from __future__ import annotations

import json
import os
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import save_rgb

pytestmark = pytest.mark.node

REPO = Path(__file__).resolve().parents[1]
CANDIDATES = [os.environ.get("PHYSLAYER_NODE_DIR"), str(REPO / ".tmp" / "node"), str(Path.home() / ".cache" / "physlayer-node")]


def _node_dir() -> Path | None:
    for c in CANDIDATES:
        if c and (Path(c) / "node_modules" / "@modelcontextprotocol").is_dir() and (Path(c) / "bin" / "node").exists():
            return Path(c)
    return None


NODE_DIR = _node_dir()
needs_node = pytest.mark.skipif(NODE_DIR is None, reason="node tools not installed: run tools/node_tools.sh "
                                "(or set PHYSLAYER_NODE_DIR) to install the MCP Inspector and the conformance suite")


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{NODE_DIR / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env.pop("PHYSLAYER_MCP_TOKEN", None)
    return env


@pytest.fixture(scope="module")
def coffee_root(tmp_path_factory, coffee):
    root = tmp_path_factory.mktemp("photos")
    save_rgb(root / "coffee.png", coffee)
    return root


def inspector(root: Path, *args: str, timeout: float = 180) -> subprocess.CompletedProcess:
    cmd = [str(NODE_DIR / "bin" / "node"), str(NODE_DIR / "node_modules" / ".bin" / "mcp-inspector"), "--cli", "-q",
           "--format", "json", sys.executable, "-m", "physlayer_agent", "mcp", "--root", str(root), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=_env(), cwd=str(root))


def _result(proc) -> dict:
    assert proc.returncode == 0, f"exit {proc.returncode}\nstdout: {proc.stdout[-3000:]}\nstderr: {proc.stderr[-3000:]}"
    out = json.loads(proc.stdout)
    return out.get("result", out)


@needs_node
def test_inspector_lists_tools_with_portable_schemas(coffee_root):
    proc = inspector(coffee_root, "--strict", "--method", "tools/list")  # --strict: exit 6 on a schema problem
    res = _result(proc)
    names = {t["name"] for t in res["tools"]}
    assert {"analyze_scene", "segment_object", "estimate_depth", "build_layers", "get_plan_schema", "validate_plan",
            "simulate", "render", "animate"} <= names
    assert "Warning" not in proc.stderr, proc.stderr[-2000:]


@needs_node
def test_inspector_reports_a_tool_error_with_exit_5(coffee_root):
    proc = inspector(coffee_root, "--method", "tools/call", "--tool-name", "analyze_scene",
                     "--tool-args-json", json.dumps({"image": "../../etc/passwd"}))
    assert proc.returncode == 5, proc.stdout[-2000:] + proc.stderr[-2000:]


@needs_node
def test_inspector_calls_analyze_scene_on_a_real_photo(coffee_root):
    args = {"image": "coffee.png", "objects": [{"label": "cup", "box": {"x0": 180, "y0": 10, "x1": 420, "y1": 220}}]}
    res = _result(inspector(coffee_root, "--method", "tools/call", "--tool-name", "analyze_scene",
                            "--tool-args-json", json.dumps(args)))
    assert not res.get("isError")
    sc = res["structuredContent"]
    assert sc["width"] == 600 and sc["height"] == 400
    assert [o["id"] for o in sc["objects"]] == ["cup"]
    assert any(c["type"] == "image" for c in res["content"])


def _stages_missing() -> str | None:
    import importlib

    for mod, fn in (("perception", "analyze"), ("planning", "plan_run"), ("physics", "simulate_run"), ("synthesis", "render_run")):
        try:
            if not hasattr(importlib.import_module(f"physlayer_agent.{mod}"), fn):
                return f"{mod}.{fn}"
        except ImportError:
            return f"{mod}.{fn}"
    return None


@needs_node
@pytest.mark.slow
@pytest.mark.parametrize("era", ["legacy", "modern"])
def test_inspector_calls_animate_on_a_real_photo(coffee_root, era):
    missing = _stages_missing()
    if missing:
        pytest.skip(f"stage {missing} is not available yet")
    args = {"image": "coffee.png", "instruction": "push the cup to the left",
            "objects": [{"label": "cup", "box": {"x0": 180, "y0": 10, "x1": 420, "y1": 220}}]}
    res = _result(inspector(coffee_root, "--protocol-era", era, "--method", "tools/call", "--tool-name", "animate",
                            "--tool-args-json", json.dumps(args), timeout=300))
    assert not res.get("isError")
    sc = res["structuredContent"]
    assert sc["status"] in ("rendered", "checks_failed"), sc
    assert sc["video_uri"].endswith("/video.mp4")
    run = coffee_root / "runs" / sc["run_id"]
    assert (run / "video.mp4").stat().st_size > 1000
    assert any(c["type"] == "resource_link" for c in res["content"])


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _conformance(cmd: list[str], baseline: str, tmp_path: Path, scenarios: str = "active") -> set[str]:
    """Start an HTTP server with ``cmd`` + --port, run the whole active suite against it with
    ``baseline`` as the expected failures; return the scenarios whose checks all passed."""
    port = _free_port()
    proc = subprocess.Popen([*cmd, "--port", str(port)], env=_env(), cwd=str(tmp_path),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                    break
            except OSError:
                time.sleep(0.1)
        suite = NODE_DIR / "node_modules" / "@modelcontextprotocol" / "conformance" / "dist" / "index.js"
        out = tmp_path / "results"
        run = subprocess.run([str(NODE_DIR / "bin" / "node"), str(suite), "server", "--url", f"http://127.0.0.1:{port}/mcp",
                              "--expected-failures", str(REPO / "tools" / baseline), "-o", str(out), "--suite", scenarios],
                             capture_output=True, text=True, timeout=300, env=_env())
    finally:
        proc.terminate()
        proc.wait(10)
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]
    passed = set()
    for checks in out.glob("*/checks.json"):
        if all(c.get("status") in ("SUCCESS", "INFO") for c in json.loads(checks.read_text())):
            # folder names end in a timestamp: server-<scenario>-2026-12-13T12-47-20-123Z
            passed.add(re.sub(r"-\d{4}-\d{2}-\d{2}T.*$", "", checks.parent.name.removeprefix("server-")))
    return passed


@needs_node
def test_conformance_suite_against_the_physlayer_server(tmp_path):
    """The shipped server: every scenario that needs no fixture passes."""
    passed = _conformance([sys.executable, "-m", "physlayer_agent", "mcp", "--transport", "http", "--root", str(tmp_path)],
                          "conformance_baseline.yml", tmp_path)
    assert {"server-initialize", "ping", "logging-set-level", "completion-complete", "tools-list", "tools-call-error",
            "resources-list", "resources-subscribe", "resources-unsubscribe", "prompts-list",
            "server-sse-multiple-streams", "dns-rebinding-protection"} <= passed, sorted(passed)


@needs_node
def test_conformance_suite_with_fixtures(tmp_path):
    """The same server plus the suite's fixture names: every scenario of the active suite
    passes -- content types, progress, sampling, logging, completions, elicitation (the
    SEP-1034 defaults and SEP-1330 enums), subscriptions, resources and prompts."""
    passed = _conformance([sys.executable, str(REPO / "tools" / "conformance_server.py"), "--root", str(tmp_path)],
                          "conformance_fixture_baseline.yml", tmp_path, scenarios="all")
    assert {"tools-list", "tools-call-image", "tools-call-with-progress", "tools-call-sampling", "tools-call-mixed-content",
            "resources-read-binary", "resources-templates-read", "prompts-get-with-image", "prompts-list",
            "logging-set-level", "tools-call-with-logging", "completion-complete", "tools-call-elicitation",
            "elicitation-sep1034-defaults", "elicitation-sep1330-enums", "resources-subscribe",
            "resources-unsubscribe"} <= passed, sorted(passed)
    # The whole active suite of conformance 0.1.16 (30) and, of the two pending scenarios,
    # json-schema-2020-12 (server-sse-polling is the baseline's one entry).
    assert "json-schema-2020-12" in passed and len(passed) == 31, sorted(passed)
    pin = re.search(r'CONFORMANCE_VERSION:-([0-9.]+)', (REPO / "tools" / "node_tools.sh").read_text()).group(1)
    pkg = NODE_DIR / "node_modules" / "@modelcontextprotocol" / "conformance" / "package.json"
    assert json.loads(pkg.read_text())["version"] == pin  # the version CI installs is the one tested
