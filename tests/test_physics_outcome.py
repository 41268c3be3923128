"""Outcome checks: each fires on a built violation and stays quiet on the right outcome.

Given scenes built from masks (a box on a floor, a pyramid, a book on a shelf, a candle on a
book), when a plan is simulated with the instruction it answers, then the checks judge what
the user would see -- from the instruction and the support graph, not the plan's own
expectations. Numbers are checked against analytic solutions (a sliding box stops after
v0^2 / (2 mu g); a body coasting in a top view leaves the frame at (W - x0) / v).
"""

from __future__ import annotations

import math

import pytest
from _physics_scenes import SceneBuilder, control_plan, phys

from physlayer_agent.physics import simulate
from physlayer_agent.physics.outcome import intent_for, outcome_checks
from physlayer_agent.schema.intent import Intent

W, H = 640, 480
S = max(W, H)
TWO_LAYERS = [{"index": 0, "depth_min": 0, "depth_max": 2.5}, {"index": 1, "depth_min": 2.5, "depth_max": 9}]


def names(report):
    return {str(v.check) for v in report.violations}


def outcome(report):
    """Only the outcome checks' violations."""
    return [v for v in report.violations if v.check in {"bystander", "pass_through", "asked_motion", "stays_visible",
                                                        "removed_support", "lands_on", "verb_speed"}]


def held(builder, oid, *by):
    next(o for o in builder.objects if o["id"] == oid)["held_by"] = list(by)
    return builder


def floor_scene():
    b = SceneBuilder(W, H)
    b.box("box", 100, 340, 160, 400, label="wooden box").box("cup", 450, 350, 490, 400, label="white cup")
    b.ground("floor", y=399.5, kind="floor")  # radius 0.5: flush with the masks' last row
    return held(held(b, "box", "floor"), "cup", "floor")


def push(oid, vx, instruction, friction=0.5, **sim):
    plan = control_plan([oid], [phys(oid, 1.0, friction, 0.2)],
                        [{"object_id": oid, "kind": "velocity", "vector": {"x": vx, "y": 0, "z": 0}}], **sim)
    plan.instruction = instruction
    return plan


def test_a_right_push_passes_every_outcome_check():
    b = floor_scene()
    report = simulate(b.scene(), push("box", -1.2, "push the box to the left"), b.masks).report
    assert "asked_motion" in report.checks_run and "bystander" in report.checks_run
    assert outcome(report) == []


def test_a_push_the_wrong_way_is_not_what_was_asked():
    b = floor_scene()
    report = simulate(b.scene(), push("box", 1.2, "push the box to the left"), b.masks).report
    v = next(v for v in report.violations if v.check == "asked_motion")
    assert v.object_id == "box" and v.needed is not None and v.needed.x == pytest.approx(-1.0)
    assert v.limit == pytest.approx(0.05 * S) and v.unit == "px"


def test_asked_distance_matches_the_sliding_box_analytically():
    """A box launched at v0 on a floor with friction mu_box * mu_floor stops after
    v0^2 / (2 mu g): the check's observed distance is that number, and it is short of 5 % of S."""
    b = floor_scene()
    v0, mu = 0.5, 0.5 * 1.0  # the builder's floor has friction 1.0; pymunk multiplies the two
    result = simulate(b.scene(), push("box", -v0, "push the box to the left"), b.masks)
    traj, report = result.trajectory, result.report
    analytic = v0**2 / (2 * mu * 9.81) * traj.px_per_m
    v = next(v for v in report.violations if v.check == "asked_motion")
    assert float(v.observed) == pytest.approx(analytic, rel=0.1)
    assert analytic < 0.05 * S


def test_a_bystander_that_nothing_touched_may_not_move():
    """The cup has lost its floor (a support of another layer only): it drops although nothing
    moving touched it."""
    b = SceneBuilder(W, H)
    b.box("box", 100, 340, 160, 400, label="wooden box", layer=0)
    b.box("cup", 450, 350, 490, 400, label="white cup", layer=1)
    b.ground("floor", y=400.5, kind="floor", layers=[0])
    held(b, "box", "floor")
    report = simulate(b.scene(), push("box", -1.2, "push the box to the left"), b.masks).report
    v = next(v for v in report.violations if v.check == "bystander")
    assert v.object_id == "cup" and float(v.observed) > 0.005 * S and v.limit == pytest.approx(0.005 * S)


def test_a_bystander_hit_by_the_target_may_move():
    b = floor_scene()
    result = simulate(b.scene(), push("box", 6.0, "push the box to the right hard"), b.masks)
    traj, report = result.trajectory, result.report
    cup = traj.path("cup")
    assert cup[-1].x - cup[0].x > 0.005 * S  # it was hit and moved
    assert [v for v in report.violations if v.check == "bystander"] == []


def test_a_pyramid_that_collapses_by_itself_is_caught():
    """Three blocks: the top one is in another layer than the two it stands on (a split
    contact group), so it falls through them while the user only pushed a ball."""
    b = SceneBuilder(W, H, layers=TWO_LAYERS)
    b.box("block_1", 300, 360, 360, 400, label="block", layer=0)
    b.box("block_2", 362, 360, 422, 400, label="block", layer=0)
    b.box("block_3", 331, 319, 391, 359, label="block", layer=1, depth=3.0)
    b.disk("ball", 200, 380, 20, label="red ball", layer=0)
    b.ground("floor", y=400.5, kind="floor")
    for o in ("block_1", "block_2", "ball"):
        held(b, o, "floor")
    held(b, "block_3", "block_1", "block_2")
    report = simulate(b.scene(), push("ball", -0.3, "roll the ball to the left"), b.masks).report
    found = {(v.check, v.object_id) for v in report.violations}
    assert ("pass_through", "block_3") in found and ("bystander", "block_3") in found
    # the same pyramid in one layer stands
    for o in b.objects:
        o["layer"], o["depth"] = 0, 2.0
    report = simulate(b.scene(), push("ball", -0.3, "roll the ball to the left"), b.masks).report
    assert outcome(report) == []


def test_a_book_through_its_shelf_is_caught_and_a_ball_in_front_of_it_is_free():
    b = SceneBuilder(W, H, layers=TWO_LAYERS)
    b.box("book", 200, 200, 260, 250, label="blue book", layer=1, depth=3.0)
    b.disk("ball", 400, 150, 15, label="red ball", layer=0)
    b.ground("shelf", y=250.5, kind="shelf", layers=[0], x0=100, x1=500)  # misses the book's layer
    b.ground("floor", y=470.5, kind="floor")
    held(b, "book", "shelf")
    held(b, "ball")  # airborne, in front of the shelf
    plan = control_plan(["ball"], [phys("ball", 0.3, 0.5, 0.3)], [])
    plan.instruction = "drop the ball"
    report = simulate(b.scene(), plan, b.masks).report
    found = {(v.check, v.object_id) for v in report.violations}
    assert ("pass_through", "book") in found
    assert ("pass_through", "ball") not in found and ("asked_motion", "ball") not in found


def test_a_push_that_leaves_at_once_is_too_fast_and_frame_times_do_not_matter():
    """Top view, no friction: the box coasts and leaves at t = (W - x_right) / v, whatever the
    frames sampled; a push may not leave within 0.3 s."""
    b = SceneBuilder(W, H, view="top").box("box", 500, 200, 560, 260, label="wooden box").table()
    for frames in (None, 16):
        sim = {"frames": frames} if frames else {}
        result = simulate(b.scene(), push("box", 4.0, "push the box to the right", **sim), b.masks)
        traj, report = result.trajectory, result.report
        v = next(v for v in report.violations if v.check == "verb_speed")
        centre = 530.0
        t_exit = (W - centre) / (4.0 * traj.px_per_m)
        assert t_exit < 0.3 and v.time_s == pytest.approx(t_exit, abs=0.01)
        assert "stays_visible" in names(report)


def test_off_the_table_allows_leaving_but_not_within_a_third_of_a_second():
    b = SceneBuilder(W, H, view="top").box("box", 300, 200, 360, 260, label="wooden box")
    slow = simulate(b.scene(), push("box", 0.9, "push the box off the table"), b.masks).report
    assert not {"stays_visible", "verb_speed"} & names(slow)
    fast = simulate(b.scene(), push("box", 30.0, "push the box off the table"), b.masks).report
    assert "verb_speed" in names(fast) and "stays_visible" not in names(fast)


def test_gently_is_slower_than_hard():
    b = floor_scene()
    gentle_fast = simulate(b.scene(), push("box", -3.0, "gently push the box to the left"), b.masks).report
    assert "verb_speed" in names(gentle_fast)
    hard_slow = simulate(b.scene(), push("box", -0.9, "push the box hard to the left"), b.masks).report
    assert "verb_speed" in names(hard_slow)
    gentle_ok = simulate(b.scene(), push("box", -0.9, "gently push the box to the left"), b.masks).report
    assert "verb_speed" not in names(gentle_ok)


def candle_scene():
    b = SceneBuilder(W, H)
    b.box("book", 250, 360, 390, 400, label="blue book").box("candle", 300, 280, 330, 359, label="white candle")
    b.ground("table", y=400.5, kind="table")
    return held(held(b, "book", "table"), "candle", "book")


def remove_plan(*static):
    from physlayer_agent.schema.plan import AnimationPlan

    plan = AnimationPlan.model_validate({"task_type": "remove", "targets": ["book"], "remove": {"object_ids": ["book"]},
                                         "objects": [phys("candle", 0.3, 0.5, 0.2, static="candle" in static)]})
    plan.instruction = "remove the book"
    return plan


def test_removing_the_book_drops_the_candle_and_a_plan_cannot_pin_it():
    b = candle_scene()
    report = simulate(b.scene(), remove_plan(), b.masks).report
    assert outcome(report) == []
    pinned = simulate(b.scene(), remove_plan("candle"), b.masks).report
    v = next(v for v in pinned.violations if v.check == "removed_support")
    assert v.object_id == "candle" and v.limit == pytest.approx(min(0.05 * S, 0.5 * 40))


def insert_plan(x):
    from physlayer_agent.schema.plan import AnimationPlan

    plan = AnimationPlan.model_validate({
        "task_type": "insert", "targets": ["ball_new"], "objects": [phys("ball_new", 0.2, 0.6, 0.3)],
        "insert": {"object_id": "ball_new", "label": "rubber ball", "size_px": 30, "position": {"x": x, "y": 200}}})
    plan.instruction = "drop a ball on the book"
    return plan


def test_an_insert_must_land_on_its_target():
    b = candle_scene()
    good = simulate(b.scene(), insert_plan(360), b.masks).report
    assert [v for v in good.violations if v.check == "lands_on"] == []
    missed = simulate(b.scene(), insert_plan(560), b.masks).report
    v = next(v for v in missed.violations if v.check == "lands_on")
    assert v.needed is not None and v.needed.x < 0 and float(v.limit) == pytest.approx(320 - 560, abs=1)


def test_the_intent_comes_from_the_words_not_the_plan():
    b = floor_scene()
    scene = b.scene()
    i = intent_for(scene, "gently push the wooden box toward the cup")
    assert (i.task, i.targets, i.verb, i.toward, i.leave_ok) == ("control", ["box"], "push", "cup", False)
    assert i.strength < 1
    assert intent_for(scene, "kick the box off the table").leave_ok
    assert intent_for(scene, "push the cup away").leave_ok
    assert not intent_for(scene, "push the cup away from the box").leave_ok
    assert intent_for(scene, "push the cup away from the box").away_from == "box"
    d = intent_for(scene, "slide the box to the right").direction
    assert (d.x, d.y, d.z) == (1, 0, 0)
    # a plan that says the motion may leave the frame relaxes nothing: the checks never read it
    plan = push("box", 4.0, "push the box to the left", allow_leave_frame=True)
    result = simulate(scene, plan, b.masks)
    traj, report = result.trajectory, result.report
    assert {"asked_motion"} <= names(report)
    left = Intent(task="control", verb="push", targets=["box"], direction={"x": -1, "y": 0, "z": 0})
    direct = outcome_checks(scene, left, traj)
    assert direct and not math.isnan(float(direct[0].observed))


def test_a_line_along_the_removed_books_top_does_not_hold_the_candle():
    """Perception may find the book's own top edge as a 'shelf': it goes with the book, so a
    candle that stays up on it after the book is removed is caught."""
    b = candle_scene()
    b.ground("edge_1", y=359.5, kind="shelf", x0=250, x1=390)
    b.supports[-1]["source"] = "detected"
    held(b, "candle", "book", "edge_1")
    report = simulate(b.scene(), remove_plan(), b.masks).report
    v = next(v for v in report.violations if v.check == "removed_support")
    assert v.object_id == "candle" and float(v.observed) < 1.0


def test_off_the_table_means_it_must_fall():
    b = SceneBuilder(W, H)
    b.box("box", 300, 260, 360, 300, label="wooden box")
    b.ground("table", y=299.5, kind="table", x0=100, x1=500).ground("floor", y=470.5, kind="floor")
    held(b, "box", "table")
    short = simulate(b.scene(), push("box", 1.2, "push the box off the table"), b.masks).report
    v = next(v for v in short.violations if v.check == "asked_motion")
    assert v.needed is not None and v.needed.y == 1.0
    over = simulate(b.scene(), push("box", 3.0, "push the box off the table"), b.masks).report
    assert "asked_motion" not in names(over) and "pass_through" not in names(over)


def test_an_insert_that_comes_to_rest_out_of_sight_is_not_a_landing():
    """A cat's head fills the picture's top: a ball dropped on it rests above the frame."""
    b = SceneBuilder(W, H).box("cat", 100, 0, 500, 480, label="tabby cat")
    b.ground("floor", y=479.5, kind="floor")
    held(b, "cat", "floor")
    from physlayer_agent.schema.plan import AnimationPlan

    plan = AnimationPlan.model_validate({
        "task_type": "insert", "targets": ["ball_new"],
        "objects": [phys("ball_new", 0.2, 0.6, 0.3), phys("cat", 5.0, static=True)],
        "insert": {"object_id": "ball_new", "label": "ball", "size_px": 60, "position": {"x": 300, "y": -80}}})
    plan.instruction = "drop a ball on the cat"
    report = simulate(b.scene(), plan, b.masks).report
    v = next(v for v in report.violations if v.check == "lands_on")
    assert "outside the picture" in str(v.observed)


def _spun_box(omega, instruction="knock over the wooden box"):
    plan = control_plan(["box"], [phys("box", 1.0, 0.8, 0.1, omega=omega)], [])
    plan.instruction = instruction
    return plan


def test_knocked_over_means_turned_over_and_the_planner_rate_does_it_analytically():
    """'Knock over' asks for a turn over the bottom edge, not a slide (a slide of 60 px passes
    every other check). The planner's rate (planning.motion._tip_rate) is 4 x the edge rate
    omega_e = sqrt(6 g (d - h) / 2) / d, because a spin about the centre keeps only
    I_centre / I_edge = 1/4 of itself when the block meets the floor: that rate turns the
    60 px cube over once; half of it rocks it and lets it fall back."""
    from physlayer_agent.planning.motion import _tip_rate

    b = floor_scene()
    result = simulate(b.scene(), push("box", -1.2, "knock over the wooden box"), b.masks)
    v = next(v for v in outcome(result.report) if v.check == "asked_motion")
    assert v.object_id == "box" and v.unit == "deg" and v.limit == pytest.approx(45.0)
    assert not [v for v in outcome(simulate(b.scene(), push("box", -1.2, "push the wooden box"), b.masks).report)
                if v.check == "asked_motion"]  # the same slide is a fine push
    ppm = result.trajectory.px_per_m
    rate = _tip_rate(60 / ppm, 60 / ppm)
    d = math.sqrt(2) * 60 / ppm
    assert rate == pytest.approx(max(3.0, 4 * 1.05 * math.sqrt(6 * 9.81 * (d - 60 / ppm) / 2) / d))
    tipped = simulate(b.scene(), _spun_box(-rate), b.masks)
    end = tipped.trajectory.frames[-1].objects[0]
    assert end.angle == pytest.approx(-math.pi / 2, abs=0.15)  # on its side, once over
    assert not [v for v in outcome(tipped.report) if v.check == "asked_motion"]
    rocked = simulate(b.scene(), _spun_box(-0.5 * rate), b.masks)
    assert abs(rocked.trajectory.frames[-1].objects[0].angle) < 0.1  # it fell back
    assert [v for v in outcome(rocked.report) if v.check == "asked_motion"]


@pytest.mark.parametrize("text, tips", [
    ("knock over the box", True), ("tip the box over to the right", True), ("topple the box", True),
    ("knock the box down", True), ("push over the box", True), ("push the box over the edge", False),
    ("roll the box over the cup", False), ("push the box", False)])
def test_which_words_ask_for_a_tip_over(text, tips):
    assert intent_for(floor_scene().scene(), text).tips is tips
