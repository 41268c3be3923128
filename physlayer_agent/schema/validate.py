"""Validation of a plan in three passes, every problem reported with where, what, allowed.

1. jsonschema against the canonical schema (all errors, with JSON pointers);
2. pydantic (cross-field rules the schema cannot say: the task's sub-object, NaN);
3. semantics against a Scene when one is given (ids exist, positions inside the image).
"""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from ..errors import InputFileError, Problem
from .plan import AnimationPlan, InsertSpec
from .registry import json_schema
from .scene import Scene

__all__ = ["load_json", "validate_plan", "pointer", "pydantic_problems", "nesting_depth", "cut", "MAX_DEPTH"]


def load_json(path: str | Path) -> Any:
    """Read a JSON file, raising InputFileError naming the file and what is wrong."""
    p = Path(path)
    if not p.exists():
        raise InputFileError(p, "no such file")
    if p.is_dir():
        raise InputFileError(p, "is a folder, expected a JSON file")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise InputFileError(p, f"cannot be read as UTF-8 text ({e.__class__.__name__})") from None
    if not text.strip():
        raise InputFileError(p, "is empty, expected a JSON object")
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise InputFileError(p, f"is not valid JSON: {e.msg} at line {e.lineno} column {e.colno}") from None
    except RecursionError:
        raise InputFileError(p, f"is nested too deeply; allowed: at most {MAX_DEPTH} levels") from None


MAX_DEPTH = 64  # a plan is about 5 levels deep


def nesting_depth(data: Any, stop: int = MAX_DEPTH + 1) -> int:
    """How deep lists and objects nest (iterative: a 100000-level document costs no stack)."""
    deepest, todo = 0, [(data, 1)]
    while todo:
        node, depth = todo.pop()
        if isinstance(node, (dict, list)):
            deepest = max(deepest, depth)
            if deepest >= stop:
                return deepest
            todo.extend((v, depth + 1) for v in (node.values() if isinstance(node, dict) else node))
    return deepest


def cut(text: str, limit: int = 200) -> str:
    """A message or value cut to ``limit`` characters, saying how long it was."""
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def pointer(parts) -> str:
    out = ""
    for p in parts:
        out += "/" + str(p).replace("~", "~0").replace("/", "~1")
    return out or "/"


@cache
def _validator(name: str):
    from jsonschema import Draft202012Validator

    return Draft202012Validator(json_schema(name))


def _short(value: Any) -> Any:
    text = json.dumps(value, default=str)
    return value if len(text) <= 80 else f"{text[:77]}... ({len(text)} characters)"


def _allowed(err) -> str | None:
    v, s = err.validator, err.validator_value
    if v in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        sch = err.schema
        lo = sch.get("minimum", sch.get("exclusiveMinimum"))
        hi = sch.get("maximum", sch.get("exclusiveMaximum"))
        if lo is not None and hi is not None:
            return f"{lo} to {hi}"
        return {"minimum": ">= ", "maximum": "<= ", "exclusiveMinimum": "> ", "exclusiveMaximum": "< "}[v] + str(s)
    if v == "enum":
        return "one of " + ", ".join(map(str, s))
    if v == "type":
        return f"type {s}"
    if v == "additionalProperties":
        return "known fields: " + ", ".join(err.schema.get("properties", {}))
    if v == "required":
        return "required: " + ", ".join(s)
    if v in ("minItems", "maxItems", "minLength", "maxLength"):
        return f"{v} {s}"
    if v == "pattern":
        return f"matches {s}"
    if v == "anyOf":
        return "null or a valid value (see the schema)"
    return None


def _schema_problems(data: Any, name: str) -> list[Problem]:
    probs = []
    for err in sorted(_validator(name).iter_errors(data), key=lambda e: list(map(str, e.absolute_path))):
        loc = pointer(err.absolute_path)
        if err.validator == "additionalProperties":
            extra = sorted(set(err.instance) - set(err.schema.get("properties", {})))
            for key in extra:
                probs.append(Problem(pointer([*err.absolute_path, key]), "unknown field", None, _allowed(err)))
            continue
        if err.validator == "required":
            missing = err.message.split("'")[1] if "'" in err.message else err.message
            probs.append(Problem(pointer([*err.absolute_path, missing]), "required field is missing", None, None))
            continue
        if err.validator == "anyOf" and err.context:  # report the most specific branch error
            best = min(err.context, key=lambda e: len(e.schema_path))
            probs.append(Problem(loc, cut(best.message), _short(err.instance), _allowed(best)))
            continue
        if err.validator in ("maxLength", "maxItems") and hasattr(err.instance, "__len__"):
            # jsonschema's message repeats the whole value: say its size instead
            unit = "characters" if err.validator == "maxLength" else "items"
            probs.append(Problem(loc, f"too long: {len(err.instance)} {unit}", None, f"at most {err.validator_value}"))
            continue
        probs.append(Problem(loc, cut(err.message), _short(err.instance), _allowed(err)))
    return probs


def pydantic_problems(exc: ValidationError) -> list[Problem]:
    probs = []
    for e in exc.errors():
        loc = pointer([p for p in e["loc"]])
        msg = cut(e["msg"].removeprefix("Value error, "))
        probs.append(Problem(loc, msg, _short(e.get("input")) if e["type"] != "missing" else None, None, "model"))
    return probs


def _non_finite(data: Any, path=()) -> list[Problem]:
    if isinstance(data, float) and not math.isfinite(data):
        return [Problem(pointer(path), "number is not finite", str(data), "a finite number", "schema")]
    if isinstance(data, dict):
        return [p for k, v in data.items() for p in _non_finite(v, (*path, k))]
    if isinstance(data, list):
        return [p for i, v in enumerate(data) for p in _non_finite(v, (*path, i))]
    return []


class _Semantic:
    """The semantic problems of one plan on one scene, collected in the order of the plan."""

    def __init__(self, plan: AnimationPlan, scene: Scene) -> None:
        self.scene = scene
        self.scene_ids = set(scene.object_ids)
        inserted = plan.insert.object_id if plan.insert else None
        self.known = self.scene_ids | ({inserted} if inserted else set())
        self.listing = ", ".join(sorted(self.scene_ids)) or "(none)"
        self.probs: list[Problem] = []

    def add(self, loc: str, msg: str, value: Any, allowed: str) -> None:
        self.probs.append(Problem(loc, msg, value, allowed, "semantic"))

    def need(self, loc: str, oid: str | None, pool: set[str] | None = None) -> None:
        """``oid`` names an object of ``pool`` (default: the scene's and the inserted one)."""
        if oid is not None and oid not in (self.known if pool is None else pool):
            self.add(loc, f"object id {oid!r} is not in the scene", oid, f"one of {self.listing}")

    def references(self, plan: AnimationPlan) -> None:
        for i, t in enumerate(plan.targets):
            self.need(f"/targets/{i}", t)
        for i, o in enumerate(plan.objects):
            self.need(f"/objects/{i}/object_id", o.object_id)
        for i, e in enumerate(plan.expectations):
            self.need(f"/expectations/{i}/object_id", e.object_id)
            self.need(f"/expectations/{i}/other_id", e.other_id)
            if e.kind == "collides" and e.other_id is None:
                self.add(f"/expectations/{i}/other_id", "collides needs other_id", None, "an object id")

    def control(self, plan: AnimationPlan) -> None:
        for i, a in enumerate(plan.control.actions if plan.control else []):
            self.need(f"/control/actions/{i}/object_id", a.object_id)
            if a.object_id in self.scene_ids and not self.scene.object(a.object_id).movable:
                self.add(f"/control/actions/{i}/object_id", "object is not movable", a.object_id, "a movable object")

    def remove(self, plan: AnimationPlan) -> None:
        for i, oid in enumerate(plan.remove.object_ids if plan.remove else []):
            self.need(f"/remove/object_ids/{i}", oid, self.scene_ids)

    def insert(self, plan: AnimationPlan) -> None:
        ins = plan.insert
        if ins is None:
            return
        if ins.object_id in self.scene_ids:
            self.add("/insert/object_id", "id already used by a scene object", ins.object_id, "a new id")
        W, H = self.scene.image.width, self.scene.image.height
        if not (0 <= ins.position.x < W):
            self.add("/insert/position/x", "position outside the image", ins.position.x, f"0 to {W}")
        if not (-H <= ins.position.y < H):  # above the frame is allowed: things can drop in
            self.add("/insert/position/y", "position outside the image", ins.position.y, f"{-H} to {H}")
        self.sprite(ins)

    def sprite(self, ins: InsertSpec) -> None:
        """What each kind of inserted sprite needs."""
        if ins.sprite == "cutout":
            if ins.source_object_id is None:
                self.add("/insert/source_object_id", "cutout needs source_object_id", None, f"one of {self.listing}")
            else:
                self.need("/insert/source_object_id", ins.source_object_id, self.scene_ids)
        if ins.sprite == "image" and not ins.image_file:
            self.add("/insert/image_file", "sprite=image needs image_file", None, "a path to an RGBA image")
        if ins.sprite == "primitive" and ins.primitive is None:
            self.add("/insert/primitive", "sprite=primitive needs primitive", None, "sphere, box or cylinder")


def _semantic(plan: AnimationPlan, scene: Scene) -> list[Problem]:
    found = _Semantic(plan, scene)
    found.references(plan)
    found.control(plan)
    found.remove(plan)
    found.insert(plan)
    return found.probs


def validate_plan(data: Any, scene: Scene | None = None) -> tuple[AnimationPlan | None, list[Problem]]:
    """Validate a plan (a dict, or a path to plan.json). Returns the plan when valid."""
    if isinstance(data, (str, Path)):
        data = load_json(data)
    if not isinstance(data, dict):
        return None, [Problem("/", "a plan is a JSON object", type(data).__name__, "an object")]
    depth = nesting_depth(data)
    if depth > MAX_DEPTH:
        return None, [Problem("/", "the plan is nested too deeply", f"{depth}+ levels", f"at most {MAX_DEPTH} levels")]
    probs = _non_finite(data) + _schema_problems(data, "plan")
    try:
        plan = AnimationPlan.model_validate(data)
    except ValidationError as e:
        seen = {p.loc for p in probs}
        probs += [p for p in pydantic_problems(e) if p.loc not in seen]
        plan = None
    if scene is not None:  # every problem in one pass: a bad mass does not hide an unknown target
        seen = {p.loc for p in probs}
        found = _semantic(plan, scene) if plan is not None else _semantic_raw(data, scene)
        probs += [p for p in found if p.loc not in seen]
    return (plan if not probs else None), probs


def _obj(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def _semantic_raw(data: dict[str, Any], scene: Scene) -> list[Problem]:
    """The id checks of :func:`_semantic` on a plan that failed the model (what can be read)."""
    scene_ids = set(scene.object_ids)
    ins = _obj(data.get("insert"))
    inserted = ins.get("object_id") if isinstance(ins.get("object_id"), str) else None
    known = scene_ids | ({inserted} if inserted else set())
    listing = ", ".join(sorted(scene_ids)) or "(none)"
    refs: list[tuple[str, Any, set[str]]] = []

    def items(value: Any) -> list[Any]:
        return value if isinstance(value, list) else []

    refs += [(f"/targets/{i}", t, known) for i, t in enumerate(items(data.get("targets")))]
    for key, field in (("objects", "object_id"), ("expectations", "object_id"), ("expectations", "other_id")):
        refs += [(f"/{key}/{i}/{field}", o.get(field), known) for i, o in enumerate(items(data.get(key)))
                 if isinstance(o, dict)]
    for sub, key, pool in (("remove", "object_ids", scene_ids), ("control", "actions", known)):
        block = _obj(data.get(sub))
        for i, v in enumerate(items(block.get(key))):
            oid = v.get("object_id") if isinstance(v, dict) else v
            refs.append((f"/{sub}/{key}/{i}" + ("/object_id" if isinstance(v, dict) else ""), oid, pool))
    return [Problem(loc, f"object id {oid!r} is not in the scene", oid, f"one of {listing}", "semantic")
            for loc, oid, pool in refs if isinstance(oid, str) and oid not in pool]
