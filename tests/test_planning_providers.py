"""The real SDKs (openai, anthropic, google-genai) against loopback servers in their API shape.

Given a fake server on 127.0.0.1 that answers like the provider, when the agent loop runs
through the official SDK, then the request the SDK sends carries the model, the messages and
the provider's wire schema; a scripted conversation (out of range -> violates physics ->
good) ends in a valid plan on attempt 3 with the feedback text in the prompts; transport
errors back off and are never shown to the model.
"""

from __future__ import annotations

import json

import pytest
from test_planning_corpus import load_corpus

from physlayer_agent.errors import UserError
from physlayer_agent.planning import Budget, Settings, plan_scene
from physlayer_agent.planning.providers import TransportError
from physlayer_agent.planning.rule_planner import plan_instruction
from physlayer_agent.schema import CheckReport, Violation
from physlayer_agent.schema.wire import wire_schema
from physlayer_agent.testing.fake_llm import FakeLLMServer, Scripted

SHAPES = ["openai", "anthropic", "gemini"]
INSTRUCTION = "push the red ball to the right"
SPEED_LIMIT = 5.0


@pytest.fixture(scope="module")
def scene():
    return load_corpus()[0]["tabletop"]


def script(scene) -> tuple[str, str, str]:
    """(mass out of range, too fast for the checks, good) -- the same plan three ways."""
    good = plan_instruction(scene, INSTRUCTION).plan.model_dump(mode="json")
    bad = json.loads(json.dumps(good))
    bad["objects"][0]["mass_kg"] = 50
    fast = json.loads(json.dumps(good))
    fast["control"]["actions"][0]["vector"]["x"] = 20.0
    return json.dumps(bad), json.dumps(fast), json.dumps(good)


def speed_checks(plan):
    """Stand-in for physics: a speed limit, reported the way physics reports violations."""
    viol = []
    for a in plan.control.actions if plan.control else []:
        if a.kind == "velocity" and a.vector.norm() > SPEED_LIMIT:
            viol.append(Violation(check="explosion", object_id=a.object_id, frame=3, observed=round(a.vector.norm(), 3),
                                  allowed=f"<= {SPEED_LIMIT:g} m/s", hint="lower the velocity action"))
    return CheckReport(passed=not viol, violations=viol, checks_run=["explosion"])


def turns(shape: str, body: dict) -> list[tuple[str, str]]:
    """The conversation as the SDK put it on the wire, normalised to (role, text)."""
    if shape == "openai":
        return [(m["role"], m["content"]) for m in body["messages"]]
    if shape == "anthropic":
        return [("system", body["system"])] + [(m["role"], m["content"] if isinstance(m["content"], str)
                                                else m["content"][0]["text"]) for m in body["messages"]]
    sys_text = body["systemInstruction"]["parts"][0]["text"]
    return [("system", sys_text)] + [("assistant" if c["role"] == "model" else "user", c["parts"][0]["text"]) for c in body["contents"]]


def sent_schema(shape: str, body: dict) -> dict:
    if shape == "openai":
        rf = body["response_format"]
        assert rf["type"] == "json_schema" and rf["json_schema"]["strict"] is True and rf["json_schema"]["name"] == "plan"
        return rf["json_schema"]["schema"]
    if shape == "anthropic":
        assert body["output_config"]["format"]["type"] == "json_schema"
        return body["output_config"]["format"]["schema"]
    gc = body["generationConfig"]
    assert gc["responseMimeType"] == "application/json"
    return gc["responseJsonSchema"]


def sent_model(shape: str, req) -> str:
    return req.path.split("/models/")[1].split(":")[0] if shape == "gemini" else req.body["model"]


@pytest.mark.parametrize("shape", SHAPES)
def test_scripted_conversation_ends_valid_on_attempt_3(shape, scene):
    bad, fast, good = script(scene)
    with FakeLLMServer(shape, [bad, fast, good]) as srv:
        out, _, _ = plan_scene(scene, INSTRUCTION, provider=shape, model="test-model",
                               settings=Settings(base_url=srv.base_url), simulate=speed_checks)
        reqs = srv.requests
    assert out.status == "ok" and len(out.attempts) == 3
    assert out.plan.control.actions[0].vector.x < SPEED_LIMIT
    assert [a.stage for a in out.attempts] == ["schema", "physics", "ok"]
    assert len(reqs) == 3
    # what the SDK actually sent: model, schema, messages
    for r in reqs:
        assert sent_model(shape, r) == "test-model"
        assert sent_schema(shape, r.body) == wire_schema("plan", shape).schema
    first = turns(shape, reqs[0].body)
    assert [role for role, _ in first] == ["system", "user"]
    assert "AnimationPlan" in first[0][1] and "mass_kg 0.1 to 10" in first[0][1]
    assert '"ball_0"' in first[1][1] and f'Instruction: "{INSTRUCTION}"' in first[1][1]
    # attempt 2: base prompt + the bad reply + its schema problem
    second = turns(shape, reqs[1].body)
    assert [role for role, _ in second] == ["system", "user", "assistant", "user"]
    assert second[:2] == first and json.loads(second[2][1])["objects"][0]["mass_kg"] == 50
    fb = second[3][1]
    assert "attempt 1 of 3" in fb and '"loc": "/objects/0/mass_kg"' in fb and '"observed": 50' in fb and "0.1 to 10" in fb
    assert "http" not in fb.lower()
    # attempt 3: base prompt + only the last (too fast) reply + its physics violation; no full history
    third = turns(shape, reqs[2].body)
    assert [role for role, _ in third] == ["system", "user", "assistant", "user"]
    assert json.loads(third[2][1])["control"]["actions"][0]["vector"]["x"] == 20.0
    fb3 = third[3][1]
    assert "attempt 2 of 3" in fb3 and "physics checks" in fb3
    assert '"loc": "objects[ball_0]"' in fb3 and "explosion at frame 3" in fb3 and '"allowed": "<= 5 m/s"' in fb3
    assert "mass_kg" not in fb3 and '"mass_kg": 50' not in json.dumps(third)


@pytest.mark.parametrize("shape,status", [("openai", 503), ("openai", 429), ("anthropic", 529), ("gemini", 503)])
def test_transport_errors_back_off_and_are_not_shown(shape, status, scene):
    _, _, good = script(scene)
    slept: list[float] = []
    with FakeLLMServer(shape, [Scripted(status=status), Scripted(status=status), good]) as srv:
        out, _, _ = plan_scene(scene, INSTRUCTION, provider=shape, settings=Settings(base_url=srv.base_url),
                               budget=Budget(backoff_s=0.25), sleep=slept.append)
        bodies = [r.body for r in srv.requests]
    assert out.status == "ok" and len(out.attempts) == 1 and out.attempts[0].transport_retries == 2
    assert slept == [0.25, 0.5]
    assert bodies[0] == bodies[1] == bodies[2]  # the failure never reached the prompt


def test_transport_gives_up_after_the_retry_budget(scene):
    slept: list[float] = []
    with FakeLLMServer("openai", [Scripted(status=500)] * 5) as srv:
        with pytest.raises(TransportError, match="gave up after 3 tries"):
            plan_scene(scene, INSTRUCTION, provider="openai", settings=Settings(base_url=srv.base_url),
                       budget=Budget(transport_retries=2, backoff_s=0.1), sleep=slept.append)
    assert slept == [0.1, 0.2]


def test_client_errors_stop_at_once(scene):
    with FakeLLMServer("openai", [Scripted(status=401)]) as srv:
        with pytest.raises(UserError, match="HTTP 401"):
            plan_scene(scene, INSTRUCTION, provider="openai", settings=Settings(base_url=srv.base_url), sleep=lambda s: None)
        assert len(srv.requests) == 1


def test_missing_key_names_the_variable(scene, monkeypatch):
    for var in ("OPENAI_API_KEY", "OPENAI_BASE_URL", "ANTHROPIC_API_KEY", "ANTHROPIC_BASE_URL", "GEMINI_API_KEY",
                "GOOGLE_API_KEY", "GEMINI_BASE_URL"):
        monkeypatch.delenv(var, raising=False)
    for shape, var in [("openai", "OPENAI_API_KEY"), ("anthropic", "ANTHROPIC_API_KEY"), ("gemini", "GEMINI_API_KEY")]:
        with pytest.raises(UserError, match=var):
            plan_scene(scene, INSTRUCTION, provider=shape)


def test_token_budget_stops_the_loop(scene):
    bad, fast, good = script(scene)
    with FakeLLMServer("openai", [Scripted(bad, input_tokens=900, output_tokens=200), fast, good]) as srv:
        out, _, _ = plan_scene(scene, INSTRUCTION, provider="openai", settings=Settings(base_url=srv.base_url),
                               budget=Budget(max_tokens=1000), simulate=speed_checks)
    assert out.status == "budget" and len(out.attempts) == 1 and "token budget" in out.reason


def test_wall_time_budget_stops_the_loop(scene):
    bad, fast, good = script(scene)
    ticks = iter([0.0, 0.0, 0.0, 10.0, 10.0, 10.0])
    with FakeLLMServer("openai", [bad, fast, good]) as srv:
        from physlayer_agent.planning.loop import run_loop
        from physlayer_agent.planning.providers import get_provider

        out = run_loop(scene, INSTRUCTION, get_provider("openai"), Settings(base_url=srv.base_url),
                       Budget(max_wall_s=5.0), speed_checks, clock=lambda: next(ticks, 10.0))
    assert out.status == "budget" and len(out.attempts) == 1 and "wall-time" in out.reason
