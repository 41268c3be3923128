"""Issue 13's unreasonable refusals and bad forces, one test each, on the corpus's described
scenes: given a scene and the sentence a person typed, when planned offline, then the plan
names what the person meant and its numbers follow from the physics."""

from __future__ import annotations

import math

import pytest
from test_planning_corpus import load_corpus

from physlayer_agent.planning.grading import described_masks, speed_of
from physlayer_agent.planning.rule_planner import plan_instruction
from physlayer_agent.planning.solver import G

SCENES = load_corpus()[0]


def plan(scene: str, text: str):
    res = plan_instruction(SCENES[scene], text)
    assert res.plan is not None, res.unsupported
    return res.plan


@pytest.mark.parametrize(
    "scene,text,task,targets",
    [
        ("dominoes", "knock over the first domino", "control", ["domino_1"]),
        ("dominoes", "remove the third domino", "remove", ["domino_3"]),
        ("pool", "hit the cue ball", "control", ["cue"]),
        ("pool", "remove the 8 ball", "remove", ["ball_8"]),
        ("ball_shelf", "push the 3 ball off the shelf", "control", ["ball_3"]),
        ("utensils", "remove the big spoon", "remove", ["spoon_0"]),
        ("mugs", "slide the cup to the right", "control", ["cup_0"]),  # a mug stands beside it
        ("pig_ball", "roll the pink ball", "control", ["ball_0"]),  # its mask's colour came out grey
        ("stones", "slide the top yellow stone", "control", ["stone_2"]),  # not a new stone
        ("pool", "remove all the balls", "remove", ["cue"] + [f"ball_{i}" for i in range(1, 16)]),
        ("books", "remove the books", "remove", [f"book_{i}" for i in range(5)]),
        ("ball_shelf", "remove the leftmost two balls", "remove", ["ball_3", "ball_8"]),
        ("ball_shelf", "take the second ball from the left away", "remove", ["ball_8"]),
        ("books", "remove the tallest book", "remove", ["book_3"]),
        ("utensils", "remove the top right spoon", "remove", ["spoon_1"]),
        ("stones", "remove the glass", "remove", ["vase_0"]),  # a material word as a noun
        ("stones", "push the block to the right", "control", ["cube_0"]),
    ],
)
def test_a_person_is_understood(scene, text, task, targets):
    p = plan(scene, text)
    assert p.task_type == task and sorted(p.targets) == sorted(targets)


def test_nouns_glued_together_are_two_things():
    p = plan("toy_car", "drop a basketball on the car")
    assert p.task_type == "insert" and p.targets == ["new_basketball", "car_0"]
    assert p.insert.label == "basketball" and p.insert.primitive == "sphere"


def test_ambiguity_offers_phrases_that_tell_the_candidates_apart():
    res = plan_instruction(SCENES["ball_shelf"], "push the ball")
    assert res.plan is None
    for phrase in ("'the 3 ball' (ball_3)", "'the 8 ball' (ball_8)", "'the white ball' (cue)", "'the 5 ball' (ball_5)"):
        assert phrase in res.unsupported
    assert "ambiguous" in plan_instruction(SCENES["utensils"], "remove the spoon").unsupported


def test_the_only_candidate_wins_over_a_colour_the_scene_lacks_but_two_do_not():
    assert plan("pig_ball", "roll the pink ball").targets == ["ball_0"]
    res = plan_instruction(SCENES["ball_shelf"], "remove the pink ball")
    assert res.plan is None and "no pink ball" in res.unsupported


# -- forces from the physics -------------------------------------------------------------
def _mu(p, oid, support_mu):
    return p.physics_for(oid).friction * support_mu


def test_a_push_uses_v_sqrt_2_mu_g_d_with_the_support_friction():
    """A box on a table: v = sqrt(2 mu g d), mu = object's x support's (pymunk multiplies)."""
    scene = SCENES["tabletop"]
    p = plan("tabletop", "push the book to the right")
    ppm = p.simulation.px_per_m
    d = next(e.min_distance_px for e in p.expectations if e.kind == "moves") / 0.3 / ppm
    v = speed_of(p, "book_0")
    assert v == pytest.approx(math.sqrt(2 * _mu(p, "book_0", scene.surfaces[0].friction) * G * d), rel=0.02)
    assert v < 1.5  # not the 3.4-4.3 m/s that sent things out of the picture in 0.4 s
    slippery = scene.model_copy(update={"surfaces": [scene.surfaces[0].model_copy(update={"friction": 0.15})]})
    v2 = speed_of(plan_instruction(slippery, "push the book to the right").plan, "book_0")
    assert v2 == pytest.approx(v * math.sqrt(0.15 / scene.surfaces[0].friction), rel=0.02)


def test_adverbs_scale_the_distance():
    def travel(text):
        p = plan("tabletop", text)
        return next(e.min_distance_px for e in p.expectations if e.kind == "moves")

    plain = travel("push the book to the right")
    assert travel("gently push the book to the right") < plain < travel("push the book hard to the right")
    assert travel("slightly push the book to the right") < plain


def test_off_the_shelf_clears_the_edge():
    p = plan("ball_shelf", "push the 3 ball off the shelf")
    ball, shelf = SCENES["ball_shelf"].object("ball_3"), SCENES["ball_shelf"].supports[0]
    travel = next(e.min_distance_px for e in p.expectations if e.kind == "moves") / 0.3
    assert travel >= (ball.centroid.x - shelf.segment.a.x) + ball.box.width / 2
    assert p.simulation.allow_leave_frame


def test_hit_x_into_y_reaches_y():
    """On the pool table (a top view), the cue ball's speed under the table's resistance
    carries it past the gap to the 1 ball."""
    from physlayer_agent.planning.solver import ROLL_RESISTANCE, stop_distance

    p = plan("pool", "hit the cue ball into the 1 ball")
    cue, one = SCENES["pool"].object("cue"), SCENES["pool"].object("ball_1")
    gap_m = (one.box.x0 - cue.box.x1) / p.simulation.px_per_m
    v = speed_of(p, "cue")
    assert stop_distance(ROLL_RESISTANCE, v) > gap_m
    assert v > 0.3  # not the 0.08 m/s of before
    assert any(e.kind == "collides" and e.other_id == "ball_1" for e in p.expectations)


def test_throw_and_launch_are_thrust_over_time():
    launch = plan("rocket", "launch the rocket")
    forces = [a for a in launch.control.actions if a.kind == "force"]
    assert forces and forces[0].duration_s >= 1.0 and forces[0].vector.y < 0
    mass = launch.physics_for("rocket_0").mass_kg
    assert -forces[0].vector.y > mass * G  # more than its weight: it rises
    throw = plan("tabletop", "throw the ball at the right cup")
    f = [a for a in throw.control.actions if a.kind == "force"]
    assert f and 0 < f[0].duration_s < 0.5


@pytest.mark.parametrize(
    "name,kg,cm,material",
    [
        ("tennis ball", 0.1, 6.7, "felt"),
        ("basketball", 0.62, 24, "rubber"),
        ("brick", 2.3, 21.5, "clay"),
        ("sugar cube", 0.1, 1.6, "sugar"),
        ("marble", 0.1, 1.6, "glass"),
        ("apple", 0.18, 8, "fruit"),
    ],
)
def test_inserted_things_have_their_real_size_mass_and_material(name, kg, cm, material):
    p = plan("toy_car", f"drop a {name} on the box")
    phys = p.physics_for(p.insert.object_id)
    assert phys.mass_kg == pytest.approx(kg, rel=0.02) and phys.material == material
    assert p.insert.size_px == pytest.approx(max(6.0, cm / 100 * p.simulation.px_per_m), rel=0.02)
    assert p.insert.label == name


def test_unknown_names_fall_back_to_shape_and_material_words():
    p = plan("toy_car", "drop a wooden cylinder on the box")
    assert p.insert.primitive == "cylinder" and p.physics_for(p.insert.object_id).material == "wood"


# -- in the physics --------------------------------------------------------------------
@pytest.mark.parametrize(
    "scene,text,oid,sign",
    [
        ("mugs", "slide the cup to the left", "cup_0", -1),
        ("coffee", "slide the cup to the left", "cup_0", -1),
        ("pool", "strike the white ball gently to the left", "cue", -1),
    ],
)
def test_a_slide_travels_visibly_and_stops_in_the_frame(scene, text, oid, sign):
    from physlayer_agent.physics import simulate

    sc = SCENES[scene]
    p = plan(scene, text)
    result = simulate(sc, p, described_masks(sc))
    traj, report = result.trajectory, result.report
    first = next(o for o in traj.frames[0].objects if o.id == oid)
    last = next(o for o in traj.frames[-1].objects if o.id == oid)
    assert report.passed, [v.feedback() for v in report.violations]
    assert sign * (last.x - first.x) >= 10 and 0 <= last.x <= sc.image.width
    # and it has stopped: the last second moves less than 2 px
    later = next(o for o in traj.frames[-31].objects if o.id == oid)
    assert abs(last.x - later.x) < 2.0


def test_an_insert_on_something_the_scene_lacks_asks_for_it_instead_of_inventing_a_spot():
    """Offline, without vision: 'on the astronaut' with no astronaut found is a refusal that
    says so and asks for a box (or a vision provider), never a ball dropped anywhere."""
    from physlayer_agent.planning.rule_planner import plan_instruction

    res = plan_instruction(SCENES["tabletop"], "drop a ball on the elephant")
    assert res.plan is None and res.refusal.kind == "missing" and res.refusal.subject == "elephant"
    assert "give its box or a point" in res.unsupported and "vision provider" in res.unsupported
    for text in ("drop a ball on the table", "drop a ball", "drop a ball on the blue book"):
        assert plan_instruction(SCENES["tabletop"], text).plan is not None, text
