"""Side-view scene model: contacts that hold at t=0 (issue 11, side-view part).

Given a built scene with known masks, when it is simulated, then side-by-side neighbours
collide instead of passing through each other, a scene with correct masks is at rest, and
each settle repair does what it says.
"""

from __future__ import annotations

import numpy as np
import pytest
from _physics_scenes import SceneBuilder, control_plan, phys
from _physics_scenes import scene_with as _scene
from _physics_scenes import surface_line as _line

from physlayer_agent.physics import simulate
from physlayer_agent.physics.contacts import collision_masks, split_pair
from physlayer_agent.schema.scene import Scene


def _row(H=240, W=320):
    """Two blocks side by side on a table whose shared boundary wiggles by a pixel from row to
    row, as a segmentation's does: the masks share no pixel, their hulls overlap."""
    left = np.zeros((H, W), bool)
    right = np.zeros((H, W), bool)
    for y in range(150, 200):
        edge = 160 + (1 if y % 2 else -1)
        left[y, 100:edge] = True
        right[y, edge:220] = True
    b = SceneBuilder(W, H).mask("a", left).mask("b", right)
    return b, _scene(b, [_line("table", 0, 320, 200, kind="table")], {"a": ["table"], "b": ["table"]},
                     touching=[("a", "b")])


def test_a_wiggly_shared_boundary_is_split_at_one_line():
    b, s = _row()
    a, c = (b.masks["a"] > 0), (b.masks["b"] > 0)
    ca, cb = split_pair(a, c)
    ra, lb = np.flatnonzero(ca.any(axis=0)).max(), np.flatnonzero(cb.any(axis=0)).min()
    assert ra < lb and lb - ra <= 2  # no shared column left, at most one pixel of gap
    assert ca.sum() >= 0.95 * a.sum() and cb.sum() >= 0.95 * c.sum()
    # one lying over the other's top (their columns overlap deeply) is no side contact: untouched
    over = np.zeros_like(a)
    over[150:160, 130:220] = True
    assert split_pair(a & ~over, over)[1] is over
    assert collision_masks([], {"a": a})["a"] is a


def test_a_pushed_block_pushes_its_neighbour_instead_of_sliding_into_it():
    b, s = _row()
    plan = control_plan(["a"], [phys("a", v=(1.5, 0.0, 0.0)), phys("b")], steps=30)
    traj = simulate(s, plan, b.masks).trajectory
    pa, pb = traj.path("a"), traj.path("b")
    assert pb[-1].x - pb[0].x > 5  # the neighbour was pushed
    gap0 = pb[0].x - pa[0].x
    assert min(q.x - p.x for p, q in zip(pa, pb, strict=True)) > gap0 - 4  # a never slid into b
    # deeper overlaps are occlusions (one in front of the other): ghosted, the push passes through
    s.touching = []
    deep = {"a": b.masks["a"].copy(), "b": b.masks["b"]}
    deep["a"][150:200, 160:172] = 255
    traj = simulate(s, plan, deep).trajectory
    pa, pb = traj.path("a"), traj.path("b")
    assert pb[-1].x - pb[0].x < 1 and pa[-1].x - pa[0].x > 30


def _wiggly_pair(amp: int):
    H, W = 240, 320
    left, right = np.zeros((H, W), bool), np.zeros((H, W), bool)
    for y in range(150, 200):
        e = 160 + (amp if y % 2 else -amp)
        left[y, 100:e], right[y, e:220] = True, True
    b = SceneBuilder(W, H).mask("a", left).mask("b", right)
    return b, _scene(b, [_line("table", 0, 320, 200, kind="table")], {"a": ["table"], "b": ["table"]})


def test_overlapping_outlines_push_apart_and_the_settle_separates_them():
    from physlayer_agent.perception.settle import settle_scene, simulate_still

    b, s = _wiggly_pair(2)  # a boundary wiggling 2 px either way, the pair not known as touching
    masks = {k: v > 0 for k, v in b.masks.items()}
    moved, _ = simulate_still(s, masks)
    assert moved["a"] > 2 and moved["b"] > 2  # as perceived, they push each other apart
    before = masks["a"].sum()
    rep = settle_scene(s, masks)
    assert [(r.object_id, r.action) for r in rep.repairs] == [("a", "separate_outlines")]
    assert 0 < before - masks["a"].sum() <= 0.2 * before and not (masks["a"] & masks["b"]).any()
    assert rep.passed and max(rep.residual_px.values()) <= 1.0 and not any(o.held_static for o in s.objects)


def test_a_small_settling_from_mask_noise_reseats_the_outline_and_the_photo_stays():
    from physlayer_agent.perception.settle import settle_scene

    # a block whose mask stops 4 px short of the block under it (a segmentation's ragged
    # edge), the support graph having missed the contact: it drops 4 px onto it, level
    b = SceneBuilder(320, 480).box("low", 100, 156, 200, 200).box("top", 120, 112, 180, 152)
    s = _scene(b, [_line("floor", 0, 320, 200, kind="floor")], {"low": ["floor"]})
    rep = settle_scene(s, {k: v > 0 for k, v in b.masks.items()})
    assert [(r.object_id, r.action) for r in rep.repairs] == [("top", "reseat_outline")]
    assert rep.moved_px["top"] > 2 and rep.residual_px["top"] <= 1.0 and rep.passed
    dx, dy, angle, cx, cy = s.object("top").rest_pose
    assert dy == pytest.approx(4.0, abs=1.0) and abs(dx) < 0.5 and abs(angle) < 0.01
    assert not s.object("top").held_static
    # it still falls when its support goes, drawn from where the photo has it
    plan = {"task_type": "remove", "targets": ["low"], "remove": {"object_ids": ["low"]}, "simulation": {"steps": 30}}
    traj = simulate(s, plan, b.masks).trajectory
    path = traj.path("top")
    origin = next(t.origin for t in traj.tracks if t.id == "top")
    # p -> (x, y) + R(angle) (p - origin) is the identity at t=0: the cut-out is drawn as in the photo
    assert (path[0].x, path[0].y, path[0].angle) == pytest.approx((origin.x, origin.y, 0.0), abs=1e-6)
    assert path[-1].y - path[0].y > 20


def test_a_settling_that_turns_an_outline_is_held_not_reseated():
    from physlayer_agent.perception.settle import settle_scene

    # the block under it has a top sloping 4 px (a ragged mask): reseating it turned would
    # leave a tilted top for whatever lands on it, so it is held still instead
    b = SceneBuilder(320, 480)
    low = np.zeros((480, 320), bool)
    for x in range(100, 200):
        low[156 + (x - 100) * 4 // 100:200, x] = True
    b.mask("low", low).box("top", 120, 112, 180, 152)
    s = _scene(b, [_line("floor", 0, 320, 200, kind="floor")], {"low": ["floor"]})
    rep = settle_scene(s, {k: v > 0 for k, v in b.masks.items()})
    assert [(r.object_id, r.action) for r in rep.repairs] == [("top", "hold_static")]
    assert s.object("top").rest_pose is None and s.object("top").held_static and rep.passed


def test_the_row_is_at_rest_without_any_repair():
    from physlayer_agent.perception.settle import settle_scene

    b, s = _row()
    rep = settle_scene(s, {k: v > 0 for k, v in b.masks.items()})
    assert rep.passed and rep.repairs == [], rep.moved_px


# -- a launch is a burn, not a kick --------------------------------------------------------------
def _pad():
    b = SceneBuilder(320, 480, focal=500.0, horizon=-20.0).box("rocket", 150, 200, 170, 400, label="rocket")
    b.ground("floor", y=400.5, kind="floor")
    b.objects[0]["held_by"] = ["floor"]
    return b


def test_a_launch_burns_along_the_body_axis_for_the_whole_video_and_leaves_the_top():
    from physlayer_agent.physics.outcome import intent_for, outcome_checks
    from physlayer_agent.planning.rule_planner import plan_instruction
    from physlayer_agent.planning.solver import animation_s

    b = _pad()
    s = b.scene()
    p = plan_instruction(s, "launch the rocket").plan
    (burn,) = [a for a in p.control.actions if a.kind == "force"]
    assert burn.duration_s == pytest.approx(animation_s(p.simulation), abs=0.05) and burn.vector.x == 0
    traj = simulate(s, p, b.masks).trajectory
    ys = [q.y for q in traj.path("rocket")]
    assert all(y1 <= y0 + 0.5 for y0, y1 in zip(ys, ys[1:], strict=False))  # it never sinks back
    assert ys[-1] < 0  # its centre is above the top of the picture
    assert not [v for v in outcome_checks(s, intent_for(s, "launch the rocket", p), traj) if v.check == "asked_motion"]


def test_a_launch_that_coasts_up_and_falls_back_is_caught():
    from physlayer_agent.physics.outcome import intent_for, outcome_checks

    b = _pad()
    s = b.scene()
    kick = control_plan(["rocket"], [phys("rocket", mass=2.0, elasticity=0.1)],
                        [{"object_id": "rocket", "kind": "force", "vector": {"x": 0, "y": -30.0, "z": 0},
                          "duration_s": 1.0}], steps=120)
    kick.instruction = "launch the rocket"
    traj = simulate(s, kick, b.masks).trajectory
    ys = [q.y for q in traj.path("rocket")]
    assert min(ys) < ys[0] - 50 and ys[-1] > min(ys) + 50  # up, then back down
    bad = [v for v in outcome_checks(s, intent_for(s, "launch the rocket", kick), traj)
           if v.check == "asked_motion" and "whole animation" in v.hint]
    assert bad and bad[0].observed > 50 and bad[0].limit == pytest.approx(0.01 * 480)
    # a plain lift may come back down: "lift the rocket" is no launch
    assert not [v for v in outcome_checks(s, intent_for(s, "lift the rocket", kick), traj)
                if v.check == "asked_motion" and "falls back" in v.hint]


# -- floors per layer ---------------------------------------------------------------------------
def _box_mask(x0, y0, x1, y1, H=300, W=400):
    m = np.zeros((H, W), bool)
    m[y0:y1, x0:x1] = True
    return m


def _floors(objs, on_floor, layer, used=(), held=None):
    """finish_surfaces on boxes: ``objs`` id -> (x0, y0, x1, y1) or a mask."""
    from physlayer_agent.perception.supports import finish_surfaces

    masks = {k: (_box_mask(*v) if isinstance(v, tuple) else v) for k, v in objs.items()}
    boxes = {}
    for k, m in masks.items():
        ys, xs = np.nonzero(m)
        boxes[k] = objs[k] if isinstance(objs[k], tuple) else (int(xs.min()), int(ys.min()), int(xs.max()) + 1,
                                                              int(ys.max()) + 1)
    bottoms = {k: float(np.nonzero(m)[0].max()) for k, m in masks.items()}
    held_by = held or {k: [] for k in masks}
    out = finish_surfaces(list(used), held_by, on_floor, bottoms, boxes, layer, {k: 2.0 for k in masks}, masks,
                          (300, 400), "side", [])
    return {s.id: s for s in out}, held_by


def test_a_back_layer_falls_to_a_floor_behind_the_front_one_not_to_the_image_bottom():
    shelf = Scene.model_validate({"image": {"path": "i", "width": 1, "height": 1}, "camera": {"focal_px": 1,
                                  "horizon_row": 0}, "surfaces": [_line("shelf", 150, 390, 80)]}).surfaces[0]
    surf, held = _floors({"bike": (20, 100, 300, 250), "bottle": (200, 50, 215, 80)}, {"bike": "guessed"},
                         {"bike": 0, "bottle": 1}, used=[shelf], held={"bike": [], "bottle": ["shelf"]})
    assert held["bike"] == ["floor_L0"] and surf["floor_L0"].segment.a.y == 250
    back = surf["floor_L1"]
    assert back.layers == [1] and back.source == "guessed" and back.segment.a.y == 250  # behind the bike, not y=300
    assert surf["floor"].segment.a.y == 300 and surf["floor"].source == "guessed"  # the last resort stays


def test_no_full_width_floor_in_mid_air_at_a_base():
    # a post standing on the floor and, in its layer, a box floating higher up: the box gets a
    # short guessed line under its own base, never one across the picture
    surf, held = _floors({"post": (20, 150, 60, 260), "box": (250, 40, 290, 80)}, {"post": "guessed", "box": "guessed"},
                         {"post": 0, "box": 0})
    assert held["post"] == ["floor_L0"] and surf["floor_L0"].segment.a.y == 260
    (local,) = [s for sid, s in surf.items() if sid.startswith("floor_L0_")]
    assert held["box"] == [local.id] and local.segment.a.y == 80
    assert local.segment.a.x >= 250 - 30 and local.segment.b.x <= 290 + 30  # its base and a margin only
    # a failed, sparse mask in a big box says nothing about where the floor is: airborne
    sparse = np.zeros((300, 400), bool)
    sparse[60:80:4, 250:290:4] = True
    surf, held = _floors({"post": (20, 150, 60, 260), "blob": sparse}, {"post": "guessed", "blob": "guessed"},
                         {"post": 0, "blob": 0})
    held_blob = held["blob"]
    assert held_blob == [] and not [s for s in surf if s.startswith("floor_L0_")]


def test_a_held_object_stays_held_while_something_slides_on_top_of_it():
    # a held block (its rest not explained) under a block pushed across its top: pressed onto
    # what holds it, it stays put; the pushed block slides on it
    b = SceneBuilder(320, 240).box("base", 100, 150, 220, 200).box("top", 130, 120, 170, 150)
    s = _scene(b, [_line("floor", 0, 320, 200, kind="floor")], {"base": ["floor"], "top": ["base"]})
    s.object("base").held_static = True
    traj = simulate(s, control_plan(["top"], [phys("top", v=(0.6, 0.0, 0.0)), phys("base")], steps=30),
                    b.masks).trajectory
    base, top = traj.path("base"), traj.path("top")
    assert top[-1].x - top[0].x > 10
    assert (base[-1].x, base[-1].y, base[-1].angle) == pytest.approx((base[0].x, base[0].y, 0.0), abs=1e-6)


def test_a_shelf_edge_behind_an_object_is_an_occlusion_not_a_wall():
    """A shelf edge that crosses a photographed object's outline (the shelf runs behind the
    motorcycle) does not hold or block it, and is no penetration; what stands on the shelf
    still stands on it."""
    H, W = 240, 320
    tall, cup = np.zeros((H, W), bool), np.zeros((H, W), bool)
    tall[80:200, 60:120] = True  # stands on the table, the shelf edge at y=120 runs behind it
    cup[100:120, 200:230] = True  # stands on the shelf
    b = SceneBuilder(W, H).mask("tall", tall).mask("cup", cup)
    s = _scene(b, [_line("table", 0, 320, 200, kind="table"), _line("shelf", 40, 300, 120)],
               {"tall": ["table"], "cup": ["shelf"]})
    plan = control_plan(["tall"], [phys("tall", v=(1.0, 0.0, 0.0)), phys("cup")], steps=40)
    res = simulate(s, plan, b.masks)
    assert not [v for v in res.report.violations if v.check == "penetration"], res.report.violations
    pt, pc = res.trajectory.path("tall"), res.trajectory.path("cup")
    assert pt[-1].x - pt[0].x > 20  # slid along the table, the shelf edge did not stop it
    assert abs(pt[-1].y - pt[0].y) < 2 and abs(pc[-1].y - pc[0].y) < 2  # neither fell nor was lifted
