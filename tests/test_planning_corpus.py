"""Prompt-regression corpus on the offline planner: the rates are computed, printed, asserted.

Given hand-written scenes (one synthetic, six describing real photos), when each sentence
of tests/data/prompt_corpus.yaml is planned offline, then the task type, targets, direction
and property ranges match the expectations at the rates the issue sets, every plan validates
against its scene, and out-of-scope sentences come back 'unsupported' with a reason.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from physlayer_agent.planning.offline import plan_instruction
from physlayer_agent.schema import AnimationPlan, Scene
from physlayer_agent.schema.validate import validate_plan

CORPUS = Path(__file__).parent / "data" / "prompt_corpus.yaml"


def scene_from_spec(spec: dict) -> Scene:
    W, H = spec["size"]
    objs = []
    for o in spec["objects"]:
        x0, y0, x1, y1 = o["box"]
        objs.append({
            "id": o["id"], "label": o["label"], "box": {"x0": x0, "y0": y0, "x1": x1, "y1": y1},
            "mask": f"masks/{o['id']}.png", "area_px": int((x1 - x0) * (y1 - y0)),
            "centroid": {"x": (x0 + x1) / 2, "y": (y0 + y1) / 2}, "depth": o["depth"], "layer": o.get("layer", 0),
            "movable": o.get("movable", True), "material": o.get("material"), "color": o.get("color"),
            "shape": o.get("shape"), "contact_row": y1,
        })
    sups = [{"id": s["id"], "kind": s["kind"], "segment": {"a": {"x": s["from"][0], "y": s["from"][1]},
                                                           "b": {"x": s["to"][0], "y": s["to"][1]}}} for s in spec["supports"]]
    layers: dict[int, list] = {}
    for o in objs:
        layers.setdefault(o["layer"], []).append(o)
    # contiguous ranges with boundaries between layers, as the layering stage writes them
    keys = sorted(layers)
    lo = {k: min(o["depth"] for o in layers[k]) for k in keys}
    hi = {k: max(o["depth"] for o in layers[k]) for k in keys}
    bounds = [0.0] + [(hi[a] + lo[b]) / 2 for a, b in zip(keys, keys[1:])] + [hi[keys[-1]] * 2 + 1]
    return Scene.model_validate({
        "image": {"path": "image.png", "width": W, "height": H}, "view": spec["view"],
        "camera": {"focal_px": spec["focal_px"], "horizon_row": spec["horizon_row"]},
        "objects": objs, "supports": sups,
        "layers": [{"index": k, "depth_min": bounds[i], "depth_max": bounds[i + 1],
                    "object_ids": [o["id"] for o in layers[k]]} for i, k in enumerate(keys)],
    })


def load_corpus() -> tuple[dict[str, Scene], list[dict]]:
    data = yaml.safe_load(CORPUS.read_text())
    return {k: scene_from_spec(v) for k, v in data["scenes"].items()}, [c for c in data["cases"] if c["split"] == "dev"]


def plan_direction(plan: AnimationPlan, target: str):
    """The direction the plan claims for its first target: a 'moves' expectation, else the
    velocity it sets, else 'falls' (down)."""
    for e in plan.expectations:
        if e.object_id == target and e.kind == "moves" and e.direction is not None:
            return (e.direction.x, e.direction.y, e.direction.z)
    if plan.control:
        for a in plan.control.actions:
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
    return sum(x * y for x, y in zip(a, b)) / (na * nb) if na and nb else 0.0


def direction_ok(plan: AnimationPlan, scene: Scene, expected, new_id: str | None) -> bool:
    first = plan.targets[0]
    if isinstance(expected, str) and expected.startswith("spin:"):
        spins = [a.amount for a in (plan.control.actions if plan.control else []) if a.kind == "spin" and a.object_id == first]
        return bool(spins) and (spins[0] > 0) == (expected == "spin:cw")
    got = plan_direction(plan, first)
    if got is None:
        return False
    if isinstance(expected, str):
        how, oid = expected.split(":")
        other = scene.object(oid)
        if plan.insert is not None and first == plan.insert.object_id:
            src = plan.insert.position
            sx, sy = src.x, src.y
        else:
            c = scene.object(first).centroid
            sx, sy = c.x, c.y
        vec = (other.centroid.x - sx, other.centroid.y - sy, 0.0)
        if how == "away_from":
            vec = tuple(-v for v in vec)
        expected = vec
    return _cos(got, expected) >= 0.9


def speed_of(plan: AnimationPlan, oid: str) -> float:
    for a in (plan.control.actions if plan.control else []):
        if a.object_id == oid and a.kind == "velocity":
            return a.vector.norm()
    p = plan.physics_for(oid)
    return p.initial_velocity.norm() if p else 0.0


def grade(scenes: dict[str, Scene], entries: list[dict]) -> dict:
    stats = {"n": 0, "task": 0, "targets": 0, "dir_n": 0, "dir": 0, "props_n": 0, "props": 0,
             "valid": 0, "oos_n": 0, "oos": 0, "failures": []}
    for e in entries:
        scene = scenes[e["scene"]]
        res = plan_instruction(scene, e["text"] or "")
        if e["task"] == "unsupported":
            stats["oos_n"] += 1
            if res.plan is None and res.unsupported and res.unsupported.startswith("unsupported"):
                stats["oos"] += 1
            else:
                stats["failures"].append((e["text"], "expected unsupported", res.plan.task_type if res.plan else None))
            continue
        stats["n"] += 1
        plan = res.plan
        if plan is None:
            stats["failures"].append((e["text"], "unsupported", res.unsupported))
            if "direction" in e:
                stats["dir_n"] += 1
            continue
        _, probs = validate_plan(plan.model_dump(mode="json"), scene)
        stats["valid"] += not probs
        if probs:
            stats["failures"].append((e["text"], "invalid", [str(p) for p in probs]))
        new_id = plan.insert.object_id if plan.insert else None
        want = {new_id if t == "$new" else t for t in e["targets"]}
        stats["task"] += plan.task_type == e["task"]
        stats["targets"] += set(plan.targets) == want
        if plan.task_type != e["task"] or set(plan.targets) != want:
            stats["failures"].append((e["text"], "task/targets", plan.task_type, plan.targets))
        if "direction" in e:
            stats["dir_n"] += 1
            ok = direction_ok(plan, scene, e["direction"], new_id)
            stats["dir"] += ok
            if not ok:
                stats["failures"].append((e["text"], "direction", plan_direction(plan, plan.targets[0])))
        for oid, ranges in (e.get("props") or {}).items():
            oid = new_id if oid == "$new" else oid
            for key, (lo, hi) in ranges.items():
                stats["props_n"] += 1
                val = speed_of(plan, oid) if key == "speed" else getattr(plan.physics_for(oid), key, None)
                ok = val is not None and lo <= val <= hi
                stats["props"] += ok
                if not ok:
                    stats["failures"].append((e["text"], f"{oid}.{key}", val, [lo, hi]))
    return stats


def test_corpus_is_big_enough():
    scenes, entries = load_corpus()
    supported = [e for e in entries if e["task"] != "unsupported"]
    assert len(supported) >= 40
    assert len({e["scene"] for e in supported}) >= 6
    assert len([e for e in entries if e["task"] == "unsupported"]) >= 5


def test_offline_planner_meets_the_corpus_rates(capsys):
    scenes, entries = load_corpus()
    s = grade(scenes, entries)
    rates = {
        "task type": s["task"] / s["n"], "targets": s["targets"] / s["n"], "direction": s["dir"] / s["dir_n"],
        "properties": s["props"] / max(1, s["props_n"]), "valid": s["valid"] / s["n"], "unsupported": s["oos"] / s["oos_n"],
    }
    with capsys.disabled():
        print("\ncorpus: " + ", ".join(f"{k} {v:.1%}" for k, v in rates.items())
              + f" ({s['n']} instructions, {s['oos_n']} out of scope)")
        for f in s["failures"]:
            print("  miss:", f)
    assert rates["task type"] >= 0.95
    assert rates["targets"] >= 0.90
    assert rates["direction"] >= 0.90
    assert s["valid"] == s["n"] - sum(1 for f in s["failures"] if f[1] == "unsupported"), "every plan must validate"
    assert rates["unsupported"] == 1.0
    assert rates["properties"] >= 0.9


@pytest.mark.parametrize("text", ["push the cup", "make the cup melt", "", "what is this?", "push the elephant"])
def test_unsupported_says_why(text):
    scenes, _ = load_corpus()
    res = plan_instruction(scenes["tabletop"], text)
    assert res.plan is None
    assert res.unsupported.startswith("unsupported: ")
    assert len(res.unsupported) > 25


def test_ambiguity_names_the_candidates():
    scenes, _ = load_corpus()
    res = plan_instruction(scenes["tabletop"], "push the cup")
    assert "cup_0" in res.unsupported and "cup_1" in res.unsupported and "left" in res.unsupported


def test_adverbs_scale_the_speed():
    scenes, _ = load_corpus()
    s = scenes["tabletop"]
    gentle = speed_of(plan_instruction(s, "gently push the ball to the right").plan, "ball_0")
    plain = speed_of(plan_instruction(s, "push the ball to the right").plan, "ball_0")
    hard = speed_of(plan_instruction(s, "push the ball hard to the right").plan, "ball_0")
    assert 0 < gentle < plain < hard


def test_remove_expects_the_supported_object_to_fall():
    scenes, _ = load_corpus()
    plan = plan_instruction(scenes["tabletop"], "remove the book").plan
    kinds = {(e.kind, e.object_id) for e in plan.expectations}
    assert ("gone", "book_0") in kinds and ("falls", "block_0") in kinds


def test_offline_is_deterministic():
    scenes, _ = load_corpus()
    a = plan_instruction(scenes["coffee"], "roll a small glass marble at the cup").plan
    b = plan_instruction(scenes["coffee"], "roll a small glass marble at the cup").plan
    assert a.model_dump() == b.model_dump()
