"""Every stage tool doing real work on a real photo, through the SDK client in both modes.

Given scikit-image's coffee photo (a cup on a saucer, seen from above) under the server's
root, when an assistant grounds the cup with a box and drives analyze -> validate ->
simulate -> render (or animate in one call, with the offline planner or its own model
through sampling), then each step returns structured results, pictures and resource links,
the artifacts are readable as resources, progress arrives and cancellation is honoured.
"""

from __future__ import annotations

import base64
import json

import anyio
import pytest

mcp = pytest.importorskip("mcp")


MODES = ["auto", "legacy"]
CUP = {"label": "cup", "box": {"x0": 180, "y0": 10, "x1": 420, "y1": 220}}


def _need(mod: str, fn: str) -> None:
    import importlib

    try:
        ok = hasattr(importlib.import_module(f"physlayer_agent.{mod}"), fn)
    except ImportError:
        ok = False
    if not ok:
        pytest.skip(f"stage {mod}.{fn} is not available yet")


@pytest.fixture(scope="module")
def analyzed(app):
    """One analysis of the coffee photo shared by the tests that only read it."""
    _need("perception", "analyze")

    async def go():
        async with mcp.Client(app, mode="auto") as c:
            return await c.call_tool("analyze_scene", {"image": "coffee.png", "objects": [CUP]})

    r = anyio.run(go)
    assert not r.is_error, r.content[0].text
    return r


def push_left(run_id: str) -> dict:
    return {"instruction": "push the cup to the left", "task_type": "control", "targets": ["cup"],
            "objects": [{"object_id": "cup", "mass_kg": 0.3, "friction": 0.4, "elasticity": 0.2}],
            "control": {"actions": [{"object_id": "cup", "kind": "impulse", "vector": {"x": -0.6, "y": 0, "z": 0}}]},
            "expectations": [{"kind": "moves", "object_id": "cup", "direction": {"x": -1, "y": 0, "z": 0}, "min_distance_px": 10}],
            "simulation": {"steps": 30, "size": 256}}


def test_analyze_scene_returns_objects_preview_and_resources(app, root, analyzed):
    sc = analyzed.structured_content
    assert (sc["width"], sc["height"]) == (600, 400)
    cup = sc["objects"][0]
    assert cup["id"] == "cup" and cup["depth"] > 0
    b = cup["box"]
    assert 170 <= b["x0"] < b["x1"] <= 430 and b["y1"] <= 230  # the mask stays inside the grounded box
    assert [c.type for c in analyzed.content][:2] == ["text", "image"]
    img = next(c for c in analyzed.content if c.type == "image")
    assert base64.b64decode(img.data)[:2] == b"\xff\xd8"  # a JPEG thumbnail
    run = root / "runs" / sc["run_id"]
    for rel in ("scene.json", "masks/cup.png", "depth.npy", "background.png"):
        assert (run / rel).is_file(), rel


@pytest.mark.parametrize("mode", MODES)
def test_base64_image_is_analyzed_too(app, root, mode):
    _need("perception", "analyze")
    data = base64.b64encode((root / "coffee.png").read_bytes()).decode()

    async def go():
        async with mcp.Client(app, mode=mode) as c:
            return await c.call_tool("analyze_scene", {"image_base64": "data:image/png;base64," + data, "objects": [CUP]})

    r = anyio.run(go)
    assert not r.is_error, r.content[0].text
    assert r.structured_content["objects"][0]["id"] == "cup"


@pytest.mark.parametrize("mode", MODES)
def test_stage_by_stage_validate_simulate_render(app, root, analyzed, mode):
    _need("physics", "simulate_run")
    _need("synthesis", "render_run")
    rid = analyzed.structured_content["run_id"]
    progress: list[tuple[float, str]] = []

    async def on_progress(p, total, msg):
        progress.append((p, msg or ""))

    async def go():
        async with mcp.Client(app, mode=mode) as c:
            v = await c.call_tool("validate_plan", {"plan": push_left(rid), "run_id": rid})
            s = await c.call_tool("simulate", {"run_id": rid})
            r = await c.call_tool("render", {"run_id": rid, "size": 256, "gif": False}, progress_callback=on_progress)
            video = await c.read_resource(f"physlayer://runs/{rid}/video.mp4")
            traj = await c.read_resource(f"physlayer://runs/{rid}/trajectory.json")
            return v, s, r, video, traj

    v, s, r, video, traj = anyio.run(go)
    assert v.structured_content["valid"], v.structured_content
    assert not s.is_error, s.content[0].text
    sim = s.structured_content
    assert sim["steps"] == 30
    cup = next(t for t in sim["tracks"] if t["id"] == "cup")
    assert cup["end"]["x"] < cup["start"]["x"] - 5  # pushed left: it moved left
    assert not r.is_error, r.content[0].text
    links = [c for c in r.content if c.type == "resource_link"]
    assert links and str(links[0].uri) == f"physlayer://runs/{rid}/video.mp4" and links[0].mime_type == "video/mp4"
    assert any(c.type == "image" for c in r.content)  # the keyframe sheet
    blob = base64.b64decode(video.contents[0].blob)
    assert video.contents[0].mime_type == "video/mp4" and blob[4:8] == b"ftyp"
    assert json.loads(traj.contents[0].text)["steps"] == 30
    assert progress and progress[-1][0] == 100.0 and any("render" in m for _, m in progress)


def test_simulate_reports_check_violations_with_hints(app, analyzed):
    _need("physics", "simulate_run")
    rid = analyzed.structured_content["run_id"]
    plan = push_left(rid)
    plan["control"]["actions"][0]["vector"]["x"] = -400.0  # a violent shove: off the picture
    plan["simulation"]["steps"] = 60

    async def go():
        async with mcp.Client(app, mode="auto") as c:
            return await c.call_tool("simulate", {"run_id": rid, "plan": plan})

    s = anyio.run(go)
    assert not s.is_error, s.content[0].text
    sim = s.structured_content
    assert sim["passed"] is False
    assert sim["violations"] and all(v["hint"] for v in sim["violations"])


def test_segment_object_and_estimate_depth_redo_the_scene(app, root):
    _need("perception", "analyze")

    async def go():
        async with mcp.Client(app, mode="auto") as c:
            a = await c.call_tool("analyze_scene", {"image": "coffee.png", "objects": [CUP]})
            rid = a.structured_content["run_id"]
            s = await c.call_tool("segment_object", {"run_id": rid, "label": "saucer", "box": {"x0": 60, "y0": 20, "x1": 560, "y1": 330},
                                                    "movable": False})
            between = json.loads((root / "runs" / rid / "scene.json").read_text())
            d = await c.call_tool("estimate_depth", {"run_id": rid, "horizon_row": -400})
            return rid, s, between, d

    rid, s, scene, d = anyio.run(go)
    assert not s.is_error, s.content[0].text
    assert s.structured_content["id"] == "saucer" and s.structured_content["movable"] is False
    assert any(c.type == "image" for c in s.content)
    assert [o["id"] for o in scene["objects"]] == ["cup", "saucer"]
    assert not d.is_error, d.content[0].text
    dep = d.structured_content
    assert set(dep["objects"]) == {"cup", "saucer"} and 0 < dep["min"] <= dep["median"] <= dep["max"]
    assert scene["camera"]["horizon_row"] != -400  # before estimate_depth
    after = json.loads((root / "runs" / rid / "scene.json").read_text())
    assert after["camera"]["horizon_row"] == -400 and after["camera"]["horizon_source"] == "given"


def _full_stack() -> None:
    for mod, fn in (("perception", "analyze"), ("planning", "plan_run"), ("physics", "simulate_run"), ("synthesis", "render_run")):
        _need(mod, fn)


@pytest.mark.parametrize("mode", MODES)
def test_animate_offline_end_to_end(app, root, mode):
    _full_stack()

    async def go():
        async with mcp.Client(app, mode=mode) as c:
            return await c.call_tool("animate", {"image": "coffee.png", "instruction": "push the cup to the left",
                                                 "objects": [CUP], "planner": "offline"})

    r = anyio.run(go)
    assert not r.is_error, r.content[0].text
    res = r.structured_content
    assert res["planner"] == "offline" and res["status"] in ("rendered", "checks_failed"), res
    assert res["task_type"] == "control" and res["targets"] == ["cup"]
    assert (root / "runs" / res["run_id"] / "video.mp4").stat().st_size > 1000
    assert any(c.type == "resource_link" for c in r.content)


@pytest.mark.parametrize("mode", MODES)
def test_animate_plans_with_the_clients_model_through_sampling(app, root, mode):
    """The client's model answers the sampling request with a plan; the server validates,
    simulates and renders it, and says the plan came from sampling."""
    _full_stack()
    from mcp_types import CreateMessageResult, TextContent

    asked: list[str] = []

    async def client_model(context, params):
        prompt = params.messages[-1].content.text
        asked.append((params.system_prompt or "") + prompt)
        plan = push_left("")
        # seen from above: no gravity, a gentle push that stays in the picture
        plan["simulation"] = {"steps": 40, "size": 256, "gravity": False}
        plan["control"]["actions"][0].update(kind="velocity", vector={"x": -0.1, "y": 0, "z": 0}, duration_s=1.0)
        return CreateMessageResult(role="assistant", model="test-model", content=TextContent(type="text", text=json.dumps(plan)))

    async def go():
        async with mcp.Client(app, mode=mode, sampling_callback=client_model) as c:
            return await c.call_tool("animate", {"image": "coffee.png", "instruction": "push the cup to the left", "objects": [CUP]})

    r = anyio.run(go)
    assert not r.is_error, r.content[0].text
    res = r.structured_content
    assert res["planner"] == "sampling", res
    assert asked and "cup" in asked[0] and "push the cup to the left" in asked[0]
    plan = json.loads((root / "runs" / res["run_id"] / "plan.json").read_text())
    assert plan["simulation"]["steps"] == 40  # the client's plan, not the offline planner's
    assert res["video_uri"].endswith("/video.mp4")


def test_animate_unsupported_instruction_is_a_clear_answer(app):
    _full_stack()

    async def go():
        async with mcp.Client(app, mode="auto") as c:
            return await c.call_tool("animate", {"image": "coffee.png", "instruction": "make it sing a song about Tuesday",
                                                 "objects": [CUP], "planner": "offline"})

    r = anyio.run(go)
    res = r.structured_content if not r.is_error else None
    if r.is_error:  # a planner may refuse with an error; it must still say why
        assert "sing" in r.content[0].text or "support" in r.content[0].text
    else:
        assert res["status"] in ("unsupported", "checks_failed", "rendered")
        if res["status"] == "unsupported":
            assert res["unsupported"]


def test_cancelling_a_long_call_stops_it_and_the_server_keeps_serving(app, root, analyzed):
    """A cancelled request returns at once; the stage thread stops at its next progress call,
    and its atomic writes leave no video behind."""
    _need("synthesis", "render_run")
    _need("physics", "simulate_run")
    rid = analyzed.structured_content["run_id"]
    run = root / "runs" / rid
    plan = push_left(rid)
    plan["simulation"] = {"steps": 590, "size": 384}

    async def go():
        async with mcp.Client(app, mode="legacy") as c:
            v = await c.call_tool("validate_plan", {"plan": plan, "run_id": rid})
            assert v.structured_content["valid"], v.structured_content
            s = await c.call_tool("simulate", {"run_id": rid})
            assert not s.is_error, s.content[0].text
            (run / "video.mp4").unlink(missing_ok=True)
            started = anyio.Event()

            async def on_progress(progress, total, message):
                if progress and progress > 0:
                    started.set()  # the server is rendering: now cancel (not while the request is in transit)

            t0 = anyio.current_time()
            with anyio.move_on_after(20.0) as scope:
                async with anyio.create_task_group() as tg:
                    async def call():
                        await c.call_tool("render", {"run_id": rid, "gif": False}, progress_callback=on_progress)

                    tg.start_soon(call)
                    await started.wait()
                    t0 = anyio.current_time()
                    scope.cancel()
            waited = anyio.current_time() - t0
            await anyio.sleep(4.0)  # an uncancelled render of these 591 frames takes ~4 s here
            after = await c.call_tool("get_plan_schema", {})
            return waited, after

    waited, after = anyio.run(go)
    assert waited < 2.0
    assert not after.is_error
    assert not (run / "video.mp4").exists()
    assert not list(run.glob(".video.*"))


@pytest.mark.parametrize("mode", MODES)
def test_a_bad_client_plan_falls_back_to_the_offline_planner(app, root, mode):
    """The client's model answers with prose: the loop feeds the problems back -- by sampling
    again mid-call where the protocol allows it (legacy), once per call otherwise -- and
    then the offline planner takes over; the client's attempts stay in a transcript."""
    _full_stack()
    from mcp_types import CreateMessageResult, TextContent

    calls: list[int] = []

    async def chatty_model(context, params):
        calls.append(len(params.messages))
        return CreateMessageResult(role="assistant", model="chatty", content=TextContent(type="text", text="Sure! The cup moves."))

    async def go():
        async with mcp.Client(app, mode=mode, sampling_callback=chatty_model) as c:
            return await c.call_tool("animate", {"image": "coffee.png", "instruction": "push the cup to the left",
                                                 "objects": [CUP], "max_attempts": 2, "render_video": False})

    r = anyio.run(go)
    assert not r.is_error, r.content[0].text
    res = r.structured_content
    assert res["planner"] == "offline" and res["note"], res
    assert res["status"] in ("planned", "checks_failed")
    assert len(calls) == (2 if mode == "legacy" else 1), calls
    if mode == "legacy":
        assert calls[1] > calls[0]  # the retry carries the failed reply and its problems
    assert (root / "runs" / res["run_id"] / "transcript_sampling.jsonl").is_file()
