"""PhysGen scenes play as PhysGen plays them: its push, its primitives, its stepping, its overlaps.

Oracles are independent of the code under test: closed forms (the spin of a push at the local
origin, the enclosing radius, Euler's free fall) and the trajectories PhysGen's own,
unmodified simulation produced on the same scene folders (tests/data/physgen_reference.json,
made by tools/physgen_reference.py).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from _physgen_scenes import SCENES, write_scene
from physgen_compare import centroid_tracks, errors, reference, simulate_scene

from physlayer_agent.cli import main
from physlayer_agent.physgen import PX_PER_M, import_physgen
from physlayer_agent.physics import simulate_run

H = W = 256
DT = 1 / 60


def _folder(tmp: Path, masks: dict[int, np.ndarray], obj_info: dict, **sim) -> Path:
    """A minimal PhysGen folder (flat grey photo; only masks and sim.yaml matter here)."""
    import cv2

    tmp.mkdir(parents=True, exist_ok=True)
    ids = np.zeros((H, W), np.uint8)
    for k, m in masks.items():
        ids[m] = k
    grey = np.full((H, W, 3), 128, np.uint8)
    cv2.imwrite(str(tmp / "original.png"), grey)
    cv2.imwrite(str(tmp / "inpaint.png"), grey)
    cv2.imwrite(str(tmp / "mask.png"), ids)
    base = {
        "cat": "t",
        "animation_frames": 16,
        "size": [W, H],
        "num_steps": 60,
        "gravity": 0,
        "init_velocity": {},
        "init_acc": None,
        "edge_list": [],
        "obj_info": obj_info,
    }
    base.update(sim)
    (tmp / "sim.yaml").write_text(yaml.safe_dump(base))
    return tmp


def _every_step(res):
    plan = res.plan.model_copy(deep=True)
    plan.simulation.frames = None
    traj = simulate_run(res.run, plan).trajectory
    return traj


def _state(traj, oid, step):
    f = next(f for f in traj.frames if f.step == step)
    return next(o for o in f.objects if o.id == oid)


# -- the push: init_acc at the body's local origin spins a polygon ----------------------------
def test_a_block_pushed_at_its_image_origin_spins_by_the_closed_form(tmp_path):
    """A 41x21 px block at (150..190, 100..120), pushed by init_acc (-20, 8) px/s^2.

    PhysGen's polygon is the hull of the boundary pixels' centres: a 40 x 20 rectangle with
    its centre of mass c = (170, 110); its local origin is the image's (0, 0), so the impulse
    m a at r = -c gives v = a and omega = m (r x a) / I, I = m (40^2 + 20^2) / 12."""
    m = np.zeros((H, W), bool)
    m[100:121, 150:191] = True
    d = _folder(
        tmp_path / "pg",
        {1: m},
        {
            1: {
                "label": "block",
                "density": 0.5,
                "mass": None,
                "friction": 0.5,
                "elasticity": 0.2,
                "primitive": "polygon",
            }
        },
        init_acc={1: [-20.0, 8.0]},
    )
    res = import_physgen(d, tmp_path / "run")
    ax, ay = -20.0, 8.0
    rx, ry = -170.0, -110.0
    omega = (rx * ay - ry * ax) / ((40**2 + 20**2) / 12)  # the mass cancels
    assert omega == pytest.approx(-21.36, abs=0.005)  # negative: counter-clockwise on screen
    traj = _every_step(res)
    for n in (1, 30, 60):  # no gravity, nothing to hit: the push's velocity and spin stay
        s = _state(traj, "block", n)
        assert s.omega == pytest.approx(omega, rel=1e-9)
        assert s.angle == pytest.approx(omega * n * DT, rel=1e-9)
        assert (s.vx, s.vy) == pytest.approx((ax, ay), rel=1e-9)
        assert (s.x, s.y) == pytest.approx((170 + ax * n * DT, 110 + ay * n * DT), abs=1e-6)
    assert any("spin of -21.36" in n and "local origin" in n for n in res.notes)


def test_an_irregular_polygon_spins_by_its_hull_moment(tmp_path):
    """An L-shaped toy: the spin from the convex hull's area moments (shoelace, computed here)."""
    import cv2

    m = np.zeros((H, W), bool)
    m[60:130, 40:70] = True
    m[110:130, 70:140] = True
    d = _folder(
        tmp_path / "pg",
        {3: m},
        {3: {"label": "toy", "density": 1.0, "mass": None, "friction": 0.5, "elasticity": 0.3, "primitive": "polygon"}},
        init_acc={3: [-100.0, 0.0]},
    )
    res = import_physgen(d, tmp_path / "run")
    ys, xs = np.nonzero(m)
    hull = cv2.convexHull(np.stack([xs, ys], 1).astype(np.float64).astype(np.float32))[:, 0, :].astype(np.float64)
    x, y = hull[:, 0], hull[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    area = cross.sum() / 2
    cx, cy = ((x + x1) * cross).sum() / (6 * area), ((y + y1) * cross).sum() / (6 * area)
    jz = ((x * x + x * x1 + x1 * x1 + y * y + y * y1 + y1 * y1) * cross).sum() / 12  # about the origin
    i_cm = abs(jz) - abs(area) * (cx * cx + cy * cy)  # per unit density, about the centre of mass
    omega = abs(area) * ((-cx) * 0.0 - (-cy) * (-100.0)) / i_cm
    traj = _every_step(res)
    assert _state(traj, "toy", 10).omega == pytest.approx(omega, rel=1e-6)
    assert res.run.read_json("physgen_import.json")["objects"]["toy"]["angular_velocity_rad_s"] == pytest.approx(
        omega, rel=1e-6
    )


def test_a_pushed_circle_does_not_spin(tmp_path):
    """A circle's body sits at its centre in PhysGen: the impulse goes through the centre."""
    yy, xx = np.mgrid[0:H, 0:W]
    d = _folder(
        tmp_path / "pg",
        {1: (xx - 200) ** 2 + (yy - 80) ** 2 <= 15**2},
        {1: {"label": "ball", "mass": 50, "density": None, "friction": 0.5, "elasticity": 0.5, "primitive": "circle"}},
        init_acc={1: [-100.0, 50.0]},
    )
    res = import_physgen(d, tmp_path / "run")
    s = _state(_every_step(res), "ball", 20)
    assert s.omega == 0.0 and (s.vx, s.vy) == pytest.approx((-100.0, 50.0))


# -- primitives: a circle gets the mask's enclosing radius ------------------------------------
def test_a_circle_primitive_gets_the_enclosing_radius_and_rests_on_it(tmp_path):
    """A 21x21 px square declared a circle: pixel centres span 20 px, so PhysGen's circle
    (cv2.minEnclosingCircle) has r = 10 sqrt(2) = 14.14 px, not the equal-area 21/sqrt(pi) = 11.85 px.
    Dropped onto the edge y = 200, its centre comes to rest r above it."""
    m = np.zeros((H, W), bool)
    m[100:121, 100:121] = True
    d = _folder(
        tmp_path / "pg",
        {1: m},
        {1: {"label": "ball", "mass": 20, "density": None, "friction": 0.5, "elasticity": 0.0, "primitive": "circle"}},
        gravity=980,
        num_steps=90,
        edge_list=[[[0, 200], [256, 200]]],
    )
    res = import_physgen(d, tmp_path / "run")
    r = 10 * math.sqrt(2)
    assert res.run.read_json("physgen_import.json")["objects"]["ball"]["radius_px"] == pytest.approx(r, abs=1e-3)
    assert any("r=14.14 px" in n for n in res.notes)
    s = _state(_every_step(res), "ball", 90)
    assert s.y == pytest.approx(200 - r, abs=0.3)  # pymunk's collision slop is 0.1 px
    assert abs(s.y - (200 - 21 / math.sqrt(math.pi))) > 2.0


def test_every_pool_ball_is_a_circle_of_its_enclosing_radius(tmp_path):
    """Pool: 16 circle primitives (the import traced 7 of them as polygons before)."""
    from physlayer_agent.physics import load_masks
    from physlayer_agent.physics.inputs import prepare

    folder = write_scene("pool", tmp_path / "data")
    res = import_physgen(folder, tmp_path / "run")
    setup = prepare(res.scene, res.plan, load_masks(res.run, res.scene))
    assert [b.geometry.kind for b in setup.bodies] == ["circle"] * 16
    # A disk of radius 14 about a non-integer centre: its boundary pixels' enclosing circle is
    # within a pixel of 14 (and never the equal-area radius of the clipped, overlapped masks).
    cue = next(b for b in setup.bodies if b.id == res.id_map[1])
    assert cue.geometry.circle[2] == pytest.approx(14.0, abs=0.05)
    assert all(13.0 < b.geometry.circle[2] < 14.6 for b in setup.bodies)


# -- overlaps at t=0 are left to pymunk ---------------------------------------------------
def test_circles_overlapping_at_t0_are_pushed_apart_as_pymunk_does(tmp_path):
    """Two equal discs overlapping by 4 px, at rest, no gravity: PhysGen leaves the overlap to
    pymunk, whose position correction separates them symmetrically along the line of centres
    (no velocity is left: the correction is a bias, not momentum); our own semantics ghost the
    pair, so it stays put."""
    yy, xx = np.mgrid[0:H, 0:W]
    a, b = (xx - 100) ** 2 + (yy - 128) ** 2 <= 20**2, (xx - 136) ** 2 + (yy - 128) ** 2 <= 20**2
    info = {
        i: {"label": "ball", "mass": 10, "density": None, "friction": 0.3, "elasticity": 0.5, "primitive": "circle"}
        for i in (1, 2)
    }
    d = _folder(tmp_path / "pg", {1: a & ~b, 2: b}, info, num_steps=30)
    pg = import_physgen(d, tmp_path / "run")
    traj = _every_step(pg)
    c1, c2 = (_state(traj, oid, 0) for oid in ("ball", "ball_2"))
    s1, s2 = (_state(traj, oid, 30) for oid in ("ball", "ball_2"))
    assert s1.x < c1.x - 1 and s2.x > c2.x + 1
    assert c1.x - s1.x == pytest.approx(s2.x - c2.x, abs=1e-6) and s1.y == s2.y == c1.y
    r = [pg.run.read_json("physgen_import.json")["objects"][k]["radius_px"] for k in ("ball", "ball_2")]
    assert s2.x - s1.x == pytest.approx(sum(r), abs=0.3)  # just touching, to pymunk's slop
    ours = import_physgen(d, tmp_path / "ours", semantics="physlayer")
    o = _every_step(ours)
    assert _state(o, "ball", 30).x == pytest.approx(_state(o, "ball", 0).x, abs=1e-6)


# -- against PhysGen's own simulation -------------------------------------------------------
@pytest.mark.parametrize("name", SCENES)
def test_matches_physgen_run_unmodified(name, tmp_path):
    """Mean distance <= 2 px between our and PhysGen's initial-mask-centroid tracks, every step."""
    per = errors(name, reference()["scenes"][name], tmp_path)
    mean = float(np.mean(np.concatenate(list(per.values()))))
    assert mean <= 2.0, {k: round(float(v.mean()), 2) for k, v in per.items()}


def test_the_reference_holds_the_outcomes_that_matter():
    """The committed PhysGen numbers show what each scene is about (else the comparison is weak)."""
    ref = reference()["scenes"]
    toy, ball = ref["pig_ball"]["objects"]["3"], ref["pig_ball"]["objects"]["1"]
    assert max(abs(a) for a in toy["angle"]) > math.pi  # the push spins the toy: it flips off the book
    assert ball["centroid"][-1][1] > 512 and ball["centroid"][-1][0] < 182  # off the shelf's end, out of the picture
    rack = [o for k, o in ref["pool"]["objects"].items() if k != "1"]
    assert sum(math.dist(o["centroid"][0], o["centroid"][-1]) > 20 for o in rack) >= 12  # the break
    dom = ref["domino"]["objects"]
    assert all(abs(dom[str(i)]["angle"][-1]) > 1.0 for i in range(1, 7))  # all six fall
    first = [next(n for n, a in enumerate(dom[str(i)]["angle"]) if abs(a) > 0.3) for i in range(6, 0, -1)]
    assert first == sorted(first)  # right to left
    assert ref["car"]["objects"]["1"]["centroid"][-1][0] < 0  # it drives out of the picture


def test_our_refinements_would_not_match(tmp_path):
    """The comparison can fail: 8 sub-steps change pig_ball's outcome (the ball's path)."""
    per = errors("pig_ball", reference()["scenes"]["pig_ball"], tmp_path, substeps=8)
    assert float(np.mean(per[1])) > 20.0


def test_frames_are_the_states_physgen_shows(tmp_path):
    res, _ = simulate_scene("domino", tmp_path / "a")
    traj = simulate_run(res.run, res.plan).trajectory
    assert [f.step for f in traj.frames] == [0] + [10 * k + 1 for k in range(1, 16)]  # 160 steps, 16 frames
    ref = reference()["scenes"]["domino"]["objects"]
    ours = centroid_tracks(res, traj)
    for k, f in enumerate(traj.frames):
        for pid, track in ours.items():
            assert math.dist(track[k], ref[str(pid)]["centroid"][f.step]) < 0.01


# -- limits: every scene PhysGen ships is accepted, with its own values ----------------------
def test_pool_break_speed_and_small_elasticities_are_kept(tmp_path):
    pool = import_physgen(write_scene("pool", tmp_path / "d"), tmp_path / "pool")
    cue = next(g for g in pool.plan.source_physics if g.object_id == pool.id_map[1])
    assert cue.initial_velocity.x * PX_PER_M == pytest.approx(-5982.35)  # 59.9 m/s: PhysGen's own break
    assert pool.plan.physics_for(pool.id_map[1]).initial_velocity.x == -50.0  # what a planner may propose
    assert any("x speed (m/s) -59.88" in n and "kept as PhysGen gives it" in n for n in pool.notes)
    dom = import_physgen(write_scene("domino", tmp_path / "d"), tmp_path / "dom")
    assert {g.elasticity for g in dom.plan.source_physics} == {0.01}
    car = import_physgen(write_scene("car", tmp_path / "d"), tmp_path / "car")
    assert car.scene.supports[0].elasticity == 1.0 and car.plan.source_physics[0].elasticity == 0.05


def test_cli_says_which_semantics(tmp_path, capsys):
    d = write_scene("car", tmp_path / "d")
    assert main(["import-physgen", str(d), "-o", str(tmp_path / "run")]) == 0
    out = capsys.readouterr().out
    assert "1 sub-steps" in out and "physgen semantics" in out and "note: semantics physgen" in out
    assert (
        main(["import-physgen", str(d), "-o", str(tmp_path / "run2"), "--semantics", "physlayer", "--substeps", "4"])
        == 0
    )
    assert "4 sub-steps" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:
        main(["import-physgen", str(d), "-o", str(tmp_path / "run3"), "--semantics", "bullet"])
    assert e.value.code == 2 and "invalid choice: 'bullet'" in capsys.readouterr().err


# -- render: PhysGen's background everywhere it differs from the photo ----------------------
def test_no_shadow_or_outline_stays_where_the_car_started(tmp_path):
    import cv2

    from physlayer_agent.synthesis import RenderOptions, frames, load_inputs

    res, _ = simulate_scene("car", tmp_path)
    traj = simulate_run(res.run, res.plan).trajectory
    folder = tmp_path / "data" / "car"
    photo = cv2.cvtColor(cv2.imread(str(folder / "original.png")), cv2.COLOR_BGR2RGB).astype(int)
    inpaint = cv2.cvtColor(cv2.imread(str(folder / "inpaint.png")), cv2.COLOR_BGR2RGB).astype(int)
    mask = cv2.imread(str(folder / "mask.png"), cv2.IMREAD_UNCHANGED) > 0
    ring = (np.abs(photo - inpaint).max(axis=-1) > 30) & ~mask  # the shadow only the photo has
    assert ring.sum() > 300
    out = list(frames(load_inputs(res.run), RenderOptions(shadows=False)))
    first, last = out[0].astype(int), out[-1].astype(int)
    assert np.abs(first[ring] - photo[ring]).max() <= 1  # frame 0 is the photo, as in PhysGen
    assert traj.frames[-1].objects[0].x < 0  # the car has left the picture
    assert np.abs(last[ring] - inpaint[ring]).mean() < 2.0
    assert np.abs(last[mask] - inpaint[mask]).mean() < 2.0  # and its hole is the background
