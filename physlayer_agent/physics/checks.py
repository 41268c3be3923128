"""Physics checks: is the trajectory plausible, and did the instruction happen?

Every violation says which check, which object, at which frame, what was observed, what is
allowed, and a hint naming the plan field to change -- a planner retries from that.

Plausibility (bounds are in SI unless stated):

* ``non_finite`` -- a body's state became NaN/inf (it is frozen and hidden from then on);
* ``explosion`` -- speed above ``min(60, max(2, 1.5 (v_in + v_hit + v_fall) + 1))`` m/s, where
  ``v_in`` is what the plan's initial velocity and actions can give the object, ``v_hit`` twice
  the largest such speed of any other object (what a hit can pass on) and ``v_fall`` =
  ``sqrt(2 g * 2 H / px_per_m)`` (falling twice the picture's height); or spin above
  ``max(100, 1.5 * v_bound / r)`` rad/s (rolling at that bound) plus any commanded spin;
* ``penetration`` -- overlap at the end of a step deeper than one sub-step of travel (``|v| h``,
  what a discrete contact test lets through) plus ``max(2 px, 0.1 r)`` (``r`` the equivalent
  radius); ghosted t0 pairs excluded;
* ``energy_gain`` -- after the last input (actions end), kinetic + rotational + depth +
  potential energy rising above its value at that time by more than ``5 %`` of the energy
  scale (max kinetic energy plus the potential energy's range) plus ``m g * 3 px`` per
  body (settling on a support);
* ``left_frame`` -- the centre of mass leaves the picture after having been inside it,
  unless ``simulation.allow_leave_frame``;
* ``depth_range`` -- depth at or behind the camera (``z <= 0``);
* ``scale_range`` -- perspective scale outside ``[0.2, 5]``;
* ``insert_overlap`` -- the inserted body still overlaps something at t0 by more than 0.5 px.

The instruction (``plan.expectations``): ``moves`` -> ``direction`` (travelled at least
``min_distance_px`` along the direction at some frame, and still on that side of its start
at the end; depth counts at ``px_per_m``),
``gone`` -> ``removed``, ``collides`` -> ``collision`` (the two touched at some step),
``stays`` (never farther than ``min_distance_px`` from the start), ``falls`` (went down by at
least ``min_distance_px``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..schema.checks import CheckName, CheckReport, Violation
from ..schema.intent import Intent
from ..schema.plan import MAX_SPIN, AnimationPlan
from ..schema.scene import Scene
from ..schema.trajectory import Trajectory
from .depth import S_MAX, S_MIN
from .outcome import CHECKS, compound_checks, outcome_checks

__all__ = ["check", "SPEED_CAP", "INSERT_TOL_PX"]

SPEED_CAP = 60.0  # m/s: beyond this nothing in a photo is plausible (plan speeds cap at 50)
INSERT_TOL_PX = 0.5
ENERGY_REL = 0.05
SETTLE_PX = 3.0


def _frame_of(traj: Trajectory, step: int) -> int:
    for f in traj.frames:
        if f.step >= step:
            return f.index
    return traj.frames[-1].index if traj.frames else 0


@dataclass
class _Run:
    """One trajectory as the checks read it: the paths per object and the world's figures."""

    traj: Trajectory
    plan: AnimationPlan
    d: Any  # engine.Diagnostics, or None for a trajectory without its world
    ppm: float
    g: float  # m/s^2
    units_per_m: float
    static: set
    paths: dict[str, list]
    frame_of_state: dict[int, int]  # id(state) -> its frame index

    @classmethod
    def of(cls, plan: AnimationPlan, traj: Trajectory, d) -> _Run:
        ppm = traj.px_per_m
        paths: dict[str, list] = {t.id: [] for t in traj.tracks if not t.removed}
        frame_of_state: dict[int, int] = {}
        for f in traj.frames:  # one pass: traj.path() per object would be quadratic
            for s in f.objects:
                if s.id in paths:
                    paths[s.id].append(s)
                frame_of_state[id(s)] = f.index
        return cls(traj, plan, d, ppm, traj.gravity_px_s2 / ppm if ppm > 0 else 0.0,
                   d.units_per_m if d is not None else 1.0, d.static if d is not None else set(), paths,
                   frame_of_state)

    def at(self, state) -> int:
        return self.frame_of_state.get(id(state), 0)


def check(scene: Scene, plan: AnimationPlan, trajectory: Trajectory, diagnostics=None,
          intent: Intent | None = None) -> CheckReport:
    """Run every check that the inputs allow; ``diagnostics`` come from the simulation
    (:class:`~physlayer_agent.physics.engine.Diagnostics`) and enable the ones that need the
    world (non-finite, penetration, insert overlap, touch-based collisions). The outcome
    checks (:mod:`.outcome`) run for ``intent``, else for the intent of ``plan.instruction``
    when the plan carries one."""
    v: list[Violation] = []
    run: list[CheckName] = []
    d = diagnostics
    traj = trajectory
    r = _Run.of(plan, traj, d)
    if d is not None:
        run.append(CheckName.non_finite)
        v += _non_finite(r)
    run.append(CheckName.explosion)
    v += _explosions(r)
    if d is not None:
        run.append(CheckName.penetration)
        v += _penetrations(r)
    if r.g >= 0 and d is not None:
        run.append(CheckName.energy_gain)
        masses = {t.id: t.mass_kg for t in traj.tracks}
        v += _energy(traj, plan, d, r.paths, masses, r.static, r.units_per_m)
    if not plan.simulation.allow_leave_frame:
        run.append(CheckName.left_frame)
        v += _left_frame(r)
    run += [CheckName.depth_range, CheckName.scale_range]
    v += _depth_and_scale(r)
    if plan.insert is not None and d is not None:
        run.append(CheckName.insert_overlap)
        v += _insert_overlap(d)
    removed = {t.id for t in traj.tracks if t.removed}
    v += _expectations(traj, plan, d, r.paths, removed, run, r.units_per_m)
    if intent is not None:
        run += CHECKS
        v += outcome_checks(scene, intent, traj, d)
    elif plan.instruction.strip():  # a compound instruction ("...; also ...") is judged clause by clause
        run += CHECKS
        v += compound_checks(scene, plan.instruction, plan, traj, d)
    return CheckReport(passed=not v, violations=v, checks_run=list(dict.fromkeys(run)))


def _non_finite(r: _Run) -> list[Violation]:
    return [Violation(check="non_finite", object_id=oid, frame=_frame_of(r.traj, step), observed="NaN or inf",
                      allowed="finite position, angle and velocity",
                      hint=f"lower the forces/impulses/velocities on {oid!r} or give it a larger mass_kg")
            for oid, step in sorted(r.d.non_finite.items())]


def _explosions(r: _Run) -> list[Violation]:
    """Speeds and spins beyond what the inputs, a hit and a fall can give (module docstring)."""
    plan, d, ppm, g, H = r.plan, r.d, r.ppm, r.g, r.traj.height
    v_fall = math.sqrt(2 * g * 2 * H / ppm) if g > 0 else 0.0
    spins: dict[str, float] = {}
    for a in plan.control.actions if plan.control else []:
        if a.kind == "spin":
            spins[a.object_id] = max(spins.get(a.object_id, 0.0), abs(a.amount))
    inputs = dict(d.input_speed) if d is not None else {o.object_id: o.initial_velocity.norm() for o in plan.objects}
    out: list[Violation] = []
    for oid, path in r.paths.items():
        if oid in r.static:
            continue
        po = plan.physics_for(oid)
        v_in = d.input_speed.get(oid, 0.0) if d is not None else (po.initial_velocity.norm() if po else 0.0)
        # a hit can pass on up to twice the hitter's speed (elastic, light target)
        v_hit = 2 * max((sp for o, sp in inputs.items() if o != oid), default=0.0)
        bound = min(SPEED_CAP, max(2.0, 1.5 * (v_in + v_hit + v_fall) + 1.0))
        radius = d.radius.get(oid, 10.0) if d is not None else 10.0
        w_bound = (max(MAX_SPIN, 1.5 * bound * ppm / max(radius, 1.0)) + spins.get(oid, 0.0)
                   + (abs(po.angular_velocity) if po else 0.0))
        found = _too_fast(r, oid, path, bound, w_bound, v_in + v_hit)
        if found is not None:
            out.append(found)
    return out


def _too_fast(r: _Run, oid: str, path: list, bound: float, w_bound: float, v_given: float) -> Violation | None:
    """The first state of ``oid`` above its speed or spin bound; a fall past the picture's
    height raises the speed bound by what the drop gives."""
    ppm, g, H = r.ppm, r.g, r.traj.height
    y_start = path[0].y if path else 0.0
    for s in path:
        if not s.visible:
            continue
        speed = math.sqrt((s.vx / ppm) ** 2 + (s.vy / ppm) ** 2 + (s.vz / r.units_per_m) ** 2)
        if g > 0 and s.y > y_start + 2 * H:  # fell past the picture's height: energy sets the bound
            drop = math.sqrt(2 * g * (s.y - y_start) / ppm)
            bound = max(bound, min(SPEED_CAP, 1.5 * (v_given + drop) + 1.0))
        if speed > bound:
            return Violation(check="explosion", object_id=oid, frame=r.at(s), observed=round(speed, 3),
                             allowed=f"<= {bound:.3g} m/s",
                             hint=f"{oid!r} moves implausibly fast: lower the force/impulse/velocity on it, "
                                  "raise its mass_kg, or check that masks do not overlap supports")
        if abs(s.omega) > w_bound:
            return Violation(check="explosion", object_id=oid, frame=r.at(s), observed=round(s.omega, 3),
                             allowed=f"|omega| <= {w_bound:.3g} rad/s",
                             hint=f"{oid!r} spins implausibly fast: lower torque/spin or angular_velocity")
    return None


def _penetrations(r: _Run) -> list[Violation]:
    out = []
    for oid, (excess, step, other, pen) in sorted(r.d.penetration.items()):
        tol = max(2.0, 0.1 * r.d.radius.get(oid, 10.0))
        if excess > tol:
            out.append(Violation(check="penetration", object_id=oid, frame=_frame_of(r.traj, step),
                                 observed=round(pen, 3),
                                 allowed=f"<= {tol:.3g} px beyond one sub-step of travel ({pen - excess:.3g} px)",
                                 hint=f"{oid!r} sinks into {other!r}: lower its speed or the forces on it, "
                                      "or raise simulation.substeps"))
    return out


def _left_frame(r: _Run) -> list[Violation]:
    """An object whose centre leaves the picture after having been inside it."""
    W, H = r.traj.width, r.traj.height
    out = []
    for oid, path in r.paths.items():
        was_in = False
        for s in path:
            inside = 0 <= s.x <= W and 0 <= s.y <= H
            if inside:
                was_in = True
            elif was_in and s.visible:
                out.append(Violation(check="left_frame", object_id=oid, frame=r.at(s),
                                     observed=f"({s.x:.1f}, {s.y:.1f}) px", allowed=f"0..{W} x 0..{H} px",
                                     hint=f"{oid!r} leaves the picture: lower its speed/force, or set "
                                          "simulation.allow_leave_frame=true (or simulation.bounds=true)"))
                break
    return out


def _depth_and_scale(r: _Run) -> list[Violation]:
    out = []
    for oid, path in r.paths.items():
        behind = next((s for s in path if s.z <= 0), None)
        if behind is not None:
            out.append(Violation(check="depth_range", object_id=oid, frame=r.at(behind), observed=round(behind.z, 4),
                                 allowed="z > 0 (in front of the camera)",
                                 hint=f"{oid!r} passes behind the camera: lower the -z velocity/force/impulse on it"))
        bad = next((s for s in path if s.z > 0 and not (S_MIN <= s.scale <= S_MAX)), None)
        if bad is not None:
            out.append(Violation(check="scale_range", object_id=oid, frame=r.at(bad), observed=round(bad.scale, 4),
                                 allowed=f"{S_MIN} to {S_MAX}",
                                 hint=f"{oid!r} moves too far in depth (scale z0/z): "
                                      "lower its z velocity/force/impulse"))
    return out


def _insert_overlap(d) -> list[Violation]:
    if d.insert_overlap_px <= INSERT_TOL_PX:
        return []
    return [Violation(check="insert_overlap", object_id=d.insert_id, frame=0, observed=round(d.insert_overlap_px, 3),
                      allowed=f"<= {INSERT_TOL_PX} px at t0",
                      hint=f"the inserted object overlaps {d.insert_overlap_with!r} even lifted by "
                           f"{d.insert_lift_px:.0f} px: move insert.position (above it) "
                           "or make insert.size_px smaller")]


def _energies(traj: Trajectory, d, paths, masses, static, units_per_m) -> list[float]:
    ppm = traj.px_per_m
    g_px = traj.gravity_px_s2
    e = []
    for f in traj.frames:
        total = 0.0
        for s in f.objects:
            if s.id in static or not s.visible:
                continue
            m = masses[s.id]
            y = s.y
            if d.slide and s.scale > 0 and s.scale != 1.0:
                # potential energy in pymunk's frame, not the image's: undo the horizon slide
                y -= (d.contact0.get(s.id, 0.0) - d.horizon_row) * (s.scale - 1.0)
            ke = 0.5 * m * (s.vx**2 + s.vy**2) + 0.5 * d.moments.get(s.id, 0.0) * (s.scale**2) * s.omega**2
            total += (ke - m * g_px * y) / ppm**2 + 0.5 * m * (s.vz / units_per_m) ** 2
        e.append(total)
    return e


def _energy(traj, plan, d, paths, masses, static, units_per_m) -> list[Violation]:
    if len(traj.frames) < 2:
        return []
    e = _energies(traj, d, paths, masses, static, units_per_m)
    ref_i = next((f.index for f in traj.frames if f.time_s >= d.last_input_s + traj.dt - 1e-9), None) \
        if d.last_input_s >= 0 else 0
    if ref_i is None:
        return []
    ppm = traj.px_per_m
    ke_max = 0.0
    for f in traj.frames:
        ke = sum(0.5 * masses[s.id] * (s.vx**2 + s.vy**2) / ppm**2 for s in f.objects if s.id not in static and s.visible)
        ke_max = max(ke_max, ke)
    pe_range = max(e) - min(e) if e else 0.0
    g_m = traj.gravity_px_s2 / ppm
    settle = sum(masses[o] * max(g_m, 1.0) * SETTLE_PX / ppm for o in paths if o not in static)
    tol = ENERGY_REL * (ke_max + pe_range) + settle + 1e-9
    for i in range(ref_i + 1, len(e)):
        if e[i] - e[ref_i] > tol:
            worst = max(range(ref_i + 1, len(e)), key=lambda k: e[k])
            return [Violation(check="energy_gain", object_id=None, frame=worst, observed=round(e[worst] - e[ref_i], 6),
                              allowed=f"<= {tol:.3g} J gained after the last input (frame {ref_i})",
                              hint="energy appears from nowhere: objects overlap each other or a support at the start; "
                                   "move insert.position, fix the masks/supports, or raise simulation.substeps")]
    return []


def _expectations(traj, plan, d, paths, removed, run, units_per_m) -> list[Violation]:
    out = []
    ppm = traj.px_per_m
    touched = set(d.touched) if d is not None else set()
    for ev in traj.events:
        touched.add(frozenset((ev.a, ev.b)))
    for e in plan.expectations:
        oid = e.object_id
        path = paths.get(oid, [])
        if e.kind == "gone":
            run.append(CheckName.removed)
            visible = [s for s in path if s.visible]
            if oid not in removed or visible:
                out.append(Violation(check="removed", object_id=oid, frame=None, observed=f"visible in {len(visible)} frames",
                                     allowed="absent from every frame",
                                     hint=f"add {oid!r} to remove.object_ids (task_type remove)"))
            continue
        if e.kind == "collides":
            run.append(CheckName.collision)
            if frozenset((oid, e.other_id)) not in touched:
                out.append(Violation(check="collision", object_id=oid, frame=None, observed="no contact",
                                     allowed=f"{oid!r} touches {e.other_id!r} at some step",
                                     hint=f"aim {oid!r} at {e.other_id!r}: change its initial_velocity or the action "
                                          "vector, or insert.position; check both are in the same layer"))
            continue
        name = {"moves": CheckName.direction, "stays": CheckName.stays, "falls": CheckName.falls}[e.kind]
        run.append(name)
        if not path:
            out.append(Violation(check=name, object_id=oid, frame=None, observed="not simulated",
                                 allowed="an object in the trajectory", hint=f"{oid!r} is removed or unknown"))
            continue
        s0 = path[0]

        def disp(s, s0=s0):
            return (s.x - s0.x, s.y - s0.y, (s.z - s0.z) / units_per_m * ppm)

        if e.kind == "moves":
            u = e.direction
            if u is not None and u.norm() > 0:
                n = u.norm()
                ux, uy, uz = u.x / n, u.y / n, u.z / n
                along = [dx * ux + dy * uy + dz * uz for dx, dy, dz in map(disp, path)]
                # far enough at some frame, and still on the commanded side at the end: a pushed
                # pagoda that tips forward and rocks back behind its start did not move that way
                best = max(along, default=0.0) if along and along[-1] > 0 else min(along[-1] if along else 0.0, 0.0)
                allowed = f">= {e.min_distance_px:g} px along ({ux:.2f}, {uy:.2f}, {uz:.2f}), ending on that side"
            else:
                best = max((math.hypot(dx, dy) for dx, dy, _ in map(disp, path)), default=0.0)
                allowed = f">= {e.min_distance_px:g} px in any direction"
            if best < e.min_distance_px:
                out.append(Violation(check="direction", object_id=oid, frame=None, observed=round(best, 3), allowed=allowed,
                                     hint=f"push {oid!r} harder or longer along the direction (control.actions vector / "
                                          "duration_s, or objects[].initial_velocity), or lower its friction"))
        elif e.kind == "stays":
            worst = max((math.hypot(dx, dy) for dx, dy, _ in map(disp, path)), default=0.0)
            if worst >= max(e.min_distance_px, 1e-9):
                out.append(Violation(check="stays", object_id=oid, frame=None, observed=round(worst, 3),
                                     allowed=f"< {e.min_distance_px:g} px from its start",
                                     hint=f"{oid!r} should stay: raise its friction or mass_kg, make it static, "
                                          "or remove what pushes it"))
        else:
            drop = max((s.y - s0.y for s in path), default=0.0)
            if drop < e.min_distance_px:
                out.append(Violation(check="falls", object_id=oid, frame=None, observed=round(drop, 3),
                                     allowed=f">= {e.min_distance_px:g} px downwards",
                                     hint=f"{oid!r} should fall: remove its support (remove.object_ids), "
                                          "push it off (control.actions), or turn simulation.gravity on"))
    return out
