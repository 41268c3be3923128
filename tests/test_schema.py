"""The contract: canonical schemas are valid Draft 2020-12, round-trip, and do not drift."""

from __future__ import annotations

import json

import pytest
from builders import good_plan, scene_with
from jsonschema import Draft202012Validator

from physlayer_agent.schema import AnimationPlan, CheckReport, Scene, Trajectory
from physlayer_agent.schema.registry import DIALECT, MODELS, committed_schema, json_schema, schema_names


@pytest.mark.parametrize("name", schema_names())
def test_canonical_schema_is_valid_draft_2020_12(name):
    schema = json_schema(name)
    assert schema["$schema"] == DIALECT
    Draft202012Validator.check_schema(schema)  # raises on an invalid schema


@pytest.mark.parametrize("name", schema_names())
def test_committed_schema_files_match_the_models(name):
    # Regenerate with: python -m physlayer_agent.schema.registry
    assert committed_schema(name) == json_schema(name), f"schema/json/{name}.json drifted from the model"


def test_every_model_is_registered():
    assert {"scene", "plan", "trajectory", "checks"} <= set(MODELS)


def test_plan_round_trips_through_json():
    plan = good_plan()
    again = AnimationPlan.model_validate_json(plan.model_dump_json())
    assert again == plan
    # and the JSON a model dumps validates against its own canonical schema
    Draft202012Validator(json_schema("plan")).validate(json.loads(plan.model_dump_json()))


def test_scene_round_trips_and_validates():
    scene = scene_with("cup", "book")
    data = json.loads(scene.model_dump_json())
    Draft202012Validator(json_schema("scene")).validate(data)
    assert Scene.model_validate(data) == scene


def test_trajectory_and_checks_round_trip():
    traj = Trajectory.model_validate({
        "width": 64, "height": 48, "dt": 1 / 30, "substeps": 8, "steps": 1, "fps": 30, "px_per_m": 100,
        "gravity_px_s2": 981,
        "tracks": [{"id": "cup", "origin": {"x": 10, "y": 10}, "z0": 2.0, "mass_kg": 0.3}],
        "frames": [{"index": 0, "step": 0, "time_s": 0, "objects": [
            {"id": "cup", "x": 10, "y": 10, "angle": 0, "z": 2.0, "scale": 1, "layer": 0}]}],
    })
    assert Trajectory.model_validate_json(traj.model_dump_json()) == traj
    assert traj.path("cup")[0].x == 10
    rep = CheckReport(passed=False, violations=[{"check": "explosion", "object_id": "cup", "frame": 3,
                                                 "observed": 120.0, "allowed": "<= 50 m/s", "hint": "lower the impulse"}])
    assert CheckReport.model_validate_json(rep.model_dump_json()) == rep
    fb = rep.violations[0].feedback()
    assert fb == {"loc": "objects[cup]", "msg": "explosion at frame 3: lower the impulse", "observed": 120.0, "allowed": "<= 50 m/s",
                  "check": "explosion"}


def test_scene_rejects_duplicate_object_ids():
    scene = scene_with("cup")
    data = json.loads(scene.model_dump_json())
    data["objects"].append(data["objects"][0])
    with pytest.raises(ValueError, match="duplicate object id 'cup'"):
        Scene.model_validate(data)


@pytest.mark.parametrize("field,value", [("mass_kg", 0.09), ("mass_kg", 10.01), ("friction", 0.05),
                                         ("friction", 1.01), ("elasticity", 0.95), ("elasticity", 0.0)])
def test_paper_ranges_are_enforced(field, value):
    data = json.loads(good_plan().model_dump_json())
    data["objects"][0][field] = value
    with pytest.raises(ValueError, match=field):
        AnimationPlan.model_validate(data)


def test_task_type_needs_its_sub_object_and_another_task_may_come_along():
    data = json.loads(good_plan().model_dump_json())
    data["control"] = None
    with pytest.raises(ValueError, match="'control' is null; it is required"):
        AnimationPlan.model_validate(data)
    data = json.loads(good_plan().model_dump_json())
    data["remove"] = {"object_ids": ["book"]}  # a follow-up's "also remove the book"
    plan = AnimationPlan.model_validate(data)
    assert plan.task_type == "control" and plan.remove.object_ids == ["book"]
