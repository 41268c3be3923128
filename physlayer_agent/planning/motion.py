"""Control plans: what to do to each named object so that it moves the way the sentence says.

The distance comes from the verb and adverbs (fractions of the picture, see lexicon.py),
limited by the room ahead so the object stops in the frame (and on its support) unless the
sentence sends it off or out; the speeds and forces come from ``solver.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .. import materials
from ..schema.common import Vec3 as V3
from ..schema.plan import (
    Action,
    ActionKind,
    AnimationPlan,
    ControlSpec,
    Expectation,
    ExpectKind,
    ObjectPhysics,
    SimSettings,
    TaskType,
)
from . import lexicon as L
from . import solver as S
from .resolver import Obj
from .sentence import NP, Unsupported

if TYPE_CHECKING:
    from .rule_planner import OfflineResult, Planner

__all__ = ["build_control"]

THROW_S = 0.2  # a throw is a push held for a fifth of a second
LAUNCH_OUT = 0.6  # a launched object clears the top of the picture after this share of the video
HOLD_S = 1.0  # a steady push when something is in the way
ROLLING_INERTIA = 1.5  # a rolling solid disc's inertia against a push at its centre, in masses
HOLD_MARGIN = 1.05  # ... with a force this much over the pile's friction
PACE_S = 0.1  # ... at a pace set again this often
HARD_PACE = 0.7  # image sizes per second: a hard push's pace (the checks want >= 0.6)
SPIN_TURN = math.pi  # radians a plain spin turns on a table (seen from above)
TWIST_RATE = 2 * math.pi  # rad/s a hand turns a thing lying on a table, at most
TWIST_RISE_S = 0.3  # ... reached after this long
TWIST_RISE_STEPS = 3
CARRY_MARGIN = 0.6  # of the friction that can carry what lies on a turning thing
Vec3 = tuple[float, float, float]
_LEAVE_WORDS = (
    "out of the picture",
    "out of the frame",
    "out of the image",
    "off the screen",
    "out of view",
    "off screen",
)


def _mode(pl: Planner, stem: str, sense: L.VerbSense, patients: list[Obj]) -> str:
    fixed = [o for o in patients if not o.movable]
    if fixed:
        raise Unsupported(
            f"unsupported: {fixed[0].id} ({fixed[0].label}) is fixed in place (movable=false); "
            "it can be removed, or something can be thrown at it"
        )
    mode = sense.mode
    if (stem == "knock" and pl.has("knock over", "knock down")) or pl.has(
        "tip over", "push over", "fall over", "topple"
    ):
        mode = "topple"
    if mode == "drop" and stem in ("place", "put", "add", "insert", "spawn", "dump"):
        raise Unsupported(
            f"unsupported: '{stem} the {patients[0].id}' moves an object somewhere without a physical cause; "
            "push, throw or drop it instead"
        )
    if mode == "drop" and not pl.sv.side:
        raise Unsupported(
            "unsupported: the photo is a top view (gravity points into the picture), so nothing can fall "
            "across it; push or slide the object instead"
        )
    return mode


def build_control(pl: Planner, stem: str, sense: L.VerbSense, patients: list[Obj], refs: list[NP]) -> OfflineResult:
    from .rule_planner import OfflineResult

    mode = _mode(pl, stem, sense, patients)
    phys = pl.all_physics()
    by_id = {p.object_id: p for p in phys}
    leave = sense.leaves_frame or pl.has(*_LEAVE_WORDS)
    moves = [Motion(pl, o, by_id[o.id], mode, stem, sense, refs, leave) for o in patients]
    actions = [a for m in moves for a in m.actions]
    exps = [e for m in moves for e in m.expectations]
    leave = leave or any(m.leaves for m in moves)
    sim = SimSettings(px_per_m=round(pl.ppm(patients[0]), 3), allow_leave_frame=leave)
    if pl.hold:  # a steady push presses a pile together: finer sub-steps keep contacts from sinking in
        sim = sim.model_copy(update={"substeps": 2 * sim.substeps})
    plan = AnimationPlan(
        instruction=pl.text,
        task_type=TaskType.control,
        targets=[o.id for o in patients],
        objects=phys,
        control=ControlSpec(actions=actions),
        expectations=exps,
        simulation=sim,
        rationale=f"offline: {stem} -> "
        + "; ".join(m.summary for m in moves)
        + f" (adverb x{pl.adverb():.2f}, strength x{pl.strength:.2f})",
    )
    return OfflineResult(plan=plan, notes=pl.notes)


def rolls(o: Obj) -> bool:
    """A named thing is what its noun says; only an unnamed one ('red round object') is
    judged by its outline."""
    return (
        o.head in ("ball", "marble", "sphere", "orb")
        or "ball" in o.words
        or (o.shape == "round" and o.head in L.GENERIC)
    )


@dataclass
class Motion:
    pl: Planner
    o: Obj
    p: ObjectPhysics
    mode: str
    stem: str
    sense: L.VerbSense
    refs: list[NP]
    leave_asked: bool
    actions: list[Action] = field(default_factory=list)
    expectations: list[Expectation] = field(default_factory=list)
    leaves: bool = False
    summary: str = ""

    def __post_init__(self) -> None:
        pl, o, mode = self.pl, self.o, self.mode
        self.side = pl.sv.side
        self.ppm = pl.ppm(o)
        self.f = pl.adverb()
        self.short = min(pl.sv.W, pl.sv.H)
        self.sup = sup = S.support_of(pl.sv, o)
        pushed_off = mode == "drop" and self.side and sup is not None and sup.kind not in ("ground", "floor")
        if pushed_off and sup is not None:
            # "make the bottle fall": it stands on a shelf or a box; it falls only over an edge,
            # so it is pushed off the nearer end of what holds it
            mode = self.mode = "push"
            sx = -1.0 if o.cx - sup.x0 < sup.x1 - o.cx else 1.0
            d, how, aim = (sx, 0.0, 0.0), f"off {sup.id} to fall", None
        else:
            d, how, aim = pl.direction(o, self.refs, self._default())
        self.d, self.aim = d, aim
        travel = self._travel(d, how, aim)
        pl.travel[o.id] = travel
        if mode == "bounce":
            self.p.elasticity = max(self.p.elasticity, 0.8)
        v = self._push(d, travel, aim) if mode not in ("spin", "drop") else (0.0, 0.0, 0.0)
        spin = self._spin(v)
        if spin:
            self.actions.append(
                Action(object_id=o.id, kind=ActionKind.spin, amount=round(max(-100.0, min(100.0, spin)), 4))
            )
        self._expect(d, pl.travel.get(o.id, travel), aim)
        if pushed_off:
            self.expectations.append(
                Expectation(kind=ExpectKind.falls, object_id=o.id, min_distance_px=round(max(3.0, 0.15 * o.h), 1))
            )
        speed = math.hypot(*v[:2])
        self.summary = (
            f"{o.id} {mode} {how}"
            + (f", {travel:.0f} px at {speed:.2f} m/s" if speed else "")
            + (f", spin {spin:.1f} rad/s" if spin else "")
        )

    def _default(self) -> Vec3:
        side, mode = self.side, self.mode
        up = (0.0, -1.0, 0.0) if side else (0.0, 0.0, -1.0)
        if mode in ("bounce", "flip", "lift"):
            return up
        if mode == "pull":
            return (0.0, 0.0, -1.0)
        if mode in ("push", "roll", "topple", "throw"):
            return self.pl.to_centre(self.o)
        return (0.0, 0.0, 0.0)

    # -- how far ---------------------------------------------------------------------------
    def _travel(self, d: Vec3, how: str, aim: Obj | None) -> float:
        o, sv = self.o, self.pl.sv
        vis = self.sense.frac * self.f * self.short
        if self.mode == "topple":
            return 0.05 * self.short * self.f
        planar = math.hypot(d[0], d[1])
        if planar < 1e-9:
            return vis
        ux, uy = d[0] / planar, d[1] / planar
        if "off" in how:
            need = S.edge_clearance(o, self.sup, 1.0 if ux > 0 else -1.0) if self.side and self.sup else None
            gap = self._clear_ahead(ux, uy, max(need or 0.0, vis))
            if gap is not None and gap < 0.5 * min(o.w, o.h):
                self.pl.blocked.add(o.id)  # a pile to shove off the end: a kick bounces back
            self.leaves = True  # it falls off its support: wherever it lands is fine
            return max(vis, 1.25 * need) if need is not None else max(vis, 1.2 * max(o.w, o.h))
        if aim is not None:
            return self._gap(aim) + max(0.06 * self.short, 0.4 * vis)
        if self.leave_asked:
            return vis
        room = S.room_ahead(sv, o, ux, uy, self.sup if self.side and abs(uy) < 0.5 else None, stay_on=True)
        gap = self._clear_ahead(ux, uy, room)
        # what was asked must be seen: the outcome checks want >= 5% of the image, so stopping
        # short of a neighbour is only worth it when that still leaves a visible move
        visible = 0.06 * max(sv.W, sv.H)
        if gap is not None and gap >= max(0.5 * min(o.w, o.h), visible):
            room = gap  # stop before the next thing rather than knock it over (an adjacent one gets pushed)
        elif gap is not None and gap < 0.5 * min(o.w, o.h):
            self.pl.blocked.add(o.id)  # something touches it on that side: a shove may not do
        # "a bit" / "slightly" still has to be seen: never less than the visible move where
        # there is room for it
        return max(min(max(vis, visible), 0.8 * room), min(vis, visible))

    def _clear_ahead(self, ux: float, uy: float, reach: float) -> float | None:
        """Pixels to the nearest object of the same layer in the way, if any."""
        o = self.o
        ahead = [u for u in self.pl.sv.objects
                 if u is not o and u.layer == o.layer and _in_path(o, u, ux, uy, reach) and _ahead_of(o, u, ux, uy)]
        return min((self._gap(u) for u in ahead), default=None)

    def _gap(self, aim: Obj) -> float:
        """Pixels from the object's surface to the aimed one's along the line between them."""
        o = self.o
        dist = math.hypot(aim.cx - o.cx, aim.cy - o.cy)
        ux, uy = (aim.cx - o.cx) / max(dist, 1e-6), (aim.cy - o.cy) / max(dist, 1e-6)

        def half(b: Obj) -> float:
            return min(b.w / 2 / max(abs(ux), 1e-6), b.h / 2 / max(abs(uy), 1e-6))

        return max(0.0, dist - half(o) - half(aim))

    # -- how fast ------------------------------------------------------------------------
    def _push(self, d: Vec3, travel: float, aim: Obj | None) -> Vec3:
        o, k = self.o, self.pl.strength
        planar = math.hypot(d[0], d[1])
        vx = vy = 0.0
        if planar > 1e-9:
            ux, uy = d[0] / planar, d[1] / planar
            d_m = travel / self.ppm
            if self.mode == "throw" or (self.mode == "lift" and self.sense.leaves_frame):
                return self._thrust(ux, uy, d_m, aim)
            if self.side and uy < -0.5:  # up against gravity: rise by the travel
                vy = -math.sqrt(2 * S.G * d_m * -uy) * k
                vx = ux * math.sqrt(2 * S.G * d_m) * k if abs(ux) > 0.2 else 0.0
            elif self.side and uy > 0.5:
                vx, vy = ux * d_m / 0.5 * k, uy * d_m / 0.5 * k
            else:
                vx, vy = self._slide(ux, uy, d_m, aim)
        vz = self._depth_speed(d, aim, math.hypot(vx, vy))
        v = (round(_clip(vx), 4), round(_clip(vy), 4), round(_clip(vz), 4))
        if any(v):
            self.actions.insert(0, Action(object_id=o.id, kind=ActionKind.velocity, vector=V3(x=v[0], y=v[1], z=v[2])))
        return v

    def _slide(self, ux: float, uy: float, d_m: float, aim: Obj | None) -> tuple[float, float]:
        """v = sqrt(2 mu g d): friction stops a slider (pymunk: mu_object * mu_support; a top
        view's table acts the same way, physics/planar.py); rolling things in a side view get
        rolling resistance as a braking force."""
        o, k = self.o, self.pl.strength
        braked = rolls(o) and self.side
        if braked:
            mu = S.ROLL_RESISTANCE
        elif not self.side:
            mu = self._loaded_mu(o)
        else:
            mu = self.p.friction * (self.sup.friction if self.sup is not None else 0.6)
        v = S.slide_speed(mu, d_m)
        if self.leave_asked:  # a kick sends it on its way: it should cross the picture in about a second
            v = max(v, d_m / 1.0)
        if (self.pl.hold or self._carries()) and not self.leave_asked:
            # pushed steadily, what lies on it moves with it: the table holds the whole stack
            riders = sum(self.pl.physics(u).mass_kg for u in self._lying_on(o)) if not self.side else 0.0
            return self._held(ux, uy, d_m, self._top_mu(o, self.p) * (1 + riders / self.p.mass_kg)
                              if not self.side else mu)
        v *= k
        vx, vy = v * ux, (v * uy if not self.side else 0.0)
        if braked and not self.leaves and not self.leave_asked:
            self._brake(o, v, mu, (vx, vy), aim)
        return vx, vy

    def _top_mu(self, o: Obj, p: ObjectPhysics) -> float:
        """Friction of a thing lying on the table seen from above, or on the objects the
        support graph puts under it: what the physics applies (physics/planar.py)."""
        from ..physics.planar import contact_friction, table_friction

        scene = self.pl.sv.scene
        under = [u for u in self.pl.sv.objects if scene is not None and o.id in scene.object_ids
                 and u.id in scene.object(o.id).held_by]
        mus = [self.pl.physics(u).friction for u in under] or [table_friction(scene)]
        return contact_friction(p.friction, sum(mus) / len(mus), o.label)

    def _carries(self) -> bool:
        """Seen from above, something lies on the object (a cup on the saucer): it is pushed
        steadily, so friction carries what lies on it along, not shoved out from under it."""
        return not self.side and bool(self._lying_on(self.o))

    def _loaded_mu(self, o: Obj) -> float:
        """A push's deceleration over g, seen from above: the table's friction on the whole
        load, and what lies on the object held back by its own friction until it catches
        up (a saucer pushed out from under its cup): (mu m_total + sum mu_i m_i) / m."""
        on = self._lying_on(o)
        if not on:
            return self._top_mu(o, self.p)
        phys = [self.pl.physics(u) for u in on]
        m = self.p.mass_kg
        total = m + sum(q.mass_kg for q in phys)
        drag = sum(self._top_mu(u, q) * q.mass_kg for u, q in zip(on, phys, strict=True))
        return (self._top_mu(o, self.p) * total + drag) / m

    def _brake(self, o: Obj, v: float, mu: float, vel: tuple[float, float], aim: Obj | None) -> None:
        until = None
        if aim is not None:  # keep its speed for the contact: brake only until it gets there
            until = _time_to(v, mu, self._gap(aim) / self.ppm)
        # a ball rolling on a shelf brakes its spin too: a solid disc (I = m r^2 / 2, pymunk's
        # circle) rolling without slipping has the inertia of 3/2 m against a force at its centre
        force, dur = S.brake(ROLLING_INERTIA * self.p.mass_kg, mu, vel, until)
        end = S.animation_s() - 3 * SimSettings().dt
        rests = until is None and dur <= end
        dur = min(dur, end)
        if dur > 0:
            self.actions.append(
                Action(
                    object_id=o.id,
                    kind=ActionKind.force,
                    vector=V3(x=round(force[0], 4), y=round(force[1], 4), z=0.0),
                    duration_s=round(dur, 4),
                )
            )
        if rests and dur > 0:
            # at rest, static friction holds it: the brake, applied in whole sub-steps,
            # would otherwise leave a creep backwards
            self._rest_at(dur)

    def _rest_at(self, t: float) -> None:
        """Velocity and spin set to zero two sub-steps after the brake ends (after its last
        sub-step, whatever the sub-step count a repair chooses)."""
        o = self.o
        sim = SimSettings()
        t = round(min(t + 2 * sim.dt / sim.substeps, S.animation_s(sim) - sim.dt), 4)
        self.actions.append(Action(object_id=o.id, kind=ActionKind.velocity, vector=V3(x=0.0, y=0.0, z=0.0), start_s=t))
        if rolls(o) and self.side:
            self.actions.append(Action(object_id=o.id, kind=ActionKind.spin, amount=0.0, start_s=t))

    def _held(self, ux: float, uy: float, d_m: float, mu: float) -> tuple[float, float]:
        """Something is in the way: push steadily, as a hand would. A force as large as the
        friction of the object and what lies ahead of it (a margin over it) is held for
        HOLD_S, and the hand's pace d_m / HOLD_S is set again every PACE_S: a force alone,
        near the pile's friction, either moves nothing or runs away, by how far the guessed
        friction is off; the pace bounds both. Then friction stops them."""
        o, k, sv = self.o, self.pl.strength, self.pl.sv
        riding = {u.id for u in self._lying_on(o)}
        ahead = [
            u
            for u in sv.objects
            if u is not o and u.id not in riding and u.layer == o.layer and u.movable
            and _in_path(o, u, ux, uy, d_m * self.ppm) and _ahead_of(o, u, ux, uy)
        ]
        for u in ahead:  # the pile stops in the picture, and on its shelf unless shoved off it
            stay = self.side and not self.leaves and not self.leave_asked
            sup_u = S.support_of(sv, u) if self.side else None
            if not stay and sup_u is not None and S.falls_off_first(sv, u, ux, sup_u):
                continue  # shoved off its shelf's end inside the picture: it falls there
            room_u = S.room_ahead(sv, u, ux, uy, sup_u if stay else None, stay_on=stay)
            d_m = min(d_m, max(0.8 * room_u, 4.0) / self.ppm)
        loads = [(self.p.mass_kg, mu)] + [(self.pl.physics(u).mass_kg, self._friction_of(u)) for u in ahead]
        self.pl.travel[o.id] = d_m * self.ppm  # what the checks should expect of the pile
        # a repair that found the pile short pushes harder (the margin over its friction sets
        # how fast it gathers pace: distance ~ margin, as a shove's ~ speed^2)
        f = (1 + (HOLD_MARGIN - 1) * max(k, 1.0)) * sum(m * mu_u * S.G for m, mu_u in loads)
        T = HOLD_S
        v = k * d_m / T
        if self.f > 1.01:  # "hard": a brisk shove (the verb's speed band), over in less time
            v = max(v, HARD_PACE * max(sv.W, sv.H) / self.ppm)
            T = max(PACE_S, min(HOLD_S, d_m / v))
        fx, fy = f * ux, (f * uy if not self.side else 0.0)
        self.actions.append(
            Action(
                object_id=o.id,
                kind=ActionKind.force,
                vector=V3(x=round(_clip(fx, 1e4), 4), y=round(_clip(fy, 1e4), 4), z=0.0),
                duration_s=round(T, 4),
            )
        )
        if self.side and not rolls(o):
            # the hand keeps it upright: a force at its centre of mass against a heavy thing
            # would tip it back and let it climb over what it pushes
            self.actions.append(Action(object_id=o.id, kind=ActionKind.spin, amount=0.0, duration_s=round(T, 4)))
        for i in range(max(1, round(T / PACE_S))):
            self.actions.append(
                Action(
                    object_id=o.id,
                    kind=ActionKind.velocity,
                    vector=V3(x=round(_clip(v * ux), 4), y=round(_clip(v * uy), 4) if not self.side else 0.0, z=0.0),
                    start_s=round(i * PACE_S, 4),
                )
            )
        return 0.0, 0.0

    def _launch(self, k: float, m: float, g: float) -> Vec3:
        """A launch is a rocket's burn: thrust along the body's axis (a force in body
        coordinates, which turn with it) for the whole video, strong enough that its base
        clears the top of the picture after LAUNCH_OUT of the time -- it rises and keeps
        rising, it does not coast up on one kick and fall back."""
        o = self.o
        burn = S.animation_s()
        out_m = (o.box[3] + 0.1 * o.h) / self.ppm  # from the ground row to beyond the top edge
        a = 2 * out_m / (LAUNCH_OUT * burn) ** 2 * k
        fy = -m * (a + g)
        self.actions.append(
            Action(object_id=o.id, kind=ActionKind.force, vector=V3(x=0.0, y=round(max(-1e4, fy), 4), z=0.0),
                   duration_s=round(burn, 4))
        )
        self.leaves = True
        return (0.0, -a * LAUNCH_OUT * burn, 0.0)

    def _friction_of(self, u: Obj) -> float:
        """The friction coefficient that holds ``u`` where it lies (times g: its deceleration)."""
        pu = self.pl.physics(u)
        if not self.side:
            return self._top_mu(u, pu)
        if rolls(u):
            return S.ROLL_RESISTANCE
        sup = S.support_of(self.pl.sv, u)
        return pu.friction * (sup.friction if sup is not None else 0.6)

    def _thrust(self, ux: float, uy: float, d_m: float, aim: Obj | None) -> Vec3:
        """A throw or a launch: a force held over time (not one kick)."""
        o, k, m = self.o, self.pl.strength, self.p.mass_kg
        g = S.G if self.side else 0.0
        if self.mode == "lift":
            return self._launch(k, m, g)
        if self.side:  # a 45-degree lob lands d_m away: v = sqrt(g d)
            reach = abs(aim.cx - o.cx) / self.ppm if aim is not None else d_m
            v = math.sqrt(S.G * max(reach, 0.05)) * k
            sx = 1.0 if ux >= 0 else -1.0
            dv = (sx * v / math.sqrt(2), -v / math.sqrt(2)) if abs(uy) < 0.9 else (0.0, -v)
        else:
            v = S.slide_speed(self._top_mu(o, self.p), d_m) * k
            dv = (v * ux, v * uy)
        fx, fy = S.thrust(m, dv, THROW_S, g)
        self.actions.append(
            Action(
                object_id=o.id,
                kind=ActionKind.force,
                vector=V3(x=round(_clip(fx, 1e4), 4), y=round(_clip(fy, 1e4), 4), z=0.0),
                duration_s=THROW_S,
            )
        )
        self.leaves = self.sense.leaves_frame
        return (dv[0], dv[1], 0.0)

    def _twist(self, sign: float, turn: float) -> None:
        """Seen from above, a spin is a hand turning the object: its turn rate is held
        (rising over TWIST_RISE_S) until it has turned ``turn`` radians, and the table's
        friction stops it after. The rate is kept low enough that what lies on it is carried
        round by friction (a cup on a turning saucer); let go, it coasts w^2 / (2 a_f) with
        a_f = (4/3) mu g / R for a disc the object's size (physics/planar.py)."""
        o = self.o
        r_m = max(math.sqrt(max(o.w * o.h, 1.0)) / 2, 1.0) / self.ppm
        arm = 0.1 if materials.rolls(o.label) else 1.0
        a_f = 4 / 3 * self._top_mu(o, self.p) * S.G * arm / r_m
        w = min(TWIST_RATE * self.f * self.pl.strength, self._carry_spin(self._lying_on(o)))
        hold = max(0.0, turn - w * w / (2 * a_f)) / w + TWIST_RISE_S / 2  # the rise covers half its time at w
        hold = min(max(hold, TWIST_RISE_S), S.animation_s() - 0.5)
        rise = TWIST_RISE_S / TWIST_RISE_STEPS
        for k in range(TWIST_RISE_STEPS):
            rate = w * (k + 1) / (TWIST_RISE_STEPS + 1)
            self.actions.append(Action(object_id=o.id, kind=ActionKind.spin, amount=round(sign * rate, 4),
                                       start_s=round(k * rise, 4), duration_s=round(rise, 4)))
        self.actions.append(Action(object_id=o.id, kind=ActionKind.spin, amount=round(sign * w, 4),
                                   start_s=round(TWIST_RISE_S, 4), duration_s=round(hold - TWIST_RISE_S, 4)))

    def _carry_spin(self, on: list[Obj]) -> float:
        """The fastest turn (rad/s) at which friction still carries round what lies on the
        object: w^2 r <= mu g at each one's distance r from the centre (with a margin)."""
        out = math.inf
        for u in on:
            r = max(math.hypot(u.cx - self.o.cx, u.cy - self.o.cy), 0.1 * max(u.w, u.h)) / self.ppm
            out = min(out, math.sqrt(CARRY_MARGIN * self._top_mu(u, self.pl.physics(u)) * S.G / r))
        return out

    def _lying_on(self, o: Obj) -> list[Obj]:
        """What lies on ``o`` in the support graph, and on those, and so on."""
        scene = self.pl.sv.scene
        if scene is None:
            return []
        held = {x.id: set(x.held_by) for x in scene.objects}
        out: list[Obj] = []
        frontier = {o.id}
        while frontier:
            nxt = {u.id for u in self.pl.sv.objects if held.get(u.id, set()) & frontier and u not in out and u is not o}
            out.extend(u for u in self.pl.sv.objects if u.id in nxt)
            frontier = nxt
        return out

    def _depth_speed(self, d: Vec3, aim: Obj | None, planar_v: float) -> float:
        o = self.o
        if aim is not None and abs(aim.depth - o.depth) > 1e-6 and planar_v > 0:
            # aimed at something at another depth: travel in depth too, to meet it
            t_hit = math.hypot(aim.cx - o.cx, aim.cy - o.cy) / self.ppm / planar_v
            return (aim.depth - o.depth) / max(t_hit, 0.05)
        if not d[2]:
            return 0.0
        frac = min(0.6, 0.35 * self.f * self.pl.strength)
        return math.copysign(frac * o.depth / S.animation_s(), d[2])

    def _spin(self, v: Vec3) -> float:
        o, mode, f, k = self.o, self.mode, self.f, self.pl.strength
        if mode == "spin":
            sign = -1.0 if any(w in L.SPIN_CCW for w in self.pl.t) else 1.0
            if self.side:
                return sign * 2 * math.pi * f * k
            self._twist(sign, SPIN_TURN * f * k)
            return 0.0
        if (mode == "roll" or rolls(o)) and self.side and v[0]:
            return v[0] * self.ppm / max(2.0, min(o.w, o.h) / 2)  # rolling without slipping
        if mode == "flip":
            return 2 * math.pi * f * k
        if mode == "topple":
            return (1.0 if self.d[0] >= 0 else -1.0) * _tip_rate(o.w / self.ppm, o.h / self.ppm) * f * k
        return 0.0

    # -- what the checks should see --------------------------------------------------------
    def _expect(self, d: Vec3, travel: float, aim: Obj | None) -> None:
        o, mode = self.o, self.mode
        planar = math.hypot(d[0], d[1])
        if mode == "drop":
            self.expectations.append(
                Expectation(kind=ExpectKind.falls, object_id=o.id, min_distance_px=round(max(3.0, 0.15 * o.h), 1))
            )
        elif mode not in ("spin", "topple") and (planar > 0 or d[2]):
            dist = max(3.0, 0.3 * travel) if planar > 0 else 1.0
            if aim is not None:
                dist = max(3.0, 0.5 * self._gap(aim))
            self.expectations.append(
                Expectation(
                    kind=ExpectKind.moves,
                    object_id=o.id,
                    direction=V3(x=round(d[0], 4), y=round(d[1], 4), z=d[2]),
                    min_distance_px=round(dist, 1),
                )
            )
        if aim is not None:
            self.expectations.append(Expectation(kind=ExpectKind.collides, object_id=o.id, other_id=aim.id))


def _tip_rate(w_m: float, h_m: float) -> float:
    """The spin (rad/s, about the centre) that turns a w x h block over its bottom edge.

    Turning over the edge needs, about that edge, omega_e^2 >= 6 g (d/2 - h/2) / d^2 (d the
    diagonal: the kinetic energy must lift the centre from h/2 to d/2). A spin given about
    the centre meets the surface at once and keeps only its angular momentum about the edge:
    I_centre / I_edge = 1/4 of the rate. So the rate given is 4 x omega_e, with a margin for
    the slide's friction; a fixed rate rocks a big box and lets it fall back."""
    w_m, h_m = max(w_m, 1e-3), max(h_m, 1e-3)
    d = math.hypot(w_m, h_m)
    omega_e = math.sqrt(6.0 * 9.81 * (0.5 * d - 0.5 * h_m)) / d
    return max(3.0, 4.0 * 1.05 * omega_e)


def _in_path(o: Obj, u: Obj, ux: float, uy: float, reach: float) -> bool:
    """Whether ``u`` lies in the band ``o`` sweeps moving ``reach`` px along (ux, uy)."""
    x0, y0, x1, y1 = o.box
    sx0, sx1 = min(x0, x0 + ux * reach), max(x1, x1 + ux * reach)
    sy0, sy1 = min(y0, y0 + uy * reach), max(y1, y1 + uy * reach)
    return u.box[0] < sx1 and u.box[2] > sx0 and u.box[1] < sy1 - 0.1 * o.h and u.box[3] > sy0 + 0.1 * o.h


def _ahead_of(o: Obj, u: Obj, ux: float, uy: float, slack: float = 3.0) -> bool:
    """Whether ``u`` starts beyond ``o``'s leading edge (within ``slack`` px) along the motion:
    a box that overlaps it deeply lies beside or over it (an occlusion), not in its way."""
    if abs(ux) >= abs(uy):
        lead = u.box[0] - o.box[2] if ux > 0 else o.box[0] - u.box[2]
    else:
        lead = u.box[1] - o.box[3] if uy > 0 else o.box[1] - u.box[3]
    return lead >= -slack


def _time_to(v: float, mu: float, gap_m: float) -> float | None:
    """Seconds to cover ``gap_m`` from speed v under deceleration mu*g (None: it stops short)."""
    a = mu * S.G
    disc = v * v - 2 * a * gap_m
    if disc <= 0:
        return None
    return (v - math.sqrt(disc)) / a


def _clip(v: float, lim: float = 50.0) -> float:
    return max(-lim, min(lim, v))
