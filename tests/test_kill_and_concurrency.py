"""Run folders under kill -9 and under concurrent runs.

Given a complete run of the coffee photo, when a second ``physlayer animate`` into the same
folder is killed with SIGKILL -- before the plan, while frames are being rendered, after the
video is written but before render.json, or in the middle of swapping its files in -- then
the folder holds either exactly the previous results (marked interrupted) or, for a kill
during the swap, exactly the new ones once the next run has taken the dead run's lock; the
next run removes the debris. When two runs start on one folder, one is refused naming its
holder (or waits with --wait), and the folder ends up wholly from one run. Eight MCP clients
over HTTP run the whole pipeline at once without an error or a mixed run.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import anyio
import numpy as np
import pytest
from hostile import CUP_BOX, folder_hashes

from physlayer_agent.cli import main
from physlayer_agent.rundir import RunDir

REPO = str(Path(__file__).resolve().parent.parent)
ENV = {**os.environ, "PYTHONPATH": REPO}


def argv(photo: Path, out: Path, instruction: str = "push the cup to the left", *extra: str) -> list[str]:
    return ["animate", str(photo), instruction, "--object", CUP_BOX, "-o", str(out), "--steps", "30", "--size", "128",
            "--quiet", *extra]


def consistent(folder: Path) -> None:
    run = RunDir(folder, create=False)
    arts = run.manifest()["artifacts"]
    assert "commit" not in run.manifest() and "running" not in run.manifest()
    for rel, entry in arts.items():
        assert (folder / rel).stat().st_size == entry["bytes"], rel
    files = {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}
    extra = {f for f in files - set(arts) if not f.startswith("history") and f not in ("manifest.json", ".lock")}
    assert not extra, extra
    if "summary.json" in arts:  # one run's plan, video and summary
        summary = json.loads((folder / "summary.json").read_text())
        plan = json.loads((folder / "plan.json").read_text())
        assert summary["instruction"] == plan["instruction"]
        assert {"video.mp4", "render.json", "trajectory.json"} <= set(arts)


@pytest.fixture
def photo(tmp_path, coffee):
    from PIL import Image

    p = tmp_path / "photo.png"
    Image.fromarray(np.ascontiguousarray(coffee[::2, ::2])).save(p)
    return p


@pytest.fixture
def good(tmp_path, photo):
    out = tmp_path / "run"
    assert main(argv(photo, out)) in (0, 3)
    consistent(out)
    return out


KILL_AT = {
    "before-the-plan": """
        import physlayer_agent.planning as planning
        planning.plan_run = lambda *a, **k: die()
    """,
    "while-rendering": """
        from physlayer_agent.synthesis import encode
        real = encode.Mp4Writer.write
        count = [0]
        def write(self, frame):
            count[0] += 1
            if count[0] == 5:
                die()
            return real(self, frame)
        encode.Mp4Writer.write = write
    """,
    "after-the-video-before-render-json": """
        from physlayer_agent import rundir
        real = rundir.RunDir.write_json
        def write_json(self, rel, obj, stage=None):
            if str(rel) == "render.json":
                assert self.exists("video.mp4")
                die()
            return real(self, rel, obj, stage)
        rundir.RunDir.write_json = write_json
    """,
    "during-the-swap": """
        from physlayer_agent import rundir
        real, moved = os.replace, []
        def replace(src, dst):
            real(src, dst)
            if "/.staging/" in str(src) and "/.staging/" not in str(dst):
                moved.append(dst)
                if len(moved) == 3:
                    die()
        rundir.os.replace = replace
    """,
}


@pytest.mark.parametrize("point", list(KILL_AT))
def test_kill_9_leaves_the_previous_results_or_a_finishable_commit(good, photo, point):
    before = folder_hashes(good)
    script = "import os, signal, sys\ndef die():\n    os.kill(os.getpid(), signal.SIGKILL)\n" + \
        textwrap.dedent(KILL_AT[point]) + "\nfrom physlayer_agent.cli import main\nsys.exit(main(sys.argv[1:]))\n"
    r = subprocess.run([sys.executable, "-c", script, *argv(photo, good, "push the cup to the right")], env=ENV,
                       capture_output=True, timeout=120)
    assert r.returncode == -signal.SIGKILL, r.stderr.decode()[-2000:]
    assert RunDir(good, create=False).status() == "interrupted"
    if point != "during-the-swap":
        assert folder_hashes(good) == before  # exactly the previous complete results
    debris = [p for p in good.rglob("*") if p.name.startswith((".staging", ".tmp-"))]
    assert point == "during-the-swap" or debris  # the killed run did leave some
    with RunDir(good, create=False).lock(wait=0):  # the dead run's lock is stale: taken over at once
        pass
    consistent(good)
    after = RunDir(good, create=False)
    if point == "during-the-swap":  # the journal is finished: the new run's results, whole
        assert json.loads((good / "plan.json").read_text())["instruction"] == "push the cup to the right"
    assert not [p for p in good.rglob("*") if p.name.startswith((".staging", ".tmp-"))]
    assert any(h["event"] == "interrupted" for h in after.history())
    assert main(argv(photo, good)) in (0, 3)  # and the folder works as before
    consistent(good)


def test_two_cli_runs_on_one_folder_never_mix(tmp_path, photo, good):
    procs = [subprocess.Popen([sys.executable, "-m", "physlayer_agent", *argv(photo, good, text)], env=ENV,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)
             for text in ("push the cup to the left", "push the cup to the right")]
    results = [(p.wait(120), p.stderr.read().decode()) for p in procs]
    codes = sorted(c for c, _ in results)
    assert codes[0] in (0, 3) and codes[1] == 2, results
    refused = next(err for c, err in results if c == 2)
    assert "is busy: held by host" in refused and "pid " in refused and "--wait" in refused
    consistent(good)
    # asked to wait, both finish, one after the other, and the folder is the second one's
    procs = [subprocess.Popen([sys.executable, "-m", "physlayer_agent", *argv(photo, good, text, "--wait", "120")],
                              env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
             for text in ("push the cup to the left", "push the cup to the right")]
    assert all(p.wait(240) in (0, 3) for p in procs)
    consistent(good)
    runs = [h for h in RunDir(good, create=False).history() if h["event"] == "committed"]
    assert len(runs) >= 3


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_eight_mcp_clients_over_http_run_the_pipeline_at_once(tmp_path, photo):
    mcp = pytest.importorskip("mcp")
    from mcp.client.streamable_http import streamable_http_client

    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "physlayer_agent", "mcp", "--transport", "http", "--port", str(port),
                             "--root", str(tmp_path)], env={k: v for k, v in ENV.items() if k != "PHYSLAYER_MCP_TOKEN"},
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                    break
            except OSError:
                time.sleep(0.1)
        url = f"http://127.0.0.1:{port}/mcp"
        cup = {"label": "cup", "box": {"x0": 90, "y0": 5, "x1": 220, "y1": 150}}
        plan = {"instruction": "push the cup to the left", "task_type": "control", "targets": ["cup"],
                "control": {"actions": [{"object_id": "cup", "kind": "impulse",
                                         "vector": {"x": -0.6, "y": 0, "z": 0}}]},
                "simulation": {"steps": 30, "size": 128}}

        async def one(i: int, out: list):
            async with mcp.Client(streamable_http_client(url), mode="auto" if i % 2 else "legacy") as c:
                a = await c.call_tool("analyze_scene", {"image": photo.name, "objects": [cup]})
                rid = a.structured_content["run_id"] if not a.is_error else None
                s = await c.call_tool("simulate", {"run_id": rid, "plan": plan})
                r = await c.call_tool("render", {"run_id": rid, "gif": False})
                out.append((rid, [x.is_error for x in (a, s, r)], r.content[0].text))

        async def go():
            out: list = []
            async with anyio.create_task_group() as tg:
                for i in range(8):
                    tg.start_soon(one, i, out)
            return out

        results = anyio.run(go)
    finally:
        proc.terminate()
        proc.wait(10)
    assert len(results) == 8
    assert all(errs == [False, False, False] for _, errs, _ in results), results
    ids = {rid for rid, _, _ in results}
    assert len(ids) == 8
    for rid in ids:
        folder = tmp_path / "runs" / rid
        consistent(folder)
        assert (folder / "video.mp4").stat().st_size > 1000


def test_two_identical_sampling_animate_calls_make_two_runs(tmp_path, photo):
    """The sampling resolver analyses the photo to write the prompt; two identical calls at
    once used to race it and leave three runs. They take turns now: one run per call."""
    mcp = pytest.importorskip("mcp")
    from mcp_types import CreateMessageResult, TextContent

    from physlayer_agent.server.app import ServerConfig, build_server

    (tmp_path / "root").mkdir()
    (tmp_path / "root" / "photo.png").write_bytes(photo.read_bytes())
    app = build_server(ServerConfig(roots=[tmp_path / "root"]))
    plan = {"instruction": "push the cup to the left", "task_type": "control", "targets": ["cup"],
            "control": {"actions": [{"object_id": "cup", "kind": "impulse", "vector": {"x": -0.15, "y": 0, "z": 0}}]},
            "simulation": {"steps": 30, "size": 128}}

    async def model(context, params):
        return CreateMessageResult(role="assistant", model="m", content=TextContent(type="text", text=json.dumps(plan)))

    args = {"image": "photo.png", "instruction": "push the cup to the left", "render_video": False,
            "objects": [{"label": "cup", "box": {"x0": 90, "y0": 5, "x1": 220, "y1": 150}}]}

    async def go():
        out: list = []

        async def one():
            async with mcp.Client(app, mode="legacy", sampling_callback=model) as c:
                out.append(await c.call_tool("animate", args))

        async with anyio.create_task_group() as tg:
            tg.start_soon(one)
            tg.start_soon(one)
        return out

    results = anyio.run(go)
    assert all(not r.is_error for r in results), [r.content[0].text for r in results]
    assert all(r.structured_content["planner"] == "sampling" for r in results)
    runs = [p for p in (tmp_path / "root" / "runs").iterdir() if p.is_dir()]
    assert len(runs) == 2, [p.name for p in runs]
    assert {r.structured_content["run_id"] for r in results} == {p.name for p in runs}
