"""Stacked objects: what stands on another object shares its depth and layer."""

from __future__ import annotations

import numpy as np

from physlayer_agent.demo.scene import render_demo_scene
from physlayer_agent.perception import AnalyzeOptions, analyze, parse_object_hint
from physlayer_agent.perception.stacking import rests_on


def _rect(h, w, x0, y0, x1, y1):
    m = np.zeros((h, w), bool)
    m[y0:y1, x0:x1] = True
    return m


def test_a_box_on_a_box_rests_on_it_and_a_neighbour_does_not():
    h, w = 200, 300
    masks = {
        "book": _rect(h, w, 40, 150, 200, 170),
        "cup": _rect(h, w, 60, 110, 100, 150),  # bottom row 149 sits on the book's top row 150
        "ball": _rect(h, w, 230, 140, 260, 170),  # beside the book, on the floor
        "lamp": _rect(h, w, 120, 60, 150, 100),  # floating above the book: 50 px gap
    }
    assert rests_on(masks) == {"cup": "book"}


def test_chains_resolve_to_the_lowest_support():
    h, w = 200, 200
    masks = {"box": _rect(h, w, 20, 160, 180, 190), "book": _rect(h, w, 40, 140, 160, 160),
             "cup": _rect(h, w, 60, 100, 100, 140)}
    assert rests_on(masks) == {"book": "box", "cup": "box"}


def test_demo_mug_on_the_book_shares_its_depth_and_layer(tmp_path):
    demo = render_demo_scene(256)
    truth = {o.label: o.rests_on for o in demo.objects}
    assert truth["cup"] == "book"
    scene = analyze(demo.image, tmp_path / "run", AnalyzeOptions(objects=[parse_object_hint(h) for h in demo.hints]))
    cup, book = scene.object("cup"), scene.object("book")
    assert cup.rests_on == "book" and scene.object("ball").rests_on is None
    assert cup.depth == book.depth and cup.layer == book.layer
    # no ground line at the mug's base: its support is the book itself
    grounds = [s for s in scene.supports if s.kind == "ground"]
    assert all(abs(s.segment.a.y - cup.contact_row) > 5 for s in grounds)
