"""Metric scale from objects of a standard size (a mug is about 10 cm tall)."""

from __future__ import annotations

import pytest

from physlayer_agent.demo.scene import render_demo_scene
from physlayer_agent.materials import typical_height
from physlayer_agent.perception import AnalyzeOptions, analyze, parse_object_hint
from physlayer_agent.perception.scale import camera_height_from_sizes


def test_camera_height_inverts_the_pinhole():
    # a 0.1 m mug 50 px tall at depth 2 m (computed for h = 1 m) with f = 500: it looks
    # 0.2 m tall, so the camera is half as high as assumed
    assert camera_height_from_sizes([("white mug", 50, 2.0)], 500.0) == pytest.approx((0.5, 1))
    # objects of no standard size do not vote; the median of the rest wins
    votes = [("box", 80, 1.0), ("mug", 50, 2.0), ("cup", 45, 2.0), ("bottle", 100, 1.0)]
    h, n = camera_height_from_sizes(votes, 500.0)
    assert n == 3 and h == pytest.approx(sorted([0.5, 0.09 * 500 / 90, 0.25 * 500 / 100])[1])
    assert camera_height_from_sizes([("red round object", 40, 1.0)], 500.0) is None


def test_typical_height_reads_the_object_word():
    assert typical_height("the teal coffee mug") == 0.10
    assert typical_height("bottles") == 0.25
    assert typical_height("ball") is None  # balls come in every size


def test_demo_scale_matches_its_ground_truth(tmp_path):
    demo = render_demo_scene(512)
    scene = analyze(demo.image, tmp_path / "run", AnalyzeOptions(objects=[parse_object_hint(h) for h in demo.hints]))
    assert scene.camera.height_source == "size_prior:1"  # the mug votes
    assert scene.camera.height_m == pytest.approx(demo.camera_height_m, rel=0.15)
    book = scene.object("book")
    assert scene.camera.focal_px / book.depth == pytest.approx(demo.px_per_m, rel=0.15)  # px per metre at the book
    given = analyze(demo.image, tmp_path / "given", AnalyzeOptions(objects=[parse_object_hint(h) for h in demo.hints],
                                                                   camera_height_m=1.0))
    assert given.camera.height_source == "given" and given.camera.height_m == 1.0
