"""Side-view scene model: contacts that hold at t=0 (issue 11, side-view part).

Given a built scene with known masks, when it is simulated, then side-by-side neighbours
collide instead of passing through each other, a scene with correct masks is at rest, and
each settle repair does what it says.
"""

from __future__ import annotations

import numpy as np
from _physics_scenes import SceneBuilder, control_plan, phys

from physlayer_agent.physics import simulate
from physlayer_agent.physics.contacts import collision_masks, split_pair
from physlayer_agent.schema.scene import Scene


def _line(sid, x0, x1, y, layers=(), kind="shelf"):
    return {"id": sid, "kind": kind, "segment": {"a": {"x": x0, "y": y}, "b": {"x": x1, "y": y}, "radius": 2.0},
            "layers": list(layers), "friction": 0.8, "elasticity": 0.0}


def _scene(b: SceneBuilder, surfaces, held, touching=()) -> Scene:
    s = b.scene()
    s.surfaces = [Scene.model_validate({"image": {"path": "i", "width": 1, "height": 1},
                                        "camera": {"focal_px": 1, "horizon_row": 0}, "surfaces": [x]}).surfaces[0]
                  for x in surfaces]
    for o in s.objects:
        o.held_by = held.get(o.id, [])
    s.touching = [list(p) for p in touching]
    return s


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
    traj, diag = simulate(s, plan, b.masks)
    pa, pb = traj.path("a"), traj.path("b")
    assert pb[-1].x - pb[0].x > 5  # the neighbour was pushed
    gap0 = pb[0].x - pa[0].x
    assert min(q.x - p.x for p, q in zip(pa, pb, strict=True)) > gap0 - 4  # a never slid into b
    # without the contact known (an occlusion), the two overlap at t=0 and pass through
    s.touching = []
    traj, _ = simulate(s, plan, b.masks)
    pa, pb = traj.path("a"), traj.path("b")
    assert pb[-1].x - pb[0].x < 1 and pa[-1].x - pa[0].x > 30


def test_the_row_is_at_rest_without_any_repair():
    from physlayer_agent.perception.settle import settle_scene

    b, s = _row()
    rep = settle_scene(s, {k: v > 0 for k, v in b.masks.items()})
    assert rep.passed and rep.repairs == [], rep.moved_px
