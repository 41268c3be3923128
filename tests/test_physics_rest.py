"""Where a dropped ball can rest: on a flat spot, not on a slope, a peak or in a notch.

Given an upper surface (an object's top profile), the ball's seat follows analytic shapes (an
incline drops it by d tan(theta) over d); it rests on a flat top and on a slope its rolling
resistance holds, rolls down a steeper one, is balanced on an apex and wedged in a notch.
Given a ball that ends balanced on an apex (a symmetric drop in real pymunk), the outcome
check calls it and names the slope and where it is flat; a ball on a flat top passes. And
the planner drops where the ball can rest, off the apex when there is no such spot.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from _physics_scenes import SceneBuilder, phys

from physlayer_agent.perception.support_graph import top_profile
from physlayer_agent.physics import simulate
from physlayer_agent.physics.rest import FLAT, PEAK, SLOPE, WEDGED, Surface, allowed_deg, flat_under, judge, roll
from physlayer_agent.planning.rule_planner import plan_instruction
from physlayer_agent.schema.plan import AnimationPlan

W, H = 640, 480


def surface(f, x0=0, x1=200):
    """A surface sampled once a pixel from row(x)."""
    return Surface.from_profile([float(f(x + 0.5)) for x in range(x0, x1)], x0, x1)


def test_the_seat_on_an_incline_drops_by_d_tan_theta():
    theta = math.radians(30)
    s = Surface(0, np.array([100.0 + math.tan(theta) * (x + 0.5) for x in range(200)]))
    r = 8.0
    # a ball on an incline touches it where the normal passes through its centre: its seat
    # is the surface row under it less r / cos(theta)
    assert s.seat(100.0, r) == pytest.approx(100.0 + math.tan(theta) * 100.0 - r / math.cos(theta), abs=0.2)
    assert s.seat(110.0, r) - s.seat(100.0, r) == pytest.approx(10 * math.tan(theta), abs=0.1)
    rest = judge(s, 100.0, r, 0.01)
    assert rest.kind == SLOPE and rest.slope_deg == pytest.approx(30.0, abs=1.0)


def test_a_slope_rests_only_within_what_rolling_resistance_and_a_pixel_hold():
    r = 40.0  # a big ball: a pixel over its radius is 1.4 deg
    limit = allowed_deg(r, 0.05)
    assert limit == pytest.approx(math.degrees(math.atan(0.05 + 1 / r)), abs=1e-6)
    for deg, kind in ((0.5 * limit, FLAT), (2.0 * limit, SLOPE)):
        k = math.tan(math.radians(deg))
        s = surface(lambda x, k=k: 300.0 + k * x, 0, 400)
        assert judge(s, 200.0, r, 0.05).kind == kind, deg


def test_flat_peak_notch_and_hollow():
    r = 6.0
    flat = surface(lambda x: 100.0)
    assert judge(flat, 100.0, r, 0.01).kind == FLAT and flat_under(flat, 100.0, r, 0.01)
    peak = surface(lambda x: 100.0 + abs(x - 100.0))  # 45 deg either side
    assert judge(peak, 100.0, r, 0.01).kind == PEAK and not flat_under(peak, 100.0, r, 0.01)
    notch = surface(lambda x: 100.0 - math.tan(math.radians(60)) * abs(x - 100.0))  # a V, 60 deg faces
    rest = judge(notch, 100.0, r, 0.01)
    assert rest.kind == WEDGED and rest.slope_deg == pytest.approx(60.0, abs=8.0)
    # a hollow it sits in, touching its bottom (a shallow bowl 5 r across): at rest
    hollow = surface(lambda x: 100.0 + math.sqrt(max(0.0, (5 * r) ** 2 - (x - 100.0) ** 2)) - 5 * r)
    assert judge(hollow, 100.0, r, 0.01).kind == FLAT
    # a post narrower than the ball, falling away on both sides: balanced on it
    post = surface(lambda x: 100.0 if abs(x - 100.0) < 2 else 130.0)
    assert judge(post, 100.0, r, 0.01).kind == PEAK


def test_a_ball_rolls_down_to_a_flat_spot_or_off_the_thing():
    # a ridge at x=60 falling right onto a flat shelf from x=90 to 140, then off the end
    s = surface(lambda x: 100.0 + abs(x - 60.0) if x < 90 else 130.0, 20, 140)
    kind, end = roll(s, 75.0, 5.0, 0.01, 20, 140)
    assert kind == FLAT and 90 <= end <= 140
    kind, end = roll(s, 45.0, 5.0, 0.01, 20, 140)
    assert kind == "off" and end < 20


def _apex_scene():
    """A steep-sided peak (a nose cone) on the floor: its top is a 45 deg apex at x=320."""
    b = SceneBuilder(W, H)
    yy, xx = np.mgrid[0:H, 0:W]
    b.mask("cone", (yy >= 200 + np.abs(xx - 320)) & (yy < 400) & (np.abs(xx - 320) < 120), label="cone")
    b.box("block", 450, 300, 590, 400, label="block")
    b.ground("floor", y=399.5, kind="floor")
    for o in b.objects:
        o["held_by"] = ["floor"]
        bx = o["box"]
        o["top_profile"] = top_profile(b.masks[o["id"]] > 0, (bx["x0"], bx["y0"], bx["x1"], bx["y1"]), n=240)
    return b


def _drop(target, x, y):
    plan = AnimationPlan.model_validate({
        "task_type": "insert", "targets": ["new_ball", target],
        "objects": [phys("new_ball", 0.1, 0.6, 0.1), phys("cone", 10.0, 0.6, 0.1, static=True),
                    phys("block", 10.0, 0.6, 0.1, static=True)],
        "insert": {"object_id": "new_ball", "label": "ball", "sprite": "primitive", "primitive": "sphere",
                   "size_px": 12.0, "position": {"x": x, "y": y}},
        "simulation": {"steps": 120}})
    plan.instruction = f"drop a ball on the {target}"
    return plan


def _rest_violations(report):
    return [v for v in report.violations if v.check == "lands_on" and v.unit == "deg"]


def test_a_ball_balanced_on_an_apex_is_caught_and_one_on_a_flat_top_passes():
    """The violation built in real pymunk: dropped exactly over the apex, the simulation's
    symmetry keeps the ball balanced on it; the check calls that, with the slope it needs
    and the nearest flat spot. Dropped on the flat block it rests, and passes."""
    b = _apex_scene()
    result = simulate(b.scene(), _drop("cone", 320.0, 150.0), b.masks)
    ball = result.trajectory.path("new_ball")
    assert abs(ball[-1].x - 320.0) < 0.5 and ball[-1].y < 200  # balanced on the apex, at rest
    [v] = _rest_violations(result.report)
    assert v.object_id == "new_ball" and "peak" in str(v.observed)
    assert v.limit == pytest.approx(allowed_deg(6.0, 2 * 0.008), abs=0.2) and "no spot flat" in v.hint
    good = simulate(b.scene(), _drop("block", 520.0, 250.0), b.masks)
    assert abs(good.trajectory.path("new_ball")[-1].y - 294.0) < 1.5  # on the block's top
    assert _rest_violations(good.report) == []


def test_the_planner_drops_where_a_ball_can_rest_and_off_an_apex_where_none_is():
    b = _apex_scene()
    wide = SceneBuilder(W, H)
    yy, xx = np.mgrid[0:H, 0:W]
    # a peak near the middle and a flat shoulder on the right: it lands on the shoulder
    wide.mask("rock", ((yy >= 200 + np.abs(xx - 300)) | ((xx >= 330) & (yy >= 230))) & (yy < 400)
              & (xx > 180) & (xx < 470), label="rock")
    wide.ground("floor", y=399.5, kind="floor")
    for sb in (b, wide):
        for o in sb.objects:
            bx = o["box"]
            o["top_profile"] = top_profile(sb.masks[o["id"]] > 0, (bx["x0"], bx["y0"], bx["x1"], bx["y1"]), n=240)
    p = plan_instruction(wide.scene(), "drop a ball on the rock").plan
    r = p.insert.size_px / 2
    assert 330 + r - 1.5 <= p.insert.position.x <= 470 - r  # its footprint on the shoulder, to a pixel
    # only a cone: not on its apex (where only a symmetric simulation keeps it), but on a
    # face clear of it: the ball rolls off and ends on the floor
    p = plan_instruction(b.scene(), "drop a ball on the cone").plan
    assert abs(p.insert.position.x - 320.5) >= 3.0
    end = simulate(b.scene(), p, b.masks).trajectory.path("new_ball")[-1]
    assert end.y > 399.5 - p.insert.size_px and abs(end.x - 320.0) > 100


def test_a_ball_on_a_shelf_may_roll_when_a_lighter_ball_lands_on_its_shoulder():
    """A round target held by the shelf alone rolls when hit (nothing else holds it): not the
    'shoved target' a rocket on its pad would be. The dropped ball rolls off it (a ball's
    top is no landing spot) and the planner sends it towards the picture's middle."""
    b = SceneBuilder(W, H).disk("big_ball", 120, 380, 20, label="big ball", material="rubber")
    b.ground("shelf", y=400.5, kind="shelf", x0=0.0, x1=600.0)
    b.objects[0]["held_by"], b.objects[0]["shape"] = ["shelf"], "round"
    bx = b.objects[0]["box"]
    b.objects[0]["top_profile"] = top_profile(b.masks["big_ball"] > 0, (bx["x0"], bx["y0"], bx["x1"], bx["y1"]), n=40)
    p = plan_instruction(b.scene(), "drop a marble on the big ball").plan
    assert p.insert.position.x > 120.5  # off its top, on the side away from the frame's near edge
    result = simulate(b.scene(), p, b.masks)
    on_shelf = [s for s in result.trajectory.path(p.insert.object_id) if abs(s.y - (400.0 - p.insert.size_px / 2)) < 2]
    assert on_shelf and on_shelf[0].x > 140  # rolled off it to the right, onto the shelf
    assert not [v for v in result.report.violations if v.check == "lands_on" and v.object_id == "big_ball"]


def test_the_colour_word_picks_which_book_it_lands_on():
    from physlayer_agent.physics.outcome import intent_for

    b = SceneBuilder(W, H).box("red_book", 100, 370, 300, 400, label="red book")
    b.box("blue_book", 120, 340, 260, 370, label="blue book").ground("floor", y=400.5, kind="floor")
    assert intent_for(b.scene(), "drop a rock on the red book").lands_on == "red_book"
    assert intent_for(b.scene(), "drop a rock on the blue book").lands_on == "blue_book"


def _ball_on(b, x, y, steps=150):
    """A stone ball (rolling resistance 0.25) put on something at (x, y); its path."""
    plan = AnimationPlan.model_validate({
        "task_type": "insert", "targets": ["new_ball"],
        "objects": [{**phys("new_ball", 0.2, 0.6, 0.1), "material": "stone"},
                    *[phys(o["id"], 10.0, 0.6, 0.1, static=True) for o in b.objects]],
        "insert": {"object_id": "new_ball", "label": "ball", "sprite": "primitive", "primitive": "sphere",
                   "size_px": 16.0, "position": {"x": x, "y": y}},
        "simulation": {"steps": steps}})
    plan.instruction = "drop a ball"
    traj = simulate(b.scene(), plan, b.masks).trajectory
    return [(f.time_s, s) for f in traj.frames for s in f.objects if s.id == "new_ball"]


@pytest.mark.parametrize("deg, stays", [(15.0, True), (30.0, False)])
def test_rolling_resistance_holds_a_ball_on_a_slope_only_within_it(deg, stays):
    """Stone on wood: c = 0.25 + 0.005. The brake slows a rolling body by c g (the flat-floor
    test above); gravity drives a rolling disc (I = m r^2 / 2) down a slope at 2/3 g sin(theta),
    so it holds while 2/3 sin(theta) < c: up to 22.5 deg. Braked in every sub-step, a held ball
    does not creep (braked once a step it crept by what gravity moved it within the step)."""
    b = SceneBuilder(W, H)
    yy, xx = np.mgrid[0:H, 0:W]
    b.mask("ramp", (yy >= 300 - np.tan(math.radians(deg)) * (xx - 100)) & (yy < 400) & (xx > 100) & (xx < 500),
           label="ramp", material="wood")
    b.ground("floor", y=399.5, kind="floor")
    x = 400.0
    top = 300 - math.tan(math.radians(deg)) * (x - 100)
    path = _ball_on(b, x, top - 8 / math.cos(math.radians(deg)) - 1.0)
    settled = [s for t, s in path if t >= 1.0]
    moved = math.hypot(settled[-1].x - settled[0].x, settled[-1].y - settled[0].y)
    assert (moved < 0.5) == stays, moved


def test_a_ball_on_a_corner_past_its_centre_rolls_off():
    """A corner is no face to press into: the stone ball whose centre is just past the book's
    end (its box ends at x = 400) rolls off it, though the contact's slope there (~7 deg) is
    well within its rolling resistance: without the corner rule it stayed perched."""
    b = SceneBuilder(W, H).box("book", 200, 370, 400, 400, label="book", material="paper")
    b.ground("floor", y=399.5, kind="floor")
    _, end = _ball_on(b, 401.0, 360.0)[-1]
    assert end.y > 385 and end.x > 405  # on the floor beside the book
