"""The MCP server in-process, through the SDK's own Client, in both protocol modes.

Given a server confined to a temporary root, when a client lists and calls tools, then the
schemas, structured results, resources and prompt are what a client relies on -- and every
bad input comes back as an ``isError`` result while the server keeps answering.
"""

from __future__ import annotations

import base64
import json
import os

import anyio
import pytest
from builders import good_plan, scene_with

mcp = pytest.importorskip("mcp")

from physlayer_agent.rundir import RunDir  # noqa: E402
from physlayer_agent.server import Limits, ServerConfig, build_server  # noqa: E402

MODES = ["auto", "legacy"]
TOOLS = {"analyze_scene", "segment_object", "estimate_depth", "build_layers", "get_plan_schema", "validate_plan",
         "simulate", "render", "animate"}


@pytest.fixture
def root(tmp_path):
    r = tmp_path / "root"
    r.mkdir()
    return r


@pytest.fixture
def app(root, tmp_path):
    return build_server(ServerConfig(roots=[root], runs_dir=tmp_path / "runs", limits=Limits(max_image_bytes=200_000, max_file_bytes=200_000, max_image_pixels=1_000_000)))


def scene_run(app, *ids: str) -> RunDir:
    """A run holding a scene (what analyze_scene leaves), made directly from the contract."""
    run = app.physlayer_state.runs.new("test")
    run.write_json("scene.json", scene_with(*ids))
    return run


def call(app, mode, name, args, **client_kw):
    async def go():
        async with mcp.Client(app, mode=mode, **client_kw) as c:
            return await c.call_tool(name, args)

    return anyio.run(go)


def text_of(result) -> str:
    return "\n".join(getattr(c, "text", "") or "" for c in result.content)


@pytest.mark.parametrize("mode", MODES)
def test_lists_every_tool_with_input_and_output_schemas(app, mode):
    async def go():
        async with mcp.Client(app, mode=mode) as c:
            return (await c.list_tools()).tools

    tools = {t.name: t for t in anyio.run(go)}
    assert set(tools) >= TOOLS
    for t in tools.values():
        assert t.input_schema["type"] == "object"
        assert t.output_schema and t.output_schema["type"] == "object", t.name
        assert t.description and len(t.description) > 40
    # run ids, not arrays; bounds become schema
    assert tools["simulate"].input_schema["required"] == ["run_id"]
    assert tools["animate"].input_schema["properties"]["max_attempts"]["maximum"] == 5
    assert "sampled" not in tools["animate"].input_schema["properties"]  # filled by a resolver, not the model
    assert "run_id" in tools["analyze_scene"].output_schema["properties"]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("form", ["canonical", "openai", "gemini"])
def test_get_plan_schema_returns_the_contract(app, mode, form):
    from physlayer_agent.schema.registry import json_schema
    from physlayer_agent.schema.wire import wire_schema

    r = call(app, mode, "get_plan_schema", {"form": form})
    assert not r.is_error, text_of(r)
    got = r.structured_content
    want = json_schema("plan") if form == "canonical" else wire_schema("plan", form).schema
    assert got["schema"] == want
    assert got["uri"] == "physlayer://schemas/plan.json"
    if form != "canonical":
        assert any(s["keyword"] == "maximum" for s in got["stripped"])


@pytest.mark.parametrize("mode", MODES)
def test_validate_plan_saves_a_valid_plan_into_the_run(app, mode):
    run = scene_run(app, "cup", "book")
    plan = good_plan().model_dump(mode="json")
    r = call(app, mode, "validate_plan", {"plan": plan, "run_id": run.id})
    assert not r.is_error, text_of(r)
    assert r.structured_content["valid"] is True
    assert r.structured_content["saved"] == f"physlayer://runs/{run.id}/plan.json"
    assert json.loads(run.file("plan.json").read_text())["targets"] == ["cup"]


@pytest.mark.parametrize("mode", MODES)
def test_validate_plan_names_field_value_and_range(app, mode):
    run = scene_run(app, "cup")
    plan = good_plan().model_dump(mode="json")
    plan["objects"][0]["mass_kg"] = 50
    plan["targets"] = ["teapot"]
    r = call(app, mode, "validate_plan", {"plan": plan, "run_id": run.id})
    assert not r.is_error  # an invalid plan is a normal answer, not a tool failure
    res = r.structured_content
    assert res["valid"] is False
    locs = {p["loc"]: p for p in res["problems"]}
    assert locs["/objects/0/mass_kg"]["observed"] == 50
    assert "10" in locs["/objects/0/mass_kg"]["allowed"]
    assert not run.exists("plan.json")


def test_validate_plan_against_a_scene_catches_unknown_ids(app):
    run = scene_run(app, "book")
    r = call(app, "auto", "validate_plan", {"plan": good_plan().model_dump(mode="json"), "run_id": run.id})
    res = r.structured_content
    assert res["valid"] is False
    assert any("cup" in json.dumps(p) for p in res["problems"])


def test_server_limits_apply_to_plans(app):
    run = scene_run(app, "cup")
    plan = good_plan().model_dump(mode="json")
    plan["simulation"] = {"steps": 20000}
    res = call(app, "auto", "validate_plan", {"plan": plan, "run_id": run.id}).structured_content
    assert res["valid"] is False
    assert "limit of 3000" in res["problems"][0]["msg"]


BAD_CALLS = [
    ("analyze_scene", {"image": "../outside.png"}, "'..'"),
    ("analyze_scene", {"image": "/etc/hostname"}, "not a readable file under the allowed roots"),
    ("analyze_scene", {"image": "missing.png"}, "not a readable file under the allowed roots"),
    ("analyze_scene", {}, "exactly one of image"),
    ("analyze_scene", {"image_base64": "***not base64***"}, "not valid base64"),
    ("analyze_scene", {"image_base64": base64.b64encode(b"hello, not an image").decode()}, "not a readable image"),
    ("analyze_scene", {"image": "x.png", "objects": [{"label": "cup", "box": {"x0": 5, "y0": 5, "x1": 1, "y1": 1}}]}, "x1 > x0"),
    ("analyze_scene", {"image": 12}, "valid string"),
    ("simulate", {"run_id": "../../etc"}, "not a run id"),
    ("simulate", {"run_id": "nosuchrun"}, "no such run"),
    ("render", {"run_id": "nosuchrun"}, "no such run"),
    ("animate", {"instruction": "", "image": "x.png"}, "at least 1 character"),
    ("animate", {"instruction": "push", "image": "x.png", "max_attempts": 99}, "less than or equal to 5"),
    ("validate_plan", {"plan": "not an object"}, "valid dictionary"),
    ("get_plan_schema", {"form": "cobol"}, "canonical"),
    ("build_layers", {"run_id": "r1", "count": 99}, "less than or equal to 8"),
]


@pytest.mark.parametrize("mode", MODES)
def test_bad_inputs_are_clean_tool_errors_and_the_server_survives(app, root, mode):
    async def go():
        out = []
        async with mcp.Client(app, mode=mode) as c:
            for name, args, _ in BAD_CALLS:
                out.append(await c.call_tool(name, args))
            # still answering after every failure
            ok = await c.call_tool("get_plan_schema", {})
        return out, ok

    results, ok = anyio.run(go)
    for (name, args, needle), r in zip(BAD_CALLS, results):
        assert r.is_error, (name, args)
        assert needle in text_of(r), (name, args, text_of(r))
        assert "internal error" not in text_of(r)
    assert not ok.is_error


def test_symlink_escape_is_refused(app, root, tmp_path):
    outside = tmp_path / "secret.png"
    outside.write_bytes(b"\x89PNG\r\n\x1a\n")
    os.symlink(outside, root / "link.png")
    r = call(app, "auto", "analyze_scene", {"image": "link.png"})
    assert r.is_error and "symlink" in text_of(r)


def test_oversized_images_are_refused_before_decoding(app, root):
    import cv2
    import numpy as np

    big = np.random.default_rng(0).integers(0, 255, (400, 400, 3), np.uint8)  # noise: ~480 kB as PNG
    ok, buf = cv2.imencode(".png", big)
    (root / "big.png").write_bytes(buf.tobytes())
    r = call(app, "auto", "analyze_scene", {"image": "big.png"})
    assert r.is_error and "over the limit of 200000 bytes" in text_of(r)
    r = call(app, "auto", "analyze_scene", {"image_base64": base64.b64encode(buf.tobytes()).decode()})
    assert r.is_error and "limit" in text_of(r)
    # many pixels, few bytes (a flat image compresses to almost nothing)
    ok, flat = cv2.imencode(".png", np.zeros((1200, 1200), np.uint8))
    (root / "flat.png").write_bytes(flat.tobytes())
    r = call(app, "auto", "analyze_scene", {"image": "flat.png"})
    assert r.is_error and "1200x1200 px is over the limit" in text_of(r)


@pytest.mark.parametrize("mode", MODES)
def test_resources_serve_run_artifacts_and_schemas(app, mode):
    import cv2
    import numpy as np

    run = scene_run(app, "cup")
    mask = np.zeros((384, 512), np.uint8)
    mask[200:280, 100:160] = 255
    run.write_image("masks/cup.png", mask)
    run.write_npy("depth.npy", np.linspace(1, 5, 384 * 512, dtype=np.float32).reshape(384, 512))

    async def go():
        async with mcp.Client(app, mode=mode) as c:
            templates = (await c.list_resource_templates()).resource_templates
            listed = (await c.list_resources()).resources
            scene = await c.read_resource(f"physlayer://runs/{run.id}/scene.json")
            m = await c.read_resource(f"physlayer://runs/{run.id}/masks/cup.png")
            d = await c.read_resource(f"physlayer://runs/{run.id}/depth_preview.png")
            s = await c.read_resource("physlayer://schemas/plan.json")
            runs = await c.read_resource("physlayer://runs")
            errors = []
            for uri in (f"physlayer://runs/{run.id}/masks/..%2F..%2Fsecret.png", f"physlayer://runs/{run.id}/nothing.json",
                        "physlayer://runs/nosuch/scene.json"):
                try:
                    await c.read_resource(uri)
                    errors.append(None)
                except Exception as e:  # MCPError from the server
                    errors.append(str(e))
            return templates, listed, scene, m, d, s, runs, errors

    templates, listed, scene, m, d, s, runs, errors = anyio.run(go)
    mimes = {t.uri_template: t.mime_type for t in templates}
    assert mimes["physlayer://runs/{run_id}/video.mp4"] == "video/mp4"
    assert mimes["physlayer://runs/{run_id}/masks/{object_id}.png"] == "image/png"
    assert {"physlayer://schemas/plan.json", "physlayer://runs"} <= {str(r.uri) for r in listed}
    assert json.loads(scene.contents[0].text)["objects"][0]["id"] == "cup"
    got = cv2.imdecode(np.frombuffer(base64.b64decode(m.contents[0].blob), np.uint8), cv2.IMREAD_GRAYSCALE)
    assert (got == mask).all()
    assert base64.b64decode(d.contents[0].blob)[:4] == b"\x89PNG"
    assert json.loads(s.contents[0].text)["title"] == "AnimationPlan"
    assert json.loads(runs.contents[0].text)["runs"][-1]["run_id"] == run.id
    assert all(e is not None for e in errors), errors
    assert "no artifact 'nothing.json'" in errors[1]


@pytest.mark.parametrize("mode", MODES)
def test_animate_photo_prompt_walks_through_the_tools(app, mode):
    async def go():
        async with mcp.Client(app, mode=mode) as c:
            prompts = (await c.list_prompts()).prompts
            got = await c.get_prompt("animate-photo", {"image": "desk.png", "instruction": "push the cup off the table"})
            return prompts, got

    prompts, got = anyio.run(go)
    assert [p.name for p in prompts] == ["animate-photo", "animate-object"]
    text = got.messages[0].content.text
    for step in ("analyze_scene", "validate_plan", "simulate", "render", "desk.png", "push the cup off the table"):
        assert step in text


def test_build_layers_rebuilds_from_depths(app):
    run = scene_run(app, "a", "b", "c", "d")  # depths 2, 3, 4, 5 -> 2 layers
    r = call(app, "auto", "build_layers", {"run_id": run.id})
    assert not r.is_error, text_of(r)
    layers = r.structured_content["layers"]
    assert [l["object_ids"] for l in layers] == [["a", "b"], ["c", "d"]]
    r = call(app, "legacy", "build_layers", {"run_id": run.id, "count": 4})
    assert len(r.structured_content["layers"]) == 4
    scene = json.loads(run.file("scene.json").read_text())
    assert [o["layer"] for o in scene["objects"]] == [0, 1, 2, 3]


def _json_values():
    from hypothesis import strategies as st

    scalars = st.none() | st.booleans() | st.integers(-10**12, 10**12) | st.floats(allow_nan=False) | st.text(max_size=40)
    return st.recursive(scalars, lambda kids: st.lists(kids, max_size=4) | st.dictionaries(st.text(max_size=8), kids, max_size=4),
                        max_leaves=12)


def test_the_server_survives_arbitrary_arguments(app):
    """Property: any JSON arguments to any tool give a result or an isError result -- never
    a protocol error, never an 'internal error', and the server answers the next call."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    names = sorted(TOOLS)
    keys = ["image", "image_base64", "objects", "run_id", "plan", "label", "box", "point", "form", "name", "count",
            "instruction", "planner", "max_attempts", "size", "depth_file", "horizon_row", "view", "replace"]

    @settings(max_examples=int(os.environ.get("PHYSLAYER_FUZZ_EXAMPLES", "40")), deadline=None, suppress_health_check=list(HealthCheck))
    @given(st.sampled_from(names), st.dictionaries(st.sampled_from(keys) | st.text(max_size=6), _json_values(), max_size=5))
    def check(name, args):
        if name in ("animate", "analyze_scene") and isinstance(args.get("image"), str):
            args["image"] = "nope/" + args["image"]  # never a real photo: the property is about bad input

        async def go():
            async with mcp.Client(app, mode="auto") as c:
                r = await c.call_tool(name, args)
                ok = await c.call_tool("get_plan_schema", {})
                return r, ok

        r, ok = anyio.run(go)
        if r.is_error:
            assert "internal error" not in text_of(r), (name, args, text_of(r))
        assert not ok.is_error

    check()
