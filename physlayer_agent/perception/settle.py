"""The scene at rest at t=0: simulate the perceived scene with no action, repair what moves.

A photo shows a world at rest. Whatever moves more than ``limit_px`` in about a second of
simulation with no action reveals a perception error, repaired in this order:

- ``merge_layers``: it touches (or holds, or is held by) an object in another layer -- a
  contact split across layers: its layer is merged into its partner's;
- ``add_support``: a surface under its base does not support its layer: the surface now does;
- ``extend_support``: a surface ends just short of its base: the surface is extended under it;
- ``separate_outlines``: its outline overlaps a neighbour's in the same layer (not one that
  holds it) and the two push apart: the rim where they meet is taken off its outline;
- ``reseat_outline``: it moves a little (up to twice the contact tolerance, turning at most
  :data:`RESEAT_MAX_DEG`) and comes to rest -- its
  outline is a pixel or two off what holds it (segmentation noise): the collision outline is
  moved to where it rests (``rest_pose``), the cut-out stays where the photo has it;
- ``hold_static``: nothing explains its rest: it is held still until something touches it or
  what holds it changes (then it is dynamic again, so what it held can still fall).

The report (moved before, repairs, residual after) goes into ``scene.settle``.
"""

from __future__ import annotations

import math

import numpy as np

from ..schema.scene import Scene, SettleAction, SettleRepair, SettleReport

__all__ = ["settle_scene", "simulate_still", "settle_summary", "SETTLE_S", "LIMIT_PX"]

SETTLE_S = 1.0
LIMIT_PX = 2.0
RESEAT_MAX_DEG = 0.5  # a reseat turns an outline at most this much (a turned top would tilt what lands on it)


def _still_plan(scene: Scene, duration_s: float, dt: float = 1 / 30):
    from ..schema.plan import AnimationPlan

    steps = max(2, round(duration_s / dt))
    return AnimationPlan.model_validate({
        "instruction": "(t=0 settle: no action)", "task_type": "control", "targets": [scene.objects[0].id],
        "control": {"actions": []}, "simulation": {"steps": steps, "dt": dt, "substeps": 6, "size": None},
    })


def simulate_still(scene: Scene, masks: dict[str, np.ndarray], duration_s: float = SETTLE_S,
                   geometries: dict | None = None):
    """Per-object largest displacement (px: centre travel plus rotation at its radius) in
    ``duration_s`` of no action, and the run's diagnostics. ``geometries``: a cache of the
    collision shapes, shared by the settle's runs."""
    moved, diag, _ = _still(scene, masks, duration_s, geometries)
    return moved, diag


def _still(scene: Scene, masks: dict[str, np.ndarray], duration_s: float, geometries: dict | None):
    """:func:`simulate_still` plus where each body came to rest: ``[dx, dy, angle, cx, cy]``
    of its collision outline (lifted clear at t0 or not) and whether it is still moving."""
    from ..physics.engine import run_world
    from ..physics.inputs import prepare

    setup = prepare(scene, _still_plan(scene, duration_s), masks, geometries=geometries, release_targets=False)
    traj, diag = run_world(setup, probe_every=10)
    first = {s.id: s for s in traj.frames[0].objects}
    moved = {oid: 0.0 for oid in first}
    for fr in traj.frames[1:]:
        for s in fr.objects:
            s0 = first[s.id]
            r = diag.radius.get(s.id, 0.0)
            d = math.hypot(s.x - s0.x, s.y - s0.y) + abs(s.angle - s0.angle) * r
            moved[s.id] = max(moved[s.id], d)
    rest: dict[str, tuple[list[float], bool]] = {}
    for s in traj.frames[-1].objects:
        s0 = first[s.id]
        lift = diag.lift.get(s.id, 0.0)  # its outline started this much above the photo's
        speed = math.hypot(s.vx, s.vy) + abs(s.omega) * diag.radius.get(s.id, 0.0)
        rest[s.id] = ([s.x - s0.x, s.y - s0.y - lift, s.angle - s0.angle, s0.x, s0.y], speed < 2.0)
    return moved, diag, rest


def _partner_layer(scene: Scene, oid: str) -> int | None:
    me = scene.object(oid)
    ids = set(scene.object_ids)
    for pair in scene.contacts_at_rest():
        if oid in pair:
            (other,) = pair - {oid}
            if other in ids and scene.object(other).layer != me.layer:
                return scene.object(other).layer
    return None


def _base_range(mask: np.ndarray) -> tuple[float, float, float]:
    ys, xs = np.nonzero(mask)
    return float(xs.min()), float(xs.max() + 1), float(ys.max())


def _surface_fix(scene: Scene, oid: str, mask: np.ndarray, tol: float) -> tuple[str, str] | None:
    """add_support / extend_support for the surface under this object's base, if any."""
    o = scene.object(oid)
    x0, x1, bottom = _base_range(mask)
    for i, s in enumerate(scene.surfaces):
        if not s.horizontal or s.kind == "frame":
            continue
        y = (s.segment.a.y + s.segment.b.y) / 2
        if abs(y - bottom) > tol:
            continue
        lo, hi = min(s.segment.a.x, s.segment.b.x), max(s.segment.a.x, s.segment.b.x)
        reach = max(8.0, 0.5 * (x1 - x0))
        if hi < x0 - reach or lo > x1 + reach:
            continue
        update: dict = {}
        action = None
        if s.layers and o.layer not in s.layers:
            update["layers"] = sorted({*s.layers, o.layer})
            action = "add_support", f"{s.id} now supports layer {o.layer}"
        if lo > x0 or hi < x1:
            seg = s.segment
            nlo, nhi = min(lo, x0), max(hi, x1)
            update["segment"] = seg.model_copy(update={"a": seg.a.model_copy(update={"x": nlo, "y": y}),
                                                       "b": seg.b.model_copy(update={"x": nhi, "y": y})})
            action = action or ("extend_support", f"{s.id} extended to x {nlo:.0f}..{nhi:.0f}")
        if action is None:
            continue
        scene.surfaces[i] = s.model_copy(update=update)
        if s.id not in o.held_by:
            o.held_by = [*o.held_by, s.id]
        return action
    return None


def _separate(scene: Scene, masks: dict[str, np.ndarray], oid: str, other: str | None) -> str | None:
    """Take the rim that touches ``other`` (same layer, not its holder) off this outline --
    never off a mask the user gave: that is taken as it is."""
    import cv2

    if other is None or other not in masks or other in scene.object(oid).held_by:
        return None
    if scene.object(oid).source == "given_mask":
        return None
    if scene.object(other).layer != scene.object(oid).layer or oid in scene.object(other).held_by:
        return None
    near = cv2.dilate(masks[other].astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    rim = masks[oid] & near
    if not rim.any() or rim.sum() > 0.2 * masks[oid].sum():
        return None
    masks[oid] = masks[oid] & ~rim
    return f"{int(rim.sum())} px of its outline next to {other} removed"


def _reseat(scene: Scene, oid: str, moved: float, rest: tuple[list[float], bool] | None,
            tol: float) -> str | None:
    """A small move that ends at rest is mask noise (an outline a pixel or two off what holds
    it): the collision outline is moved to where it rests; the cut-out stays where it is."""
    o = scene.object(oid)
    if rest is None or not rest[1] or moved > 2 * tol or o.rest_pose is not None:
        return None
    if abs(math.degrees(rest[0][2])) > RESEAT_MAX_DEG:
        return None  # turned that far, it is not a pixel of noise
    o.rest_pose = [round(v, 4) for v in rest[0]]
    dx, dy, a = rest[0][:3]
    return f"its outline rests {math.hypot(dx, dy):.1f} px and {math.degrees(a):.1f} deg from the photo's; moved there"


def _pushed_by(scene: Scene, masks: dict[str, np.ndarray], oid: str, movers: list[str]) -> str | None:
    """Another mover of its layer whose outline meets this one side by side (within 2 px):
    the two pushed each other apart (overlapping outlines resolved within the first steps,
    before the penetration probe saw them)."""
    import cv2

    me = scene.object(oid)
    near = cv2.dilate(masks[oid].astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    for other in movers:
        o = scene.object(other)
        if other == oid or o.layer != me.layer or other in me.held_by or oid in o.held_by or other not in masks:
            continue
        if (near & masks[other]).any():
            return other
    return None


def _repair(scene: Scene, masks: dict[str, np.ndarray], oid: str, diag, tol: float, moved: float = 0.0,
            rest: tuple[list[float], bool] | None = None, movers: list[str] | None = None,
            paired: set[str] | None = None) -> SettleRepair:
    o = scene.object(oid)
    layer = _partner_layer(scene, oid)
    if layer is not None:
        old = o.layer
        for other in scene.objects:
            if other.layer == old:
                other.layer = layer
        _relayer(scene)
        return SettleRepair(object_id=oid, action=SettleAction.merge_layers,
                            detail=f"layer {old} merged into layer {layer}")
    fix = _surface_fix(scene, oid, masks[oid], tol)
    if fix is not None:
        return SettleRepair(object_id=oid, action=SettleAction(fix[0]), detail=fix[1])
    pen = diag.penetration.get(oid)
    partner = pen[2] if pen is not None and pen[3] > 1.0 else _pushed_by(scene, masks, oid, movers or [])
    detail = _separate(scene, masks, oid, partner)
    if detail is not None:
        if paired is not None and partner is not None:
            paired.add(partner)  # one outline of the pair is enough: the other rests against it
        return SettleRepair(object_id=oid, action=SettleAction.separate_outlines, detail=detail)
    seat = _reseat(scene, oid, moved, rest, tol)
    if seat is not None:
        return SettleRepair(object_id=oid, action=SettleAction.reseat_outline, detail=seat)
    o.held_static = True
    what = "what holds it: " + ", ".join(o.held_by) if o.held_by else "nothing under it (airborne)"
    return SettleRepair(object_id=oid, action=SettleAction.hold_static, detail=f"held still until touched; {what}")


def _relayer(scene: Scene) -> None:
    """Layer records after a merge: ids per layer, ranges kept contiguous."""
    used = sorted({o.layer for o in scene.objects})
    remap = {old: new for new, old in enumerate(used)}
    for o in scene.objects:
        o.layer = remap[o.layer]
    layers = []
    for old in used:
        members = [o for o in scene.objects if o.layer == remap[old]]
        src = [lay for lay in scene.layers if lay.index == old]
        lo = min(lay.depth_min for lay in scene.layers if lay.index >= old) if src else 0.0
        layers.append((remap[old], lo, [m.id for m in members]))
    out = []
    for k, (idx, lo, ids) in enumerate(layers):
        hi = layers[k + 1][1] if k + 1 < len(layers) else max(lay.depth_max for lay in scene.layers)
        out.append(scene.layers[0].model_copy(update={"index": idx, "depth_min": lo if k else 0.0, "depth_max": hi,
                                                      "object_ids": ids}))
    scene.layers = out
    for s in scene.surfaces:
        if s.layers:
            s.layers = sorted({remap.get(x, x) for x in s.layers if x in remap} or {0})


def settle_scene(scene: Scene, masks: dict[str, np.ndarray], duration_s: float = SETTLE_S,
                 limit_px: float = LIMIT_PX, rounds: int = 4) -> SettleReport:
    """Settle ``scene`` in place (layers, surfaces, held_static; ``masks`` for separated
    outlines) and return the report. Top views (no gravity) settle trivially."""
    if not scene.objects:
        return SettleReport(duration_s=duration_s, limit_px=limit_px, passed=True)
    tol = max(3.0, 0.012 * scene.image.height)
    geos: dict = {}
    moved, diag, rest = _still(scene, masks, duration_s, geos)
    first = {k: round(v, 2) for k, v in moved.items()}
    repairs: list[SettleRepair] = []
    for round_ in range(rounds):
        movers = sorted((k for k, v in moved.items() if v > limit_px), key=lambda k: -moved[k])
        if not movers:
            break
        paired: set[str] = set()
        for oid in movers:
            o = scene.object(oid)
            if o.held_static or oid in paired:
                continue
            if round_ + 1 < rounds and set(o.held_by) & set(movers):
                continue  # it may only be falling with what holds it: repair that first
            tried = {r.action for r in repairs if r.object_id == oid}
            rep = _repair(scene, masks, oid, diag, tol, moved[oid], rest.get(oid), movers, paired)
            if rep.action in tried and rep.action != "hold_static":
                o.held_static = True
                rep = SettleRepair(object_id=oid, action=SettleAction.hold_static,
                                   detail=f"still moved after {rep.action}; held still until touched")
            repairs.append(rep)
            if rep.action == "separate_outlines":
                geos.pop(oid, None)  # its outline changed
        moved, diag, rest = _still(scene, masks, duration_s, geos)
    still = [k for k, v in moved.items() if v > limit_px and not scene.object(k).held_static]
    if still:  # the last resort for what the rounds left moving: hold it, and check again
        for oid in still:
            scene.object(oid).held_static = True
            repairs.append(SettleRepair(object_id=oid, action=SettleAction.hold_static,
                                        detail="still moving after the repairs; held still until touched"))
        moved, diag = simulate_still(scene, masks, duration_s, geos)
    residual = {k: round(v, 2) for k, v in moved.items()}
    return SettleReport(duration_s=duration_s, limit_px=limit_px, moved_px=first, repairs=repairs,
                        residual_px=residual, passed=all(v <= limit_px for v in residual.values()))


def settle_summary(report: SettleReport | None) -> str | None:
    """One line for people: 'at rest' or what moved and what was done about it."""
    if report is None:
        return None
    moved = [f"{k} {v:.1f}px" for k, v in report.moved_px.items() if v > report.limit_px]
    head = "at rest" if not moved else "moved at t=0: " + ", ".join(moved)
    fixes = "; ".join(f"{r.object_id}: {r.action} ({r.detail})" for r in report.repairs)
    tail = "" if report.passed else "; STILL MOVING: " + ", ".join(
        f"{k} {v:.1f}px" for k, v in report.residual_px.items() if v > report.limit_px)
    return head + (f" -> repaired: {fixes}" if fixes else "") + tail
