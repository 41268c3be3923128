"""Grading an instruction corpus: the library the tests, the benchmarks and ``physlayer eval``
share.

A corpus (schema version 1, e.g. ``tests/data/prompt_corpus.yaml``) holds described scenes
and cases; each case gives a scene, a sentence and what a person means by it: the task, the
targets (``$new`` = the inserted object), a direction, property ranges and, for control
runs, the outcome a video must show. These functions score one case at a time, so a runner
can tabulate per case and total per split:

>>> corpus = load_corpus("tests/data/prompt_corpus.yaml")            # doctest: +SKIP
>>> case = corpus.cases[0]                                        # doctest: +SKIP
>>> res = plan_instruction(corpus.scenes[case["scene"]], case["text"])  # doctest: +SKIP
>>> score_plan(case, res.plan, res.unsupported, corpus.scenes[case["scene"]]).ok  # doctest: +SKIP
True

``score_outcome`` judges a simulated Trajectory against ``case["outcome"]``; ``described_masks``
builds the masks a described scene lacks (ellipses for round things, boxes otherwise) so the
real physics can run on it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..schema.plan import AnimationPlan
from ..schema.scene import Scene

__all__ = [
    "Corpus",
    "CaseScore",
    "OutcomeScore",
    "load_corpus",
    "scene_from_spec",
    "described_masks",
    "score_plan",
    "score_outcome",
    "summarize",
    "plan_direction",
    "speed_of",
    "NEW",
]

NEW = "$new"
_MOVES = {"left": (-1.0, 0.0), "right": (1.0, 0.0), "up": (0.0, -1.0), "down": (0.0, 1.0)}


@dataclass
class Corpus:
    version: int
    scenes: dict[str, Scene]
    cases: list[dict[str, Any]]
    specs: dict[str, dict[str, Any]]

    def split(self, name: str | None) -> list[dict[str, Any]]:
        return [c for c in self.cases if name is None or c.get("split") == name]


def scene_from_spec(spec: dict[str, Any]) -> Scene:
    """A Scene from a described scene: size, view, focal_px, horizon_row, supports, objects."""
    W, H = spec["size"]
    objs = []
    for o in spec["objects"]:
        x0, y0, x1, y1 = _box(o["box"])
        objs.append(
            {
                "id": o["id"],
                "label": o["label"],
                "box": {"x0": x0, "y0": y0, "x1": x1, "y1": y1},
                "mask": f"masks/{o['id']}.png",
                "area_px": max(1, int((x1 - x0) * (y1 - y0))),
                "centroid": {"x": (x0 + x1) / 2, "y": (y0 + y1) / 2},
                "depth": o.get("depth", 1.0),
                "layer": o.get("layer", 0),
                "movable": o.get("movable", True),
                "material": o.get("material"),
                "color": o.get("color"),
                "shape": o.get("shape"),
                "contact_row": y1,
                "rests_on": o.get("rests_on"),
            }
        )
    sups = [
        {
            "id": s["id"],
            "kind": s["kind"],
            "segment": {"a": {"x": s["from"][0], "y": s["from"][1]}, "b": {"x": s["to"][0], "y": s["to"][1]}},
            **({"friction": s["friction"]} if "friction" in s else {}),
        }
        for s in spec.get("supports", [])
    ]
    layers: dict[int, list] = {}
    for o in objs:
        layers.setdefault(o["layer"], []).append(o)
    # contiguous ranges with boundaries between layers, as the layering stage writes them
    keys = sorted(layers)
    lo = {k: min(o["depth"] for o in layers[k]) for k in keys}
    hi = {k: max(o["depth"] for o in layers[k]) for k in keys}
    bounds = [0.0] + [(hi[a] + lo[b]) / 2 for a, b in zip(keys, keys[1:], strict=False)] + [hi[keys[-1]] * 2 + 1]
    return Scene.model_validate(
        {
            "image": {"path": spec.get("photo", "image.png"), "width": W, "height": H},
            "view": spec.get("view", "side"),
            "camera": {"focal_px": spec.get("focal_px", max(W, H)), "horizon_row": spec.get("horizon_row", H / 2)},
            "objects": objs,
            "supports": sups,
            "layers": [
                {
                    "index": k,
                    "depth_min": bounds[i],
                    "depth_max": bounds[i + 1],
                    "object_ids": [o["id"] for o in layers[k]],
                }
                for i, k in enumerate(keys)
            ],
        }
    )


def _box(b: Any) -> tuple[float, float, float, float]:
    """[x0, y0, x1, y1] or the photo corpus's "x0,y0,x1,y1" string."""
    vals = [float(v) for v in (b.split(",") if isinstance(b, str) else b)]
    if len(vals) != 4:
        raise ValueError(f"box {b!r}: needs x0, y0, x1, y1")
    x0, y0, x1, y1 = vals
    return x0, y0, x1, y1


def load_corpus(path: str | Path) -> Corpus:
    import yaml

    from ..errors import InputFileError

    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as e:
        raise InputFileError(p, f"cannot read the corpus: {e}") from None
    if not isinstance(data, dict) or data.get("version") != 1:
        raise InputFileError(p, f"version: {data.get('version') if isinstance(data, dict) else None!r}; allowed: 1")
    specs = data.get("scenes") or {}
    cases = data.get("cases") or []
    missing = sorted({c.get("scene") for c in cases} - set(specs))
    if missing:
        raise InputFileError(p, f"cases name scenes that are not in 'scenes': {missing}")
    scenes = {k: scene_from_spec(v) for k, v in specs.items() if "objects" in v and "size" in v}
    return Corpus(1, scenes, cases, specs)


def described_masks(scene: Scene) -> dict[str, Any]:
    """Full-size masks for a described scene: an ellipse for round things, the box otherwise
    (an elliptic cup would rock and roll away)."""
    import cv2
    import numpy as np

    H, W = scene.image.height, scene.image.width
    out = {}
    for o in scene.objects:
        m = np.zeros((H, W), np.uint8)
        b = o.box
        if o.shape == "round":
            cv2.ellipse(
                m,
                (int((b.x0 + b.x1) / 2), int((b.y0 + b.y1) / 2)),
                (max(1, int(b.width / 2) - 1), max(1, int(b.height / 2) - 1)),
                0,
                0,
                360,
                255,
                -1,
            )
        else:
            m[int(b.y0) : int(b.y1), int(b.x0) : int(b.x1)] = 255
        out[o.id] = m
    return out


# -- one case ------------------------------------------------------------------------------
@dataclass
class CaseScore:
    id: str
    split: str
    task_ok: bool
    targets_ok: bool
    direction_ok: bool | None = None  # None: the case names no direction
    props: list[tuple[str, bool]] = field(default_factory=list)
    valid: bool = True
    refused: str | None = None
    notes: list[str] = field(default_factory=list)
    out_of_scope: bool = False  # the case expects a refusal

    @property
    def ok(self) -> bool:
        return (
            self.task_ok
            and self.targets_ok
            and self.direction_ok is not False
            and all(ok for _, ok in self.props)
            and self.valid
        )


def plan_direction(plan: AnimationPlan, target: str) -> tuple[float, float, float] | None:
    """The direction the plan claims for ``target``: a 'moves' expectation, else the
    velocity or force it sets, else 'falls' (down)."""
    for e in plan.expectations:
        if e.object_id == target and e.kind == "moves" and e.direction is not None:
            return (e.direction.x, e.direction.y, e.direction.z)
    for a in plan.control.actions if plan.control else []:
        if a.object_id == target and a.kind in ("velocity", "impulse", "force") and a.vector.norm() > 0:
            return (a.vector.x, a.vector.y, a.vector.z)
    phys = plan.physics_for(target)
    if phys is not None and phys.initial_velocity.norm() > 0:
        v = phys.initial_velocity
        return (v.x, v.y, v.z)
    if any(e.object_id == target and e.kind == "falls" for e in plan.expectations):
        return (0.0, 1.0, 0.0)
    return None


def _cos(a, b) -> float:
    na, nb = math.sqrt(sum(x * x for x in a)), math.sqrt(sum(x * x for x in b))
    return sum(x * y for x, y in zip(a, b, strict=True)) / (na * nb) if na and nb else 0.0


def direction_ok(plan: AnimationPlan, scene: Scene, expected: Any) -> bool:
    first = plan.targets[0]
    if isinstance(expected, str) and expected.startswith("spin:"):
        spins = [
            a.amount
            for a in (plan.control.actions if plan.control else [])
            if a.kind == "spin" and a.object_id == first
        ]
        return bool(spins) and (spins[0] > 0) == (expected == "spin:cw")
    got = plan_direction(plan, first)
    if got is None:
        return False
    if isinstance(expected, str):
        how, oid = expected.split(":")
        other = scene.object(oid)
        if plan.insert is not None and first == plan.insert.object_id:
            sx, sy = plan.insert.position.x, plan.insert.position.y
        else:
            c = scene.object(first).centroid
            sx, sy = c.x, c.y
        vec = (other.centroid.x - sx, other.centroid.y - sy, 0.0)
        expected = tuple(-v for v in vec) if how == "away_from" else vec
    return _cos(got, expected) >= 0.9


def speed_of(plan: AnimationPlan, oid: str) -> float:
    """|velocity| of the object's first velocity action, else of its initial velocity (m/s)."""
    for a in plan.control.actions if plan.control else []:
        if a.object_id == oid and a.kind == "velocity":
            return a.vector.norm()
    p = plan.physics_for(oid)
    return p.initial_velocity.norm() if p else 0.0


def score_plan(case: dict[str, Any], plan: AnimationPlan | None, refused: str | None, scene: Scene) -> CaseScore:
    """Task, targets, direction and property ranges of one planned case. An 'unsupported'
    case is right when the planner refused with a reason."""
    cid, split = str(case.get("id", "")), str(case.get("split", ""))
    if case["task"] == "unsupported":
        ok = plan is None and bool(refused) and str(refused).startswith("unsupported")
        return CaseScore(
            cid, split, ok, ok, refused=refused, notes=[] if ok else ["expected a refusal"], out_of_scope=True
        )
    if plan is None:
        return CaseScore(
            cid,
            split,
            False,
            False,
            False if "direction" in case else None,
            refused=refused,
            notes=[f"refused: {refused}"],
        )
    from ..schema.validate import validate_plan

    _, probs = validate_plan(plan.model_dump(mode="json"), scene)
    new_id = plan.insert.object_id if plan.insert else None
    want = {new_id if t == NEW else t for t in case.get("targets", [])}
    s = CaseScore(cid, split, plan.task_type == case["task"], set(plan.targets) == want, valid=not probs)
    if not (s.task_ok and s.targets_ok):
        s.notes.append(f"got {plan.task_type} {plan.targets}")
    if "direction" in case:
        s.direction_ok = direction_ok(plan, scene, case["direction"])
        if not s.direction_ok:
            s.notes.append(f"direction {plan_direction(plan, plan.targets[0])}")
    for oid, ranges in (case.get("props") or {}).items():
        oid = str(new_id if oid == NEW else oid)
        for key, (lo, hi) in ranges.items():
            val = speed_of(plan, oid) if key == "speed" else getattr(plan.physics_for(oid), key, None)
            ok = val is not None and lo <= val <= hi
            s.props.append((f"{oid}.{key}", ok))
            if not ok:
                s.notes.append(f"{oid}.{key}={val} not in [{lo}, {hi}]")
    if probs:
        s.notes.append("invalid: " + "; ".join(str(p) for p in probs[:3]))
    return s


# -- outcome of a simulated control run --------------------------------------------------
@dataclass
class OutcomeScore:
    id: str
    ok: bool
    why: list[str] = field(default_factory=list)


def score_outcome(case: dict[str, Any], trajectory: Any, plan: AnimationPlan | None = None) -> OutcomeScore:
    """Whether a simulated run shows ``case["outcome"]``: each named object moved the asked
    way by at least ``min_px`` (``moved: any`` -- in any direction) and is still in the
    picture at the end unless ``may_leave``; ``still`` objects moved less than 5 px."""
    why: list[str] = []
    new_id = plan.insert.object_id if plan is not None and plan.insert is not None else None
    first, last = trajectory.frames[0], trajectory.frames[-1]
    W, H = trajectory.width, trajectory.height
    for oid, want in (case.get("outcome") or {}).items():
        oid = new_id if oid == NEW and new_id else oid
        a = next((o for o in first.objects if o.id == oid), None)
        path = [next((o for o in f.objects if o.id == oid), None) for f in trajectory.frames]
        b = next((o for o in last.objects if o.id == oid), None)
        if a is None or b is None:
            why.append(f"{oid}: not in the trajectory")
            continue
        if want == "still":
            moved = max(math.hypot(s.x - a.x, s.y - a.y) for s in path if s is not None)
            if moved >= 5.0:
                why.append(f"{oid}: should stay, moved {moved:.0f} px")
            continue
        why += _moved(oid, want, a, path, b, W, H)
    return OutcomeScore(str(case.get("id", "")), not why, why)


def _moved(oid: str, want: dict[str, Any], a: Any, path: list[Any], b: Any, W: int, H: int) -> list[str]:
    need = float(want.get("min_px", 10))
    d = _MOVES.get(str(want.get("moved", "any")))
    pts = [s for s in path if s is not None]
    if d is None:
        got = max(math.hypot(s.x - a.x, s.y - a.y) for s in pts)
    else:
        got = max((s.x - a.x) * d[0] + (s.y - a.y) * d[1] for s in pts)
    why = []
    if got < need:
        why.append(f"{oid}: moved {got:.0f} px {want.get('moved', 'any')}, needs {need:g}")
    inside = 0 <= b.x <= W and 0 <= b.y <= H and b.visible
    if not inside and not want.get("may_leave"):
        why.append(f"{oid}: ends outside the picture at ({b.x:.0f}, {b.y:.0f})")
    return why


def summarize(scores: Iterable[CaseScore]) -> dict[str, Any]:
    """Rates over supported cases (task, targets, direction, properties, valid) and the share
    of out-of-scope cases refused."""
    sc = list(scores)
    sup = [s for s in sc if not s.out_of_scope]
    oos = [s for s in sc if s.out_of_scope]
    dirs = [s for s in sup if s.direction_ok is not None]
    props = [ok for s in sup for _, ok in s.props]

    def rate(xs: list[bool]) -> float | None:
        return sum(xs) / len(xs) if xs else None

    return {
        "n": len(sup),
        "out_of_scope": len(oos),
        "task": rate([s.task_ok for s in sup]),
        "targets": rate([s.targets_ok for s in sup]),
        "direction": rate([bool(s.direction_ok) for s in dirs]),
        "direction_n": len(dirs),
        "properties": rate(props),
        "valid": rate([s.valid for s in sup if not s.refused]),
        "refused_ok": rate([s.task_ok for s in oos]),
        "failures": [(s.id, s.notes) for s in sc if not s.ok],
    }
