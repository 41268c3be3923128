"""One image reader for everything, and plans made up by hypothesis.

Given a phone photo stored sideways with an EXIF orientation, when it is read, then it comes
back upright and a box in displayed coordinates is accepted; given a PNG that declares
16000x16000 pixels in 31 KB, when it is read, then it is refused from the header in
milliseconds; given any JSON hypothesis can make in a plan's shape, when it is validated
(in-process, through ``physlayer validate`` and through the MCP tool), then the answer is a
verdict with bounded problems, never an exception; and only ``imageio`` decodes images.
"""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

import anyio
import numpy as np
import pytest
from hostile import bomb_png, check_message, exif_rotated_jpeg
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from physlayer_agent.errors import InputFileError
from physlayer_agent.imageio import read_header, read_image

PACKAGE = Path(__file__).resolve().parent.parent / "physlayer_agent"


def test_only_the_imageio_module_decodes_images():
    pattern = re.compile(r"cv2\.imread|cv2\.imdecode|Image\.open\(")
    users = sorted(str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py") if pattern.search(p.read_text()))
    # synthesis/encode.py opens its own GIF output to count frames (a probe, not an input)
    assert users == ["imageio.py", "synthesis/encode.py"], users


def test_exif_orientation_is_applied_so_displayed_boxes_work(tmp_path, coffee):
    from physlayer_agent.perception import analyze
    from physlayer_agent.perception.options import AnalyzeOptions, parse_object_hint

    small = np.ascontiguousarray(coffee[::2, ::2])  # 300x200 as displayed
    p = exif_rotated_jpeg(tmp_path / "phone.jpg", small)
    assert read_header(p).width == 200  # stored sideways
    rgb = read_image(p)
    assert rgb.shape == small.shape
    assert np.abs(rgb.astype(int) - small.astype(int)).mean() < 6  # upright: the same picture
    scene = analyze(p, tmp_path / "run", AnalyzeOptions(objects=[parse_object_hint("cup=90,5,220,150")]))
    assert (scene.image.width, scene.image.height) == (300, 200)
    cup = scene.object("cup")
    assert 90 <= cup.centroid.x <= 220 and 5 <= cup.centroid.y <= 150


def test_a_decompression_bomb_is_refused_from_the_header(tmp_path):
    p = bomb_png(tmp_path / "bomb.png", 16000, 16000)
    assert p.stat().st_size < 64_000
    t0 = time.perf_counter()
    with pytest.raises(InputFileError, match=r"16000x16000 = 256.0 MP, over the limit of 40.0 MP"):
        read_image(p)
    assert time.perf_counter() - t0 < 1.0
    big = bomb_png(tmp_path / "big.png", 30000, 30000)
    with pytest.raises(InputFileError, match=r"needs about \d+ MiB, more than half of the \d+ MiB"):
        read_image(big, max_pixels=10**9)


def test_16_bit_depth_pngs_and_alpha_survive(tmp_path):
    import cv2

    d = (np.arange(64 * 48, dtype=np.uint16).reshape(48, 64) * 7)
    cv2.imwrite(str(tmp_path / "d.png"), d)
    got = read_image(tmp_path / "d.png", "unchanged", exif=False)
    assert got.dtype == np.uint16 and np.array_equal(got, d)
    rgba = np.zeros((10, 12, 4), np.uint8)
    rgba[..., 2] = 200
    rgba[2:5, 3:7, 3] = 255
    cv2.imwrite(str(tmp_path / "s.png"), cv2.cvtColor(rgba, cv2.COLOR_RGBA2BGRA))
    back = read_image(tmp_path / "s.png", "rgba")
    assert np.array_equal(back, rgba)


json_leaf = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12),
                      st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=30))
json_value = st.recursive(json_leaf, lambda kids: st.lists(kids, max_size=4) |
                          st.dictionaries(st.text(max_size=12), kids, max_size=4), max_leaves=20)
KEYS = ["instruction", "task_type", "targets", "objects", "control", "insert", "remove", "simulation", "gravity",
        "rationale", "expectations"]
plan_like = st.fixed_dictionaries({}, optional={k: json_value for k in KEYS}) | st.dictionaries(
    st.sampled_from(KEYS), json_value, max_size=8)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plan=plan_like)
def test_any_plan_shaped_json_gets_a_verdict_not_an_exception(plan):
    from builders import scene_with

    from physlayer_agent.schema.validate import validate_plan

    good, problems = validate_plan(plan, scene_with("cup", "book"))
    assert (good is None) == bool(problems)
    for p in problems:
        assert len(str(p)) <= 1000, str(p)[:200]
        assert p.loc.startswith("/")


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(plan=plan_like)
def test_generated_plans_through_the_cli_exit_0_or_2_with_bounded_output(tmp_path, capsys, plan):
    from physlayer_agent.cli import main

    f = tmp_path / "p.json"
    f.write_text(json.dumps(plan, allow_nan=True))
    code = main(["validate", str(f)])
    out = capsys.readouterr()
    assert code in (0, 2)
    if code == 2:
        check_message(out.out + out.err, ())


@settings(max_examples=2, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                HealthCheck.function_scoped_fixture])
@given(plans=st.lists(plan_like, min_size=20, max_size=20))
def test_generated_plans_through_the_mcp_tool_get_a_verdict(tmp_path, plans):
    mcp = pytest.importorskip("mcp")

    from physlayer_agent.server.app import ServerConfig, build_server

    plans = [json.loads(json.dumps(p).replace("NaN", "0").replace("Infinity", "1")) for p in plans]
    app = build_server(ServerConfig(roots=[tmp_path]))

    async def go():
        async with mcp.Client(app) as c:
            return [await c.call_tool("validate_plan", {"plan": p}) for p in plans]

    for r in anyio.run(go):
        text = r.content[0].text
        assert not r.is_error, text
        assert "Traceback" not in text and len(json.dumps(r.structured_content)) < 200_000


def test_normals_are_stored_at_a_working_resolution_and_scaled_back_up():
    """An 11000x3600 photo left 475 MB of float32 normals; stored at <= 2048 px a side in
    float16 they take 1/50 of that or less, and the renderer gets unit normals at full size again."""
    from physlayer_agent.perception.scene_builder import ARRAY_SIDE, _working
    from physlayer_agent.synthesis.inputs import _full_size

    h, w = 3600, 11000
    yy, xx = np.mgrid[0:h:4, 0:w:4].astype(np.float32)  # a smooth dome at a quarter of the size (fast)
    n = np.dstack([np.sin(xx / w * 3), np.cos(yy / h * 3), -np.ones_like(xx)])
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    stored = _working(n).astype(np.float16)
    assert max(stored.shape[:2]) == ARRAY_SIDE and stored.dtype == np.float16
    full = _full_size(stored.astype(np.float32), n.shape[0], n.shape[1])
    assert full.shape == n.shape
    assert np.allclose(np.linalg.norm(full, axis=2), 1.0, atol=1e-3)
    assert np.abs(full - n).max() < 0.02
    assert stored.nbytes * 50 < h * w * 3 * 4  # against float32 at the photo's full size
