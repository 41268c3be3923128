"""Given scenes built from numpy masks, when a plan is simulated, then the motion is the
analytic one -- with tolerances that come from the integrator, not from luck.

Integrator facts used below (h = dt / substeps): Chipmunk moves a body with the velocity of
the previous sub-step, which biases constant-acceleration motion by ``a h t / 2``; the
simulation starts from ``v0 + a h / 2`` (leapfrog), which makes it exact for constant
acceleration, so free fall and projectiles are checked to 1e-6 px. Friction is applied by the
contact solver one sub-step late, so sliding is checked to ``mu g h`` in velocity and
``mu g h t`` in distance.
"""

from __future__ import annotations

import json
import math

import pytest
from _physics_scenes import SceneBuilder, control_plan, phys

from physlayer_agent.physics import simulate

G = 9.81


def test_free_fall_is_half_g_t_squared_at_every_frame():
    b = SceneBuilder().box("a", 100, 60, 140, 100)  # far above anything: no supports
    scene = b.scene()
    traj = simulate(scene, control_plan(["a"], [phys("a")]), b.masks).trajectory
    assert traj.px_per_m == pytest.approx(500 / 2.0)  # f / Z of the target
    g_px = G * traj.px_per_m
    assert traj.gravity_px_s2 == pytest.approx(g_px)
    path = traj.path("a")
    assert len(path) == 161 and traj.fps == pytest.approx(30)
    h = traj.dt / traj.substeps
    for f, s in zip(traj.frames[1:60], path[1:60]):
        t = f.time_s
        exact = 0.5 * g_px * t * t
        assert s.y - path[0].y == pytest.approx(exact, abs=1e-6)
        assert abs(s.y - path[0].y - exact) <= 0.02 * exact  # the 2 % bound, from frame 1
        assert s.x == pytest.approx(path[0].x, abs=1e-9)
    # without the half-kick the first frame would be off by g h t / 2 (~12 % at 8 sub-steps)
    assert 0.5 * g_px * h * traj.dt / (0.5 * g_px * traj.dt**2) > 0.1


def test_projectile_follows_the_parabola_and_range():
    b = SceneBuilder(width=800).disk("ball", 60, 250, 10)
    vx, vy = 3.0, -2.0
    traj = simulate(b.scene(), control_plan(["ball"], [phys("ball", mass=0.2, v=(vx, vy, 0))]), b.masks).trajectory
    ppm, g_px = traj.px_per_m, traj.gravity_px_s2
    p0 = traj.path("ball")[0]
    for f, s in zip(traj.frames, traj.path("ball")):
        t = f.time_s
        assert s.x - p0.x == pytest.approx(vx * ppm * t, abs=1e-6)
        assert s.y - p0.y == pytest.approx(vy * ppm * t + 0.5 * g_px * t * t, abs=1e-6)
    # range back at launch height: 2 vx vy / g
    path = traj.path("ball")
    i = next(k for k in range(2, len(path)) if path[k].y >= p0.y)
    a, c = path[i - 1], path[i]
    x_cross = a.x + (c.x - a.x) * (p0.y - a.y) / (c.y - a.y)
    expected = 2 * vx * abs(vy) / G * ppm
    # linear interpolation across one frame of a parabola: error <= g_px dt^2 / 8 * |dx/dy|
    assert x_cross - p0.x == pytest.approx(expected, abs=g_px * traj.dt**2 / 8 * (vx / abs(vy)) + 1e-6)


@pytest.mark.parametrize("e_each", [0.9, 0.1])
def test_one_dimensional_collision_momentum_and_restitution(e_each):
    b = SceneBuilder(view="top").disk("a", 150, 240, 20).disk("b", 260, 240, 20).table()  # frictionless
    ma, mb, v = 1.0, 3.0, 2.0
    plan = control_plan(["a", "b"], [phys("a", ma, 0.1, e_each, v=(v, 0, 0)), phys("b", mb, 0.1, e_each)], steps=40)
    traj = simulate(b.scene(), plan, b.masks).trajectory
    assert traj.gravity_px_s2 == 0  # top view: no gravity in the image plane
    ppm = traj.px_per_m
    end = traj.frames[-1]
    va = next(s for s in end.objects if s.id == "a").vx / ppm
    vb = next(s for s in end.objects if s.id == "b").vx / ppm
    assert ma * va + mb * vb == pytest.approx(ma * v, rel=1e-6)  # momentum: exact (impulses are equal and opposite)
    e = e_each * e_each  # pymunk combines elasticities by product
    assert (vb - va) / v == pytest.approx(e, abs=0.02)
    assert va == pytest.approx((ma - e * mb) * v / (ma + mb), abs=0.03)
    assert any({ev.a, ev.b} == {"a", "b"} for ev in traj.events)
    ev = next(ev for ev in traj.events if {ev.a, ev.b} == {"a", "b"})
    assert ev.impulse == pytest.approx((1 + e) * ma * mb / (ma + mb) * v, rel=0.02)


def test_sliding_decelerates_at_mu_g():
    b = SceneBuilder().box("crate", 100, 370, 180, 400).ground(y=400.5, friction=1.0)
    mu, v0 = 0.5, 3.0
    traj = simulate(b.scene(), control_plan(["crate"], [phys("crate", 2.0, mu, 0.1, v=(v0, 0, 0))]), b.masks).trajectory
    ppm = traj.px_per_m
    h = traj.dt / traj.substeps
    a = mu * G
    t_stop = v0 / a
    path = traj.path("crate")
    for f, s in zip(traj.frames, path):
        t = f.time_s
        if 0.1 < t < t_stop - 0.1:
            assert s.vx / ppm == pytest.approx(v0 - a * t, abs=a * h * 1.01 + 1e-3)
    dist = (path[-1].x - path[0].x) / ppm
    assert dist == pytest.approx(v0 * v0 / (2 * a), abs=a * h * t_stop + 2e-3)
    assert abs(path[-1].angle) < 1e-3  # a wide crate slides, it does not tip


def test_layers_isolate_and_the_same_layer_collides():
    def run(layer_b):
        b = (SceneBuilder(view="top").box("a", 100, 200, 140, 240, layer=0)
             .box("b", 200, 200, 240, 240, depth=2.1, layer=layer_b).table())  # frictionless
        plan = control_plan(["a"], [phys("a", 1.0, 0.1, 0.5, v=(3.0, 0, 0)), phys("b", 1.0, 0.1, 0.5)], steps=40)
        return simulate(b.scene(), plan, b.masks).trajectory

    apart = run(1)
    pa, pb = apart.path("a"), apart.path("b")
    assert pb[-1].x == pytest.approx(pb[0].x, abs=1e-9)  # b never touched
    assert pa[-1].x - pa[0].x == pytest.approx(3.0 * apart.px_per_m * apart.frames[-1].time_s, abs=1e-6)  # a passed through
    assert max(s.x for s in pa) > pb[0].x + 40  # really went past b
    assert not apart.events

    together = run(0)
    qb = together.path("b")
    assert qb[-1].x - qb[0].x > 50  # b was hit and moves
    assert any({ev.a, ev.b} == {"a", "b"} for ev in together.events)


def test_removing_the_support_makes_the_object_fall():
    b = SceneBuilder().box("book", 100, 340, 260, 400, label="book").box("cup", 150, 300, 190, 340, label="cup").ground(y=400.5)
    scene = b.scene()
    base = {"targets": ["book"], "objects": [phys("cup", 0.3, 0.5, 0.2)], "simulation": {"steps": 30}}
    kept = simulate(scene, {**base, "task_type": "control", "control": {"actions": []}}, b.masks).trajectory
    gone = simulate(scene, {**base, "task_type": "remove", "remove": {"object_ids": ["book"]}}, b.masks).trajectory
    c_kept, c_gone = kept.path("cup"), gone.path("cup")
    assert abs(c_kept[-1].y - c_kept[0].y) < 1.0  # resting on the book
    assert c_gone[-1].y - c_gone[0].y == pytest.approx(60, abs=1.5)  # fell by the book's height onto the ground
    assert gone.track("book").removed and not gone.path("book")
    assert all(s.id != "book" for f in gone.frames for s in f.objects)


def test_impulse_force_spin_units():
    b = SceneBuilder(view="top").box("a", 100, 200, 140, 240).box("b", 300, 300, 340, 340).box("c", 500, 100, 540, 140).table()
    plan = control_plan(["a", "b", "c"], [phys("a", 0.5), phys("b", 2.0), phys("c", 1.0)], actions=[
        {"object_id": "a", "kind": "impulse", "vector": {"x": 2.0, "y": 0, "z": 0}},
        {"object_id": "b", "kind": "force", "vector": {"x": 0, "y": -4.0, "z": 0}, "duration_s": 0.5},
        {"object_id": "c", "kind": "spin", "amount": 3.0, "start_s": 0.2},
    ], steps=30)
    traj = simulate(b.scene(), plan, b.masks).trajectory
    ppm = traj.px_per_m
    assert traj.path("a")[-1].vx / ppm == pytest.approx(2.0 / 0.5)  # dv = J / m
    pb = traj.path("b")
    for f, s in zip(traj.frames, pb):
        t = min(f.time_s, 0.5)
        if f.time_s <= 0.5:
            assert s.y - pb[0].y == pytest.approx(-0.5 * 2.0 * ppm * t * t, abs=1e-6)  # a = F / m, exact
    pc = traj.path("c")
    assert pc[5].omega == 0 and pc[7].omega == pytest.approx(3.0)  # spins from 0.2 s (frame 6), clockwise positive
    assert pc[-1].angle == pytest.approx(3.0 * (traj.frames[-1].time_s - 0.2), abs=3.0 * traj.dt)


def test_mass_sets_density_and_defaults_come_from_materials():
    b = SceneBuilder(view="top").box("a", 100, 200, 140, 240, material="metal").box("b", 300, 200, 340, 240, material="foam")
    traj = simulate(b.scene(), control_plan(["a"], [phys("a", 3.0)]), b.masks).trajectory
    assert traj.track("a").mass_kg == 3.0
    # not in the plan: density * 0.5 A^1.5 (A in m^2 at its depth), clamped to 0.1..10
    area_m2 = 1600 / (500 / 2.0) ** 2
    assert traj.track("b").mass_kg == pytest.approx(max(0.1, min(10.0, 50 * 0.5 * area_m2**1.5)))
    origin = traj.track("a").origin
    assert (origin.x, origin.y) == pytest.approx((119.5, 219.5), abs=0.3)  # centre of gravity at t0 = mask centroid


def test_sampling_every_step_or_sixteen_frames_and_determinism():
    b = SceneBuilder().box("a", 100, 60, 140, 100).disk("ball", 300, 80, 15).ground(y=400.5)
    plan = control_plan(["a"], [phys("a"), phys("ball", 0.2, 0.5, 0.8, v=(-1, 0, 0))])
    t1 = simulate(b.scene(), plan, b.masks).trajectory
    t2 = simulate(b.scene(), plan, b.masks).trajectory
    d1, d2 = t1.model_dump(exclude={"timings_ms"}), t2.model_dump(exclude={"timings_ms"})
    assert json.dumps(d1) == json.dumps(d2)
    assert {"prepare", "build", "step", "checks", "total"} <= set(t1.timings_ms)
    sixteen = control_plan(["a"], [phys("a"), phys("ball", 0.2, 0.5, 0.8, v=(-1, 0, 0))], frames=16)
    t16 = simulate(b.scene(), sixteen, b.masks).trajectory
    assert len(t16.frames) == 16 and t16.frames[0].step == 0 and t16.frames[-1].step == 160
    assert [f.step for f in t16.frames] == [round(k * 160 / 15) for k in range(16)]
    assert t16.fps == pytest.approx(15 / (160 / 30))
    by_step = {f.step: f for f in t1.frames}
    for f in t16.frames:  # the same states, only fewer
        assert f.objects[0].y == by_step[f.step].objects[0].y


def test_insert_falls_onto_the_ground_and_is_lifted_clear():
    b = SceneBuilder().box("table", 200, 300, 440, 400, movable=False, label="table").ground(y=400.5)
    scene = b.scene()
    plan = {"task_type": "insert", "targets": ["ball"], "objects": [phys("ball", 0.2, 0.6, 0.5)],
            "insert": {"object_id": "ball", "label": "red ball", "size_px": 40, "position": {"x": 320, "y": 310}},
            "expectations": [{"kind": "collides", "object_id": "ball", "other_id": "table"}]}
    result = simulate(scene, plan, b.masks)
    traj, report, diag, setup = result.trajectory, result.report, result.diagnostics, result.setup
    assert diag.insert_lift_px == pytest.approx(30, abs=1.0)  # centre 310, radius 20, table top 300 -> lifted ~30 px
    assert diag.insert_overlap_px <= 0.5
    assert setup.bodies[-1].z0 == 2.0  # depth of what lies under it
    assert traj.track("ball").source == "inserted"
    assert report.passed, report.violations
    # the stationary table is a static body: it never moves
    assert {(s.x, s.y) for s in traj.path("table")} == {(traj.path("table")[0].x, traj.path("table")[0].y)}


@pytest.mark.parametrize("bounds", [False, True])
def test_frame_bounds_close_the_picture(bounds):
    b = SceneBuilder(view="top").disk("ball", 560, 240, 15)
    # perception marks the picture's border as 'frame' supports: they close the world only with bounds
    b.supports.append({"id": "frame_right", "kind": "frame", "segment": {"a": {"x": 640, "y": 0}, "b": {"x": 640, "y": 480}}})
    plan = control_plan(["ball"], [phys("ball", 0.2, 0.5, 0.5, v=(5, 0, 0))], bounds=bounds, steps=60)
    result = simulate(b.scene(), plan, b.masks)
    traj, report = result.trajectory, result.report
    xmax = max(s.x for s in traj.path("ball"))
    if bounds:
        assert xmax <= 640 + 1 and report.passed
    else:
        assert xmax > 640 and any(v.check == "left_frame" for v in report.violations)


def test_overlapping_scene_masks_do_not_explode():
    # two masks from one photo share a 6 px strip; without ghosting pymunk would push them apart
    b = SceneBuilder().box("book", 100, 340, 260, 400).box("cup", 150, 294, 190, 346).ground(y=400.5)
    result = simulate(b.scene(), control_plan(["cup"], [phys("cup", 0.3), phys("book", 1.0)], steps=60), b.masks)
    traj, report = result.trajectory, result.report
    for oid in ("cup", "book"):
        p = traj.path(oid)
        assert max(math.hypot(s.vx, s.vy) for s in p) / traj.px_per_m < 0.5
    assert report.passed, report.violations


def test_a_force_on_a_spinning_body_keeps_its_direction_in_the_picture():
    # a plan's force is in the picture's frame: it must not turn with the body (pymunk's
    # *_at_local_point would, and a rolling ball's brake would soon push it on)
    b = SceneBuilder(view="top").box("a", 100, 200, 140, 240).table()  # frictionless
    plan = control_plan(["a"], [phys("a", 2.0)], actions=[
        {"object_id": "a", "kind": "spin", "amount": 6.0, "duration_s": 1.0},
        {"object_id": "a", "kind": "force", "vector": {"x": 3.0, "y": 0, "z": 0}, "duration_s": 1.0},
        {"object_id": "a", "kind": "impulse", "vector": {"x": 0, "y": 1.0, "z": 0}, "start_s": 0.5}], steps=60)
    traj = simulate(b.scene(), plan, b.masks).trajectory
    ppm, path = traj.px_per_m, traj.path("a")
    for f, s in zip(traj.frames, path, strict=True):
        if 0 < f.time_s <= 1.0:
            assert abs(s.angle) > 0 or f.time_s < 0.1
            assert s.x - path[0].x == pytest.approx(0.5 * 1.5 * ppm * f.time_s**2, rel=0.02, abs=0.5)  # a = F / m
            assert s.vy / ppm == pytest.approx(0.0 if f.time_s <= 0.5 else 0.5, abs=1e-6)  # dv = J / m, along y


def test_torque_gives_angular_acceleration_tau_over_i():
    b = SceneBuilder(view="top").box("a", 100, 200, 180, 240).table()  # frictionless
    plan = control_plan(["a"], [phys("a", 2.0)], actions=[
        {"object_id": "a", "kind": "torque", "amount": 0.05, "duration_s": 0.5}], steps=30)
    result = simulate(b.scene(), plan, b.masks)
    traj, diag = result.trajectory, result.diagnostics
    ppm = traj.px_per_m
    inertia_m = diag.moments["a"] / ppm**2  # kg m^2
    # a solid 80 x 40 px box: I = m (w^2 + h^2) / 12
    assert inertia_m == pytest.approx(2.0 * ((80 / ppm) ** 2 + (40 / ppm) ** 2) / 12, rel=0.03)
    for f, s in zip(traj.frames, traj.path("a")):
        if f.time_s <= 0.5:
            assert s.omega == pytest.approx(0.05 / inertia_m * f.time_s, rel=1e-6, abs=1e-9)  # positive: clockwise
    assert traj.path("a")[-1].omega == pytest.approx(0.05 / inertia_m * 0.5, rel=1e-6)


def test_relative_depth_uses_the_physgen_scale():
    b = SceneBuilder(height=512, width=512, depth_units="relative").box("a", 100, 60, 140, 100, depth=0.5)
    traj = simulate(b.scene(), control_plan(["a"], [phys("a")], steps=5), b.masks).trajectory
    assert traj.px_per_m == pytest.approx(100.0) and traj.gravity_px_s2 == pytest.approx(981.0)


def test_trajectory_and_report_round_trip_through_json():
    from physlayer_agent.schema.checks import CheckReport
    from physlayer_agent.schema.trajectory import Trajectory

    b = SceneBuilder().box("a", 100, 60, 140, 100).disk("ball", 300, 380, 15).ground(y=400.5)
    result = simulate(b.scene(), control_plan(["a"], [phys("a"), phys("ball", 0.2, v=(-1, 0, 0))], steps=40), b.masks)
    traj, report = result.trajectory, result.report
    again = Trajectory.model_validate_json(traj.model_dump_json())  # full validation of what was built fast
    assert again == traj
    assert CheckReport.model_validate_json(report.model_dump_json()) == report
