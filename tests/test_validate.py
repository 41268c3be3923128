"""Validation: valid plans pass; every kind of bad plan is rejected naming the field."""

from __future__ import annotations

import copy
import json
import math

from builders import good_plan, scene_with
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from physlayer_agent.schema.validate import validate_plan

finite = lambda lo, hi: st.floats(lo, hi, allow_nan=False, allow_infinity=False)  # noqa: E731
vec = st.fixed_dictionaries({"x": finite(-5, 5), "y": finite(-5, 5), "z": finite(-2, 2)})


@st.composite
def plans(draw):
    """Valid plans of every task type over a scene with cup, book and ball."""
    ids = ["cup", "book", "ball"]
    task = draw(st.sampled_from(["insert", "remove", "control"]))
    props = lambda oid: {  # noqa: E731
        "object_id": oid, "mass_kg": draw(finite(0.1, 10)), "friction": draw(finite(0.1, 1.0)),
        "elasticity": draw(finite(0.1, 0.9)), "initial_velocity": draw(vec),
        "angular_velocity": draw(finite(-100, 100)),
    }
    targets = draw(st.lists(st.sampled_from(ids), min_size=1, max_size=3, unique=True))
    steps = draw(st.integers(1, 400))
    plan = {"task_type": task, "targets": targets, "objects": [props(t) for t in targets],
            "simulation": {"steps": steps, "dt": draw(finite(0.005, 0.1)),
                           "frames": draw(st.one_of(st.none(), st.integers(2, min(64, steps + 1)))) if steps >= 1 else None}}
    if task == "insert":
        plan["insert"] = {"object_id": "new_ball", "label": "red ball", "size_px": draw(finite(4, 200)),
                          "position": {"x": draw(finite(0, 511)), "y": draw(finite(-100, 383))}}
        plan["objects"].append(props("new_ball"))
    elif task == "remove":
        plan["remove"] = {"object_ids": [targets[0]]}
    else:
        plan["control"] = {"actions": [{"object_id": t, "kind": draw(st.sampled_from(["force", "impulse", "velocity"])),
                                        "vector": draw(vec), "start_s": draw(finite(0, 3)),
                                        "duration_s": draw(finite(0, 2))} for t in targets]}
    return plan


SCENE = scene_with("cup", "book", "ball")
NUMERIC = [("objects", 0, "mass_kg", 10.5), ("objects", 0, "mass_kg", 0.01), ("objects", 0, "friction", 1.7),
           ("objects", 0, "elasticity", 0.95), ("objects", 0, "angular_velocity", 1e6),
           ("simulation", "steps", 0), ("simulation", "dt", -0.1), ("simulation", "substeps", 1000)]


def _set(d, path, value):
    for p in path[:-1]:
        d = d[p]
    d[path[-1]] = value


def _locs(problems):
    return [p.loc for p in problems]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plans())
def test_generated_valid_plans_validate(data):
    plan, problems = validate_plan(data, SCENE)
    assert problems == [] and plan is not None


@settings(max_examples=40, deadline=None)
@given(plans(), st.sampled_from(NUMERIC))
def test_out_of_range_values_are_rejected_naming_the_field(data, mutation):
    *path, value = mutation
    bad = copy.deepcopy(data)
    _set(bad, path, value)
    plan, problems = validate_plan(bad, SCENE)
    assert plan is None
    pointer = "/" + "/".join(map(str, path))
    hit = [p for p in problems if p.loc == pointer]
    assert hit, (pointer, _locs(problems))
    assert hit[0].value == value and hit[0].allowed  # says what it got and what is allowed


@settings(max_examples=30, deadline=None)
@given(plans(), st.sampled_from(["objects/0", "simulation", ""]), st.text("abcdefgh_", min_size=3, max_size=8))
def test_unknown_fields_are_rejected(data, where, key):
    bad = copy.deepcopy(data)
    node = bad
    for part in filter(None, where.split("/")):
        node = node[int(part)] if part.isdigit() else node[part]
    if key in node:
        return
    node[key] = 1
    plan, problems = validate_plan(bad, SCENE)
    assert plan is None
    assert f"/{where}/{key}".replace("//", "/") in _locs(problems)


@settings(max_examples=30, deadline=None)
@given(plans(), st.sampled_from([("objects", 0, "mass_kg"), ("objects", 0, "friction"), ("simulation", "dt")]),
       st.sampled_from(["heavy", [1], {"a": 1}, True]))
def test_wrong_types_are_rejected(data, path, value):
    bad = copy.deepcopy(data)
    _set(bad, path, value)
    plan, problems = validate_plan(bad, SCENE)
    assert plan is None and "/" + "/".join(map(str, path)) in _locs(problems)


@settings(max_examples=30, deadline=None)
@given(plans(), st.sampled_from([("objects", 0, "mass_kg"), ("objects", 0, "initial_velocity", "x"),
                                 ("simulation", "dt")]), st.sampled_from([math.nan, math.inf, -math.inf]))
def test_non_finite_numbers_are_rejected(data, path, value):
    bad = copy.deepcopy(data)
    _set(bad, path, value)
    plan, problems = validate_plan(bad, SCENE)
    assert plan is None
    pointer = "/" + "/".join(map(str, path))
    assert any(p.loc == pointer and "finite" in p.message for p in problems), _locs(problems)


def test_more_frames_than_states_is_rejected():
    data = json.loads(good_plan().model_dump_json())
    data["simulation"].update(steps=10, frames=16)
    plan, problems = validate_plan(data)
    assert plan is None and any("frames=16 is more than steps + 1 = 11" in p.message for p in problems)


def test_all_errors_are_reported_at_once():
    data = json.loads(good_plan().model_dump_json())
    data["objects"][0]["mass_kg"] = 50
    data["objects"][0]["friction"] = -1
    data["task_type"] = "explode"
    plan, problems = validate_plan(data)
    locs = _locs(problems)
    assert plan is None
    assert {"/objects/0/mass_kg", "/objects/0/friction", "/task_type"} <= set(locs)
    task = [p for p in problems if p.loc == "/task_type"][0]
    assert task.allowed == "one of insert, remove, control"


def test_semantic_checks_name_the_unknown_id():
    data = json.loads(good_plan().model_dump_json())
    data["targets"] = ["teapot"]
    plan, problems = validate_plan(data, scene_with("cup", "book"))
    assert plan is None
    (p,) = problems
    assert p.loc == "/targets/0" and p.value == "teapot" and p.allowed == "one of book, cup"


def test_semantic_insert_rules():
    data = json.loads(good_plan().model_dump_json())
    data.update(task_type="insert", control=None, insert={
        "object_id": "cup", "label": "copy", "sprite": "cutout", "position": {"x": 9000, "y": 10}})
    plan, problems = validate_plan(data, scene_with("cup", "book"))
    locs = _locs(problems)
    assert "/insert/object_id" in locs  # id clash
    assert "/insert/position/x" in locs  # outside the image
    assert "/insert/source_object_id" in locs  # cutout without a source


def test_missing_sub_object_is_reported_by_the_model_pass():
    data = json.loads(good_plan().model_dump_json())
    data["control"] = None
    plan, problems = validate_plan(data)
    assert plan is None
    assert any("'control' is null; it is required" in p.message for p in problems)
