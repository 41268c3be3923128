"""The time loop: sub-steps, control actions, depth motion, layer changes, sampled frames.

Each of ``steps`` steps of ``dt`` runs ``substeps`` pymunk steps of ``h = dt / substeps``;
in each sub-step the active actions are applied, depth is integrated beside pymunk and the
space is stepped. After each step: non-finite bodies are frozen (and reported), a body's
layer follows its depth, its collision shape follows its scale, and the diagnostics the
checks need (penetration) are taken. The same inputs give the same trajectory: pymunk is
deterministic for the same insertion order, and nothing here is random.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

from ..schema.trajectory import Frame, ObjectState, Track, Trajectory
from .depth import horizon_offset
from .inputs import Setup
from .tasks import Schedule, lift_clear
from .world import SimBody, World

__all__ = ["Diagnostics", "run_world", "sample_steps", "PENETRATION_EVERY"]

PENETRATION_EVERY = 4  # steps between overlap probes (deep overlaps persist longer than that)


@dataclass
class Diagnostics:
    """What the checks need beyond the trajectory (kept out of trajectory.json)."""

    px_per_m: float = 1.0
    gravity_m_s2: float = 0.0
    units_per_m: float = 1.0
    horizon_row: float = 0.0
    slide: bool = False
    masses: dict[str, float] = field(default_factory=dict)
    moments: dict[str, float] = field(default_factory=dict)  # kg px^2 at scale 1
    static: set[str] = field(default_factory=set)
    radius: dict[str, float] = field(default_factory=dict)  # equivalent radius, px
    contact0: dict[str, float] = field(default_factory=dict)
    # worst (excess px over one sub-step of travel, step, other id, raw px)
    penetration: dict[str, tuple[float, int, str | None, float]] = field(default_factory=dict)
    non_finite: dict[str, int] = field(default_factory=dict)  # id -> first step
    insert_id: str | None = None
    insert_overlap_px: float = 0.0
    insert_overlap_with: str | None = None
    insert_lift_px: float = 0.0
    last_input_s: float = -1.0
    input_speed: dict[str, float] = field(default_factory=dict)  # m/s the inputs can explain
    touched: set = field(default_factory=set)
    released: list[tuple[str, int]] = field(default_factory=list)  # held bodies let go: (id, step)
    lift: dict[str, float] = field(default_factory=dict)  # px a body started lifted clear of a t0 overlap
    round: set[str] = field(default_factory=set)  # bodies whose collision shape is a circle (they roll)
    rolling: dict[str, float] = field(default_factory=dict)  # rolling-resistance coefficient per body
    masks: dict[str, Any] = field(default_factory=dict)  # scene id -> its photo mask (bool): what hides what


def sample_steps(steps: int, frames: int | None, physgen: bool = False) -> list[int]:
    """Steps shown as frames: every one (``frames=None``) or ``frames`` spread uniformly.

    PhysGen's semantics sample as PhysGen does: its history holds the state after each step,
    frame k > 0 shows ``history[k * (steps // frames)]`` (after step ``k * (steps // frames) + 1``)
    and frame 0 the photo.

    >>> sample_steps(220, 16, physgen=True)[:4], sample_steps(220, 16)[:4]
    ([0, 14, 27, 40], [0, 15, 29, 44])
    """
    if frames is None:
        return list(range(steps + 1))
    if physgen and steps >= frames:
        stride = steps // frames
        return [0] + [k * stride + 1 for k in range(1, frames)]
    return [round(k * steps / (frames - 1)) for k in range(frames)]


def _input_speeds(setup: Setup) -> dict[str, float]:
    out = {}
    for b in setup.bodies:
        vx, vy, vz = b.velocity
        out[b.id] = math.sqrt(vx * vx + vy * vy + vz * vz)
    if setup.plan.control:
        for a in setup.plan.control.actions:
            b = next((x for x in setup.bodies if x.id == a.object_id), None)
            if b is None:
                continue
            mag = a.vector.norm()
            if a.kind == "force":
                out[b.id] += mag * max(a.duration_s, setup.plan.simulation.dt) / b.mass
            elif a.kind == "impulse":
                out[b.id] += mag / b.mass
            elif a.kind == "velocity":
                out[b.id] += mag
    return out


def run_world(setup: Setup, progress=None, probe_every: int = PENETRATION_EVERY) -> tuple[Trajectory, Diagnostics]:
    t_start = time.perf_counter()
    plan, scene = setup.plan, setup.scene
    sim = plan.simulation
    dt, n_sub = sim.dt, sim.substeps
    h = dt / n_sub
    world = World(setup, dt, n_sub)
    schedule = Schedule(plan, dt)
    diag = _diagnostics(setup, world, schedule)
    world.start(schedule)
    t_built = time.perf_counter()

    wanted = set(sample_steps(sim.steps, sim.frames, world.physgen))
    raw: list[tuple[int, list[tuple]]] = []  # (step, per-body state tuples): models are built after the loop
    slide = diag.slide
    v0 = scene.camera.horizon_row
    order = list(world.bodies.values())
    dynamic = [sb for sb in order if not sb.spec.static]
    # round bodies under gravity roll: they get rolling resistance (PhysGen's semantics have none)
    rolling = [] if world.physgen or world.setup.gravity_px_s2 <= 0 else \
        [sb for sb in dynamic if sb.geometry.kind == "circle" and sb.spec.rolling > 0]
    ppm, ppm2 = setup.px_per_m, setup.px_per_m**2

    def record(step: int) -> None:
        raw.append((step, [_state(world, sb, slide, v0) for sb in order]))

    record(0)
    start = {sb.spec.id: world.com(sb) for sb in order}
    prev_speed: dict[str, float] = {}
    friction: dict[str, float] = {}  # depth friction deceleration (m/s^2) from last step's contacts
    report_every = max(1, sim.steps // 20)
    for step in range(1, sim.steps + 1):
        world.new_step(step)
        _substeps(world, schedule, dynamic, friction, (step - 1) * dt, h, n_sub, ppm, ppm2, rolling)
        if world.held:
            diag.released.extend((oid, step) for oid in world.release_held(start))
        if world.planar is not None:
            world.planar.step()
        probe = step % probe_every == 0 or step == sim.steps
        for sb in dynamic:
            if sb.alive:
                _after_step(world, sb, diag, step, probe, step in wanted, friction, prev_speed, h)
        if step in wanted:
            record(step)
        if progress is not None and step % report_every == 0:
            progress("simulate", step / sim.steps, f"step {step}/{sim.steps}")
    t_done = time.perf_counter()
    diag.touched = set(world.contacts.touched)
    traj = _assemble(setup, world, raw, order)
    traj.timings_ms = {"build": (t_built - t_start) * 1000, "step": (t_done - t_built) * 1000,
                       "assemble": (time.perf_counter() - t_done) * 1000}
    return traj, diag


def _diagnostics(setup: Setup, world: World, schedule: Schedule) -> Diagnostics:
    """The t=0 world made ready (overlaps settled or ghosted, the inserted body placed) and
    the figures the checks read about it."""
    plan, scene = setup.plan, setup.scene
    sim = plan.simulation
    diag = Diagnostics(px_per_m=setup.px_per_m, gravity_m_s2=sim.gravity_m_s2 if setup.gravity_on else 0.0,
                       units_per_m=setup.units_per_m, horizon_row=scene.camera.horizon_row,
                       slide=scene.view == "side", insert_id=setup.inserted, last_input_s=schedule.last_input_s,
                       input_speed=_input_speeds(setup))
    if not world.physgen:  # PhysGen leaves shapes that overlap at t=0 to pymunk
        world.settle_initial_overlaps()
        world.ghost_initial_overlaps()
    if setup.inserted is not None:
        _place_insert(world, world.bodies[setup.inserted], diag)
    diag.lift = dict(world.offset)
    for sb in world.bodies.values():
        diag.masses[sb.spec.id] = sb.spec.mass
        diag.moments[sb.spec.id] = sb.moment0
        diag.radius[sb.spec.id] = math.sqrt(max(sb.geometry.area, 1.0) / math.pi)
        diag.contact0[sb.spec.id] = sb.spec.contact0
        diag.rolling[sb.spec.id] = sb.spec.rolling
        if sb.geometry.kind == "circle":
            diag.round.add(sb.spec.id)
        if sb.spec.static:
            diag.static.add(sb.spec.id)
    return diag


def _substeps(world: World, schedule: Schedule, dynamic: list[SimBody], friction: dict[str, float], base_t: float,
              h: float, n_sub: int, ppm: float, ppm2: float, rolling: list[SimBody] | None = None) -> None:
    """One step: in each sub-step the active actions, depth beside pymunk, then pymunk, then
    the rolling resistance of round bodies. Braked once a step instead, a ball on a slope its
    resistance holds would creep on by what gravity moved it within the step (a ball on a
    flower's petals crept 8 px in 5 s)."""
    has_actions = schedule.pending(base_t)
    moving_z = [sb for sb in dynamic if sb.alive and sb.depth_active]
    for j in range(n_sub):
        fz: dict[str, float] = {}
        if has_actions:
            _apply_actions(world, schedule, base_t + j * h, h, ppm, ppm2, fz, moving_z)
        for sb in moving_z:
            az = fz.get(sb.spec.id, 0.0) / sb.spec.mass if fz else 0.0
            sb.depth.step(az, h, friction.get(sb.spec.id, 0.0) if az == 0.0 else 0.0)
        world.space.step(h)
        for sb in rolling or ():
            if sb.alive:
                world.roll_resist(sb, world.setup.gravity_px_s2, h)


def _apply_actions(world: World, schedule: Schedule, t: float, h: float, ppm: float, ppm2: float,
                   fz: dict[str, float], moving_z: list[SimBody]) -> None:
    """The actions active in the sub-step at ``t``; a body pushed in depth starts moving in z."""
    for action, once in schedule.active(t, h):
        sb = world.bodies.get(action.object_id)
        if sb is None or not sb.alive or sb.spec.static:
            continue
        _apply(sb, action, once, ppm, ppm2, fz)
    for oid in fz:
        sb = world.bodies[oid]
        if not sb.depth_active:
            sb.depth_active = True
            moving_z.append(sb)


def _after_step(world: World, sb: SimBody, diag: Diagnostics, step: int, probe: bool, keep: bool,
                friction: dict[str, float], prev_speed: dict[str, float], h: float) -> None:
    """After a step, one live body: frozen when non-finite, its layer and shape following its
    depth, its state kept for the frame, its overlap probed."""
    b = sb.body
    p, v = b.position, b.velocity
    a, w = b.angle, b.angular_velocity
    px, py, vx, vy = p.x, p.y, v.x, v.y
    if not math.isfinite(px + py + vx + vy + a + w + sb.depth.z + sb.depth.vz):  # any NaN/inf poisons the sum
        diag.non_finite.setdefault(sb.spec.id, step)
        world.kill(sb)
        return
    sb.read = (px, py, vx, vy, a, w)
    if sb.depth_active:
        _follow_depth(world, sb, diag.gravity_m_s2, friction)
    speed = math.hypot(vx, vy)
    if not (probe or keep):
        sb.read = None
    if probe:
        pen, other = world.penetration(sb)
        if pen > 0:
            # Contacts are found once shapes overlap: up to one sub-step of travel is the
            # integrator's own penetration, so only the excess over it counts.
            allowance = max(speed, prev_speed.get(sb.spec.id, 0.0)) * h
            excess = pen - allowance
            if excess > diag.penetration.get(sb.spec.id, (-math.inf, 0, None, 0.0))[0]:
                diag.penetration[sb.spec.id] = (excess, step, other, pen)
    prev_speed[sb.spec.id] = speed


def _follow_depth(world: World, sb: SimBody, g_m: float, friction: dict[str, float]) -> None:
    """A body moving in depth: the friction its supports give the next step, its layer, its scale."""
    # contacts first: a rescale rebuilds the pieces and forgets them until next step
    mu = world.support_friction(sb) if g_m > 0 else 0.0
    resting = g_m > 0 and world.resting(sb)
    friction[sb.spec.id] = mu * g_m
    world.update_layer(sb)
    if sb.depth.needs_rescale():
        world.rescale(sb, sb.depth.shape_target(), keep_bottom=resting)
        sb.read = None  # the rescale may have moved it


def _assemble(setup: Setup, world: World, raw: list[tuple[int, list[tuple]]], order: list[SimBody]) -> Trajectory:
    """The Trajectory from the recorded states: frames, tracks (removed objects too), events."""
    scene, sim = setup.scene, setup.plan.simulation
    dt, n_sub = sim.dt, sim.substeps
    ids = [sb.spec.id for sb in order]
    frames = [Frame.model_construct(index=i, step=st, time_s=st * dt,
                                    objects=[_object_state(oid, tup) for oid, tup in zip(ids, states, strict=True)])
              for i, (st, states) in enumerate(raw)]
    tracks = [Track(id=sb.spec.id, source=sb.spec.source, origin={"x": sb.origin[0], "y": sb.origin[1]}, z0=sb.spec.z0,
                    mass_kg=sb.spec.mass) for sb in order]
    for rid in setup.removed:
        o = scene.object(rid)
        tracks.append(Track(id=rid, source="scene", origin={"x": o.centroid.x, "y": o.centroid.y}, z0=o.depth,
                            mass_kg=0.1, removed=True))
    n_frames = len(frames)
    fps = 1.0 / dt if sim.frames is None else (n_frames - 1) / (sim.steps * dt)
    return Trajectory(width=scene.image.width, height=scene.image.height, dt=dt, substeps=n_sub, steps=sim.steps,
                      fps=fps, px_per_m=setup.px_per_m, gravity_px_s2=setup.gravity_px_s2, tracks=tracks,
                      frames=frames, events=world.contacts.events)


_STATE_FIELDS = ("x", "y", "angle", "z", "scale", "layer", "vx", "vy", "vz", "omega", "visible")
_STATE_SET = frozenset(("id",) + _STATE_FIELDS)


def _object_state(oid: str, tup: tuple) -> ObjectState:
    """An ObjectState from values the loop produced (finite floats, checked there): built
    without re-validation, which would cost more than the simulation itself."""
    obj = ObjectState.__new__(ObjectState)
    d = dict(zip(_STATE_FIELDS, tup))
    d["id"] = oid
    object.__setattr__(obj, "__dict__", d)
    object.__setattr__(obj, "__pydantic_fields_set__", set(_STATE_SET))
    object.__setattr__(obj, "__pydantic_extra__", None)
    object.__setattr__(obj, "__pydantic_private__", None)
    return obj


def _state(world: World, sb: SimBody, slide: bool, v0: float) -> tuple:
    if sb.spec.static:
        x, y = sb.origin
        return (x, y, 0.0, sb.spec.z0, 1.0, sb.layer, 0.0, 0.0, 0.0, 0.0, True)
    if not sb.alive:
        last = sb.last
        return last[:-1] + (False,)  # frozen: the last finite state, hidden
    if sb.read is None:
        b = sb.body
        p, v = b.position, b.velocity
        sb.read = (p.x, p.y, v.x, v.y, b.angle, b.angular_velocity)
    px, py, vx, vy, a, w = sb.read
    sb.read = None  # read afresh after the next step
    cx, cy = sb.origin  # centre of gravity in body-local (t0 image) coordinates
    c, si = math.cos(a), math.sin(a)
    x = px + c * cx - si * cy
    y = py + si * cx + c * cy + world.offset.get(sb.spec.id, 0.0)
    z = sb.depth.z
    visible = z > 0
    s = sb.depth.z0 / z if visible else 0.0
    if slide and visible and s != 1.0:
        y += horizon_offset(s, v0, sb.spec.contact0)
    st = (x, y, a, z, s, sb.layer, vx, vy, sb.depth.vz, w, visible)
    sb.last = st
    return st


def _apply(sb: SimBody, action, once: bool, ppm: float, ppm2: float, fz: dict) -> None:
    body = sb.body
    vec = action.vector
    kind = action.kind
    m = sb.spec.mass
    # a plan's forces and impulses are in the picture's frame: pymunk's *_at_local_point
    # would turn them with the body (a rolling ball's brake would soon push it on)
    at = body.local_to_world(body.center_of_gravity)
    if kind == "force":
        body.apply_force_at_world_point((vec.x * ppm, vec.y * ppm), at)
        if vec.z:
            fz[sb.spec.id] = fz.get(sb.spec.id, 0.0) + vec.z
    elif kind == "impulse":
        body.apply_impulse_at_world_point((vec.x * ppm, vec.y * ppm), at)
        if vec.z:
            sb.depth.add_impulse(vec.z / m)
            sb.depth_active = True
    elif kind == "velocity":
        body.velocity = (vec.x * ppm, vec.y * ppm)
        sb.depth.set_velocity(vec.z)
        sb.depth_active = sb.depth_active or vec.z != 0.0
    elif kind == "torque":
        body.torque += action.amount * ppm2
    elif kind == "spin":  # once at start_s, or every sub-step while held (duration_s > 0)
        body.angular_velocity = action.amount


def _place_insert(world: World, sb: SimBody, diag: Diagnostics) -> None:
    """Lift the inserted body clear of whatever it overlaps at t0 (within its layer). Seen
    from above there is no up to lift it to: what it overlaps is what it lies on."""
    if sb.spec.static:
        return
    if not world.setup.gravity_on:
        world.ghost_overlaps_of(sb)
        diag.insert_lift_px, diag.insert_overlap_px, diag.insert_overlap_with = 0.0, 0.0, None
        return
    height = 2 * sb.geometry.radius

    def overlap(dy: float) -> float:
        sb.body.position = (0.0, -dy)
        world.space.reindex_shapes_for_body(sb.body)
        return world.penetration(sb, ignore_ghosts=False)[0]

    lift = lift_clear(overlap, height)
    sb.body.position = (0.0, 0.0)
    world.space.reindex_shapes_for_body(sb.body)
    if lift > 0:
        # Keep body-local = image coordinates of t0: rebuild the pieces where it now starts.
        world.rebuild(sb, _shift(sb.geometry, -lift))
        sb.spec.contact0 -= lift
        diag.contact0[sb.spec.id] = sb.spec.contact0
    pen, other = world.penetration(sb, ignore_ghosts=False)
    diag.insert_lift_px = lift
    diag.insert_overlap_px = pen
    diag.insert_overlap_with = other


def _shift(geo, dy: float):
    g = geo.scaled(1.0, (0.0, 0.0))
    g.polygons = [[(x, y + dy) for x, y in p] for p in g.polygons]
    if g.circle is not None:
        g.circle = (g.circle[0], g.circle[1] + dy, g.circle[2])
    g.centroid = (g.centroid[0], g.centroid[1] + dy)
    g.bottom += dy
    return g
