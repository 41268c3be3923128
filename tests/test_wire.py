"""Wire schemas: each provider's rules hold on every node, and nothing is lost silently."""

from __future__ import annotations

import json

import pytest
from builders import good_plan
from jsonschema import Draft202012Validator

from physlayer_agent.errors import UserError
from physlayer_agent.schema import AnimationPlan
from physlayer_agent.schema.registry import json_schema
from physlayer_agent.schema.wire import WIRE_PROVIDERS, normalize_reply, wire_schema

PROVIDERS = sorted(WIRE_PROVIDERS)
FORBIDDEN_LOGIC = {"allOf", "not", "if", "then", "else"}
BOUNDS = {"minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "multipleOf"}


def nodes(schema, path=""):
    """Every sub-schema with its pointer."""
    if isinstance(schema, dict):
        yield path, schema
        for k, v in schema.items():
            if k in ("properties", "$defs"):
                for name, sub in v.items():
                    yield from nodes(sub, f"{path}/{k}/{name}")
            elif k in ("items", "additionalItems"):
                yield from nodes(v, f"{path}/{k}")
            elif k == "anyOf":
                for i, sub in enumerate(v):
                    yield from nodes(sub, f"{path}/anyOf/{i}")


@pytest.fixture(params=PROVIDERS)
def wire(request):
    return wire_schema("plan", request.param)


def test_every_object_is_closed(wire):
    objects = [(p, n) for p, n in nodes(wire.schema) if "properties" in n]
    assert len(objects) >= 8
    for p, n in objects:
        assert n.get("additionalProperties") is False, p


def test_every_property_is_required(wire):
    for p, n in nodes(wire.schema):
        if "properties" in n:
            assert set(n["required"]) == set(n["properties"]), p


def test_optional_fields_become_nullable(wire):
    canonical = json_schema("plan")
    optional = set(canonical["properties"]) - set(canonical.get("required", []))
    assert "insert" in optional and "rationale" in optional
    validator = Draft202012Validator(wire.schema)
    for key in optional:
        sub = {"$defs": wire.schema.get("$defs", {}), **wire.schema["properties"][key]}
        assert Draft202012Validator(sub).is_valid(None), f"{key} should accept null on the {wire.provider} wire"
    assert validator is not None


def test_no_logic_keywords(wire):
    for p, n in nodes(wire.schema):
        assert not (FORBIDDEN_LOGIC & set(n)), p


def test_no_numeric_bounds_but_ranges_are_described(wire):
    for p, n in nodes(wire.schema):
        assert not (BOUNDS & set(n)), p
    text = json.dumps(wire.schema)
    assert "0.1 to 10" in text  # mass range stated in words
    mass = [n for p, n in nodes(wire.schema) if p.endswith("/properties/mass_kg")][0]
    assert ">= 0.1" in mass["description"] and "<= 10" in mass["description"]


def test_stripped_keywords_are_reported(wire):
    stripped = {(s.path, s.keyword) for s in wire.stripped}
    assert ("/$defs/ObjectPhysics/properties/mass_kg", "minimum") in stripped
    assert ("/$defs/ObjectPhysics/properties/mass_kg", "maximum") in stripped
    assert any(k == "default" for _, k in stripped)


def test_wire_schema_is_valid_and_accepts_a_full_plan(wire):
    Draft202012Validator.check_schema(wire.schema)
    full = json.loads(good_plan().model_dump_json())  # every key present, None as null
    errors = list(Draft202012Validator(wire.schema).iter_errors(full))
    assert not errors, [e.message for e in errors[:3]]


def test_wire_schema_rejects_a_missing_key(wire):
    full = json.loads(good_plan().model_dump_json())
    del full["rationale"]
    assert not Draft202012Validator(wire.schema).is_valid(full)


def test_openai_keeps_refs_and_a_closed_object_root():
    w = wire_schema("plan", "openai")
    assert w.schema["type"] == "object" and "$defs" in w.schema
    refs = [n["$ref"] for _, n in nodes(w.schema) if "$ref" in n]
    assert refs and all(r.split("/")[-1] in w.schema["$defs"] for r in refs)


@pytest.mark.parametrize("provider", ["gemini", "json"])
def test_inlining_providers_have_no_references(provider):
    w = wire_schema("plan", provider)
    text = json.dumps(w.schema)
    assert "$ref" not in text and "$defs" not in text


def test_gemini_orders_properties():
    w = wire_schema("plan", "gemini")
    for p, n in nodes(w.schema):
        if "properties" in n:
            assert n["propertyOrdering"] == list(n["properties"]), p


def test_unknown_provider_is_a_user_error():
    with pytest.raises(UserError, match="unknown wire provider 'mistral'; known: "):
        wire_schema("plan", "mistral")


def test_normalize_reply_turns_wire_nulls_into_defaults():
    reply = json.loads(good_plan().model_dump_json())
    reply["objects"][0]["angular_velocity"] = None  # wire: nullable, canonical: float with default
    reply["objects"][0]["initial_velocity"] = None
    reply["simulation"]["substeps"] = None
    plan = AnimationPlan.model_validate(normalize_reply(reply))
    assert plan.objects[0].angular_velocity == 0.0
    assert plan.simulation.substeps == 8
    assert plan.insert is None  # a canonical null stays null
