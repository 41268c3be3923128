"""Grounding by the client's model through MCP sampling, with the official client in both modes.

Given the coffee photo and no objects, when the client offers sampling, then
``analyze_scene`` sends the photo as an ``ImageContent`` part with a grounding request, and
the box the client's model names for the cup is segmented like a user box (a mask inside
that box, over most of the cup). ``animate`` sends the photo with its first planning
prompt; a reply that grounds the cup re-segments the run before planning, and the plan then
acts on the grounded cup. A client without sampling, or ``ground="off"``, gets the
automatic proposals as before.
"""

from __future__ import annotations

import base64
import json

import anyio
import numpy as np
import pytest

mcp = pytest.importorskip("mcp")

from mcp_types import CreateMessageResult, ImageContent, TextContent  # noqa: E402

MODES = ["auto", "legacy"]
CUP_BOX = {"x0": 180, "y0": 10, "x1": 420, "y1": 220}
GROUNDING = {"objects": [{"label": "cup", "box": CUP_BOX, "material": "ceramic"}],
             "surfaces": [{"label": "table top", "kind": "table", "box": {"x0": 0, "y0": 150, "x1": 600, "y1": 400}}]}


def _parts(params) -> tuple[list[ImageContent], str]:
    content = params.messages[-1].content
    items = content if isinstance(content, list) else [content]
    images = [c for c in items if isinstance(c, ImageContent)]
    return images, "\n".join(c.text for c in items if isinstance(c, TextContent))


def _decoded(image: ImageContent) -> np.ndarray:
    import cv2

    return cv2.imdecode(np.frombuffer(base64.b64decode(image.data), np.uint8), cv2.IMREAD_COLOR)


def _reply(data: dict) -> CreateMessageResult:
    text = TextContent(type="text", text=json.dumps(data))
    return CreateMessageResult(role="assistant", model="test-vlm", content=text)


@pytest.mark.parametrize("mode", MODES)
def test_analyze_scene_grounds_the_objects_with_the_clients_model(app, root, mode):
    seen: list[tuple[list[ImageContent], str]] = []

    async def vlm(context, params):
        seen.append(_parts(params))
        return _reply(GROUNDING)

    async def go():
        async with mcp.Client(app, mode=mode, sampling_callback=vlm) as c:
            return await c.call_tool("analyze_scene", {"image": "coffee.png"})

    r = anyio.run(go)
    assert not r.is_error, r.content[0].text
    sc = r.structured_content
    assert len(seen) == 1
    images, text = seen[0]
    assert len(images) == 1 and images[0].mime_type == "image/jpeg"
    assert _decoded(images[0]).shape == (400, 600, 3)  # the whole photo, at its size (under 1568 px)
    assert "600 x 400" in text and "box" in text
    assert sc["grounded"] == ["cup"]
    cup = next(o for o in sc["objects"] if o["label"] == "cup")
    assert cup["source"] != "proposed"
    from physlayer_agent.imageio import read_image

    mask = read_image(root / "runs" / sc["run_id"] / json.loads(
        (root / "runs" / sc["run_id"] / "scene.json").read_text())["objects"][0]["mask"], "gray") > 127
    ys, xs = np.nonzero(mask)
    assert xs.min() >= CUP_BOX["x0"] - 2 and xs.max() <= CUP_BOX["x1"] + 2 and ys.max() <= CUP_BOX["y1"] + 2
    assert mask.sum() > 0.3 * (CUP_BOX["x1"] - CUP_BOX["x0"]) * (CUP_BOX["y1"] - CUP_BOX["y0"])
    surfaces = json.loads((root / "runs" / sc["run_id"] / "scene.json").read_text())["surfaces"]
    named = [s for s in surfaces if s["source"] == "planner"]  # the model's table top, a planner surface
    assert len(named) == 1 and "table" in named[0]["label"], surfaces


def test_no_grounding_without_sampling_or_when_off(app):
    calls: list[int] = []

    async def vlm(context, params):
        calls.append(1)
        return _reply(GROUNDING)

    async def go():
        async with mcp.Client(app, mode="auto") as c:
            plain = await c.call_tool("analyze_scene", {"image": "coffee.png"})
        async with mcp.Client(app, mode="auto", sampling_callback=vlm) as c:
            off = await c.call_tool("analyze_scene", {"image": "coffee.png", "ground": "off"})
            given = await c.call_tool("analyze_scene", {"image": "coffee.png",
                                                        "objects": [{"label": "mug", "box": CUP_BOX}]})
        return plain, off, given

    plain, off, given = anyio.run(go)
    for r in (plain, off, given):
        assert not r.is_error, r.content[0].text
        assert r.structured_content["grounded"] == []
    assert calls == []  # objects given, or grounding off: the client's model is not asked
    assert [o["label"] for o in given.structured_content["objects"]] == ["mug"]


def _push_cup_left() -> dict:
    return {"instruction": "push the cup to the left", "task_type": "control", "targets": ["cup"],
            "objects": [{"object_id": "cup", "mass_kg": 0.3, "friction": 0.4, "elasticity": 0.2}],
            "control": {"actions": [{"object_id": "cup", "kind": "impulse", "vector": {"x": -0.6, "y": 0, "z": 0}}]},
            "expectations": [{"kind": "moves", "object_id": "cup", "direction": {"x": -1, "y": 0, "z": 0},
                              "min_distance_px": 10}],
            "simulation": {"steps": 30, "size": 256}}


@pytest.mark.parametrize("mode", MODES)
def test_animate_grounds_with_the_photo_then_plans_on_the_grounded_cup(app, root, mode):
    seen: list[tuple[list[ImageContent], str]] = []

    async def vlm(context, params):
        seen.append(_parts(params))
        if len(seen) == 1:  # the first planning prompt: the photo, and a request to ground
            return _reply({**_push_cup_left(), "targets": ["cup"], "grounding": GROUNDING})
        return _reply(_push_cup_left())

    async def go():
        async with mcp.Client(app, mode=mode, sampling_callback=vlm) as c:
            return await c.call_tool("animate", {"image": "coffee.png", "instruction": "push the cup to the left",
                                                 "render_video": False})

    r = anyio.run(go)
    assert not r.is_error, r.content[0].text
    res = r.structured_content
    images, text = seen[0]
    assert len(images) == 1 and _decoded(images[0]).shape == (400, 600, 3)
    assert "grounding" in text
    assert res["grounded"] == ["cup"] and res["targets"] == ["cup"], res
    scene = json.loads((root / "runs" / res["run_id"] / "scene.json").read_text())
    assert [o["label"] for o in scene["objects"]] == ["cup"]
    if mode == "legacy":  # the plan is asked for again, mid-call, on the grounded scene
        assert len(seen) >= 2 and '"cup"' in seen[1][1]
    else:  # one sample per call on 2026-07-28: the offline planner plans on the grounded scene
        assert len(seen) == 1 and res["planner"] == "offline" and "sampling stopped" in res["note"]
