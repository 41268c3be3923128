"""Touching in the picture is not touching in depth: an object whose base stands on a shelf
line and also meets another object's outline is held by that object only when it can be at
the shelf's depth. One that runs on across the shelf line (a chair back in front of the
shelf, the motorcycle in front of the garage shelf with the basin) is an occluder: no
support, no contact, no shared contact group; the thing on the shelf keeps the shelf's depth
and its layer. A real support (a saucer on the shelf, a box standing in front of the shelf
with a cup on it) is kept.

Masks are drawn with numpy, so what holds what is known exactly.
"""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest

from physlayer_agent.perception import AnalyzeOptions, ObjectHint, analyze
from physlayer_agent.perception.support_graph import support_graph
from physlayer_agent.perception.surfaces import SurfaceHint, hint_surface

H, W = 240, 320
SHELF_ROW = 120


def _rect(y0, y1, x0, x1) -> np.ndarray:
    m = np.zeros((H, W), bool)
    m[y0:y1, x0:x1] = True
    return m


def _shelf():
    return hint_surface(SurfaceHint("shelf", box=(0, SHELF_ROW, W, SHELF_ROW + 4)), "shelf", (H, W))


def _chair(posts: bool) -> np.ndarray:
    """A chair back in front of the shelf: its seat-back panel covers the shelf edge below the
    book's base and runs on down to the floor; with ``posts`` its frame also rises on both
    sides of the book (as the motorcycle's outline does around the basin)."""
    m = _rect(SHELF_ROW, 230, 100, 220)
    if posts:
        m |= _rect(60, SHELF_ROW, 100, 118) | _rect(60, SHELF_ROW, 202, 220)
    return m


BOOK = _rect(80, SHELF_ROW, 140, 180)  # its base row 119: on the shelf line
VASE = _rect(90, SHELF_ROW, 250, 270)  # beside it on the same shelf


def _grouped(groups, a, b) -> bool:
    return any(a in g and b in g for g in groups)


@pytest.mark.parametrize("posts", [False, True])
def test_an_outline_that_runs_on_across_the_shelf_line_is_an_occlusion_not_a_support(posts):
    masks = {"chair": _chair(posts), "book": BOOK, "vase": VASE}
    g = support_graph(masks, [_shelf()], "side", horizon=20.0)
    assert g.held_by["book"] == ["shelf"] and g.held_by["vase"] == ["shelf"]
    assert "chair" not in g.held_by["book"] and not g.held_by["chair"]  # the chair stands on the floor
    assert ("book", "chair") not in g.touching and ("chair", "book") not in g.touching
    assert not _grouped(g.groups, "book", "chair") and _grouped(g.groups, "book", "vase")  # side by side on it


def test_a_real_support_on_the_shelf_or_in_front_of_it_is_kept():
    saucer = _rect(112, SHELF_ROW, 130, 190)  # 8 px thick, stands on the shelf line
    cup = _rect(80, 112, 145, 175)
    coaster = _rect(117, SHELF_ROW, 230, 280)  # 3 px thick: the shelf line is within reach of the mug's base
    mug = _rect(90, 117, 240, 270)
    box = _rect(100, 230, 20, 80)  # stands on the floor in front of the shelf, across its line
    jar = _rect(70, 100, 35, 65)  # on the box's top, well above the shelf line
    masks = {"saucer": saucer, "cup": cup, "coaster": coaster, "mug": mug, "box": box, "jar": jar}
    g = support_graph(masks, [_shelf()], "side", horizon=20.0)
    assert g.held_by["cup"] == ["saucer"] and g.held_by["saucer"] == ["shelf"]
    assert g.held_by["mug"] == ["coaster", "shelf"] and g.held_by["coaster"] == ["shelf"]
    assert g.held_by["jar"] == ["box"] and "shelf" not in g.held_by["box"]
    assert _grouped(g.groups, "cup", "saucer") and _grouped(g.groups, "mug", "coaster")
    assert _grouped(g.groups, "jar", "box")


def _photo_with_masks(tmp_path, masks: dict[str, np.ndarray]) -> tuple[np.ndarray, list[ObjectHint]]:
    rng = np.random.default_rng(11)
    rgb = np.full((H, W, 3), 110, np.uint8) + rng.integers(0, 10, (H, W, 3), dtype=np.uint8)
    rgb[SHELF_ROW:SHELF_ROW + 6] = (70, 60, 50)  # the shelf board
    colours = [(190, 50, 40), (40, 60, 190), (40, 160, 60), (200, 200, 200)]
    hints = []
    for (name, m), c in zip(masks.items(), colours, strict=False):
        rgb[m] = c
        path = tmp_path / f"{name}.png"
        cv2.imwrite(str(path), m.astype(np.uint8) * 255)
        hints.append(ObjectHint(name, mask=path))
    return rgb, hints


def test_the_thing_on_the_shelf_keeps_the_shelf_depth_and_its_own_layer_and_a_dropped_ball_lands_on_it(tmp_path):
    from physlayer_agent.pipeline import animate
    from physlayer_agent.rundir import RunDir
    from physlayer_agent.schema.scene import Scene
    from physlayer_agent.schema.trajectory import Trajectory

    rgb, hints = _photo_with_masks(tmp_path, {"chair": _chair(True), "book": BOOK, "vase": VASE})
    opts = AnalyzeOptions(objects=hints, horizon_row=20.0,
                          surfaces=[SurfaceHint("shelf", box=(0, SHELF_ROW, W, SHELF_ROW + 4))])
    scene = analyze(rgb, tmp_path / "a", opts)
    book, vase, chair = scene.object("book"), scene.object("vase"), scene.object("chair")
    assert book.held_by == ["user_1"] and not book.depth_source.startswith("held_by")
    assert book.depth == pytest.approx(vase.depth) and book.depth > 1.5 * chair.depth  # the shelf's depth, behind
    assert book.layer == vase.layer != chair.layer
    assert not any("chair" in g and "book" in g for g in scene.contact_groups)
    assert len(scene.layers) == min(8, max(1, math.ceil(len(scene.objects) / 2)))
    assert scene.surface("user_1").layers == [book.layer]
    # a ball dropped on the book is put in the book's layer: it lands on it, not on the chair in front
    animate(rgb, "drop a tennis ball on the book", tmp_path / "b", analyze_options=opts, make_video=False)
    run = RunDir(tmp_path / "b", create=False)
    traj, scene = run.read_model("trajectory.json", Trajectory), run.read_model("scene.json", Scene)
    (ball,) = [t for t in traj.tracks if t.source == "inserted"]
    end = traj.path(ball.id)[-1]
    assert end.layer == scene.object("book").layer
    r = json.loads(run.file("plan.json").read_text())["insert"]["size_px"] / 2
    assert 140 <= end.x <= 180 and end.y + r == pytest.approx(80, abs=3)  # resting on the book's top
