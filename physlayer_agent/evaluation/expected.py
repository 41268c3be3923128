"""A case's expected outcome (its small vocabulary) judged on a trajectory.

``still`` (moves <= 0.5 % of the image size), ``removed``, ``{moved: left|right|up|down|closer|
away|toward:ID, min_px}``, ``{falls: px}``, ``{max_drop: px}``, ``{tips: deg}``,
``{lands_on: ID}`` (the inserted object's first contact; seen from above, it ends on the
ID's box). Keys are object ids, labels
(slugified like perception names objects) or ``$new`` (the inserted object).
"""

from __future__ import annotations

import math
import re
from typing import Any

__all__ = ["judge_expected", "resolve_key"]

_DIRS = {"left": (-1, 0, 0), "right": (1, 0, 0), "up": (0, -1, 0), "down": (0, 1, 0), "closer": (0, 0, -1),
         "away": (0, 0, 1)}


def _slug(label: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", label.lower()).strip("_")


def resolve_key(key: str, scene, traj) -> str | None:
    """The trajectory id a case's outcome key names."""
    if key == "$new":
        return next((t.id for t in traj.tracks if t.source == "inserted"), None)
    ids = {t.id for t in traj.tracks}
    if key in ids:
        return key
    slug = _slug(key)
    if slug in ids:
        return slug
    return next((o.id for o in scene.objects if o.label.lower() == key.lower()), None)


def judge_expected(expected: dict[str, Any], scene, traj) -> list[str]:
    """What the trajectory misses of ``expected``; [] when everything holds."""
    S = max(traj.width, traj.height)
    misses: list[str] = []
    for key, want in expected.items():
        oid = resolve_key(key, scene, traj)
        if oid is None:
            misses.append(f"{key}: not in the run")
            continue
        track = traj.track(oid)
        path = [s for s in traj.path(oid) if s.visible]
        if want == "removed":
            if not track.removed or path:
                misses.append(f"{key}: not removed")
            continue
        if not path:
            misses.append(f"{key}: never visible")
            continue
        items = {"still": None} if want == "still" else dict(want)
        if "moved" in items:
            items["moved"] = {"dir": items["moved"], **({"min_px": items["min_px"]} if "min_px" in items else {})}
        for kind, arg in items.items():
            miss = _one(kind, arg, path, scene, traj, oid, S)
            if miss:
                misses.append(f"{key}: {miss}")
    return misses


def _one(kind: str, arg, path, scene, traj, oid: str, S: float) -> str | None:
    s0 = path[0]
    if kind == "still":
        d = max(math.hypot(s.x - s0.x, s.y - s0.y) for s in path)
        return None if d <= 0.005 * S else f"moved {d:.1f} px, expected still"
    if kind == "moved":
        return _moved(arg, path, scene, traj, oid)
    if kind == "min_px":
        return None  # read with moved
    if kind == "falls":
        drop = max(s.y - s0.y for s in path)
        return None if drop >= float(arg) else f"fell {drop:.1f} px, expected >= {arg}"
    if kind == "max_drop":
        drop = max(s.y - s0.y for s in path)
        return None if drop <= float(arg) else f"dropped {drop:.1f} px, expected <= {arg}"
    if kind == "tips":
        turn = math.degrees(max(abs(s.angle) for s in path))
        return None if turn >= float(arg) else f"turned {turn:.0f} deg, expected >= {arg}"
    if kind == "lands_on":
        target = resolve_key(str(arg), scene, traj) or str(arg)
        if scene.view == "top":  # seen from above it lies on the target: ends inside its box
            box = next((o.box for o in scene.objects if o.id == target), None)
            end = path[-1]
            inside = box is not None and box.x0 <= end.x <= box.x1 and box.y0 <= end.y <= box.y1
            return None if inside else f"ends at ({end.x:.0f}, {end.y:.0f}), off {target!r}"
        first = sorted((e.step, e.b if e.a == oid else e.a) for e in traj.events if oid in (e.a, e.b))
        got = first[0][1] if first else None
        return None if got == target else f"first touched {got!r}, expected {target!r}"
    return f"unknown expectation {kind!r}"


def _moved(arg, path, scene, traj, oid: str) -> str | None:
    spec = arg if isinstance(arg, dict) else {"dir": arg}
    direction = str(spec.get("dir", arg))
    need = float(spec.get("min_px", 0.05 * max(traj.width, traj.height)))
    s0 = path[0]
    if direction.startswith("toward:"):
        other = resolve_key(direction.split(":", 1)[1], scene, traj)
        o = next((s for s in traj.path(other)), None) if other else None
        if o is None:
            return f"toward {direction}: unknown object"
        u = (o.x - s0.x, o.y - s0.y, 0.0)
    elif direction in _DIRS:
        u = _DIRS[direction]
    else:
        return f"unknown direction {direction!r}"
    n = math.sqrt(sum(x * x for x in u)) or 1.0
    k = traj.px_per_m
    along = [((s.x - s0.x) * u[0] + (s.y - s0.y) * u[1] + (s.z - s0.z) * k * u[2]) / n for s in path]
    best = max(along) if along[-1] > 0 else along[-1]
    return None if best >= need else f"moved {best:.1f} px {direction}, expected >= {need:g}"
