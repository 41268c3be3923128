"""The demo scene: a deterministic photo-like table top whose ground truth is exact."""

from __future__ import annotations

import numpy as np
import pytest

from physlayer_agent.demo import scene as demo_scene
from physlayer_agent.demo.scene import DEMO_TASKS, render_demo_scene
from physlayer_agent.errors import UserError


@pytest.fixture(scope="module")
def scene():
    return render_demo_scene(512)


@pytest.fixture(scope="module")
def small():
    return render_demo_scene(256)


def test_render_is_deterministic_without_the_cache():
    a = demo_scene._render.__wrapped__(128)
    b = demo_scene._render.__wrapped__(128)
    assert np.array_equal(a.image, b.image)
    for oa, ob in zip(a.objects, b.objects):
        assert oa.box == ob.box and np.array_equal(oa.mask, ob.mask)


def test_callers_get_their_own_arrays(scene):
    again = render_demo_scene(512)
    again.image[:] = 0
    again.objects[0].mask[:] = False
    fresh = render_demo_scene(512)
    assert np.array_equal(fresh.image, scene.image) and fresh.objects[0].mask.any()


def test_image_is_rgb_uint8_of_the_size_asked(scene, small):
    assert scene.image.shape == (512, 512, 3) and scene.image.dtype == np.uint8
    assert small.image.shape == (256, 256, 3)
    # Photo-like: no flat areas, every channel used over a wide range.
    assert scene.image.std(axis=(0, 1)).min() > 25
    assert len(np.unique(scene.image.reshape(-1, 3), axis=0)) > 20000


def test_three_objects_with_boxes_tight_around_their_masks(scene):
    assert [o.label for o in scene.objects] == ["book", "cup", "ball"]
    for o in scene.objects:
        ys, xs = np.nonzero(o.mask)
        assert o.box == (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1)
        assert o.mask.shape == (512, 512) and o.mask.dtype == bool
        assert o.hint == f"{o.label}={o.box[0]},{o.box[1]},{o.box[2]},{o.box[3]}"
    total = sum(o.mask.astype(int) for o in scene.objects)
    assert total.max() == 1, "visible masks do not overlap"


def test_mask_areas_match_the_modelled_shapes(scene):
    ball = scene.object("ball")
    r = scene.focal_px * 0.04 / demo_scene.Z_FRONT_ROW  # 4 cm ball at the front row
    assert ball.mask.sum() == pytest.approx(np.pi * r * r, rel=0.03)
    book = scene.object("book")
    assert (book.box[2] - book.box[0]) == pytest.approx(0.231 * scene.px_per_m, abs=3)


def test_support_geometry(scene):
    # The book and the ball stand on the table-top line; the cup stands on the book.
    book, cup, ball = (scene.object(n) for n in ("book", "cup", "ball"))
    for o in (book, ball):
        assert o.rests_on is None
        assert o.contact_row == pytest.approx(scene.table_row, abs=0.5)
        assert abs(o.box[3] - scene.table_row) <= 1.5
    assert cup.rests_on == "book"
    assert book.box[1] <= cup.box[3] <= book.box[1] + 10
    assert cup.box[0] > book.box[0] and cup.box[2] < book.box[2]
    assert cup.box[2] < (book.box[0] + book.box[2]) / 2 - 10, "the middle of the book is free for the dropped ball"
    # Horizon above the table, far from the image centre (never assume the centre).
    assert scene.horizon_row < scene.table_back_row < scene.table_row < scene.table_front_row < 512
    assert abs(scene.horizon_row - 256) > 40
    # Ground-plane consistency: Z = f * h / (v_b - v0) gives the modelled depth of the front row.
    z = scene.focal_px * demo_scene.CAM_H / (scene.table_row - scene.horizon_row)
    assert z == pytest.approx(demo_scene.Z_FRONT_ROW, rel=1e-3)
    (x0, y0), (x1, y1) = scene.table_segment
    assert (x0, x1) == (0.0, 512.0) and y0 == y1 == scene.table_row


def test_plank_seams_give_the_horizon(scene):
    """The perspective cue is in the picture: vanishing lines put the horizon at its true row."""
    horizon = pytest.importorskip("physlayer_agent.perception.horizon")
    est = horizon.vanishing_horizon(scene.image)
    assert est is not None and est.source == "vanishing_lines"
    assert est.row == pytest.approx(scene.horizon_row, abs=4)


def test_geometry_scales_with_size(scene, small):
    assert small.table_row == pytest.approx(scene.table_row / 2, abs=0.01)
    assert small.horizon_row == pytest.approx(scene.horizon_row / 2)
    for a, b in zip(scene.objects, small.objects):
        assert np.allclose(np.array(b.box) * 2, a.box, atol=3)


def _lab(rgb):
    import cv2

    return cv2.cvtColor(rgb.reshape(-1, 1, 3), cv2.COLOR_RGB2LAB).reshape(-1, 3).astype(float)


def test_objects_stand_out_in_colour_from_their_surroundings(scene):
    import cv2

    anything = np.any([o.mask for o in scene.objects], axis=0)
    for o in scene.objects:
        ring = cv2.dilate(o.mask.astype(np.uint8), np.ones((15, 15), np.uint8)).astype(bool) & ~anything
        inside = _lab(scene.image[o.mask]).mean(axis=0)
        around = _lab(scene.image[ring]).mean(axis=0)
        assert np.linalg.norm(inside - around) > 25, o.label


def test_grabcut_from_each_box_recovers_the_mask(small):
    """The classical segmenter the pipeline defaults to separates every object."""
    import cv2

    bgr = cv2.cvtColor(small.image, cv2.COLOR_RGB2BGR)
    for o in small.objects:
        x0, y0, x1, y1 = o.box
        rect = (x0 - 2, y0 - 2, x1 - x0 + 4, y1 - y0 + 4)
        m = np.zeros(bgr.shape[:2], np.uint8)
        cv2.grabCut(bgr, m, rect, np.zeros((1, 65)), np.zeros((1, 65)), 4, cv2.GC_INIT_WITH_RECT)
        got = (m == cv2.GC_FGD) | (m == cv2.GC_PR_FGD)
        iou = (got & o.mask).sum() / (got | o.mask).sum()
        assert iou > 0.85, (o.label, iou)


def test_demo_tasks_one_per_task_type(scene):
    assert list(DEMO_TASKS) == ["insert", "remove", "control"]
    assert DEMO_TASKS["insert"].instruction == "drop a red rubber ball on the book"
    assert DEMO_TASKS["remove"].instruction == "remove the book"
    assert DEMO_TASKS["control"].instruction == "push the cup to the right"
    labels = {o.label for o in scene.objects}
    for kind, task in DEMO_TASKS.items():
        assert task.task_type == kind
        for e in task.expect:
            assert e["kind"] in {"moves", "gone", "collides", "stays", "falls"}
            assert e["label"] in labels or e["label"] == DEMO_TASKS["insert"].target
    # Removing the book must make something fall: the cup stands on it.
    assert scene.object("cup").rests_on == DEMO_TASKS["remove"].target


@pytest.mark.parametrize("bad", [0, 63, 5000, 256.0, "512", True])
def test_bad_size_is_a_user_error(bad):
    with pytest.raises(UserError, match="64 to 4096"):
        render_demo_scene(bad)
