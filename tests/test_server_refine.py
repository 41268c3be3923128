"""The MCP ``refine`` tool through the official client, in both protocol modes.

Given the coffee photo animated through MCP ("push the cup to the left"), when the client
calls ``refine(run_id, "slower")``, then the run keeps turn 1 and makes turn 2 in
``turns/002``, the cup still moves left but less far, and the result says which turn it is
and how the follow-up was read. ``undo`` goes back to turn 2 exactly; a run without a plan,
an unknown run or a follow-up that cannot apply is an ``isError`` naming the problem.
"""

from __future__ import annotations

import json

import anyio
import pytest

mcp = pytest.importorskip("mcp")


CUP = {"label": "cup", "box": {"x0": 180, "y0": 10, "x1": 420, "y1": 220}}


def _x_travel(folder) -> float:
    from physlayer_agent.schema.trajectory import Trajectory

    path = Trajectory.model_validate_json((folder / "trajectory.json").read_text()).path("cup")
    return path[-1].x - path[0].x


@pytest.mark.parametrize("mode", ["auto", "legacy"])
def test_refine_slower_keeps_the_turns_and_moves_the_cup_less(app, root, mode):
    video = mode == "legacy"  # one mode renders every turn; the other plans and simulates only

    async def go():
        async with mcp.Client(app, mode=mode) as c:
            first = await c.call_tool("animate", {"image": "coffee.png", "instruction": "push the cup to the left",
                                                  "objects": [CUP], "planner": "offline", "render_video": video})
            assert not first.is_error, first.content[0].text
            run_id = first.structured_content["run_id"]
            before = _x_travel(root / "runs" / run_id)
            second = await c.call_tool("refine", {"run_id": run_id, "instruction": "slower", "render_video": video})
            return first.structured_content, before, second

    first, before, r = anyio.run(go)
    assert not r.is_error, r.content[0].text
    res = r.structured_content
    run = root / "runs" / res["run_id"]
    assert res["run_id"] == first["run_id"] and res["turn"] == 2 and res["read_as"].startswith("slower: speed x")
    assert res["turn_folder"] == "turns/002" and (run / "turns" / "002" / "plan.json").is_file()
    assert (run / "turns" / "001" / "plan.json").is_file()
    assert [t["instruction"] for t in res["turns"]] == ["push the cup to the left", "slower"]
    assert res["task_type"] == "control" and res["targets"] == ["cup"] and res["planner"] == "offline"
    after = _x_travel(run)
    assert before < after < 0, (before, after)  # still to the left, less far
    assert _x_travel(run / "turns" / "001") == pytest.approx(before)  # turn 1 kept as it was
    assert res["status"] == ("rendered" if video else "planned") or res["status"] == "checks_failed"
    if video:
        links = [c for c in r.content if c.type == "resource_link"]
        assert res["video_uri"] and links and links[0].uri == res["video_uri"]
        assert (run / "turns" / "002" / "video.mp4").stat().st_size > 1000
    assert json.loads((run / "conversation.json").read_text())["turns"][-1]["read_as"] == res["read_as"]


def test_refine_undo_and_errors(app, root):
    async def go():
        async with mcp.Client(app, mode="auto") as c:
            first = await c.call_tool("animate", {"image": "coffee.png", "instruction": "push the cup to the left",
                                                  "objects": [CUP], "planner": "offline", "render_video": False})
            run_id = first.structured_content["run_id"]
            out = {"slower": await c.call_tool("refine", {"run_id": run_id, "instruction": "slower",
                                                          "render_video": False})}
            out["reverse"] = await c.call_tool("refine", {"run_id": run_id, "instruction": "the other way",
                                                          "render_video": False})
            out["undo"] = await c.call_tool("refine", {"run_id": run_id, "instruction": "undo"})
            bare = await c.call_tool("analyze_scene", {"image": "coffee.png", "objects": [CUP]})
            out["no_plan"] = await c.call_tool("refine", {"run_id": bare.structured_content["run_id"],
                                                          "instruction": "slower"})
            out["unknown"] = await c.call_tool("refine", {"run_id": "nope", "instruction": "slower"})
            out["blank"] = await c.call_tool("refine", {"run_id": run_id, "instruction": "   "})
            return run_id, out

    run_id, out = anyio.run(go)
    run = root / "runs" / run_id
    assert not out["reverse"].is_error and out["reverse"].structured_content["turn"] == 3
    undo = out["undo"].structured_content
    assert not out["undo"].is_error and undo["turn"] == 4 and "turn 2" in undo["read_as"]
    assert _x_travel(run) == pytest.approx(_x_travel(run / "turns" / "002"))  # back to "slower", exactly
    assert out["no_plan"].is_error and "no plan yet" in out["no_plan"].content[0].text
    assert out["unknown"].is_error and "nope" in out["unknown"].content[0].text
    assert out["blank"].is_error and "blank" in out["blank"].content[0].text
