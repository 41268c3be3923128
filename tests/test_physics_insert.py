"""Inserted objects on photographed things: where they drop, how they roll, what they may move.

Given a target's outline (its mask's top profile), when the offline planner drops a thing on
it, then the thing starts inside the picture over the target's visible upper surface. Given a
ball rolling on a floor, then rolling resistance stops it after v^2 / (2 c g). Given a target
held still by the t=0 settle (its support is unseen), then a much lighter ball bounces off it
and a heavy one lets it go. And the outcome check catches a light drop that shoves or topples
its target.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from _physics_scenes import SceneBuilder, phys

from physlayer_agent.materials import rolling_resistance
from physlayer_agent.perception.support_graph import top_profile
from physlayer_agent.physics import simulate
from physlayer_agent.physics.world import ROLL_SURFACE
from physlayer_agent.planning.rule_planner import plan_instruction
from physlayer_agent.schema.plan import AnimationPlan

W, H = 640, 480


def _sim(scene, plan, masks):
    r = simulate(scene, plan, masks)
    return r.trajectory, r.report


def _obj(b, oid):
    return next(o for o in b.objects if o["id"] == oid)


def _with_profiles(b):
    for o in b.objects:
        bx = o["box"]
        o["top_profile"] = top_profile(b.masks[o["id"]] > 0, (bx["x0"], bx["y0"], bx["x1"], bx["y1"]))
    return b


def drop_plan(target, x, y, mass=0.1, size=20.0, *, target_mass=2.0, omega=0.0, label="ball"):
    plan = AnimationPlan.model_validate({
        "task_type": "insert", "targets": ["new_ball", target],
        "objects": [phys("new_ball", mass, 0.6, 0.3), phys(target, target_mass, 0.5, 0.2, omega=omega)],
        "insert": {"object_id": "new_ball", "label": label, "size_px": size, "position": {"x": x, "y": y}}})
    plan.instruction = f"drop a {label} on the {target}"
    return plan


def test_top_profile_follows_the_mask_not_the_box():
    b = SceneBuilder(W, H).box("step", 100, 200, 340, 400)
    m = b.masks["step"] > 0
    m[200:300, 220:340] = False  # an L: the right half is 100 px lower
    prof = top_profile(m, (100, 200, 340, 400), n=12)
    assert prof[:6] == [200.0] * 6 and prof[6:] == [300.0] * 6
    assert top_profile(m[:, :50], (0, 0, 50, 480)) == []


def test_a_drop_starts_in_the_picture_over_the_targets_visible_top():
    """A cat-like outline whose head runs into the frame's top on the left: the ball is dropped
    where its top is seen, from inside the picture, with room to fall."""
    b = SceneBuilder(W, H)
    m = (b.box("cat", 100, 0, 500, 480).masks["cat"] > 0)
    m[0:200, 320:500] = False  # the right part (its back) is lower: its top at row 200
    b.masks["cat"] = m.astype("uint8") * 255
    b.ground("floor", y=479.5, kind="floor")
    _with_profiles(b)
    p = plan_instruction(b.scene(), "drop a ball on the cat").plan
    assert p is not None and p.insert is not None
    r = p.insert.size_px / 2
    assert 320 + r <= p.insert.position.x <= 500 - r  # over the seen top, the ball's width on it
    assert r <= p.insert.position.y <= 200 - 2 * r  # inside the picture, above the top
    # where no top is seen at all, it says so instead of pretending
    b2 = _with_profiles(SceneBuilder(W, H).box("cat", 100, 0, 500, 480).ground("floor", y=479.5, kind="floor"))
    res = plan_instruction(b2.scene(), "drop a ball on the cat")
    assert any("picture's edge" in n for n in res.notes)


def test_the_new_thing_is_sized_by_a_target_of_known_height():
    """A 20 m temple 400 px tall is 20 px/m at the target, whatever a guessed depth says: a
    10 cm rock is the 6 px minimum, not a boulder."""
    b = SceneBuilder(W, H, focal=500.0).box("temple", 100, 80, 500, 480, label="temple", depth=0.5)
    b.ground("floor", y=479.5, kind="floor")
    p = plan_instruction(_with_profiles(b).scene(), "drop a rock on the temple").plan
    assert p.insert.size_px == pytest.approx(6.0)
    cat = SceneBuilder(W, H).box("cat", 100, 180, 400, 480, label="cat", depth=0.5).ground("f", y=479.5, kind="floor")
    p = plan_instruction(_with_profiles(cat).scene(), "drop a tennis ball on the cat").plan
    assert p.insert.size_px == pytest.approx(0.067 * 300 / 0.3, rel=0.02)  # a cat is ~0.3 m tall


def test_rolling_resistance_stops_a_ball_after_v2_over_2cg():
    b = SceneBuilder(W, H).disk("ball", 100, 380, 20, label="rubber ball")
    b.ground("floor", y=400.5, kind="floor")
    _obj(b, "ball")["held_by"] = ["floor"]
    ppm = 200.0
    v = 0.8  # m/s, rolling (omega = v / r, clockwise on screen for a roll to the right)
    plan = AnimationPlan.model_validate({
        "task_type": "control", "targets": ["ball"], "control": {"actions": []},
        "objects": [phys("ball", 0.2, 0.9, 0.1, v=(v, 0.0, 0.0), omega=v * ppm / 20.0)],
        "simulation": {"px_per_m": ppm, "steps": 240}})
    plan.instruction = "roll the ball to the right"
    traj, _ = _sim(b.scene(), plan, b.masks)
    xs = [s.x for f in traj.frames for s in f.objects if s.id == "ball"]
    c = rolling_resistance("rubber") + ROLL_SURFACE
    expected = (v * ppm) ** 2 / (2 * c * 9.81 * ppm)
    assert xs[-1] - xs[0] == pytest.approx(expected, rel=0.15)
    assert abs(xs[-1] - xs[-10]) < 0.5  # at rest, not creeping


def _post_scene():
    """A tall post held still by the settle: the pad under it is not seen (airborne)."""
    b = SceneBuilder(W, H).box("post", 300, 150, 340, 420, label="post")
    b.ground("floor", y=479.5, kind="floor")
    _obj(b, "post")["held_static"] = True
    return _with_profiles(b)


@pytest.mark.parametrize("mass, stays", [(0.1, True), (5.0, False)])
def test_a_held_target_is_let_go_only_by_something_of_comparable_mass(mass, stays):
    b = _post_scene()
    traj, report = _sim(b.scene(), drop_plan("post", 326, 100, mass=mass), b.masks)
    post = [s for f in traj.frames for s in f.objects if s.id == "post"]
    moved = math.hypot(post[-1].x - post[0].x, post[-1].y - post[0].y)
    assert (moved < 0.5) == stays
    if stays:
        assert [v for v in report.violations if v.check == "lands_on"] == []


def test_a_light_drop_that_topples_its_target_is_caught():
    """The violation built: the post turns (a spin the plan gives it) as the ball lands."""
    b = _post_scene()
    _obj(b, "post")["held_static"] = False
    _obj(b, "post")["held_by"] = ["floor"]
    b.supports[0]["segment"]["a"]["y"] = b.supports[0]["segment"]["b"]["y"] = 420.5
    _, report = _sim(b.scene(), drop_plan("post", 326, 100, omega=1.5), b.masks)
    v = next(v for v in report.violations if v.check == "lands_on" and v.object_id == "post")
    assert "turned" in str(v.observed) and float(v.limit) == pytest.approx(0.01 * W)
    # a heavy thing dropped on it may move it: no such violation
    _, heavy = _sim(b.scene(), drop_plan("post", 326, 100, mass=5.0, omega=1.5), b.masks)
    assert not [v for v in heavy.violations if v.check == "lands_on" and v.object_id == "post"]


def test_a_jolt_under_a_held_body_does_not_let_it_go_but_a_lasting_move_does():
    """A cup held still by the settle stands on a plank: a heavy rock landing on the plank's
    end bounces it (a jolt: the cup stays held); the plank pushed away lets the cup go."""
    b = SceneBuilder(W, H).box("plank", 200, 380, 440, 400, label="plank").box("cup", 300, 340, 330, 380, label="cup")
    b.ground("floor", y=400.5, kind="floor")
    _obj(b, "plank")["held_by"] = ["floor"]
    cup = _obj(b, "cup")
    cup["held_by"], cup["held_static"] = ["plank"], True
    _with_profiles(b)
    traj, _ = _sim(b.scene(), drop_plan("plank", 428, 100, mass=10.0, size=20.0, target_mass=0.1), b.masks)
    plank = [s for f in traj.frames for s in f.objects if s.id == "plank"]
    assert max(abs(s.y - plank[0].y) for s in plank) > 2.0  # the plank did jolt
    cups = [s for f in traj.frames for s in f.objects if s.id == "cup"]
    assert max(math.hypot(s.x - cups[0].x, s.y - cups[0].y) for s in cups) < 0.5
    push = AnimationPlan.model_validate({
        "task_type": "control", "targets": ["plank"], "objects": [phys("plank", 0.5, 0.5, 0.2, v=(1.5, 0.0, 0.0))],
        "control": {"actions": []}})
    push.instruction = "push the plank to the right"
    b.supports[0]["friction"] = 0.1  # it slides far: the cup, let go, rides along or falls off
    traj, _ = _sim(b.scene(), push, b.masks)
    cups = [s for f in traj.frames for s in f.objects if s.id == "cup"]
    assert max(math.hypot(s.x - cups[0].x, s.y - cups[0].y) for s in cups) > 5.0


def test_only_what_the_action_sets_moving_lets_a_held_body_go():
    """A box the photo shows in mid-air drops by itself onto the held post: the post stays;
    the same box thrown by the plan knocks it loose."""
    b = _post_scene().box("box", 300, 60, 340, 100, label="box").box("stone", 500, 440, 520, 460, label="stone")
    _obj(b, "stone")["held_by"] = ["floor"]
    scene = b.scene()
    plan = {"task_type": "control", "targets": ["stone"], "objects": [phys("box", 5.0), phys("post", 2.0)],
            "control": {"actions": []}, "simulation": {"steps": 60}}
    post = simulate(scene, plan, b.masks).trajectory.path("post")
    assert max(abs(s.y - post[0].y) + abs(s.x - post[0].x) for s in post) < 0.5
    thrown = {**plan, "objects": [phys("box", 5.0, v=(0.0, 1.0, 0.0)), phys("post", 2.0)]}
    post = simulate(scene, thrown, b.masks).trajectory.path("post")
    assert max(abs(s.y - post[0].y) + abs(s.x - post[0].x) for s in post) > 2.0


def test_a_drop_is_not_aimed_where_a_neighbour_of_its_layer_reaches_higher():
    """A low box with a tall post standing over its left half (the same layer): the ball is
    dropped over the box's right half, where the box is the first thing below it."""
    b = SceneBuilder(W, H).box("box", 200, 300, 400, 400, label="box").box("post", 180, 100, 300, 400, label="post")
    b.ground("floor", y=400.5, kind="floor")
    # both outlines cover the box's left half (the post stands in front of it, touching)
    _with_profiles(b)
    p = plan_instruction(b.scene(), "drop a ball on the box").plan
    r = p.insert.size_px / 2
    assert p.insert.position.x - r > 300 and p.insert.position.x + r <= 400


def test_a_throw_from_near_the_top_edge_stays_in_the_picture_and_hits():
    """A bottle on a high shelf: the ball is thrown from the far side at about its height, near
    the picture's top. A 0.6 s lob would rise vy0^2/2g = g T^2/8 = 0.44 m above the start and
    leave through the top; the flight is shortened until the arc's top stays in the picture."""
    from physlayer_agent.planning.insertion import G, _flight_under_top

    t = _flight_under_top(0.6, 0.0, 0.1)
    assert G * t * t / 8 <= 0.1 < G * (t / 0.85) ** 2 / 8  # the longest of the tried times that fits
    assert _flight_under_top(0.6, 3.0, 0.0) == 0.6  # thrown down onto it: the arc never rises
    b = SceneBuilder(W, H).box("bottle", 420, 40, 440, 100, label="yellow bottle")
    b.ground("shelf", y=99.5, kind="shelf", x0=360, x1=640).ground("floor", y=479.5, kind="floor")
    _obj(b, "bottle")["held_by"] = ["shelf"]
    _with_profiles(b)
    p = plan_instruction(b.scene(), "throw a ball at the yellow bottle").plan
    assert p is not None and p.insert is not None
    traj, report = _sim(b.scene(), p, b.masks)
    ys = [s.y for f in traj.frames for s in f.objects if s.id == p.insert.object_id]
    assert min(ys) >= 0, min(ys)  # never above the picture
    ball = [v for v in report.violations if v.object_id == p.insert.object_id]
    assert not [v for v in ball if v.check in ("left_frame", "collision")], ball


@pytest.mark.parametrize("nearer, hidden", [(True, True), (False, False)])
def test_a_thing_that_lands_behind_a_nearer_object_is_not_seen(nearer, hidden):
    """A box on the floor and, in another layer, a tall panel whose outline covers the box's
    top. Nearer the camera, the panel hides the ball that lands on the box for the whole
    video -- what was asked happened, but nobody sees it; farther away, it is behind the ball."""
    b = SceneBuilder(W, H, layers=[{"index": 0, "depth_min": 0, "depth_max": 3.0},
                                   {"index": 1, "depth_min": 3.0, "depth_max": 9.0}])
    b.box("box", 280, 380, 380, 440, label="box", depth=4.0, layer=1)
    b.box("panel", 250, 200, 420, 479, label="panel", depth=2.0 if nearer else 6.0, layer=0 if nearer else 1)
    b.ground("floor", y=439.5, kind="floor", layers=(1,)).ground("floor0", y=479.5, kind="floor", layers=(0,))
    _obj(b, "box")["held_by"] = ["floor"]
    _obj(b, "panel")["held_by"] = ["floor0"]
    _obj(b, "panel")["held_static"] = True
    _with_profiles(b)
    plan = drop_plan("box", 330, 340, mass=0.1, size=16.0)
    plan.insert.depth = 4.0  # the box's depth: it falls in the box's layer
    plan.objects.append(AnimationPlan.model_validate({"task_type": "remove", "targets": ["panel"], "remove": {
        "object_ids": ["panel"]}, "objects": [phys("panel", 5.0, 0.5, 0.2, static=True)]}).objects[0])
    _, report = _sim(b.scene(), plan, b.masks)
    seen = [v for v in report.violations if v.check == "stays_visible" and v.object_id == "new_ball"]
    assert bool(seen) is hidden, report.violations
    if hidden:
        assert "'panel'" in seen[0].hint and seen[0].unit == "s" and float(seen[0].observed) < 1.0


@pytest.mark.parametrize("vx, hidden", [(-2.0, True), (2.0, False)])
def test_a_box_pushed_behind_a_nearer_panel_is_not_seen_to_move(vx, hidden):
    """Pushed left, the box slides on behind a nearer panel that covers it wholly: nobody sees
    the push; pushed right, into the open, it is seen."""
    from _physics_scenes import control_plan

    b = SceneBuilder(W, H, layers=[{"index": 0, "depth_min": 0, "depth_max": 3.0},
                                   {"index": 1, "depth_min": 3.0, "depth_max": 9.0}])
    b.box("box", 300, 400, 340, 440, label="box", depth=4.0, layer=1)
    b.box("panel", 40, 250, 290, 479, label="panel", depth=2.0, layer=0)
    b.ground("floor", y=439.5, kind="floor", layers=(1,)).ground("floor0", y=479.5, kind="floor", layers=(0,))
    _obj(b, "box")["held_by"] = ["floor"]
    _obj(b, "panel")["held_by"] = ["floor0"]
    plan = control_plan(["box"], [phys("box", 1.0, 0.3, 0.2), phys("panel", 5.0, 0.5, 0.2, static=True)],
                        [{"object_id": "box", "kind": "velocity", "vector": {"x": vx, "y": 0, "z": 0}}])
    plan.instruction = f"push the box to the {'left' if vx < 0 else 'right'}"
    _, report = _sim(b.scene(), plan, b.masks)
    seen = [v for v in report.violations if v.check == "stays_visible" and v.object_id == "box"]
    assert bool(seen) is hidden, report.violations


def _on_a_shelf(oid, box, label, shelf_x0):
    """``oid`` standing on a shelf (row 200, from ``shelf_x0`` to 560) above a floor."""
    b = SceneBuilder(W, H).box(oid, *box, label=label)
    b.ground("shelf", y=199.5, kind="shelf", x0=shelf_x0, x1=560).ground("floor", y=479.5, kind="floor")
    _obj(b, oid)["held_by"] = ["shelf"]
    return _with_profiles(b)


def test_make_it_fall_pushes_a_thing_off_the_shelf_it_stands_on():
    """'make the bottle fall': it stands on a shelf, so it can only fall over an edge -- the
    planner pushes it off the nearer end and it drops to the floor (it used to wait for a fall
    that nothing allowed, and fail three times)."""
    b = _on_a_shelf("bottle", (200, 140, 220, 200), "yellow bottle", 150)
    res = plan_instruction(b.scene(), "make the bottle fall")
    assert res.plan is not None and "off shelf" in res.plan.rationale
    traj, report = _sim(b.scene(), res.plan, b.masks)
    ys = [s.y for f in traj.frames for s in f.objects if s.id == "bottle"]
    assert ys[-1] - ys[0] > 200  # on the floor
    assert report.passed, report.violations


def test_a_box_that_cuts_an_object_leaves_its_top_unseen_there():
    """GrabCut keeps nothing outside the given box: a mask that reaches the box's top row was
    cut there (a temple's upper tiers above the box), so that straight line is no top."""
    from physlayer_agent.perception.support_graph import CUT

    m = np.zeros((H, W), bool)
    m[81:300, 100:200] = True  # cut along the box top (row 80) in the middle ...
    m[120:300, 60:100] = True  # ... its eaves lower down are seen
    prof = top_profile(m, (60, 81, 200, 300), n=14, cut_row=80)
    assert prof[:4] == [120.0] * 4 and set(prof[4:]) == {CUT}
    assert top_profile(m, (60, 81, 200, 300), n=14)[4:] == [81.0] * 10  # without the box: a top


def _floating_scene(profile_row):
    """A roof-like block whose photographed top (its top profile) is ``profile_row`` px below
    the outline the simulation gives it."""
    b = SceneBuilder(W, H).box("roof", 250, 300, 410, 440, label="roof")
    b.ground("floor", y=439.5, kind="floor")
    _obj(b, "roof")["held_by"] = ["floor"]
    _with_profiles(b)
    _obj(b, "roof")["top_profile"] = [300.0 + profile_row] * len(_obj(b, "roof")["top_profile"])
    return b


@pytest.mark.parametrize("row, floats", [(0.0, False), (14.0, True)])
def test_a_thing_resting_above_the_top_the_photo_shows_is_caught(row, floats):
    b = _floating_scene(row)
    _, report = _sim(b.scene(), drop_plan("roof", 330, 250, size=12.0, target_mass=5.0), b.masks)
    hit = [v for v in report.violations if v.check == "lands_on" and "above" in str(v.observed)]
    assert bool(hit) is floats, report.violations


def test_a_thing_resting_on_the_line_its_targets_box_cut_is_caught():
    from physlayer_agent.perception.support_graph import CUT

    b = _floating_scene(0.0)
    _obj(b, "roof")["top_profile"] = [CUT] * len(_obj(b, "roof")["top_profile"])
    _, report = _sim(b.scene(), drop_plan("roof", 330, 250, size=12.0, target_mass=5.0), b.masks)
    assert any(v.check == "lands_on" and "box" in str(v.observed) for v in report.violations), report.violations


def test_roll_a_ball_along_the_shelf_starts_on_it_and_rolls_along_it():
    """No object named, a surface is: the ball is set on the shelf's left end and rolls right
    along it, stopping against the box that stands on it (it was dropped from the top of the
    picture, fell 6 px onto the shelf and lay there, failing three times)."""
    b = _on_a_shelf("box", (420, 140, 470, 200), "box", 100)
    res = plan_instruction(b.scene(), "roll a ball along the shelf")
    assert res.plan is not None and "rolled along shelf" in res.plan.rationale
    assert res.plan.insert.position.x < 130  # at the shelf's left end, on it
    traj, report = _sim(b.scene(), res.plan, b.masks)
    ball = [s for f in traj.frames for s in f.objects if s.id == res.plan.insert.object_id]
    assert ball[-1].x - ball[0].x > 100 and abs(ball[-1].y - ball[0].y) < 3  # along it, still on it
    assert ball[-1].x < 420  # the box stops it
    assert report.passed, report.violations
