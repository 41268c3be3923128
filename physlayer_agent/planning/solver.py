"""Physics-aware parameters: speeds and forces from the intended outcome and the real scale.

* A push or slide travels a visible distance and stops in the picture: a sliding body
  decelerates at mu*g, so ``v = sqrt(2 mu g d)`` with mu the contact's friction -- pymunk
  multiplies the two shapes' coefficients, so that is the object's times its support's.
* Round things roll, and rolling barely slows them; a top view has no gravity in the picture
  plane. Both get the table's resistance as a braking force along the motion for the time
  they need to stop (``brake``), so "gently roll the ball" ends in the frame.
* "off the shelf" travels past the support's end; "hit X into Y" reaches Y with speed left.
* Throws and launches are thrust over time (a force held for ``duration_s``), not one kick.
* The repair step (``solve_speed``) bisects on a speed factor between "too weak" and
  "overshot", from a violation's numbers.

What holds an object up is read through ONE accessor, :func:`support_of`: the support graph
(``SceneObject.held_by``) first, then the objects and ``scene.surfaces`` under its base.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..schema.plan import SimSettings
from .resolver import Obj, SceneView

__all__ = [
    "G",
    "Support",
    "support_of",
    "slide_speed",
    "stop_distance",
    "room_ahead",
    "edge_clearance",
    "falls_off_first",
    "thrust",
    "brake",
    "ROLL_RESISTANCE",
    "TOP_VIEW_FRICTION",
    "solve_speed",
    "animation_s",
]

G = 9.81
ROLL_RESISTANCE = 0.05  # rolling on a table or felt, as a friction-like coefficient
TOP_VIEW_FRICTION = 0.5  # a table seen from above: sliding friction of object on table, combined


@dataclass(frozen=True)
class Support:
    id: str
    kind: str  # ground | table | shelf | object
    x0: float
    x1: float
    y: float  # image row of its top under the object
    friction: float


def support_of(sv: SceneView, o: Obj) -> Support | None:
    """What ``o`` rests on: the object right under its base, else the support segment under
    it (the nearest one at or below its base). None when nothing is under it."""
    base = o.box[3]
    tol = max(3.0, 0.08 * o.h)
    under = [
        u
        for u in sv.objects
        if u is not o
        and (
            u.id == o.rests_on
            or (
                u.box[0] < o.box[2] - 0.2 * o.w
                and u.box[2] > o.box[0] + 0.2 * o.w
                and abs(u.box[1] - base) <= tol
                and u.cy > o.cy
            )
        )
    ]
    if under:
        from .. import materials

        u = min(under, key=lambda x: abs(x.box[1] - base))
        mu = materials.material(u.material or materials.guess_material(u.label)).friction
        return Support(u.id, "object", u.box[0], u.box[2], u.box[1], mu)
    scene = sv.scene
    surfaces = list(scene.surfaces) if scene is not None else []
    held = set(scene.object(o.id).held_by) if scene is not None and o.id in scene.object_ids else set()
    best = None
    for s in sorted(surfaces, key=lambda s: s.id not in held):  # the support graph's own first
        a, b = s.segment.a, s.segment.b
        if s.kind in ("wall", "frame") or a.x == b.x or not min(a.x, b.x) <= o.cx <= max(a.x, b.x):
            continue
        y = a.y + (b.y - a.y) * (o.cx - a.x) / (b.x - a.x)
        found = Support(s.id, str(s.kind), min(a.x, b.x), max(a.x, b.x), y, float(s.friction))
        if s.id in held:
            return found
        if y >= base - tol and (best is None or y < best.y):
            best = found
    return best


def animation_s(sim: SimSettings | None = None) -> float:
    sim = sim or SimSettings()
    return sim.steps * sim.dt


def slide_speed(mu: float, d_m: float) -> float:
    """Initial speed (m/s) that stops after ``d_m`` metres under deceleration mu*g."""
    return math.sqrt(2 * max(mu, 1e-3) * G * max(d_m, 0.0))


def stop_distance(mu: float, v: float) -> float:
    return v * v / (2 * max(mu, 1e-3) * G)


def room_ahead(sv: SceneView, o: Obj, ux: float, uy: float, sup: Support | None, stay_on: bool) -> float:
    """Pixels the object's leading edge can travel along (ux, uy) before the frame edge, or
    the end of its support when it should stay on it."""
    lim = []
    if ux > 1e-9:
        lim.append((sv.W - o.box[2]) / ux)
        if stay_on and sup is not None:
            lim.append(max(0.0, sup.x1 - o.box[2]) / ux)
    if ux < -1e-9:
        lim.append(o.box[0] / -ux)
        if stay_on and sup is not None:
            lim.append(max(0.0, o.box[0] - sup.x0) / -ux)
    if uy > 1e-9:
        lim.append((sv.H - o.box[3]) / uy)
    if uy < -1e-9:
        lim.append(o.box[1] / -uy)
    return max(0.0, min(lim)) if lim else 0.0


def falls_off_first(sv: SceneView, o: Obj, ux: float, sup: Support) -> bool:
    """Whether ``o`` pushed along x (sign of ux) passes its support's end, and falls, before
    its leading edge reaches the picture's edge."""
    if ux > 1e-9:
        return sup.x1 + 0.5 * o.w < sv.W
    if ux < -1e-9:
        return sup.x0 - 0.5 * o.w > 0
    return False


def edge_clearance(o: Obj, sup: Support | None, sx: float) -> float | None:
    """Pixels the centre must travel along x (sign sx) for the object to tip off its support's
    end: past the edge by half its width, plus a margin."""
    if sup is None:
        return None
    edge = sup.x1 if sx > 0 else sup.x0
    return max(0.0, (edge - o.cx) * sx) + 0.6 * o.w + 4


def thrust(mass: float, dv: tuple[float, float], duration: float, gravity: float) -> tuple[float, float]:
    """Force (N, image axes) that changes the velocity by ``dv`` (m/s) over ``duration``
    seconds while holding the body against ``gravity`` (m/s^2, down the image)."""
    return mass * dv[0] / duration, mass * (dv[1] / duration - gravity)


def brake(
    mass: float, mu: float, v: tuple[float, float], until_s: float | None = None
) -> tuple[tuple[float, float], float]:
    """(force N, duration s): resistance mu*m*g against the motion until the body stops (or
    ``until_s``, when it should reach something first and keep its speed for the contact)."""
    speed = math.hypot(*v)
    if speed < 1e-9:
        return (0.0, 0.0), 0.0
    f = mu * mass * G
    t = speed / (mu * G)
    if until_s is not None:
        t = min(t, until_s)
    return (-f * v[0] / speed, -f * v[1] / speed), t


def solve_speed(lo: float | None, hi: float | None, current: float, grow: float = 1.8, shrink: float = 0.55) -> float:
    """The next speed factor of a repair: between the largest factor known too weak (``lo``)
    and the smallest known to overshoot (``hi``) -- the geometric mean when both are known,
    else a step up or down from ``current``."""
    if lo is not None and hi is not None:
        return math.sqrt(lo * hi)
    if hi is not None:
        return min(current, hi) * shrink
    if lo is not None:
        return max(current, lo) * grow
    return current
