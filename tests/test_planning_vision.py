"""Vision: the photo goes to each provider in its SDK's own form, and grounding comes back.

Given the official SDKs (openai, anthropic, google-genai) talking to loopback servers in their
API shape, when a scene is planned with its photo, then the request carries the image exactly
as that API expects it (OpenAI: an ``image_url`` content part with a base64 data URL;
Anthropic: a base64 ``image`` block before the text; Gemini: ``inlineData`` bytes), resized
to the provider's limits, and the transcript says what size was sent. When the user named no
objects, the provider is asked for the grounded plan schema, and a grounding reply flows into
segmentation and planning: the video shows the grounded object moving.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from physlayer_agent.planning import Settings, plan_scene
from physlayer_agent.planning.vision import IMAGE_LIMITS, ImageLimits, encode_image
from physlayer_agent.schema.scene import ObjectSource
from physlayer_agent.schema.wire import wire_schema
from physlayer_agent.testing.fake_llm import FakeLLMServer

SHAPES = ["openai", "anthropic", "gemini"]


def sent_images(shape: str, body: dict) -> list[tuple[str, bytes]]:
    """(mime, bytes) of every image in the request, read the way each API defines it."""
    out = []
    if shape == "openai":
        for m in body["messages"]:
            if isinstance(m["content"], list):
                for part in m["content"]:
                    if part["type"] == "image_url":
                        url = part["image_url"]["url"]
                        head, data = url.split(",", 1)
                        assert head.startswith("data:") and head.endswith(";base64")
                        out.append((head[5:-7], base64.b64decode(data)))
    elif shape == "anthropic":
        for m in body["messages"]:
            if isinstance(m["content"], list):
                kinds = [b["type"] for b in m["content"]]
                assert kinds[-1] == "text" and set(kinds[:-1]) == {"image"}  # images first, then the text
                for b in m["content"][:-1]:
                    assert b["source"]["type"] == "base64"
                    out.append((b["source"]["media_type"], base64.b64decode(b["source"]["data"])))
    else:
        for c in body["contents"]:
            for part in c["parts"]:
                if "inlineData" in part:  # the SDK writes proto-JSON: mime_type, URL-safe base64
                    d = part["inlineData"]
                    out.append((d.get("mimeType") or d["mime_type"], base64.urlsafe_b64decode(d["data"])))
    return out


def _decode(data: bytes) -> np.ndarray:
    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    assert img is not None
    return img


def coffee_scene(coffee, tmp_path, proposed: bool):
    """coffee with a given cup box, or with nothing given (automatic proposals only)."""
    from physlayer_agent.perception import AnalyzeOptions, ObjectHint, analyze

    hints = [] if proposed else [ObjectHint("cup", box=(175, 35, 445, 300))]
    scene = analyze(coffee, tmp_path / "run", AnalyzeOptions(view="top", objects=hints, sheet=False))
    assert all(o.source == ObjectSource.proposed for o in scene.objects) == proposed
    return scene


def offline_plan_json(scene, text: str) -> str:
    out, _, _ = plan_scene(scene, text)
    assert out.plan is not None, out.unsupported
    return out.plan.model_dump_json()


@pytest.mark.parametrize("shape", SHAPES)
def test_each_sdk_sends_the_photo_in_its_own_form(shape, coffee, tmp_path):
    scene = coffee_scene(coffee, tmp_path, proposed=False)
    reply = offline_plan_json(scene, "push the cup to the left")
    events: list[dict] = []
    with FakeLLMServer(shape, [reply]) as srv:
        out, _, _ = plan_scene(scene, "push the cup to the left", provider=shape,
                               settings=Settings(base_url=srv.base_url), photo=coffee, record=events.append)
        body = srv.requests[0].body
    assert out.status == "ok"
    images = sent_images(shape, body)
    assert len(images) == 1
    mime, data = images[0]
    assert mime == "image/jpeg"
    sent = _decode(data)
    assert sent.shape[:2] == (400, 600)  # coffee fits every provider's limits: sent as it is
    # it is the photo, not some other picture: compare with the original (JPEG-close)
    assert np.abs(sent[..., ::-1].astype(float) - coffee.astype(float)).mean() < 6
    (img_event,) = [e for e in events if e.get("event") == "image"]
    assert img_event["width"] == 600 and img_event["height"] == 400 and img_event["bytes"] == len(data)
    # the prompt tells the model which coordinate frame its boxes are in
    text = json.dumps(body)
    assert "600x400" in text
    # a scene with given objects is planned with the plain plan schema (nothing to ground)
    if shape == "openai":
        assert body["response_format"]["json_schema"]["schema"] == wire_schema("plan", shape).schema


@pytest.mark.parametrize("shape", SHAPES)
def test_large_photos_are_resized_to_the_providers_limits(shape):
    big = np.random.default_rng(0).integers(0, 255, (3000, 4500, 3), np.uint8)
    part = encode_image(big, IMAGE_LIMITS[shape])
    assert max(part.width, part.height) <= IMAGE_LIMITS[shape].max_side
    assert len(part.data) <= IMAGE_LIMITS[shape].max_bytes
    assert part.source_size == (4500, 3000)
    assert part.width / part.height == pytest.approx(1.5, rel=0.01)


def test_a_tight_byte_limit_lowers_quality_then_size():
    noisy = np.random.default_rng(1).integers(0, 255, (800, 800, 3), np.uint8)
    part = encode_image(noisy, ImageLimits(max_side=800, max_bytes=60_000))
    assert len(part.data) <= 60_000 and part.width < 800


def test_vision_off_sends_text_only(coffee, tmp_path):
    scene = coffee_scene(coffee, tmp_path, proposed=False)
    reply = offline_plan_json(scene, "push the cup to the left")
    with FakeLLMServer("openai", [reply]) as srv:
        plan_scene(scene, "push the cup to the left", provider="openai",
                   settings=Settings(base_url=srv.base_url, vision=False), photo=coffee)
        body = srv.requests[0].body
    assert sent_images("openai", body) == []
    assert all(isinstance(m["content"], str) for m in body["messages"])


def grounding_reply(scene_width: int, box, label="white coffee cup") -> str:
    """A reply in the grounded-plan schema: a placeholder plan and the grounding."""
    return json.dumps({
        "task_type": "control", "targets": ["white_coffee_cup"], "objects": [], "insert": None, "remove": None,
        "control": {"actions": []}, "expectations": [], "simulation": None, "rationale": "grounding first",
        "instruction": "", "version": None,
        "grounding": {"objects": [{"label": label, "box": {"x0": box[0], "y0": box[1], "x1": box[2], "y1": box[3]},
                                   "point": None, "material": "ceramic"}],
                      "surfaces": [{"label": "wooden table", "kind": "table",
                                    "box": {"x0": 0, "y0": 0, "x1": scene_width, "y1": 400}}]},
    })


@pytest.mark.parametrize("shape", SHAPES)
def test_with_no_objects_given_the_reply_grounds_them(shape, coffee, tmp_path):
    scene = coffee_scene(coffee, tmp_path, proposed=True)
    with FakeLLMServer(shape, [grounding_reply(600, (175, 35, 445, 300))]) as srv:
        out, _, _ = plan_scene(scene, "push the cup to the left", provider=shape,
                               settings=Settings(base_url=srv.base_url), photo=coffee)
        body = srv.requests[0].body
    assert out.status == "grounded"
    assert [o.label for o in out.grounding.objects] == ["white coffee cup"]
    assert out.grounding.surfaces[0].kind == "table"
    schema = {"openai": lambda b: b["response_format"]["json_schema"]["schema"],
              "anthropic": lambda b: b["output_config"]["format"]["schema"],
              "gemini": lambda b: b["generationConfig"]["responseJsonSchema"]}[shape](body)
    assert schema == wire_schema("grounded_plan", shape).schema
    assert "No objects were named by the user" in json.dumps(body)


def test_a_malformed_grounding_is_fed_back(coffee, tmp_path):
    scene = coffee_scene(coffee, tmp_path, proposed=True)
    bad = json.loads(grounding_reply(600, (175, 35, 445, 300)))
    bad["grounding"]["objects"][0]["box"] = None  # neither a box nor a point
    good = grounding_reply(600, (175, 35, 445, 300))
    with FakeLLMServer("openai", [json.dumps(bad), good]) as srv:
        out, _, _ = plan_scene(scene, "push the cup to the left", provider="openai",
                               settings=Settings(base_url=srv.base_url), photo=coffee)
        second = srv.requests[1].body
    assert out.status == "grounded" and len(out.attempts) == 2
    assert "/grounding/objects/0" in json.dumps(second) and "exactly one of box or point" in json.dumps(second)


def test_grounding_flows_into_segmentation_and_planning(coffee, tmp_path):
    """animate with no --object: reply 1 grounds the cup, perception segments it from that box,
    reply 2 (asked on the new scene) pushes it, and the video shows it moving left."""
    from physlayer_agent.perception import AnalyzeOptions, ObjectHint, analyze
    from physlayer_agent.pipeline import animate
    from physlayer_agent.schema.trajectory import Trajectory

    ref = analyze(coffee, tmp_path / "ref", AnalyzeOptions(view="top", objects=[ObjectHint("white coffee cup",
                                                                                             box=(175, 35, 445, 300))]))
    plan2 = offline_plan_json(ref, "push the white coffee cup to the left")
    with FakeLLMServer("openai", [grounding_reply(600, (175, 35, 445, 300)), plan2]) as srv:
        summary = animate(coffee, "push the cup to the left", tmp_path / "run", provider="openai",
                          analyze_options=AnalyzeOptions(view="top"),
                          planner_kwargs={"settings": Settings(base_url=srv.base_url)})
        n_requests = len(srv.requests)
    run = tmp_path / "run"
    assert n_requests == 2
    assert summary.grounded == ["white coffee cup"]
    assert summary.targets == ["white_coffee_cup"] and summary.checks_passed
    scene = json.loads((run / "scene.json").read_text())
    (cup,) = [o for o in scene["objects"] if o["id"] == "white_coffee_cup"]
    assert cup["source"] == "segmented"
    traj = Trajectory.model_validate_json((run / "trajectory.json").read_text())
    xs = [s.x for s in traj.path("white_coffee_cup")]
    assert xs[-1] < xs[0] - 30  # moved left, visibly
    assert (run / "transcript-grounding.jsonl").is_file() and (run / "video.mp4").stat().st_size > 0
    events = [json.loads(line) for line in (run / "transcript-grounding.jsonl").read_text().splitlines()]
    assert any(e.get("event") == "grounding" for e in events) and any(e.get("event") == "image" for e in events)


CASSETTES = Path(__file__).parent / "cassettes"
NOTE = ("Recorded from the loopback fake server (physlayer_agent.testing.fake_llm) through the real SDK, with "
        "skimage's coffee photo attached: scripted replies, not a real model. Re-record with PHYSLAYER_RECORD=1 "
        "pytest tests/test_planning_vision.py; tools/record_grounding.py records the same calls from a real model.")


def empty_scene():
    """coffee's size and camera, no objects: the prompt does not depend on perception."""
    from physlayer_agent.schema.scene import Scene

    return Scene.model_validate({"image": {"path": "image.png", "width": 600, "height": 400}, "view": "top",
                                 "camera": {"focal_px": 520.0, "horizon_row": -2000.0}})


@pytest.mark.parametrize("shape", SHAPES)
def test_grounding_cassette_replays(shape, coffee):
    import os

    from physlayer_agent.planning.providers import get_provider
    from physlayer_agent.planning.providers.replay import ReplayProvider

    path = CASSETTES / f"ground_{shape}_coffee.json"
    if os.environ.get("PHYSLAYER_RECORD") == "1" or not path.exists():
        with FakeLLMServer(shape, [grounding_reply(600, (175, 35, 445, 300))]) as srv:
            rec = ReplayProvider(path, stands_for=shape, live=get_provider(shape), record=True, note=NOTE)
            plan_scene(empty_scene(), "push the cup to the left", provider=rec, model="fake-model",
                       settings=Settings(base_url=srv.base_url), photo=coffee)
    data = json.loads(path.read_text())
    (entry,) = data["entries"].values()
    assert data["provider"] == shape and "fake server" in data["note"] and "grounding" in entry["text"]
    rp = ReplayProvider(path, stands_for=shape, record=False)
    out, _, _ = plan_scene(empty_scene(), "push the cup to the left", provider=rp, model="fake-model", photo=coffee)
    assert out.status == "grounded" and out.grounding.objects[0].label == "white coffee cup"
    assert rp.unused() == []
