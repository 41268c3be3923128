"""Outcome checks: does the video show what the user asked for, and nothing absurd?

They judge the trajectory against the :class:`~physlayer_agent.schema.intent.Intent` (from
the instruction, see :func:`intent_for`) and the scene's support graph -- never against the
plan's expectations, so no plan and no repair (``allow_leave_frame``) can relax them.
Distances are fractions of the image size ``S = max(W, H)``; times are seconds (frame times
differ between ``--frames 16`` and the smooth default).

* ``bystander`` -- a non-target that nothing moving touched (contact events, chained from the
  targets, the inserted object and what removed objects held) moves <= 0.5 % of S;
* ``pass_through`` -- no object's centre crosses a horizontal surface of its layer within the
  surface's extent, or passes through an object it was in contact with at t=0 (held by it,
  touching it, or a contact in the first step; occlusion overlaps are ghosted and excluded);
* ``asked_motion`` -- a pushed/rolled/slid/thrown target travels >= 5 % of S in the asked
  direction and ends on that side, and falls >= 5 % of S when pushed "off the shelf/table/X";
  a spun one turns >= 90 deg in the asked sense about itself (its centre within 10 % of S);
  a dropped airborne one falls >= 5 % of S;
* ``stays_visible`` -- a moved target stays in the picture >= 1 s unless the words allow it
  to leave (off, out, away, kick, throw...); nothing else is flung out within 1 s either;
* ``removed_support`` -- a removed object is absent from every frame, and what only it held
  falls at least min(5 % of S, half the removed holder's height);
* ``lands_on`` -- an inserted object's first contact is the named target (seen from above: it
  ends inside the target's outline), and it ends in the
  picture (its centre), at rest (<= 2 % of S per second), unless asked to leave; a target
  more than twice as heavy as what is dropped on it moves <= 1 % of S and turns <= 10 deg;
  a round one at rest on an object rests where it can (:mod:`.rest`, on the object's top
  profile as it lies at the end): not on a slope steeper than its rolling resistance holds,
  not balanced on a peak, not wedged in a notch of the outline;
* ``verb_speed`` -- a push does not leave the picture within 0.3 s; its launch speed stays at
  or under 3 S/s, "gently" at or under 0.6 S/s, and "hard" reaches at least 0.6 S/s (so a
  gentle push is always slower than a hard one).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

from ..schema.checks import CheckName, Violation
from ..schema.common import Vec3
from ..schema.intent import Intent
from ..schema.scene import Scene
from ..schema.trajectory import ObjectState, Trajectory

if TYPE_CHECKING:
    from .engine import Diagnostics

__all__ = ["outcome_checks", "compound_checks", "clauses", "intent_for", "CHECKS", "BYSTANDER_FRAC", "MOTION_FRAC",
           "VISIBLE_S", "PUSH_LEAVE_S"]

BYSTANDER_FRAC = 0.005  # of the image size
MOTION_FRAC = 0.05
VISIBLE_S = 1.0
PUSH_LEAVE_S = 0.3
LAUNCH_WINDOW_S = 0.5  # the launch speed is the peak in the first half second
SPEED_MAX = 3.0  # image sizes per second, any push
GENTLE_MAX = 0.6
HARD_MIN = 0.6
SPIN_MIN = math.pi / 2
TIP_MIN = math.pi / 4  # knocked over: turned at least this far, past where a box falls back
# "knock over the box", "tip the candle over (to the right)", "topple", "knock down"; not
# "push the cup over the edge" (over names where it goes)
TIP_RE = re.compile(r"\btopple|\b(?:fall|fell|falls)\s+over\b|\bknock\w*\b(?:\s+\w+){0,4}?\s+down\b|"
                    r"\b(?:knock|tip|push|bowl)\w*\s+over\b|"
                    r"\b(?:knock|tip|push)\w*(?:\s+\w+){1,5}?\s+over\s*(?:$|[,.;!]|\b(?:and|to|onto|into|on)\b)")
REST_FRAC = 0.02  # image sizes per second: at rest
SPIN_DRIFT_FRAC = 0.1  # a spun object's centre stays within 10 % of the image size
MOVE_VERBS = {"push", "pull", "roll", "throw", "lift", "flip", "bounce"}
THROW_VERBS = {"throw", "push", "roll", "bounce"}  # an insert that is thrown may knock its target
KNOCK_MASS_RATIO = 0.5  # an insert lighter than half its target does not move it visibly
KEPT_FRAC = 0.01  # of the image size: how far a dropped-on target may give
KEPT_TURN_DEG = 10.0
PUSH_VERBS = {"push", "roll"}
CHECKS = [CheckName.bystander, CheckName.pass_through, CheckName.asked_motion, CheckName.stays_visible,
          CheckName.removed_support, CheckName.lands_on, CheckName.verb_speed]

Path = list[tuple[int, float, ObjectState]]  # (frame index, time s, state)


@dataclass
class _Ctx:
    scene: Scene
    intent: Intent
    traj: Trajectory
    S: float
    paths: dict[str, Path]
    removed: set[str]
    inserted: set[str]
    static: set[str]
    units_per_m: float
    diag: Diagnostics | None = None
    masks: dict = field(default_factory=dict)  # scene id -> photo mask (bool), when the caller has them
    radius: dict[str, float] = field(default_factory=dict)  # equivalent radius, px
    out: list[Violation] = field(default_factory=list)

    def inside(self, s: ObjectState) -> bool:
        return s.visible and 0 <= s.x <= self.traj.width and 0 <= s.y <= self.traj.height

    def add(self, check: CheckName, oid: str | None, at: tuple[int, float] | None, observed, allowed: str, hint: str,
            limit: float | None = None, unit: str | None = None, needed: Vec3 | None = None) -> None:
        self.out.append(Violation(check=check, object_id=oid, frame=at[0] if at else None,
                                  time_s=round(at[1], 4) if at else None, observed=observed, allowed=allowed,
                                  hint=hint, limit=None if limit is None else round(limit, 3), unit=unit,
                                  needed=needed))


def outcome_checks(scene: Scene, intent: Intent, traj: Trajectory, diagnostics=None) -> list[Violation]:
    """Every outcome check on one trajectory; an empty list means the outcome is right."""
    paths: dict[str, Path] = {t.id: [] for t in traj.tracks if not t.removed}
    for f in traj.frames:
        for s in f.objects:
            if s.id in paths:
                paths[s.id].append((f.index, f.time_s, s))
    c = _Ctx(scene=scene, intent=intent, traj=traj, S=float(max(traj.width, traj.height)), paths=paths,
             removed={t.id for t in traj.tracks if t.removed},
             inserted={t.id for t in traj.tracks if t.source == "inserted"},
             static=set(diagnostics.static) if diagnostics is not None else set(),
             units_per_m=diagnostics.units_per_m if diagnostics is not None else 1.0, diag=diagnostics,
             masks=dict(getattr(diagnostics, "masks", {}) or {}), radius=dict(getattr(diagnostics, "radius", {}) or {}))
    _bystanders(c)
    _flung_out(c)
    _through_surfaces(c)
    _through_objects(c)
    if intent.task == "control":
        _control(c)
    elif intent.task == "remove":
        _remove(c)
    elif intent.task == "insert":
        _insert(c)
    return c.out


_CLAUSE = re.compile(r"\s*;\s*(?:and\s+)?(?:also\s+)?|\s*,?\s+and\s+also\s+", re.I)
# what an object may do only when no clause's action explains it
_UNEXPLAINED = (CheckName.bystander, CheckName.stays_visible)


def clauses(instruction: str) -> list[str]:
    """The parts of a compound instruction ("push the spoon to the right; also push the cup
    to the left", as a follow-up's "also" joins them), each with its own targets and direction."""
    return [part for part in _CLAUSE.split(instruction) if part.strip()] or [instruction]


def compound_checks(scene: Scene, instruction: str, plan, traj: Trajectory, diagnostics=None) -> list[Violation]:
    """The outcome checks of every clause, each judged on its own words (one direction per
    clause, not the first clause's for all). What a clause asks is checked in its own run;
    a bystander that one clause's motion explains is no bystander, so those violations count
    only when every clause reports them."""
    parts = clauses(instruction)
    if len(parts) == 1:
        return outcome_checks(scene, intent_for(scene, instruction, plan), traj, diagnostics)
    runs = [outcome_checks(scene, intent_for(scene, part, plan), traj, diagnostics) for part in parts]
    out: list[Violation] = []
    for run in runs:
        for v in run:
            if v.check in _UNEXPLAINED and not all(any(_same(v, w) for w in r) for r in runs):
                continue
            if v in out or (v.check in _UNEXPLAINED and any(_same(v, w) for w in out)):
                continue  # reported by an earlier clause already
            out.append(v)
    return out


def _same(a: Violation, b: Violation) -> bool:
    return a.check == b.check and a.object_id == b.object_id


# -- the support graph -------------------------------------------------------------------
def _held_by(scene: Scene) -> dict[str, list[str]]:
    """Object id -> the ids holding it. A scene without any support graph (written before
    there was one) gets the objects whose top its base rests on."""
    graph = {o.id: list(o.held_by) for o in scene.objects}
    if any(graph.values()) or scene.view == "top":
        return graph
    for o in scene.objects:
        h = max(o.box.height, 1.0)
        graph[o.id] = [b.id for b in scene.objects if b.id != o.id and b.box.y0 - 4 <= o.box.y1 <= b.box.y0 + 0.3 * h
                       and min(o.box.x1, b.box.x1) - max(o.box.x0, b.box.x0) > 0 and b.box.y1 > o.box.y1]
    return graph


def _falls_with(scene: Scene, gone: set[str]) -> set[str]:
    """Objects held only by removed objects (or by objects that fall with them). A detected
    or guessed surface lying on such an object's top edge is that object's outline, not a
    shelf: it goes with the object (a candle on a book falls when the book goes, whatever
    line the book's top edge made)."""
    held = _held_by(scene)
    boxes = {o.id: o.box for o in scene.objects}
    surfaces = {s.id: s for s in getattr(scene, "surfaces", [])}
    falling: set[str] = set()
    changed = True
    while changed:
        changed = False
        down = gone | falling
        for oid, by in held.items():
            if oid in down or not by:
                continue  # airborne already, or going itself
            objs = [b for b in by if b in down]
            under = [boxes[d] for d in down if d in boxes]
            rest = [b for b in by if b not in down and not _outline_of(surfaces.get(b), under)]
            if objs and not rest:
                falling.add(oid)
                changed = True
    return falling


def _outline_of(surface, boxes) -> bool:
    """Whether a detected/guessed horizontal surface runs along the top of one of ``boxes``."""
    if surface is None or str(surface.source) not in ("detected", "guessed") or not surface.horizontal:
        return False
    a, b = surface.segment.a, surface.segment.b
    x0, x1, y = min(a.x, b.x), max(a.x, b.x), (a.y + b.y) / 2
    for box in boxes:
        overlap = min(x1, box.x1) - max(x0, box.x0)
        if overlap >= 0.5 * (x1 - x0) and box.y0 - 4 <= y <= box.y0 + 0.5 * box.height:
            return True
    return False


def _moved_by_something(c: _Ctx) -> set[str]:
    """Targets, the inserted object, what removed objects held, and everything a contact
    event chains to them (a fixed point: who touched something that may move)."""
    # what a removed object held (even in part) has lost support: it may tilt or fall
    lost = {o for o, by in _held_by(c.scene).items() if set(by) & c.removed}
    moving = set(c.intent.targets) | c.inserted | _falls_with(c.scene, c.removed) | lost
    # objects only: a floor everything touches must not excuse everything
    pairs = [(e.a, e.b) for e in c.traj.events if e.a in c.paths and e.b in c.paths]
    held = _held_pairs(c) if c.scene.view == "top" else set()
    holders = _held_by(c.scene)
    changed = True
    while changed:
        changed = False
        for oid, by in holders.items():  # what a moving object holds has lost its rest
            if oid not in moving and set(by) & moving:
                moving.add(oid)
                changed = True
        for a, b in pairs:
            if (a in moving) == (b in moving):
                continue
            src, dst = (a, b) if a in moving else (b, a)
            # Seen from above, a spoon on its saucer slides over it: what rests on a thing
            # rides along with it, but does not push it.
            if (src, dst) in held:
                continue
            moving.add(dst)
            changed = True
    return moving


def _displacement(path: Path, z_px: float = 0.0) -> tuple[float, tuple[int, float]]:
    """Largest distance from the start (px; depth counts ``z_px`` px per depth unit)."""
    s0 = path[0][2]
    best, at = 0.0, (path[0][0], path[0][1])
    for i, t, s in path:
        d = math.sqrt((s.x - s0.x) ** 2 + (s.y - s0.y) ** 2 + ((s.z - s0.z) * z_px) ** 2)
        if d > best:
            best, at = d, (i, t)
    return best, at


def _bystanders(c: _Ctx) -> None:
    excused = _moved_by_something(c)
    limit = BYSTANDER_FRAC * c.S
    for oid, path in c.paths.items():
        if oid in excused or oid in c.static or not path:
            continue
        d, at = _displacement(path)
        if d > limit:
            c.add(CheckName.bystander, oid, at, round(d, 2), f"<= {limit:.3g} px (0.5% of the image) for an object "
                  "nothing moving touched", f"{oid!r} moved {d:.1f} px though no target, inserted object or falling "
                  "object touched it: its support is missing or its outline overlaps a neighbour; fix the scene "
                  f"(supports, masks) or set objects[{oid}].static=true", limit, "px")


def _flung_out(c: _Ctx) -> None:
    """A non-target (hit by something, or falling with what held it) that leaves the picture
    within 1 s although the words do not say off/out/away: flung out, not pushed aside."""
    if c.intent.leave_ok:
        return
    targets = set(c.intent.targets) | c.inserted
    for oid, path in c.paths.items():
        if oid in targets or oid in c.static or not path:
            continue
        left = _leave_time(c, path)
        if left is not None and left[1] < VISIBLE_S:
            c.add(CheckName.stays_visible, oid, left, round(left[1], 3), f"a bystander stays in the picture for >= "
                  f"{VISIBLE_S:g} s", f"{oid!r} is flung out of the picture after {left[1]:.2f} s by what hit it: "
                  "lower the speeds of what moves, or raise its mass_kg", VISIBLE_S, "s")


# -- pass-through --------------------------------------------------------------------------
def _through_surfaces(c: _Ctx) -> None:
    if c.scene.view == "top":
        return
    surfaces = [s for s in getattr(c.scene, "surfaces", []) if s.kind not in ("wall", "frame") and s.horizontal]
    held = _held_by(c.scene)
    for oid, path in c.paths.items():
        for s in surfaces:
            hit = _crossing(path, s, s.id in held.get(oid, []))
            if hit is not None:
                (i, t, st), ys = hit
                c.add(CheckName.pass_through, oid, (i, t), f"centre at y={st.y:.1f} px below {s.id!r} (y={ys:.1f})",
                      f"stays on its side of surface {s.id!r} within x {min(s.segment.a.x, s.segment.b.x):.0f}.."
                      f"{max(s.segment.a.x, s.segment.b.x):.0f}", f"{oid!r} passes through {s.id!r}: lower its speed "
                      "or raise simulation.substeps; check that the surface supports the object's layer",
                      round(ys, 2), "px")
                break


def _crossing(path: Path, s, held: bool) -> tuple[tuple[int, float, ObjectState], float] | None:
    """The first state whose centre is on the other side of the surface than in the state
    before, both within its extent. Objects in layers the surface does not support (in front
    of a shelf) are free to pass, unless the surface holds them."""
    prev = None
    for item in path:
        st = item[2]
        ys = s.y_at(st.x) if st.visible else None
        in_layer = held or not s.layers or st.layer in s.layers
        if ys is None or not in_layer:
            prev = None
            continue
        side = st.y - ys
        if prev is not None and (prev > 0) != (side > 0) and abs(side) > 1.0 and abs(prev) > 1.0:
            return item, ys
        prev = side
    return None


def _contact_pairs(c: _Ctx) -> set[tuple[str, str]]:
    """(a, b): a touched b at t=0 -- held by it, touching it side to side, or a contact that
    began in the first step (ghosted occlusion overlaps make no events)."""
    pairs: set[tuple[str, str]] = set()
    for oid, by in _held_by(c.scene).items():
        for b in by:
            pairs.add((oid, b))
    for pair in getattr(c.scene, "touching", []) or []:
        if len(pair) == 2:
            pairs.add((pair[0], pair[1]))
    for e in c.traj.events:
        if e.step <= 1:  # resting contacts begin in the first step
            pairs.add((e.a, e.b))
    return {(a, b) for a, b in pairs if a in c.paths and b in c.paths and a != b}


def _through_objects(c: _Ctx) -> None:
    boxes = {o.id: o.box for o in c.scene.objects}
    origins = {t.id: (t.origin.x, t.origin.y) for t in c.traj.tracks}
    for a, b in sorted({tuple(sorted(p)) for p in _contact_pairs(c)}):
        if a not in boxes or b not in boxes:
            continue
        if c.scene.view == "top" and ((a, b) in _held_pairs(c) or (b, a) in _held_pairs(c)):
            continue  # seen from above, a cup on its saucer overlaps it by design
        hit = _passes(c.paths[a], c.paths[b], (boxes[a], origins[a]), (boxes[b], origins[b]))
        if hit is not None:
            if _displacement(c.paths[b])[0] > _displacement(c.paths[a])[0]:
                a, b = b, a  # name the one that moved through the other
            i, t, frac = hit
            c.add(CheckName.pass_through, a, (i, t), round(frac, 3), f"overlap with {b!r} (which it touched at t=0) "
                  f"<= {PASS_FRAC:g} of the smaller outline", f"{a!r} and {b!r} pass through each other: they must "
                  "collide (one layer, one contact group); lower the speed or raise simulation.substeps",
                  PASS_FRAC, "area fraction")


PASS_FRAC = 0.4  # overlap gained since t=0, as a fraction of the smaller outline


def _held_pairs(c: _Ctx) -> set[tuple[str, str]]:
    return {(o, b) for o, by in _held_by(c.scene).items() for b in by}


def _rect(s: ObjectState, box, origin) -> tuple:
    """The object's t=0 box carried by its frame transform (rotation, scale)."""
    bx, by = box.center.x - origin[0], box.center.y - origin[1]
    co, si = math.cos(s.angle), math.sin(s.angle)
    k = s.scale or 1.0
    return ((s.x + k * (co * bx - si * by), s.y + k * (si * bx + co * by)),
            (box.width * k, box.height * k), math.degrees(s.angle))


def _overlap(r1, r2) -> float:
    import cv2
    import numpy as np

    kind, pts = cv2.rotatedRectangleIntersection(r1, r2)
    if kind == cv2.INTERSECT_NONE or pts is None or len(pts) < 3:
        return 0.0
    return float(cv2.contourArea(cv2.convexHull(np.asarray(pts, np.float32))))


def _passes(pa: Path, pb: Path, ba, bb) -> tuple[int, float, float] | None:
    """The first frame where a and b overlap by more than PASS_FRAC of the smaller box beyond
    their overlap at t=0 (outlines cut from one photo may overlap a little)."""
    if not pa or not pb:
        return None
    smaller = max(1.0, min(ba[0].width * ba[0].height, bb[0].width * bb[0].height))
    states_b = {i: s for i, _, s in pb}
    base = None
    for i, t, sa in pa:
        sb = states_b.get(i)
        if sb is None or not (sa.visible and sb.visible):
            continue
        ov = _overlap(_rect(sa, *ba), _rect(sb, *bb)) / smaller
        if base is None:
            base = ov
        elif ov - base > PASS_FRAC:
            return i, t, ov - base
    return None


# -- the instruction happened ---------------------------------------------------------------
def _direction(c: _Ctx, oid: str) -> tuple[float, float, float] | None:
    i = c.intent
    objs = {o.id: o for o in c.scene.objects}
    ref = i.toward or i.away_from
    if ref and ref in objs and oid in objs:
        a, b = objs[oid].centroid, objs[ref].centroid
        d = (b.x - a.x, b.y - a.y, 0.0)
        if i.away_from:
            d = (-d[0], -d[1], 0.0)
    elif i.direction is not None:
        d = (i.direction.x, i.direction.y, i.direction.z)
    else:
        return None
    n = math.sqrt(sum(x * x for x in d))
    return None if n == 0 else (d[0] / n, d[1] / n, d[2] / n)


def _along(c: _Ctx, path: Path, u) -> list[float]:
    s0 = path[0][2]
    k = c.traj.px_per_m / max(c.units_per_m, 1e-9)
    return [(s.x - s0.x) * u[0] + (s.y - s0.y) * u[1] + (s.z - s0.z) * k * u[2] for _, _, s in path]


def _leave_time(c: _Ctx, path: Path) -> tuple[int, float] | None:
    """(frame, time) the centre leaves the picture; the time is interpolated between the two
    samples around the exit, so 16 sampled frames give the same answer as every step."""
    prev = None
    for i, t, s in path:
        if not c.inside(s):
            if prev is None:
                continue  # not in the picture yet (an insert dropped from above it)
            if not s.visible:
                return i, t
            return i, prev[0] + (t - prev[0]) * _exit_fraction(prev[1], s, c.traj.width, c.traj.height)
        prev = (t, s)
    return None


def _exit_fraction(a: ObjectState, b: ObjectState, w: float, h: float) -> float:
    """Fraction of the segment a -> b (a inside, b outside) at which it crosses the border."""
    f = 1.0
    for p0, p1, lo, hi in ((a.x, b.x, 0.0, w), (a.y, b.y, 0.0, h)):
        if p1 < lo:
            f = min(f, (p0 - lo) / (p0 - p1))
        elif p1 > hi:
            f = min(f, (hi - p0) / (p1 - p0))
    return max(0.0, f)


def _control(c: _Ctx) -> None:
    verb = c.intent.verb or "push"
    for oid in c.intent.targets:
        path = c.paths.get(oid)
        if not path or oid in c.static:
            continue
        if verb == "spin":
            _spun(c, oid, path)
        elif verb == "drop":
            if not _held_by(c.scene).get(oid):
                _fell(c, oid, path, MOTION_FRAC * c.S)
            continue
        elif verb in MOVE_VERBS:
            if not (c.intent.tips and c.scene.view == "side"):  # knocked over: it turns, it need not travel
                _moved(c, oid, path)
            if verb == "lift" and _launched(c.intent.instruction) and c.traj.gravity_px_s2 > 0:
                _kept_rising(c, oid, path)
            if c.intent.off_support and c.scene.view == "side" and c.traj.gravity_px_s2 > 0:
                _fell(c, oid, path, MOTION_FRAC * c.S)  # "off the shelf": it leaves its support
        if c.intent.tips and c.scene.view == "side":
            _tipped(c, oid, path)
        _visible(c, oid, path)
        if verb in MOVE_VERBS and not c.intent.leave_ok:
            _seen(c, oid, path, after_px=2 * BYSTANDER_FRAC * c.S)
        if verb in PUSH_VERBS:
            _speed(c, oid, path)


def _moved(c: _Ctx, oid: str, path: Path) -> None:
    need = MOTION_FRAC * c.S
    u = _direction(c, oid)
    if u is None:
        best, at = _displacement(path, c.traj.px_per_m / max(c.units_per_m, 1e-9))
        if best < need:
            c.add(CheckName.asked_motion, oid, at, round(best, 2),
                  f">= {need:.3g} px (5% of the image) in any direction",
                  f"{oid!r} hardly moved: push it harder or longer, or lower its friction", need, "px")
        return
    along = _along(c, path, u)
    k = max(range(len(along)), key=lambda j: along[j])
    best = along[k] if along[-1] > 0 else min(along[-1], 0.0)
    if best < need:
        c.add(CheckName.asked_motion, oid, path[k][:2], round(best, 2),
              f">= {need:.3g} px (5% of the image) along ({u[0]:.2f}, {u[1]:.2f}, {u[2]:.2f}), ending on that side",
              f"{oid!r} did not move the asked way far enough: push it along the needed direction, harder or longer",
              need, "px", Vec3(x=u[0], y=u[1], z=u[2]))


def _launched(instruction: str) -> bool:
    """A launch (launch, fly, blast off): a lift that is meant to go on out of the picture."""
    from ..planning import lexicon as L

    for w in _WORD.findall(instruction.lower()):
        stem = _stem(w, L.VERBS)
        if stem:
            return L.VERBS[stem].mode == "lift" and L.VERBS[stem].leaves_frame
    return False


def _kept_rising(c: _Ctx, oid: str, path: Path) -> None:
    """A launched object rises and keeps rising: it never sinks back more than 1 % of the
    image below its highest point (one that leaves through the top and falls back in is
    caught as it comes back), so it ends out of the top or at its highest."""
    top, sank, at = path[0][2].y, 0.0, None
    for i, t, s in path:
        top = min(top, s.y)
        if s.y - top > sank:
            sank, at = s.y - top, (i, t)
    allowed = 2 * BYSTANDER_FRAC * c.S
    if sank > allowed:
        c.add(CheckName.asked_motion, oid, at, round(sank, 2), f"a launch keeps rising: it sinks <= {allowed:.3g} px "
              "(1% of the image) below its highest point", f"{oid!r} falls back after its launch: keep the thrust on "
              "along its axis for the whole animation (a control force with duration_s = steps * dt)", allowed, "px",
              Vec3(x=0.0, y=-1.0, z=0.0))


def _spun(c: _Ctx, oid: str, path: Path) -> None:
    """Turned >= 90 deg the asked way, and about itself: a spun saucer does not wander off."""
    d, at = _displacement(path)
    if d > SPIN_DRIFT_FRAC * c.S:
        c.add(CheckName.asked_motion, oid, at, round(d, 2), f"its centre stays within {SPIN_DRIFT_FRAC * c.S:.3g} px "
              "(10% of the image) while it spins", f"{oid!r} travels {d:.0f} px when asked to spin: spin it about its "
              "centre of mass (control spin/torque), with no push", SPIN_DRIFT_FRAC * c.S, "px")
    sign = -1.0 if c.intent.spin == "ccw" else 1.0
    turns = [s.angle * sign if c.intent.spin else abs(s.angle) for _, _, s in path]
    best = max(turns, default=0.0)
    if best < SPIN_MIN:
        c.add(CheckName.asked_motion, oid, path[-1][:2], round(math.degrees(best), 1),
              f">= {math.degrees(SPIN_MIN):.0f} deg {c.intent.spin or 'either way'}",
              f"spin {oid!r} faster or longer (control spin/torque amount; positive = clockwise)",
              math.degrees(SPIN_MIN), "deg")


def _tipped(c: _Ctx, oid: str, path: Path) -> None:
    """Knocked over: it turned at least 45 deg from how it stood (a box that only slid, or
    rocked and fell back, was not knocked over)."""
    a0 = path[0][2].angle
    turned = max((abs(s.angle - a0) for _, _, s in path), default=0.0)
    if turned < TIP_MIN:
        c.add(CheckName.asked_motion, oid, path[-1][:2], round(math.degrees(turned), 1),
              f">= {math.degrees(TIP_MIN):.0f} deg turned over", f"{oid!r} did not tip over: push it higher up or "
              "harder so it turns over its bottom edge (control spin with the push; positive = clockwise)",
              math.degrees(TIP_MIN), "deg")


def _fell(c: _Ctx, oid: str, path: Path, need: float) -> bool:
    y0 = path[0][2].y
    k = max(range(len(path)), key=lambda j: path[j][2].y)
    drop = path[k][2].y - y0
    if drop < need:
        c.add(CheckName.asked_motion if c.intent.task == "control" else CheckName.removed_support, oid, path[k][:2],
              round(drop, 2), f">= {need:.3g} px downwards", f"{oid!r} should fall: nothing may hold it (its support "
              "is gone or it is airborne); check the support graph and that it is not static", need, "px",
              Vec3(x=0.0, y=1.0, z=0.0))
        return False
    return True


def _visible(c: _Ctx, oid: str, path: Path) -> None:
    if c.intent.leave_ok:
        return
    left = _leave_time(c, path)
    end = path[-1][1]
    if left is not None and left[1] < min(VISIBLE_S, end):
        c.add(CheckName.stays_visible, oid, left, round(left[1], 3), f"in the picture for >= {VISIBLE_S:g} s (the "
              "instruction does not say off/out/away)", f"{oid!r} leaves the picture after {left[1]:.2f} s: lower its "
              "speed or force", VISIBLE_S, "s")


FLOAT_PX = 5.0  # a thing at rest this far above the top seen under it floats (a t=0 lift is a few px)
SEEN_FRAC = 0.3  # of a thing's disc that must show for it to count as seen


def _footprint(c: _Ctx, oid: str):
    """Points of ``oid``'s outline at t=0 relative to its position then: up to ~80 of its
    photo mask, or a disc of its equivalent radius for an inserted thing (None: unknown)."""
    import numpy as np

    if oid in c.masks:
        ys, xs = np.nonzero(c.masks[oid])
        if len(xs) == 0:
            return None
        pick = np.linspace(0, len(xs) - 1, min(80, len(xs))).astype(int)
        return xs[pick].astype(float), ys[pick].astype(float)
    r = c.radius.get(oid, 0.0)
    if r <= 0:
        return None
    g = np.linspace(-0.8, 0.8, 7)
    dx, dy = np.meshgrid(g, g)
    keep = dx * dx + dy * dy <= 0.64
    return dx[keep] * r, dy[keep] * r


def _seen(c: _Ctx, oid: str, path: Path, after_px: float = 0.0) -> None:
    """What the instruction moves or adds must be seen for >= 1 s (once it has moved
    ``after_px``), not only be in the picture: behind a nearer photographed object that stays
    put (or a mask that took in the wall behind it), a ball that lands where it was asked, or
    a basin pushed along its shelf, is a video where nothing is seen to happen."""
    import numpy as np

    foot = _footprint(c, oid)
    if not c.masks or foot is None or not path:
        return
    s0 = path[0][2]
    moved = {k for k, p in c.paths.items() if p and math.hypot(p[-1][2].x - p[0][2].x, p[-1][2].y - p[0][2].y) > 2}
    front = [o.id for o in c.scene.objects if o.id in c.masks and o.id not in moved and o.id != oid
             and o.depth < 0.95 * s0.z]
    if not front:
        return
    h, w = c.masks[front[0]].shape
    cover = np.zeros((h, w), np.int16)
    for k, oid2 in enumerate(front):
        cover[c.masks[oid2]] = k + 1
    fx, fy = foot
    if oid in c.masks:  # photo points: relative to where it stood
        fx, fy = fx - s0.x, fy - s0.y
    seen_s, hidden_by, started = 0.0, dict[str, int](), after_px <= 0
    for (_, t, s), nxt in zip(path, path[1:] + [None], strict=True):
        started = started or math.hypot(s.x - s0.x, s.y - s0.y) >= after_px
        if not started or not c.inside(s):
            continue
        ca, sa = math.cos(s.angle - s0.angle), math.sin(s.angle - s0.angle)
        xs = np.clip(np.round(s.x + ca * fx - sa * fy).astype(int), 0, w - 1)
        ys = np.clip(np.round(s.y + sa * fx + ca * fy).astype(int), 0, h - 1)
        hit = cover[ys, xs]
        if 1.0 - float((hit > 0).mean()) >= SEEN_FRAC:
            seen_s += (nxt[1] - t) if nxt is not None else 0.0
        for k in hit[hit > 0]:
            hidden_by[front[k - 1]] = hidden_by.get(front[k - 1], 0) + 1
    need = min(VISIBLE_S, path[-1][1] - path[0][1])
    if seen_s < need and hidden_by:
        by = max(hidden_by, key=lambda k: hidden_by[k])
        c.add(CheckName.stays_visible, oid, path[-1][:2], round(seen_s, 3), f"seen (>= {SEEN_FRAC:.0%} of it showing) "
              f"for >= {need:.2g} s", f"{oid!r} is hidden behind {by!r}, which is nearer the camera: move it where "
              f"{by!r} does not cover it (another landing spot or direction)", need, "s")


def _speed(c: _Ctx, oid: str, path: Path) -> None:
    left = _leave_time(c, path)
    if left is not None and left[1] < PUSH_LEAVE_S:
        c.add(CheckName.verb_speed, oid, left, round(left[1], 3), f"a push stays in the picture >= {PUSH_LEAVE_S:g} s",
              f"{oid!r} is pushed out of the picture in {left[1]:.2f} s: a push is far slower; lower its speed",
              PUSH_LEAVE_S, "s")
        return
    u = _direction(c, oid)
    early = [(i, t, s) for i, t, s in path if t <= LAUNCH_WINDOW_S] or path[:1]
    speeds = [abs(s.vx * u[0] + s.vy * u[1]) if u is not None and (u[0] or u[1]) else math.hypot(s.vx, s.vy)
              for _, _, s in early]
    k = max(range(len(speeds)), key=lambda j: speeds[j])
    v = speeds[k] / c.S
    lo, hi, word = _speed_band(c.intent.strength)
    if v > hi:
        c.add(CheckName.verb_speed, oid, early[k][:2], round(v * c.S, 1), f"<= {hi * c.S:.0f} px/s ({hi:g} image "
              f"sizes/s) for a {word} push", f"{oid!r} is launched too fast for a {word} push: lower its speed",
              hi * c.S, "px/s")
    elif v < lo:
        c.add(CheckName.verb_speed, oid, early[k][:2], round(v * c.S, 1), f">= {lo * c.S:.0f} px/s ({lo:g} image "
              f"sizes/s) for a {word} push", f"{oid!r} is too slow for a {word} push: raise its speed",
              lo * c.S, "px/s")


def _speed_band(strength: float) -> tuple[float, float, str]:
    if strength < 0.99:
        return 0.0, GENTLE_MAX, "gentle"
    if strength > 1.01:
        return HARD_MIN, SPEED_MAX, "hard"
    return 0.0, SPEED_MAX, "plain"


def _remove(c: _Ctx) -> None:
    for oid in c.intent.targets:
        seen = [i for i, _, s in c.paths.get(oid, []) if s.visible]
        if oid not in c.removed or seen:
            c.add(CheckName.removed_support, oid, (seen[0], 0.0) if seen else None, f"visible in {len(seen)} frames",
                  "absent from every frame", f"add {oid!r} to remove.object_ids", 0.0, "frames")
    boxes = {o.id: o.box for o in c.scene.objects}
    held = _held_by(c.scene)
    for oid in sorted(_falls_with(c.scene, c.removed)):
        path = c.paths.get(oid)
        if not path:
            continue
        holders = [boxes[b].height for b in held.get(oid, []) if b in boxes]
        _fell(c, oid, path, min(MOTION_FRAC * c.S, 0.5 * min(holders, default=c.S)))


def _insert(c: _Ctx) -> None:
    for oid in sorted(c.inserted):
        path = c.paths.get(oid)
        if not path:
            continue
        target = c.intent.lands_on
        if target and c.scene.view == "top":
            _lies_on(c, oid, path, target)
        elif target:
            firsts = sorted((e.step, e.b if e.a == oid else e.a) for e in c.traj.events if oid in (e.a, e.b))
            first = firsts[0][1] if firsts else None
            if first != target:
                x0 = path[0][2].x
                tb = next((o.box for o in c.scene.objects if o.id == target), None)
                dx = (tb.center.x - x0) if tb is not None else 0.0
                c.add(CheckName.lands_on, oid, None, f"first touched {first!r}" if first else "touched nothing",
                      f"lands on {target!r} first",
                      f"drop {oid!r} over {target!r}: move insert.position.x by {dx:+.0f} px",
                      round(dx, 1), "px", Vec3(x=1.0 if dx >= 0 else -1.0, y=0.0, z=0.0))
        if target:
            _target_kept(c, oid, target)
        if not c.intent.leave_ok:
            _seen(c, oid, path)
            left = _leave_time(c, path)
            if left is None:
                if _at_rest_in_view(c, oid, path):
                    _rests_stably(c, oid, path)
                    _on_box_edge(c, oid, path)
                    _floats(c, oid, path)
            else:
                c.add(CheckName.lands_on, oid, left, f"left the picture at {left[1]:.2f} s",
                      "comes to rest in the picture (the instruction does not say off/out/away)",
                      f"{oid!r} bounces or rolls out of the picture: lower its speed, its elasticity, or drop it "
                      "lower", round(left[1], 3), "s")


def _lies_on(c: _Ctx, oid: str, path: Path, target: str) -> None:
    """Seen from above, what is put on a thing lies inside its outline (its box, carried
    along) at the end: nothing collides with what it rests on."""
    tb = next((o.box for o in c.scene.objects if o.id == target), None)
    tpath = c.paths.get(target)
    if tb is None:
        return
    dx, dy = (tpath[-1][2].x - tpath[0][2].x, tpath[-1][2].y - tpath[0][2].y) if tpath else (0.0, 0.0)
    i, t, last = path[-1]
    if not (tb.x0 + dx <= last.x <= tb.x1 + dx and tb.y0 + dy <= last.y <= tb.y1 + dy):
        cx, cy = tb.center.x + dx, tb.center.y + dy
        c.add(CheckName.lands_on, oid, (i, t), f"ends at ({last.x:.0f}, {last.y:.0f}) px, off {target!r}",
              f"lies on {target!r}: inside {tb.x0 + dx:.0f}..{tb.x1 + dx:.0f} x {tb.y0 + dy:.0f}..{tb.y1 + dy:.0f} px",
              f"put {oid!r} on {target!r}: move insert.position by ({cx - last.x:+.0f}, {cy - last.y:+.0f}) px",
              round(math.hypot(cx - last.x, cy - last.y), 1), "px")


def _target_kept(c: _Ctx, oid: str, target: str) -> None:
    """What a much lighter thing is dropped on stays put: a small ball does not shove a flower
    aside or topple a rocket on its pad (it bounces off what holds the target unseen)."""
    tpath, mass = c.paths.get(target), {t.id: t.mass_kg for t in c.traj.tracks}
    if not tpath or target in c.static or c.intent.verb in THROW_VERBS:
        return
    if mass.get(oid, 0.0) >= KNOCK_MASS_RATIO * mass.get(target, 0.0):
        return  # a brick on a box may well push it over
    if _rolls_free(c, target):
        return  # a ball on a shelf rolls off a little when something lands on its shoulder
    d, at = _displacement(tpath)
    k = max(range(len(tpath)), key=lambda j: abs(tpath[j][2].angle - tpath[0][2].angle))
    turn = math.degrees(abs(tpath[k][2].angle - tpath[0][2].angle))
    limit = KEPT_FRAC * c.S
    if d > limit or turn > KEPT_TURN_DEG:
        c.add(CheckName.lands_on, target, at if d > limit else tpath[k][:2],
              f"moved {d:.1f} px, turned {turn:.0f} deg", f"<= {limit:.3g} px (1% of the image) and <= "
              f"{KEPT_TURN_DEG:g} deg for a target {mass.get(oid, 0.0):g} kg against its {mass.get(target, 0.0):g} kg",
              f"{target!r} is shoved or knocked over by the much lighter {oid!r}: it stands on something (its pad, "
              f"its stem): make {target!r} static or heavier, or drop {oid!r} onto its flat top", limit, "px")


def _rolls_free(c: _Ctx, oid: str) -> bool:
    """A round body held by surfaces alone (a ball on a shelf): nothing but rolling
    resistance keeps it in place, so any hit sets it rolling."""
    held = _held_by(c.scene).get(oid, [])
    surfaces = {s.id for s in getattr(c.scene, "surfaces", [])}
    return c.diag is not None and oid in c.diag.round and bool(held) and set(held) <= surfaces


def _at_rest_in_view(c: _Ctx, oid: str, path: Path) -> bool:
    """An inserted object ends where the user sees it (its centre in the picture: a ball that
    lands on a cat whose head fills the frame top stays unseen above it), at rest. True when
    it ends at rest in the picture."""
    i, t, last = path[-1]
    if not c.inside(last):
        c.add(CheckName.lands_on, oid, (i, t), f"ends at ({last.x:.0f}, {last.y:.0f}) px, outside the picture",
              f"ends in the picture, 0..{c.traj.width} x 0..{c.traj.height} px",
              f"{oid!r} comes to rest where nobody sees it: drop it where it lands in the picture "
              "(insert.position, a target lower in the frame)", None, "px")
        return False
    speed = math.hypot(last.vx, last.vy)
    if t >= 2 * VISIBLE_S and speed > REST_FRAC * c.S:
        c.add(CheckName.lands_on, oid, (i, t), round(speed, 1), f"at rest at the end: <= {REST_FRAC * c.S:.3g} px/s "
              "(2% of the image per second)", f"{oid!r} is still moving at the end ({speed:.0f} px/s): it balances "
              "or rolls on its target; lower its elasticity or drop it on a flatter part", REST_FRAC * c.S, "px/s")
        return False
    return t >= 2 * VISIBLE_S


def _seen_top(o) -> list[float]:
    """``o``'s top profile with the bands its box cut at the box's top (the rest is judged
    there; :func:`_on_box_edge` says it is the box's edge)."""
    from ..schema.scene import TOP_CUT

    return [o.box.y0 if t == TOP_CUT else t for t in o.top_profile]


def _on_box_edge(c: _Ctx, oid: str, path: Path) -> None:
    """An inserted thing at rest on the line where an object's box cut it (the temple's box
    starts below its upper tiers: its mask's top there is the box's edge, not the roof) rests
    on nothing the photo shows: the object goes on above it."""
    from ..perception.support_graph import CUT

    i, t, last = path[-1]
    r = c.radius.get(oid, 0.0) * (last.scale or 1.0)
    for o in c.scene.objects:
        p = c.paths.get(o.id)
        if o.id == oid or not p or not o.top_profile or CUT not in o.top_profile or o.id in c.removed:
            continue
        dx, dy = p[-1][2].x - p[0][2].x, p[-1][2].y - p[0][2].y
        n, x = len(o.top_profile), last.x - dx
        ks = range(int((x - r - o.box.x0) / max(o.box.width, 1e-9) * n),
                   int((x + r - o.box.x0) / max(o.box.width, 1e-9) * n) + 1)  # the bands under it
        below = last.y + r - (o.box.y0 + dy)  # its base under the cut line (it may sink in a little)
        tol = max(3.0, 0.5 * r)
        if not any(0 <= k < n and o.top_profile[k] == CUT for k in ks) or not -tol <= below <= r + tol:
            continue
        c.add(CheckName.lands_on, oid, (i, t), f"at rest on the top edge of {o.id!r}'s box (row {o.box.y0:.0f})",
              "rests on a top the photo shows", f"{oid!r} lies on the line where {o.id!r}'s box cut it, and "
              f"{o.id!r} goes on above it there: give {o.id!r} a box that takes in its top, or drop {oid!r} "
              "where its top is seen", None, "px")
        return


def _on_surface_line(c: _Ctx, last: ObjectState, r: float, tol: float) -> bool:
    """Whether a thing of radius ``r`` at ``last`` lies on a floor, table or shelf line of its
    layer (its base within ``tol`` of the line's top)."""
    for s in getattr(c.scene, "surfaces", []):
        holds = s.kind not in ("wall", "frame") and s.horizontal and (not s.layers or last.layer in s.layers)
        ys = s.y_at(last.x) if holds else None
        if ys is not None and abs(ys - s.segment.radius - (last.y + r)) <= tol:
            return True
    return False


def _floats(c: _Ctx, oid: str, path: Path) -> None:
    """An inserted thing at rest touches what the photo shows under it: its base is within
    a few pixels of the highest top seen across its width (or it lies on a floor, table or
    shelf line). Resting higher, it is held by the simulation's simplified outline -- a hull
    edge spanning a roof's slope -- and floats in the picture."""
    import numpy as np

    from .rest import Surface

    i, t, last = path[-1]
    r = c.radius.get(oid, 0.0) * (last.scale or 1.0)
    if c.scene.view != "side" or c.traj.gravity_px_s2 <= 0 or r <= 0:
        return
    if _on_surface_line(c, last, r, max(3.0, 0.5 * r)):
        return
    best, under = math.inf, None
    for o in c.scene.objects:
        p = c.paths.get(o.id)
        if o.id == oid or not p or not o.top_profile or o.id in c.removed or p[-1][2].layer != last.layer:
            continue
        s0, s1 = p[0][2], p[-1][2]
        if abs(s1.angle - s0.angle) > 0.05:
            return  # a turned one keeps no top profile: no judgement
        top = Surface.from_profile(_seen_top(o), o.box.x0, o.box.x1, s1.x - s0.x, s1.y - s0.y)
        lo, hi = int(math.floor(last.x - r)) - top.x0, int(math.ceil(last.x + r)) - top.x0
        rows = top.rows[max(lo, 0):max(hi, 0)]
        if rows.size and not np.isnan(rows).all():
            row = float(np.nanmin(rows))
            if row < best:
                best, under = row, o.id
    gap, tol = best - (last.y + r), max(FLOAT_PX, 0.6 * r)
    if under is not None and gap > tol:
        c.add(CheckName.lands_on, oid, (i, t), f"at rest {gap:.0f} px above {under!r}'s top seen under it",
              f"rests on what the photo shows (within {tol:.0f} px)",
              f"{oid!r} floats above {under!r}: the outline it lies on is not what the photo shows there "
              "(a hull across a slope); drop it where the top is flat", None, "px")


def _rests_stably(c: _Ctx, oid: str, path: Path) -> None:
    """A round inserted object at rest on an object rests where a real one could: the top
    profile under it (of the objects of its layer, as they lie at the end) is no steeper
    than its rolling resistance holds, no peak it balances on, no notch it is wedged in."""
    from .rest import judge, nearest_flat

    d = c.diag
    if c.scene.view != "side" or c.traj.gravity_px_s2 <= 0 or d is None or oid not in getattr(d, "round", ()):
        return
    i, t, last = path[-1]
    r = d.radius.get(oid, 0.0) * (last.scale or 1.0)
    found = _support_under(c, oid, last, r)
    if r <= 0 or found is None:
        return
    surface, support, (dx, _) = found
    rolling = d.rolling.get(oid, 0.0) + d.rolling.get(support, 0.0)
    rest = judge(surface, last.x, r, rolling)
    if rest.ok or abs(rest.seat - last.y) > max(3.0, 0.5 * r):
        return  # it rests, or not on these tops (against a side, on something else)
    box = next(o.box for o in c.scene.objects if o.id == support)
    flat = nearest_flat(surface, last.x, r, rolling, box.x0 + dx, box.x1 + dx)
    where = (f"the nearest spot flat under it is at x={flat - dx:.0f} px (photo)" if flat is not None
             else f"{support!r} has no spot flat under it: drop it on something else, or let it roll off")
    what = {"slope": "on a slope", "peak": "balanced on a peak", "wedged": "wedged in a notch of the outline"}
    c.add(CheckName.lands_on, oid, (i, t), f"at rest {what.get(rest.kind, rest.kind)} of {support!r}, "
          f"{rest.slope_deg:.0f} deg under it", f"rests where the support under it is within {rest.allowed_deg:.0f} "
          "deg of flat (its rolling resistance, to a pixel), carried from below",
          f"{oid!r} could not stay there (a real one rolls off): {where}; move insert.position.x there",
          round(rest.allowed_deg, 1), "deg",
          None if flat is None else Vec3(x=1.0 if flat >= last.x else -1.0, y=0.0, z=0.0))


def _support_under(c: _Ctx, oid: str, last: ObjectState, r: float):
    """The tops of the objects in ``oid``'s layer as they lie at the end (moved with their
    centres; a turned one keeps no top profile), laid over each other, and the one highest
    under it; None when it rests on a surface line or on none of them."""
    from .rest import Surface

    if _on_surface_line(c, last, r, max(2.0, 0.3 * r)):
        return None  # on a floor, table or shelf line: flat by construction
    tops, best = [], None
    for o in c.scene.objects:
        path = c.paths.get(o.id)
        if o.id == oid or not path or not o.top_profile or o.id in c.removed:
            continue
        s0, s1 = path[0][2], path[-1][2]
        if s1.layer != last.layer or abs(s1.angle - s0.angle) > 0.05 or not s1.visible:
            continue
        shift = (s1.x - s0.x, s1.y - s0.y)
        top = Surface.from_profile(_seen_top(o), o.box.x0, o.box.x1, *shift)
        row = top.seat(last.x, r)
        if not math.isnan(row) and (best is None or row < best[0]):
            best = (row, o.id, shift)
        tops.append(top)
    if best is None:
        return None
    return tops[0].under(tops[1:]), best[1], best[2]


# -- the intent from the instruction -------------------------------------------------------
_WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)?")


def _stem(w: str, table) -> str | None:
    for cand in (w, w[:-1], w[:-2], w[:-3], w[:-3] + "e", w[:-2] + "e", w[:-4]):
        if len(cand) >= 2 and cand in table:
            return cand
    return None


def _resolve(scene: Scene, words: list[str]) -> list[str]:
    """Scene ids whose label or id names one of ``words`` (the first word that names any)."""
    from ..planning import lexicon as L

    for w in words:
        if w in L.DETERMINERS or w in L.COLOURS or w in L.SIZES:
            continue
        w = L.SYNONYMS.get(w, w)
        sing = w[:-1] if w.endswith("s") and len(w) > 3 else w
        hits = [o.id for o in scene.objects
                if {w, sing} & set(_WORD.findall(o.label.lower()) + o.id.lower().split("_"))]
        if hits:
            return hits
        hits = [s.id for s in getattr(scene, "surfaces", []) if w in {s.kind, *(_WORD.findall((s.label or "").lower()))}
                or (w in L.SUPPORT_WORDS and L.SUPPORT_WORDS[w] == s.kind)]
        if hits:
            return hits
    return []


def _after(words: list[str], preps: tuple[str, ...]) -> list[str] | None:
    for i, w in enumerate(words):
        if w in preps:
            return words[i + 1:i + 5]
    return None


def intent_for(scene: Scene, instruction: str, plan=None) -> Intent:
    """What the instruction asks, from its words and the scene: the verb sense (lexicon), the
    adverb's strength, direction words, toward/away-from objects, what an insert lands on and
    whether leaving the picture is allowed. Targets come from the offline reference resolver
    (independent of the planner that made ``plan``); ``plan`` only fills what the words leave
    open (the targets when the resolver refuses, the inserted object's id)."""
    from ..planning import lexicon as L

    words = _WORD.findall(instruction.lower())
    verb = next(((w, _stem(w, L.VERBS)) for w in words if _stem(w, L.VERBS)), None)
    sense = L.VERBS[verb[1]] if verb and verb[1] else None
    strength = next((L.ADVERBS[w] for w in words if w in L.ADVERBS), 1.0)
    direction = _motion_direction(scene, instruction)
    away_words = _after(words, ("from",)) if "away" in words else None
    preps = ("toward", "towards", "into", "against", "at") + (("to",) if direction is None else ())
    toward_words = _after(words, preps)
    if direction is None and toward_words and set(toward_words[:2]) & L.CAMERA_WORDS:
        direction, toward_words = Vec3(x=0.0, y=0.0, z=-1.0), None
    if direction is None and sense is not None and sense.mode == "lift":
        direction = Vec3(x=0.0, y=-1.0, z=0.0)
    leave = bool(sense and sense.leaves_frame) or any(w in ("off", "out") for w in words) or \
        ("away" in words and away_words is None)
    off = _after(words, ("off",)) or []
    off_support = bool(off) and not set(off[:2]) & L.FRAME_WORDS and bool(
        set(off[:3]) & set(L.SUPPORT_WORDS) or _resolve(scene, off[:3]))
    spin: Literal["cw", "ccw"] | None = "ccw" if any(w in L.SPIN_CCW for w in words) else \
        "cw" if any(w in L.SPIN_CW for w in words) else None
    task, targets, new_id = _task_and_targets(scene, instruction, plan, sense)
    lands = None
    if task == "insert":
        on = _after(words, ("on", "onto", "into", "top", "over", "above"))
        cands = _described(scene, _resolve(scene, on), on) if on else []
        lands = _nearest(scene, cands, plan)
    if task == "insert":
        targets = [new_id] if new_id else []
    return Intent(instruction=instruction, task=task, verb=sense.mode if sense else None, targets=targets,
                  direction=direction, toward=_first(_resolve(scene, toward_words)) if toward_words else None,
                  away_from=_first(_resolve(scene, away_words)) if away_words else None,
                  spin=spin, strength=strength, leave_ok=leave, off_support=off_support, lands_on=lands,
                  tips=task == "control" and bool(TIP_RE.search(" ".join(words))))


def _motion_direction(scene: Scene, instruction: str) -> Vec3 | None:
    """The first direction word that says where to go. Words inside a noun phrase ("the
    ball on the right", "the left domino": the planner's parser marks what each phrase
    consumed) pick an object out instead; a particle right after the verb ("knock over")
    and "away from" are not directions either."""
    from ..planning import lexicon as L
    from ..planning.resolver import view_of
    from ..planning.sentence import Parser, verb_stem

    p = Parser(instruction, view_of(scene).is_noun)
    p.phrases()
    t = p.t
    i_verb = next((i for i, w in enumerate(t) if verb_stem(w) in L.VERBS), -1)
    for j, w in enumerate(t):
        if j in p.consumed or w not in L.DIRECTIONS:
            continue
        if (j == i_verb + 1 and w in L.PARTICLES) or (w == "away" and t[j + 1:j + 2] == ["from"]):
            continue
        x, y, z = L.on_the_table(L.DIRECTIONS[w], scene.view != "top")
        return Vec3(x=x, y=y, z=z)
    return None


def _first(ids: list[str]) -> str | None:
    return ids[0] if ids else None


def _task_and_targets(scene: Scene, instruction: str, plan, sense) -> tuple:
    from ..planning.rule_planner import plan_instruction

    res = plan_instruction(scene, instruction)
    ref = res.plan if res.ok else plan
    new_id = plan.insert.object_id if plan is not None and plan.insert is not None else None
    if ref is None:
        return ("remove" if sense and sense.mode == "remove" else None), [], new_id
    return str(ref.task_type), list(ref.targets), new_id


def _described(scene: Scene, cands: list[str], words: list[str]) -> list[str]:
    """Of the objects a noun names, those whose label also has the phrase's other words ("the
    red book" of a red and a blue one); all of them when none has."""
    labels = {o.id: set(_WORD.findall(o.label.lower())) | set(o.id.lower().split("_")) for o in scene.objects}
    named = [k for k in cands if set(words[:3]) & labels.get(k, set()) - {"the", "a", "an"}]
    best = max((len(set(words[:3]) & labels[k]) for k in named), default=0)
    narrowed = [k for k in named if len(set(words[:3]) & labels[k]) == best]
    return narrowed if 0 < len(narrowed) < len(cands) else cands


def _nearest(scene: Scene, cands: list[str], plan) -> str | None:
    if len(cands) <= 1 or plan is None or plan.insert is None:
        return cands[0] if cands else None
    x = plan.insert.position.x
    objs = {o.id: o.centroid.x for o in scene.objects}
    return min(cands, key=lambda k: abs(objs.get(k, x) - x))
