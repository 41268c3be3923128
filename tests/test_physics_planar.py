"""Top-view friction against analytic solutions.

Given a table seen from above (gravity points into the picture), when a body is pushed or
spun, then the table's friction slows it: a slider stops after v0^2 / (2 mu g) with
mu = mu_body * mu_table (pymunk's product), a spun disc of radius R turns
w0^2 / (2 alpha) with alpha = (4/3) mu g / R, a ball rolls against rolling resistance, and
what lies on another object (a cup on its saucer) slides over it by friction, turns with it,
and falls to the table's friction once it is off it. The support does not recoil.
"""

from __future__ import annotations

import math

import pytest
from _physics_scenes import SceneBuilder, control_plan, phys

from physlayer_agent import materials
from physlayer_agent.physics import simulate
from physlayer_agent.physics.planar import mean_radius
from physlayer_agent.physics.shapes import box_geometry, circle_geometry

G = 9.81
WOOD = materials.material("wood").friction  # the table of a top view that names none


def _h(traj) -> float:
    return traj.dt / traj.substeps


def held(builder, oid, *by):
    next(o for o in builder.objects if o["id"] == oid)["held_by"] = list(by)
    return builder


@pytest.mark.parametrize("table, mu_table", [(None, WOOD), (0.8, 0.8)])
def test_a_push_stops_after_v_squared_over_two_mu_g(table, mu_table):
    b = SceneBuilder(view="top").box("crate", 100, 200, 160, 260)
    if table is not None:
        b.table(friction=table)  # the scene names its table: its friction counts
    mu_box, v0 = 0.4, 1.5
    traj = simulate(b.scene(), control_plan(["crate"], [phys("crate", 2.0, mu_box, 0.1, v=(v0, 0, 0))], steps=120),
                       b.masks).trajectory
    ppm, a = traj.px_per_m, mu_box * mu_table * G
    path = traj.path("crate")
    t_stop = v0 / a
    for f, s in zip(traj.frames, path, strict=True):
        if 0.05 < f.time_s < t_stop - 0.05:
            assert s.vx / ppm == pytest.approx(v0 - a * f.time_s, abs=a * _h(traj) * 1.01 + 1e-3)  # decelerates at mu g
    dist = (path[-1].x - path[0].x) / ppm
    assert dist == pytest.approx(v0 * v0 / (2 * a), abs=v0 * _h(traj) + 1e-3)
    assert path[-1].vx == 0 and abs(path[-1].y - path[0].y) < 1e-6 and abs(path[-1].angle) < 1e-6  # at rest, straight


def test_a_spun_disc_turns_in_place_and_stops_after_w_squared_over_two_alpha():
    b = SceneBuilder(view="top").disk("coin", 300, 240, 40)
    mu_coin, w0 = 0.4, 10.0
    traj = simulate(b.scene(), control_plan(["coin"], [phys("coin", 1.0, mu_coin, 0.1, omega=w0)], steps=120),
                       b.masks).trajectory
    path = traj.path("coin")
    r = path[0] and math.sqrt(next(o for o in b.objects if o["id"] == "coin")["area_px"] / math.pi)  # equal-area circle
    alpha = 4 * mu_coin * WOOD * G * traj.px_per_m / (3 * r)
    assert path[-1].angle == pytest.approx(w0 * w0 / (2 * alpha), rel=0.01)
    assert path[-1].omega == 0
    assert math.hypot(path[-1].x - path[0].x, path[-1].y - path[0].y) < 1e-6  # about its own centre


def test_the_lever_arm_of_friction_is_the_footprints_mean_radius():
    assert mean_radius(circle_geometry(0, 0, 30), (0, 0)) == pytest.approx(20.0)
    # a 2a x 2a square about its centre: a (sqrt 2 + asinh 1) / 3
    a = 30.0
    sq = mean_radius(box_geometry(-a, -a, a, a), (0, 0), step=0.5)
    assert sq == pytest.approx(a * (math.sqrt(2) + math.asinh(1)) / 3, rel=0.01)


def test_a_ball_rolls_against_rolling_resistance_not_sliding_friction():
    b = SceneBuilder(view="top").disk("ball", 100, 240, 15, label="rubber ball")
    v0 = 1.0
    traj = simulate(b.scene(), control_plan(["ball"], [phys("ball", 0.2, 0.9, 0.5, v=(v0, 0, 0))], steps=150),
                       b.masks).trajectory
    a = materials.ROLL_RESISTANCE * G
    path = traj.path("ball")
    assert (path[-1].x - path[0].x) / traj.px_per_m == pytest.approx(v0 * v0 / (2 * a), abs=v0 * _h(traj) + 1e-3)


def _cup_on_saucer(saucer_mass=0.4):
    b = SceneBuilder(view="top").disk("saucer", 300, 240, 120, label="saucer").disk("cup", 300, 240, 40, label="cup")
    b.masks["saucer"] = (b.masks["saucer"] > 0) & ~(b.masks["cup"] > 0)  # one owner per pixel, as perception makes them
    return held(b, "cup", "saucer")


def test_a_cup_slides_over_its_saucer_which_stays_then_onto_the_table():
    b = _cup_on_saucer()
    mu_cup, mu_saucer, v0 = 0.5, 0.4, 2.0
    plan = control_plan(["cup"], [phys("cup", 0.3, mu_cup, 0.2, v=(v0, 0, 0)), phys("saucer", 0.4, mu_saucer, 0.2)],
                        steps=120)
    traj = simulate(b.scene(), plan, b.masks).trajectory
    ppm = traj.px_per_m
    cup, saucer = traj.path("cup"), traj.path("saucer")
    # the saucer is held by the table (its load: both weights) more than the cup drags it
    assert max(math.hypot(s.x - saucer[0].x, s.y - saucer[0].y) for s in saucer) < 0.5
    a_on = mu_cup * mu_saucer * G
    on = [(f.time_s, s) for f, s in zip(traj.frames, cup, strict=True) if s.x < 300 + 120 - 5]
    for t, s in on[2:]:
        assert s.vx / ppm == pytest.approx(v0 - a_on * t, abs=a_on * _h(traj) * 1.01 + 1e-3)  # friction with the saucer
    # off the saucer's rim its friction is the table's: it stops where the two slides add up
    x_off = (300 + 120 + OFF_PX - cup[0].x) / ppm
    v_off = math.sqrt(v0 * v0 - 2 * a_on * x_off)
    a_table = mu_cup * WOOD * G
    expected = x_off + v_off * v_off / (2 * a_table)
    assert (cup[-1].x - cup[0].x) / ppm == pytest.approx(expected, abs=0.01)


OFF_PX = 2.0  # physics.planar.OFF_MARGIN_PX: off once the centre is this far past the outline


def test_a_spun_saucer_turns_in_place_and_the_cup_on_it_turns_with_it():
    b = _cup_on_saucer()
    w0, mu_cup, mu_saucer, m_cup, m_saucer = 6.0, 0.5, 0.4, 0.3, 0.4
    plan = control_plan(["saucer"], [phys("cup", m_cup, mu_cup, 0.2), phys("saucer", m_saucer, mu_saucer, 0.2)],
                        actions=[{"object_id": "saucer", "kind": "spin", "amount": w0}], steps=90)
    res = simulate(b.scene(), plan, b.masks)
    traj, diag = res.trajectory, res.diagnostics
    cup, saucer = traj.path("cup"), traj.path("saucer")
    # Spun at once, the saucer first drags the cup round by their friction torque tau_c (both
    # slip), then the two turn as one against the table's torque tau_t (load m_s + m_c).
    ppm, arm = traj.px_per_m, (lambda oid: 2 / 3 * math.sqrt((b.masks[oid] > 0).sum() / math.pi))  # equal-area discs
    i_s, i_c = diag.moments["saucer"], diag.moments["cup"]
    tau_t = mu_saucer * WOOD * (m_saucer + m_cup) * G * ppm * arm("saucer")
    tau_c = mu_cup * mu_saucer * m_cup * G * ppm * arm("cup")
    a_s, a_c = (tau_t + tau_c) / i_s, tau_c / i_c
    t1 = w0 / (a_s + a_c)
    w1 = a_c * t1
    together = w1 * w1 / (2 * tau_t / (i_s + i_c))
    assert saucer[-1].angle == pytest.approx(w0 * t1 - a_s * t1 * t1 / 2 + together, rel=0.02)
    assert cup[-1].angle == pytest.approx(a_c * t1 * t1 / 2 + together, rel=0.02)  # carried round by friction
    assert saucer[-1].omega == pytest.approx(0, abs=1e-6) and cup[-1].omega == pytest.approx(0, abs=1e-6)
    for path in (cup, saucer):
        assert max(math.hypot(s.x - path[0].x, s.y - path[0].y) for s in path) < 1.0  # nothing wanders or is flung


def test_a_body_at_rest_stays_at_rest_and_an_ideal_table_has_no_friction():
    b = SceneBuilder(view="top").box("a", 100, 200, 140, 240).box("b", 300, 200, 340, 240).table()
    plan = control_plan(["a"], [phys("a", 1.0, 0.5, 0.2, v=(1.0, 0, 0)), phys("b", 1.0, 0.5, 0.2)], steps=15)
    traj = simulate(b.scene(), plan, b.masks).trajectory
    assert all(s.vx / traj.px_per_m == pytest.approx(1.0) for s in traj.path("a"))
    assert all(s.x == traj.path("b")[0].x for s in traj.path("b"))
