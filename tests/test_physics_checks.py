"""Every check fires on a plan built to violate it and stays quiet on a good one."""

from __future__ import annotations

import pytest
from _physics_scenes import SceneBuilder, control_plan, phys

from physlayer_agent.physics import check, simulate


def names(report):
    return {v.check for v in report.violations}


def table_scene():
    b = SceneBuilder().box("box", 100, 340, 180, 400, label="box").box("table", 300, 300, 500, 400, movable=False, label="table")
    return b.ground(y=400.5)


def drop_ball(**over):
    plan = {"task_type": "insert", "targets": ["ball"], "objects": [phys("ball", 0.2, 0.6, 0.5)],
            "insert": {"object_id": "ball", "label": "red ball", "size_px": 30, "position": {"x": 400, "y": 150}},
            "expectations": [{"kind": "falls", "object_id": "ball", "min_distance_px": 50},
                             {"kind": "collides", "object_id": "ball", "other_id": "table"},
                             {"kind": "stays", "object_id": "box", "min_distance_px": 3}]}
    plan.update(over)
    return plan


def test_a_good_plan_passes_every_check():
    b = table_scene()
    report = simulate(b.scene(), drop_ball(), b.masks).report
    assert report.passed, report.violations
    assert {"non_finite", "explosion", "penetration", "energy_gain", "left_frame", "depth_range", "scale_range",
            "insert_overlap", "falls", "collision", "stays"} <= set(report.checks_run)


def test_a_good_push_passes_direction_and_removal_passes_gone():
    b = table_scene()
    push = control_plan(["box"], [phys("box", 1.0, 0.3, 0.2)],
                        actions=[{"object_id": "box", "kind": "impulse", "vector": {"x": 1.0, "y": 0, "z": 0}}],
                        expectations=[{"kind": "moves", "object_id": "box", "direction": {"x": 1, "y": 0, "z": 0},
                                       "min_distance_px": 20}])
    assert simulate(b.scene(), push, b.masks).report.passed
    remove = {"task_type": "remove", "targets": ["box"], "remove": {"object_ids": ["box"]},
              "expectations": [{"kind": "gone", "object_id": "box"}]}
    rep = simulate(b.scene(), remove, b.masks).report
    assert rep.passed and "removed" in rep.checks_run


def test_explosion_fires_on_an_absurd_force():
    b = table_scene()
    plan = control_plan(["box"], [phys("box", 0.1)], actions=[
        {"object_id": "box", "kind": "force", "vector": {"x": 10000, "y": 0, "z": 0}, "duration_s": 1.0}],
        allow_leave_frame=True)
    rep = simulate(b.scene(), plan, b.masks).report
    v = next(v for v in rep.violations if v.check == "explosion")
    assert v.object_id == "box" and v.frame is not None and "m/s" in v.allowed and "force" in v.hint


def test_penetration_fires_when_a_body_starts_deep_in_a_support():
    b = SceneBuilder().box("box", 100, 300, 180, 400).ground(y=350.0)  # the ground line runs through the box
    rep = simulate(b.scene(), control_plan(["box"], [phys("box", 1.0)], steps=20), b.masks).report
    v = next(v for v in rep.violations if v.check == "penetration")
    assert v.object_id == "box" and v.observed > 20 and "ground" in v.hint
    fast = SceneBuilder(view="top").disk("ball", 60, 240, 10).box("wall", 150, 0, 640, 480, movable=False)
    plan = control_plan(["ball"], [phys("ball", 0.2, 0.5, 0.5, v=(50, 0, 0))], substeps=1, steps=5)
    # a fast body may end a sub-step inside a wall by its own travel: that is not flagged
    assert "penetration" not in names(simulate(fast.scene(), plan, fast.masks).report)


def test_energy_gain_fires_when_a_support_cuts_through_a_body():
    b = SceneBuilder().box("box", 100, 300, 180, 400).ground(y=350.0)  # the ground line runs through the box
    rep = simulate(b.scene(), control_plan(["box"], [phys("box", 1.0)], steps=60), b.masks).report
    assert "energy_gain" in names(rep)
    clean = SceneBuilder().box("box", 100, 300, 180, 400).ground(y=400.5)
    assert "energy_gain" not in names(simulate(clean.scene(), control_plan(["box"], [phys("box", 1.0)], steps=60), clean.masks).report)


def test_left_frame_fires_unless_allowed():
    b = SceneBuilder(view="top").disk("ball", 560, 240, 15)
    fast = [phys("ball", 0.2, 0.5, 0.5, v=(5, 0, 0))]
    rep = simulate(b.scene(), control_plan(["ball"], fast, steps=60), b.masks).report
    v = next(v for v in rep.violations if v.check == "left_frame")
    assert "allow_leave_frame" in v.hint
    assert simulate(b.scene(), control_plan(["ball"], fast, steps=60, allow_leave_frame=True), b.masks).report.passed


def test_depth_behind_camera_and_scale_out_of_range():
    b = SceneBuilder(view="top").box("a", 100, 200, 140, 240, depth=2.0)
    toward = simulate(b.scene(), control_plan(["a"], [phys("a", v=(0, 0, -20))], steps=10), b.masks).report
    assert {"depth_range", "scale_range"} <= names(toward)  # S > 5 on the way, then behind the camera
    away = simulate(b.scene(), control_plan(["a"], [phys("a", v=(0, 0, 10))], steps=60), b.masks).report
    v = next(v for v in away.violations if v.check == "scale_range")
    assert v.observed < 0.2 and "depth_range" not in names(away)
    near = simulate(b.scene(), control_plan(["a"], [phys("a", v=(0, 0, 1))], steps=30), b.masks).report
    assert near.passed


def test_insert_overlap_fires_when_the_insert_cannot_be_lifted_clear():
    b = SceneBuilder().box("tower", 200, 100, 600, 400, movable=False).ground(y=400.5)
    plan = drop_ball(insert={"object_id": "ball", "label": "red ball", "size_px": 30, "position": {"x": 400, "y": 350}},
                     expectations=[])
    rep = simulate(b.scene(), plan, b.masks).report
    v = next(v for v in rep.violations if v.check == "insert_overlap")
    assert v.object_id == "ball" and v.frame == 0 and "insert.position" in v.hint


def test_instruction_predicates_fire_when_not_met():
    b = table_scene()
    plan = control_plan(["box"], [phys("box", 1.0, 0.3, 0.2)],
                        actions=[{"object_id": "box", "kind": "impulse", "vector": {"x": 1.0, "y": 0, "z": 0}}],
                        expectations=[{"kind": "moves", "object_id": "box", "direction": {"x": -1, "y": 0, "z": 0}},
                                      {"kind": "gone", "object_id": "box"},
                                      {"kind": "collides", "object_id": "box", "other_id": "table"},
                                      {"kind": "stays", "object_id": "box", "min_distance_px": 3},
                                      {"kind": "falls", "object_id": "table", "min_distance_px": 10}])
    rep = simulate(b.scene(), plan, b.masks).report
    assert {"direction", "removed", "collision", "stays", "falls"} <= names(rep)
    for v in rep.violations:
        assert v.hint and v.allowed and v.object_id


def test_non_finite_fires_from_the_simulation_record():
    # Validated plans cannot produce NaN in pymunk; the check reads the world's record.
    b = table_scene()
    plan = control_plan(["box"], [phys("box", 1.0)], steps=10)
    result = simulate(b.scene(), plan, b.masks)
    traj, report, diag = result.trajectory, result.report, result.diagnostics
    assert report.passed
    diag.non_finite["box"] = 4
    rep = check(b.scene(), plan, traj, diag)
    v = next(v for v in rep.violations if v.check == "non_finite")
    assert v.frame == 4 and v.object_id == "box"


def test_check_runs_on_a_trajectory_alone():
    b = table_scene()
    plan = control_plan(["box"], [phys("box", 1.0)], steps=10)
    traj = simulate(b.scene(), plan, b.masks).trajectory
    rep = check(b.scene(), plan, traj)
    assert rep.passed and "penetration" not in rep.checks_run and "explosion" in rep.checks_run


@pytest.mark.parametrize("kind", ["force", "impulse", "velocity"])
def test_feedback_is_compact_for_a_planner(kind):
    b = table_scene()
    vec = {"force": 10000, "impulse": 1000, "velocity": 50}[kind]
    plan = control_plan(["box"], [phys("box", 0.1)], actions=[
        {"object_id": "box", "kind": kind, "vector": {"x": vec, "y": 0, "z": 0}, "duration_s": 0.5}], bounds=True)
    rep = simulate(b.scene(), plan, b.masks).report
    assert not rep.passed
    fb = rep.violations[0].feedback()
    assert fb["loc"].startswith("objects[") and fb["allowed"]


def test_a_hard_hit_is_not_an_explosion():
    # a heavy ball at 10 m/s knocks a light box: the box may leave at almost twice that speed
    b = SceneBuilder(width=2000, view="top").disk("ball", 100, 240, 20).box("box", 200, 220, 240, 260)
    plan = control_plan(["ball"], [phys("ball", 5.0, 0.1, 0.9, v=(10, 0, 0)), phys("box", 0.1, 0.1, 0.9)], steps=20)
    result = simulate(b.scene(), plan, b.masks)
    traj, rep = result.trajectory, result.report
    assert max(s.vx for s in traj.path("box")) / traj.px_per_m > 14  # faster than the ball was
    assert "explosion" not in names(rep) and "penetration" not in names(rep), rep.violations


def test_moves_must_end_on_the_commanded_side():
    """Far enough at some frame is not enough: a push that rocks back behind its start fails."""
    b = table_scene()
    plan = control_plan(["box"], [phys("box", 1.0, 0.3, 0.2)],
                        expectations=[{"kind": "moves", "object_id": "box", "direction": {"x": 1, "y": 0, "z": 0},
                                       "min_distance_px": 20}])
    traj = simulate(b.scene(), plan, b.masks).trajectory  # nothing pushes: it stays put
    frames = traj.model_dump()
    for i, f in enumerate(frames["frames"]):  # doctor the path: out to +40 px and back to -5 px
        x0 = frames["frames"][0]["objects"][0]["x"]
        f["objects"][0]["x"] = x0 + (40 * i / 10 if i <= 10 else max(-5.0, 40 - 5 * (i - 10)))
    from physlayer_agent.schema import Trajectory

    rocked = check(b.scene(), plan, Trajectory.model_validate(frames))
    (v,) = [v for v in rocked.violations if v.check == "direction"]
    assert v.observed < 0 and "ending on that side" in v.allowed
    for f in frames["frames"][11:]:
        f["objects"][0]["x"] = frames["frames"][0]["objects"][0]["x"] + 25  # stops 25 px along: fine
    assert "direction" not in names(check(b.scene(), plan, Trajectory.model_validate(frames)))
