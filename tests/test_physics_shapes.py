"""Masks become collision geometry: convex pieces that cover the mask, a circle where round,
robust to the border, to winding and to holes; pymunk derives mass and centre from them."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _physics_scenes import SceneBuilder, control_plan, phys

from physlayer_agent.errors import UserError
from physlayer_agent.physics import simulate
from physlayer_agent.physics.shapes import flat_base, polygon_area, shape_from_mask


def convex(poly) -> bool:
    n = len(poly)
    signs = set()
    for i in range(n):
        (x0, y0), (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n], poly[(i + 2) % n]
        cross = (x1 - x0) * (y2 - y1) - (y1 - y0) * (x2 - x1)
        if abs(cross) > 1e-9:
            signs.add(cross > 0)
    return len(signs) <= 1


def covered(geo, shape) -> np.ndarray:
    """Rasterise the geometry back (pixel centres) to compare with the mask."""
    import cv2

    out = np.zeros(shape, np.uint8)
    if geo.kind == "circle":
        cx, cy, r = geo.circle
        yy, xx = np.mgrid[0:shape[0], 0:shape[1]]
        return (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r
    for p in geo.polygons:
        pts = np.round(np.asarray(p) * 16).astype(np.int32)
        cv2.fillPoly(out, [pts], 1, lineType=cv2.LINE_8, shift=4)
    return out.astype(bool)


def iou(a, b) -> float:
    return (a & b).sum() / (a | b).sum()


def test_rectangle_is_one_piece_with_exact_area_and_centroid():
    m = np.zeros((100, 120), bool)
    m[20:60, 10:90] = True
    g = shape_from_mask(m)
    assert g.kind == "polygon" and len(g.polygons) == 1
    assert sum(g.piece_areas()) == pytest.approx(3200, rel=0.01)
    assert g.centroid == (49.5, 39.5) and g.bottom == 59.5


def test_l_shape_touching_the_border_decomposes_into_convex_pieces():
    m = np.zeros((100, 100), bool)
    m[:, :30] = True  # touches the top, left and bottom borders
    m[70:, :] = True
    g = shape_from_mask(m)
    assert g.kind == "polygon" and len(g.polygons) >= 2
    assert all(convex(p) for p in g.polygons)
    assert sum(g.piece_areas()) == pytest.approx(m.sum(), rel=0.03)
    assert iou(covered(g, m.shape), m) > 0.95


def test_round_mask_becomes_a_circle_of_equal_area():
    yy, xx = np.mgrid[0:200, 0:200]
    m = (xx - 90) ** 2 + (yy - 110) ** 2 <= 40**2
    g = shape_from_mask(m)
    assert g.kind == "circle"
    cx, cy, r = g.circle
    assert (cx, cy) == pytest.approx((90, 110), abs=1e-9) and math.pi * r * r == pytest.approx(m.sum())


def test_star_is_covered_by_a_few_convex_pieces():
    yy, xx = np.mgrid[0:200, 0:200]
    th, rr = np.arctan2(yy - 100, xx - 100), np.hypot(xx - 100, yy - 100)
    m = rr < 45 + 30 * np.cos(5 * th)
    g = shape_from_mask(m)
    assert g.kind == "polygon" and 2 <= len(g.polygons) <= 12
    assert all(convex(p) for p in g.polygons)
    assert iou(covered(g, m.shape), m) > 0.85


def test_mirrored_mask_gives_mirrored_geometry():
    # mirroring flips the outline's winding; the result must still be valid and mirrored
    m = np.zeros((100, 100), bool)
    m[:, :30] = True
    m[70:, :] = True
    a, b = shape_from_mask(m), shape_from_mask(m[:, ::-1])
    assert sum(b.piece_areas()) == pytest.approx(m.sum(), rel=0.02) and sum(a.piece_areas()) == pytest.approx(m.sum(), rel=0.02)
    assert b.centroid[0] == pytest.approx(99 - a.centroid[0])
    assert all(convex(p) for p in b.polygons)


def test_hole_is_filled_not_a_crash():
    m = np.zeros((200, 200), bool)
    m[20:180, 20:180] = True
    m[70:130, 70:130] = False
    g = shape_from_mask(m)
    assert g.kind == "polygon"
    assert g.area == m.sum()  # mass spreads over the pixels that exist
    assert sum(g.piece_areas()) == pytest.approx(160 * 160, rel=0.02)  # the outline encloses the hole
    assert g.centroid == pytest.approx((99.5, 99.5))


def test_tiny_and_thin_masks_still_give_a_shape():
    m = np.zeros((50, 50), bool)
    m[10, 10:14] = True
    g = shape_from_mask(m)
    assert g.polygons and polygon_area(g.polygons[0]) > 0
    m2 = np.zeros((50, 50), bool)
    m2[5, 5] = True
    assert shape_from_mask(m2).area == 1


def test_empty_mask_is_a_user_error():
    with pytest.raises(UserError, match="empty"):
        shape_from_mask(np.zeros((10, 10), np.uint8), name="masks['cup']")


def test_uint8_masks_and_offsets():
    m = np.zeros((40, 40), np.uint8)
    m[10:20, 10:30] = 255
    g = shape_from_mask(m, offset=(100.0, 200.0))
    assert g.centroid == (119.5, 214.5)


def test_pymunk_mass_and_centre_of_gravity_from_the_pieces():
    import pymunk

    from physlayer_agent.physics.shapes import shape_from_mask as sfm

    m = np.zeros((100, 100), bool)
    m[:, :30] = True
    m[70:, :] = True
    g = sfm(m)
    body = pymunk.Body()
    areas = g.piece_areas()
    shapes = [pymunk.Poly(body, p) for p in g.polygons]
    for s, a in zip(shapes, areas):
        s.mass = 2.0 * a / sum(areas)
    space = pymunk.Space()
    space.add(body, *shapes)
    ys, xs = np.nonzero(m)
    assert body.mass == pytest.approx(2.0)
    assert (body.center_of_gravity.x, body.center_of_gravity.y) == pytest.approx((xs.mean(), ys.mean()), abs=0.6)


def _mug_mask(h=480, w=640, cx=300, top=300, bottom=400, half=40, sag=10):
    """A mug seen from slightly above: straight sides, an elliptical bottom, a handle."""
    yy, xx = np.mgrid[0:h, 0:w]
    body = (np.abs(xx - cx) <= half) & (yy >= top)
    arc = bottom - sag + sag * np.sqrt(np.clip(1 - ((xx - cx) / half) ** 2, 0, 1))
    body &= yy <= arc
    ring = ((xx - (cx - half)) ** 2 + (yy - (top + 40)) ** 2 <= 22 ** 2) & ((xx - (cx - half)) ** 2 + (yy - (top + 40)) ** 2 >= 12 ** 2)
    return body | (ring & (xx < cx - half))


def test_flat_base_squares_off_a_curved_bottom_and_leaves_flat_ones_alone():
    mug = _mug_mask()[290:401, 240:350]
    flat = flat_base(mug)
    assert flat[-1].sum() >= 0.5 * 81  # the contact row is now a base half the body wide or more
    assert mug[-1].sum() < 0.3 * flat[-1].sum()
    assert (flat | mug).sum() == flat.sum()  # only adds pixels
    box = np.zeros((50, 40), bool)
    box[5:45, 5:35] = True
    assert (flat_base(box) == box).all()


def test_a_mug_with_a_round_bottom_and_a_handle_stands_still():
    """Objects in a photo are at rest: the traced base must not make them rock or tip."""
    b = SceneBuilder().mask("mug", _mug_mask()).ground(y=400.5)
    traj = simulate(b.scene(), control_plan(["mug"], [phys("mug", mass=0.35, friction=0.5)]), b.masks).trajectory
    end = traj.path("mug")[-1]
    assert abs(end.angle) < 0.01 and abs(end.x - traj.path("mug")[0].x) < 1.0
