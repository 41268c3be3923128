"""Segmentation from boxes and points: synthetic photos with known masks, real photos."""

from __future__ import annotations

import numpy as np
import pytest
from _perception_photos import box_of, iou, shapes_photo

cv2 = pytest.importorskip("cv2")
from physlayer_agent.perception.describe import color_name, describe, shape_word, unique_id  # noqa: E402
from physlayer_agent.perception.segment import _grabcut_refine, propose_objects, segment_box, segment_point  # noqa: E402


@pytest.fixture(scope="module")
def shapes():
    return shapes_photo()


@pytest.mark.parametrize("name", ["ball", "box", "bottle"])
def test_box_seeded_mask_matches_the_known_mask(shapes, name):
    rgb, masks = shapes
    seg = segment_box(rgb, box_of(masks[name], pad=8))
    assert iou(seg.mask, masks[name]) >= 0.85
    assert 0.5 < seg.score <= 1.0


@pytest.mark.parametrize("name", ["ball", "box"])
def test_point_seeded_mask_matches_the_known_mask(shapes, name):
    rgb, masks = shapes
    ys, xs = np.nonzero(masks[name])
    seg = segment_point(rgb, (float(xs.mean()), float(ys.mean())))
    assert iou(seg.mask, masks[name]) >= 0.85


def test_proposals_find_the_objects_and_describe_them(shapes):
    rgb, masks = shapes
    props = propose_objects(rgb, max_objects=3)
    assert len(props) == 3
    best = {name: max(iou(p.mask, m) for p in props) for name, m in masks.items()}
    assert min(best.values()) >= 0.85, best
    words = {name: describe(rgb, m)[:2] for name, m in masks.items()}
    assert words == {"ball": ("red", "round"), "box": ("green", "box"), "bottle": ("yellow", "tall")}


def test_ids_are_unique_slugs():
    taken: set[str] = set()
    assert [unique_id(s, taken) for s in ["Cup", "cup", "red round object", "cup!"]] == [
        "cup", "cup_2", "red_round_object", "cup_3"]


def test_colour_and_shape_words():
    rgb = np.zeros((50, 50, 3), np.uint8)
    m = np.ones((50, 50), bool)
    for col, name in [((250, 250, 250), "white"), ((10, 10, 10), "black"), ((30, 60, 200), "blue"),
                      ((120, 70, 30), "brown")]:
        rgb[:] = col
        assert color_name(rgb, m) == name
    flat = np.zeros((60, 60), bool)
    flat[25:35, 5:55] = True
    assert shape_word(flat) == "flat"


# -- real photos ------------------------------------------------------------------------
# References derived here by independent colour rules: the astronaut's studio backdrop is
# unsaturated grey (hair and skin are not); the coffee cup and saucer are red / white on an
# orange-brown wooden table; china.jpg's sky is a smooth colour gradient (a linear model in
# (u, v) fitted on sky pixels), the pagoda roof is not. The rocket, thin and shaded, is
# checked against a slow full-resolution GrabCut (10 iterations, no downscale): the fast
# working-resolution path must agree with it.

data = pytest.importorskip("skimage.data")


def _largest(m):
    n, lab, st, _ = cv2.connectedComponentsWithStats(m.astype(np.uint8), connectivity=8)
    return lab == 1 + int(np.argmax(st[1:, cv2.CC_STAT_AREA])) if n > 1 else m


def _fill_holes(m):
    n, lab, st, _ = cv2.connectedComponentsWithStats((~m).astype(np.uint8), connectivity=4)
    out = m.copy()
    h, w = m.shape
    for i in range(1, n):
        x, y, bw, bh, _ = st[i]
        if x > 0 and y > 0 and x + bw < w and y + bh < h:
            out[lab == i] = True
    return out


def test_astronaut_head_matches_a_colour_reference():
    rgb = data.astronaut()
    box = (150, 0, 310, 200)
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    ref = np.zeros(rgb.shape[:2], bool)
    x0, y0, x1, y1 = box
    ref[y0:y1, x0:x1] = hsv[y0:y1, x0:x1, 1] >= 50
    ref = _largest(cv2.morphologyEx(ref.astype(np.uint8), cv2.MORPH_OPEN, np.ones((5, 5), np.uint8)).astype(bool))
    assert iou(segment_box(rgb, box).mask, ref) >= 0.85


def test_coffee_cup_and_saucer_match_a_colour_reference():
    rgb = data.coffee()
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV).astype(int)
    hue, sat, val = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    ref = (((hue < 9) | (hue > 170)) & (sat > 100)) | ((sat < 70) & (val > 170))  # red glaze | white cup
    ref = cv2.morphologyEx(ref.astype(np.uint8), cv2.MORPH_OPEN, np.ones((5, 5), np.uint8))
    ref = _fill_holes(_largest(cv2.morphologyEx(ref, cv2.MORPH_CLOSE, np.ones((9, 9), np.uint8)).astype(bool)))
    ys, xs = np.nonzero(ref)
    assert 0.4 < ref.mean() < 0.6
    box = (xs.min() - 10, max(0, ys.min() - 10), xs.max() + 10, min(rgb.shape[0], ys.max() + 10))
    assert iou(segment_box(rgb, box).mask, ref) >= 0.85


def test_china_pagoda_roof_matches_a_sky_model_reference():
    from sklearn.datasets import load_sample_image

    rgb = load_sample_image("china.jpg")
    box = (90, 20, 325, 140)  # the top roof, seen against the sky
    lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).astype(np.float64)
    h, w = lab.shape[:2]
    v, u = np.mgrid[0:h, 0:w]
    sky = np.zeros((h, w), bool)
    sky[5:18, 60:360] = True  # above the roof
    sky[18:80, 60:88] = True  # left of it
    sky[18:140, 330:360] = True  # right of it
    coef, *_ = np.linalg.lstsq(np.c_[u[sky], v[sky], np.ones(sky.sum())], lab[sky], rcond=None)
    dist = np.linalg.norm(lab - np.stack([u, v, np.ones_like(u)], -1) @ coef, axis=2)
    assert np.percentile(dist[sky], 99) < 5  # the sky model fits the sky
    x0, y0, x1, y1 = box
    ref = np.zeros((h, w), bool)
    ref[y0:y1, x0:x1] = dist[y0:y1, x0:x1] > 12
    ref = cv2.morphologyEx(ref.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8)).astype(bool)
    ref = _fill_holes(_largest(ref))
    assert iou(segment_box(rgb, box).mask, ref) >= 0.85


def test_rocket_fast_path_agrees_with_full_resolution_grabcut():
    rgb = data.rocket()
    box = (290, 115, 355, 360)  # the rocket body against the evening sky
    fast = segment_box(rgb, box, tight=False).mask  # the same GrabCut, at the working size
    ref = _grabcut_refine(rgb, box, None, work_side=10_000, iters=10)
    assert ref.sum() > 0.1 * (box[2] - box[0]) * (box[3] - box[1])
    assert iou(fast, ref) >= 0.85
