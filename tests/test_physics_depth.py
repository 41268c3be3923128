"""Depth motion: S(d) is the pinhole ratio, a receding ground object slides to the horizon,
depth feels ground friction, and crossing a layer boundary changes the collision layer."""

from __future__ import annotations

import pytest
from _physics_scenes import SceneBuilder, control_plan, phys

from physlayer_agent.physics import simulate
from physlayer_agent.physics.depth import RESCALE_EPS, DepthState, contact_row, horizon_offset, scale_at

G = 9.81


@pytest.mark.parametrize("f,d", [(2.0, 0.0), (2.0, 2.0), (2.0, -1.0), (5.0, 0.37), (0.5, 10.0)])
def test_scale_is_the_pinhole_ratio(f, d):
    assert scale_at(d, f) == f / (f + d)  # exact
    assert scale_at(d, f, s0=2.0) == 2.0 * f / (f + d)
    assert scale_at(-f, f) == float("inf")  # at the camera: nothing sensible to draw


def test_horizon_slide_is_exact_for_the_pinhole():
    f_px, h_cam, v0 = 800.0, 1.5, 120.0
    z0 = 3.0
    vc0 = v0 + f_px * h_cam / z0  # where the ground at z0 projects
    for z in (1.0, 3.0, 4.5, 10.0, 100.0):
        assert contact_row(z0 / z, v0, vc0) == pytest.approx(v0 + f_px * h_cam / z, rel=1e-12)
        assert vc0 + horizon_offset(z0 / z, v0, vc0) == pytest.approx(v0 + f_px * h_cam / z, rel=1e-12)


def test_depth_state_integrates_and_friction_never_reverses():
    d = DepthState(2.0, vz=1.0)
    for _ in range(100):
        d.step(0.0, 0.01)
    assert d.z == pytest.approx(3.0) and d.scale == pytest.approx(2.0 / 3.0)
    d.step(0.0, 0.01, friction_decel_m_s2=1000.0)
    assert d.vz == 0.0


def test_receding_object_in_top_view_scales_exactly():
    b = SceneBuilder(view="top").box("a", 100, 200, 140, 240, depth=2.0)
    result = simulate(b.scene(), control_plan(["a"], [phys("a", v=(0, 0, 1.5))], steps=30), b.masks)
    traj, report = result.trajectory, result.report
    for f, s in zip(traj.frames, traj.path("a")):
        z = 2.0 + 1.5 * f.time_s
        assert s.z == pytest.approx(z, rel=1e-12)
        assert s.scale == pytest.approx(2.0 / z, rel=1e-12)  # S = z0 / z = S0 f / (f + d)
        assert s.y == pytest.approx(219.5, abs=1e-6)  # no horizon in a top view
    assert report.passed


def test_receding_ground_object_slides_to_the_horizon():
    f_px, v0, z0 = 500.0, 99.5, 2.0
    ground = v0 + f_px * 1.0 / z0  # camera 1 m above the ground: the ground at 2 m is row 349.5
    b = SceneBuilder(focal=f_px, horizon=v0).box("a", 100, 310, 160, 350, depth=z0)  # pixel rows 310..349: edge 349.5
    b.ground(y=ground + 0.5, friction=0.0)  # segment radius 0.5: its surface is the ground row
    result = simulate(b.scene(), control_plan(["a"], [phys("a", 1.0, 0.5, 0.1, v=(0, 0, 2.0))], steps=45), b.masks)
    traj, report = result.trajectory, result.report
    half = ground - traj.track("a").origin.y  # centre of gravity to the contact row at t0
    for f, s in zip(traj.frames, traj.path("a")):
        z = z0 + 2.0 * f.time_s  # frictionless ground: constant depth velocity
        assert s.z == pytest.approx(z, rel=1e-9)
        bottom = s.y + s.scale * half
        # the pinhole: the ground at z is f h / z below the horizon. The collision shape follows
        # the scale in steps of RESCALE_EPS, which moves the bottom by up to that share of ``half``.
        assert bottom == pytest.approx(v0 + f_px * 1.0 / z, abs=RESCALE_EPS * half + 0.05)
    assert traj.path("a")[-1].scale == pytest.approx(2.0 / 5.0)
    assert report.passed, report.violations


def test_depth_motion_feels_ground_friction():
    b = SceneBuilder().box("a", 100, 360, 180, 400, depth=2.0).ground(y=400.5, friction=1.0)
    mu, vz0 = 0.5, 2.0
    traj = simulate(b.scene(), control_plan(["a"], [phys("a", 1.0, mu, 0.1, v=(0, 0, vz0))], steps=30), b.masks).trajectory
    h = traj.dt / traj.substeps
    for f, s in zip(traj.frames, traj.path("a")):
        if 0.05 < f.time_s < vz0 / (mu * G) - 0.05:
            assert s.vz == pytest.approx(vz0 - mu * G * f.time_s, abs=mu * G * traj.dt + 1e-6)
    assert traj.path("a")[-1].vz == 0.0
    stop = traj.path("a")[-1].z - 2.0
    assert stop == pytest.approx(vz0**2 / (2 * mu * G), abs=mu * G * traj.dt * (vz0 / (mu * G)) + h)


def test_crossing_a_layer_boundary_changes_the_layer():
    layers = [{"index": 0, "depth_min": 0.0, "depth_max": 3.0, "object_ids": ["a"]},
              {"index": 1, "depth_min": 3.0, "depth_max": 100.0, "object_ids": ["far"]}]
    b = SceneBuilder(view="top", layers=layers).box("a", 100, 200, 140, 240, depth=2.0, layer=0)
    b.box("far", 300, 200, 340, 240, depth=4.0, layer=1)
    # a recedes (2 -> past 3 m at t = 0.5 s) and moves right towards far: it hits far only in layer 1
    plan = control_plan(["a"], [phys("a", 1.0, 0.1, 0.5, v=(1.0, 0, 2.0)), phys("far", 1.0, 0.1, 0.5)], steps=40)
    traj = simulate(b.scene(), plan, b.masks).trajectory
    for s in traj.path("a"):
        assert s.layer == (0 if s.z < 3.0 else 1)
    assert {s.layer for s in traj.path("a")} == {0, 1}
    hits = [ev for ev in traj.events if {ev.a, ev.b} == {"a", "far"}]
    assert hits and all(ev.time_s > 0.5 for ev in hits)


def test_depth_force_is_f_over_m():
    b = SceneBuilder(view="top").box("a", 100, 200, 140, 240, depth=2.0)
    plan = control_plan(["a"], [phys("a", 2.0)], actions=[
        {"object_id": "a", "kind": "force", "vector": {"x": 0, "y": 0, "z": 4.0}, "duration_s": 1.0}], steps=30)
    traj = simulate(b.scene(), plan, b.masks).trajectory
    for f, s in zip(traj.frames, traj.path("a")):
        assert s.z == pytest.approx(2.0 + 0.5 * (4.0 / 2.0) * f.time_s**2, abs=1e-9)
