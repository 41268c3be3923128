"""What a vision model names becomes perception's hints the same way for every caller.

Given a grounding whose boxes overhang the photo (models do that), when it is read for the
CLI/Python ``animate`` or for the MCP server, then every box is clipped to the photo, boxes
with nothing left are dropped, labels stay unique, surfaces become ``planner`` surfaces with
their kind in the label, and what the user named stays first.
"""

from __future__ import annotations

import json

from physlayer_agent.perception import AnalyzeOptions, ObjectHint
from physlayer_agent.perception.grounded import grounded_hints, with_grounding
from physlayer_agent.perception.surfaces import SurfaceHint
from physlayer_agent.schema.grounding import Grounding


def _grounding(objects=(), surfaces=()) -> Grounding:
    return Grounding.model_validate({"objects": list(objects), "surfaces": list(surfaces)})


def _box(x0, y0, x1, y1) -> dict:
    return {"x0": x0, "y0": y0, "x1": x1, "y1": y1}


def test_boxes_are_clipped_to_the_photo_and_empty_ones_dropped():
    g = _grounding(objects=[
        {"label": "cup", "box": _box(-30, 20, 250, 470)},          # overhangs left and bottom
        {"label": "saucer", "box": _box(650, 10, 700, 90)},        # wholly right of the photo
        {"label": "spoon", "box": _box(100, 399, 200, 450)},       # 1 px left inside: nothing to segment
        {"label": "cup", "box": _box(10, 10, 50, 50)},             # the same label again
        {"label": "coin", "point": {"x": 590.0, "y": 20.0}},
        {"label": "ball", "point": {"x": 610.0, "y": 20.0}},       # a point outside
    ])
    found = grounded_hints(g, 600, 400)
    assert [(h.label, h.box, h.point) for h in found.objects] == [
        ("cup", (0.0, 20.0, 250.0, 400.0), None), ("coin", None, (590.0, 20.0))]


def test_surfaces_are_planner_surfaces_clipped_with_their_kind_in_the_label():
    g = _grounding(surfaces=[
        {"label": "wooden desk", "kind": "table", "box": _box(-50, 300, 900, 420)},
        {"label": "top shelf", "kind": "shelf", "box": _box(345, 93, 700, 97)},
        {"label": "wall", "kind": "wall", "box": _box(0, -90, 600, -10)},   # above the photo: dropped
    ])
    found = grounded_hints(g, 600, 400)
    assert [(s.label, s.box, s.source) for s in found.surfaces] == [
        ("table (wooden desk)", (0.0, 300.0, 600.0, 400.0), "planner"),
        ("top shelf", (345.0, 93.0, 600.0, 97.0), "planner")]


def test_what_the_user_named_stays_first():
    user = AnalyzeOptions(view="top", objects=[ObjectHint("cup", box=(175, 35, 445, 300))],
                          surfaces=[SurfaceHint("table", box=(0, 350, 600, 360))])
    g = _grounding(objects=[{"label": "cup", "box": _box(0, 0, 50, 50)},
                            {"label": "spoon", "box": _box(60, 250, 300, 335)}],
                   surfaces=[{"label": "floor", "kind": "floor", "box": _box(0, 380, 600, 400)}])
    opts = with_grounding(user, g, 600, 400)
    assert [(h.label, h.box) for h in opts.objects] == [("cup", (175, 35, 445, 300)),
                                                        ("spoon", (60.0, 250.0, 300.0, 335.0))]
    assert [(s.label, s.source) for s in opts.surfaces] == [("table", "user"), ("floor", "planner")]
    assert opts.view == "top" and user.objects[1:] == []  # the caller's options are not changed


def test_animate_segments_the_clipped_box_and_keeps_the_models_table(coffee, tmp_path):
    """The CLI path (pipeline.animate) with a model that names a cup, a box beside the photo
    and a table top that overhangs both sides and the bottom (seen from the side): the cup is
    segmented, the box beside the photo is not, and the table reaches scene.json as a planner
    surface inside the photo -- as the MCP server reads the same reply."""
    from physlayer_agent.perception import analyze
    from physlayer_agent.pipeline import animate
    from physlayer_agent.planning import Settings, plan_scene
    from physlayer_agent.testing.fake_llm import FakeLLMServer

    ref = analyze(coffee, tmp_path / "ref", AnalyzeOptions(objects=[ObjectHint("white coffee cup",
                                                                                             box=(175, 35, 445, 300))]))
    out, _, _ = plan_scene(ref, "push the white coffee cup to the left")
    grounding = {"objects": [{"label": "white coffee cup", "box": _box(175, 35, 445, 300), "point": None,
                              "material": "ceramic"},
                             {"label": "ghost", "box": _box(700, 10, 800, 90), "point": None, "material": None}],
                 "surfaces": [{"label": "wooden table", "kind": "table", "box": _box(-40, 300, 900, 420)}]}
    reply = json.dumps({"task_type": "control", "targets": ["white_coffee_cup"], "objects": [], "insert": None,
                        "remove": None, "control": {"actions": []}, "expectations": [], "simulation": None,
                        "rationale": "grounding first", "instruction": "", "version": None, "grounding": grounding})
    with FakeLLMServer("openai", [reply, out.plan.model_dump_json()]) as srv:
        summary = animate(coffee, "push the cup to the left", tmp_path / "run", provider="openai",
                          analyze_options=AnalyzeOptions(), make_video=False,
                          planner_kwargs={"settings": Settings(base_url=srv.base_url)})
    assert summary.grounded == ["white coffee cup", "ghost"]  # what the model said; the ghost is off the photo
    scene = json.loads((tmp_path / "run" / "scene.json").read_text())
    assert [o["id"] for o in scene["objects"]] == ["white_coffee_cup"]
    named = [s for s in scene["surfaces"] if s["source"] == "planner"]
    assert len(named) == 1 and named[0]["kind"] == "table", scene["surfaces"]
    xs = [named[0]["segment"]["a"]["x"], named[0]["segment"]["b"]["x"]]
    assert min(xs) >= 0 and max(xs) <= 600
