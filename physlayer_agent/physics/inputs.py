"""Everything checked and derived before a single step is simulated.

A bad plan (unknown ids, NaN, out-of-range values, settings that cannot be simulated) or a
bad mask (missing, wrong size, empty) raises :class:`UserError` here, naming the field, the
value and what is allowed -- nothing is simulated and nothing written.

Units (plan in SI, trajectory in image px):

* ``px_per_m`` = ``plan.simulation.px_per_m``, else the pinhole scale ``f / Z`` at the median
  depth of the targets (metric depth), else -- relative depth -- 100 px/m per 512 px of
  image height (PhysGen's 980 px/s^2 on its 512 px scenes);
* gravity = ``g * px_per_m`` px/s^2 down the image when on (``simulation.gravity``, or from
  the view: side on, top off);
* depth units per metre: 1 for metric depth, else ``Z_ref * px_per_m / f`` (the relative
  depth of the targets stands for the metric distance the pinhole gives them).

Objects the plan does not list: movable ones get the material table's friction and
elasticity (``materials.material(obj.material)``) and a mass of ``density * V`` with
``V = 0.5 * A^1.5`` (a body half as thick as it is wide, ``A`` the mask's area in m^2 at its
depth), clamped to 0.1-10 kg; with relative depth the material's typical mass. Objects that
are not movable, or that the plan marks static, are static bodies.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidPlan, Problem, UserError
from ..materials import clamp_mass, guess_material, material, rolling_resistance
from ..schema.plan import AnimationPlan
from ..schema.scene import Scene
from .shapes import Geometry, primitive_geometry, shape_from_mask

__all__ = ["BodySpec", "Setup", "prepare", "load_plan", "acted_on", "MAX_SUBSTEPS_TOTAL"]

MAX_SUBSTEPS_TOTAL = 400_000  # steps * substeps: beyond this a run takes minutes


@dataclass
class BodySpec:
    id: str
    source: str  # scene | inserted
    geometry: Geometry
    z0: float
    layer: int
    mass: float
    friction: float
    elasticity: float
    static: bool
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m/s
    omega: float = 0.0
    contact0: float = 0.0  # lowest row at t0 (horizon slide reference)
    held: bool = False  # held still (the t=0 settle) until touched or what holds it changes
    held_by: tuple[str, ...] = ()
    rolling: float = 0.0  # rolling-resistance coefficient of its material (materials.ROLLING_RESISTANCE)


@dataclass
class Setup:
    scene: Scene
    plan: AnimationPlan
    bodies: list[BodySpec]
    removed: list[str]
    px_per_m: float
    gravity_on: bool
    gravity_px_s2: float
    units_per_m: float
    inserted: str | None = None
    insert_under: str | None = None
    sprite: Any = None
    sprite_origin: tuple[float, float] | None = None
    notes: list[str] = field(default_factory=list)


def load_plan(plan: AnimationPlan | Mapping | str | Path, scene: Scene) -> AnimationPlan:
    """A validated plan; re-validated even when given as a model (it may have been built
    with ``model_construct`` or mutated)."""
    from ..schema.validate import validate_plan

    data = plan.model_dump(mode="json") if isinstance(plan, AnimationPlan) else plan
    if isinstance(data, Mapping):
        data = dict(data)
    good, problems = validate_plan(data, scene)
    if good is None:
        raise InvalidPlan(problems, source=str(plan) if isinstance(plan, (str, Path)) else "plan")
    return good


def _physics_problems(plan: AnimationPlan, scene: Scene) -> list[Problem]:
    sim = plan.simulation
    probs = []
    if sim.frames is not None and sim.frames > sim.steps + 1:
        probs.append(Problem("/simulation/frames", "more frames than simulated states", sim.frames,
                             f"2 to steps + 1 = {sim.steps + 1}", "semantic"))
    if sim.steps * sim.substeps > MAX_SUBSTEPS_TOTAL:
        probs.append(Problem("/simulation/steps", f"steps * substeps = {sim.steps * sim.substeps} is too much work",
                             sim.steps, f"steps * substeps <= {MAX_SUBSTEPS_TOTAL}", "semantic"))
    end = sim.steps * sim.dt
    if plan.control:
        for i, a in enumerate(plan.control.actions):
            if a.start_s >= end:
                probs.append(Problem(f"/control/actions/{i}/start_s", "starts after the simulation ends", a.start_s,
                                     f"0 to {end:g} s (steps * dt)", "semantic"))
    removed = set(plan.remove.object_ids) if plan.remove else set()
    ids = {o.id for o in scene.objects}
    for i, g in enumerate(plan.source_physics):
        if g.object_id not in ids:
            probs.append(Problem(f"/source_physics/{i}/object_id", "no such scene object", g.object_id,
                                 "an id of scene.json's objects", "semantic"))
    for i, o in enumerate(plan.objects):
        if o.object_id in removed:
            probs.append(Problem(f"/objects/{i}/object_id", "object is removed by the plan and cannot have physics",
                                 o.object_id, "an object that stays", "semantic"))
    if plan.control:
        for i, a in enumerate(plan.control.actions):
            if a.object_id in removed:
                probs.append(Problem(f"/control/actions/{i}/object_id", "object is removed by the plan", a.object_id,
                                     "an object that stays", "semantic"))
            po = plan.physics_for(a.object_id)
            if po is not None and po.static:
                probs.append(Problem(f"/control/actions/{i}/object_id", "object is static in the plan", a.object_id,
                                     "a movable object (objects[].static = false)", "semantic"))
    return probs


def _mask(masks: Mapping[str, np.ndarray], oid: str, shape: tuple[int, int]) -> np.ndarray:
    if oid not in masks:
        raise UserError(f"masks[{oid!r}]: no mask for scene object {oid!r}; every scene object needs one "
                        f"(masks/{oid}.png)")
    m = np.asarray(masks[oid])
    if m.ndim == 3 and m.shape[2] in (1, 3, 4):
        m = m[..., -1] if m.shape[2] == 4 else m[..., 0]
    if m.shape != shape:
        raise UserError(f"masks[{oid!r}]: shape {m.shape} does not match the image (height, width) = {shape}")
    if m.dtype == np.bool_:
        return m
    if m.dtype == np.uint8:
        return m > 127
    if not np.isfinite(m).all():
        raise UserError(f"masks[{oid!r}]: contains NaN or infinite values")
    return m > (127 if m.dtype == np.uint8 else 0.5)


def _default_mass(mat, area_px: float, z: float, scene: Scene) -> float:
    if scene.depth_units != "m":
        return mat.typical_mass
    ppm = scene.camera.focal_px / z
    area_m2 = area_px / (ppm * ppm)
    return clamp_mass(mat.density * 0.5 * area_m2**1.5)


def _cached_shape(cache: dict[str, Geometry] | None, oid: str, mask: np.ndarray) -> Geometry:
    """The collision shape of a mask, made once per ``cache`` (None: no cache)."""
    if cache is not None and oid in cache:
        return cache[oid]
    geo = shape_from_mask(mask, name=f"masks[{oid!r}]")
    if cache is not None:
        cache[oid] = geo
    return geo


def acted_on(plan: AnimationPlan, targets: bool = True) -> set[str]:
    """Objects the plan sets in motion (an action, or an initial velocity or spin), and the
    targets of a control plan ("drop the ball": the instruction is about them)."""
    out = {a.object_id for a in plan.control.actions} if plan.control else set()
    if targets and plan.task_type == "control":
        out.update(plan.targets)
    for po in plan.objects:
        v = po.initial_velocity
        if v.x or v.y or v.z or po.angular_velocity:
            out.add(po.object_id)
    return out


def prepare(scene: Scene, plan: AnimationPlan | Mapping | str | Path, masks: Mapping[str, np.ndarray],
            sprites: Mapping[str, Any] | None = None, run_path: str | Path | None = None,
            geometries: dict[str, Geometry] | None = None, release_targets: bool = True) -> Setup:
    """Validate the inputs and derive every body, the units and the tasks' facts.

    ``geometries``: collision shapes already made from these masks (by id), reused; shapes
    made here are added to it (the t=0 settle simulates one scene several times).
    ``release_targets``: a control plan's targets are let go when held (False: the settle,
    whose plan has no instruction)."""
    from .tasks import insert_depth, insert_geometry

    plan = load_plan(plan, scene)
    probs = _physics_problems(plan, scene)
    if probs:
        raise InvalidPlan(probs)
    H, W = scene.image.height, scene.image.width
    removed = list(plan.remove.object_ids) if plan.remove else []
    full = {o.id: _mask(masks, o.id, (H, W)) for o in scene.objects}
    acted = acted_on(plan, release_targets)
    given = {g.object_id: g for g in plan.source_physics}
    bodies: list[BodySpec] = []
    for o in scene.objects:
        if o.id in removed:
            continue
        g = given.get(o.id)
        if g is not None and g.primitive is not None:
            geo = primitive_geometry(full[o.id], g.primitive, name=f"masks[{o.id!r}]")
        else:
            geo = _cached_shape(geometries, o.id, full[o.id])
        po = plan.physics_for(o.id)
        if po is not None:
            mass, fr, el = po.mass_kg, po.friction, po.elasticity
            vel = (po.initial_velocity.x, po.initial_velocity.y, po.initial_velocity.z)
            om, static = po.angular_velocity, po.static or not o.movable
        else:
            mat = material(o.material or guess_material(o.label))
            mass, fr, el = _default_mass(mat, geo.area, o.depth, scene), mat.friction, mat.elasticity
            vel, om, static = (0.0, 0.0, 0.0), 0.0, not o.movable
        if g is not None:  # an imported scene's own values, beyond the planner's ranges
            fr, el, om = g.friction, g.elasticity, g.angular_velocity
            vel = (g.initial_velocity.x, g.initial_velocity.y, g.initial_velocity.z)
        # A plan that acts on a held object, or removes what holds it, lets it go at once.
        held = o.held_static and not static and o.id not in acted and not set(o.held_by) & set(removed)
        roll = rolling_resistance((po.material if po is not None else None) or o.material or guess_material(o.label))
        bodies.append(BodySpec(o.id, "scene", geo, o.depth, o.layer, mass, fr, el, static, vel, om, geo.bottom,
                               held=held, held_by=tuple(o.held_by), rolling=roll))

    setup_inserted = None
    under = sprite = origin = None
    if plan.insert is not None:
        spec = plan.insert
        sprite = (sprites or {}).get(spec.object_id)
        if sprite is None:
            from ..sprites import make_sprite

            sprite = make_sprite(spec, run_path)
        geo, origin = insert_geometry(spec, sprite)
        z0, under = insert_depth(scene, full, spec, geo.bottom)
        if not (math.isfinite(z0) and z0 > 0):
            raise UserError(f"insert.depth: derived depth {z0!r} is not > 0; give insert.depth")
        layer = _layer(z0, scene, under)
        po = plan.physics_for(spec.object_id)
        if po is not None:
            mass, fr, el = po.mass_kg, po.friction, po.elasticity
            vel, om, static = (po.initial_velocity.x, po.initial_velocity.y, po.initial_velocity.z), po.angular_velocity, po.static
        else:
            mat = material(guess_material(spec.label))
            mass, fr, el, vel, om, static = mat.typical_mass, mat.friction, mat.elasticity, (0.0, 0.0, 0.0), 0.0, False
        roll = rolling_resistance((po.material if po is not None else None) or guess_material(spec.label))
        bodies.append(BodySpec(spec.object_id, "inserted", geo, z0, layer, mass, fr, el, static, vel, om, geo.bottom,
                               rolling=roll))
        setup_inserted = spec.object_id

    sim = plan.simulation
    z_by_id = {b.id: b.z0 for b in bodies} | {o.id: o.depth for o in scene.objects}
    zs = [z_by_id[t] for t in plan.targets if t in z_by_id] or [b.z0 for b in bodies] or [1.0]
    z_ref = float(np.median(zs))
    if sim.px_per_m is not None:
        ppm = sim.px_per_m
    elif scene.depth_units == "m":
        ppm = scene.camera.focal_px / z_ref
    else:
        ppm = H / 5.12
    gravity_on = sim.gravity if sim.gravity is not None else scene.view == "side"
    units_per_m = 1.0 if scene.depth_units == "m" else z_ref * ppm / scene.camera.focal_px
    return Setup(scene, plan, bodies, removed, ppm, gravity_on, sim.gravity_m_s2 * ppm if gravity_on else 0.0,
                 units_per_m, setup_inserted, under, sprite, origin)


def _layer(z: float, scene: Scene, under: str | None) -> int:
    if scene.layers:
        from .collision_filters import layer_of

        return layer_of(z, scene.layers)
    if under is not None:
        return scene.object(under).layer
    return 0
