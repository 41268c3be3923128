"""The agent loop on run folders: plan.json + transcript.jsonl, replayed cassettes, the CLI,
and the end-to-end loop with the real physics stage."""

from __future__ import annotations

import importlib
import json
import os
from pathlib import Path

import numpy as np
import pytest
from test_planning_corpus import load_corpus
from test_planning_providers import INSTRUCTION, script, speed_checks, turns

from physlayer_agent import cli
from physlayer_agent.planning import Settings, plan_run, plan_scene
from physlayer_agent.planning.loop import parse_reply
from physlayer_agent.planning.providers import get_provider
from physlayer_agent.planning.providers.callable import CallableProvider
from physlayer_agent.planning.providers.replay import ReplayMiss, ReplayProvider
from physlayer_agent.planning.rule_planner import plan_instruction
from physlayer_agent.rundir import RunDir
from physlayer_agent.schema import AnimationPlan
from physlayer_agent.schema.validate import validate_plan
from physlayer_agent.testing.fake_llm import FakeLLMServer

CASSETTES = Path(__file__).parent / "cassettes"
NOTE = ("Recorded from the loopback fake server (physlayer_agent.testing.fake_llm) through the real SDK: scripted "
        "replies, not a real model. Re-record with PHYSLAYER_RECORD=1 pytest tests/test_planning_loop.py.")


def has_physics() -> bool:
    try:
        return hasattr(importlib.import_module("physlayer_agent.physics"), "simulate_run")
    except ImportError:
        return False


@pytest.fixture(scope="module")
def scenes():
    return load_corpus()[0]


def write_run(path: Path, scene) -> RunDir:
    """A run folder for a hand-written scene: scene.json + a mask per object box (an ellipse
    for round things, a rectangle otherwise: an elliptic cup would rock and roll away)."""
    import cv2

    run = RunDir(path)
    run.write_json("scene.json", scene)
    H, W = scene.image.height, scene.image.width
    for o in scene.objects:
        m = np.zeros((H, W), np.uint8)
        b = o.box
        if o.shape == "round":
            cv2.ellipse(m, (int((b.x0 + b.x1) / 2), int((b.y0 + b.y1) / 2)),
                        (max(1, int(b.width / 2) - 1), max(1, int(b.height / 2) - 1)), 0, 0, 360, 255, -1)
        else:
            m[int(b.y0):int(b.y1), int(b.x0):int(b.x1)] = 255
        run.write_image(o.mask, m)
    return run


def events(run: RunDir) -> list[dict]:
    return [json.loads(line) for line in run.file("transcript.jsonl").read_text().splitlines()]


# -- replay ---------------------------------------------------------------------------
def _cassette(shape: str, scene) -> Path:
    path = CASSETTES / f"plan_{shape}_tabletop.json"
    if os.environ.get("PHYSLAYER_RECORD") == "1" or not path.exists():
        bad, fast, good = script(scene)
        with FakeLLMServer(shape, [bad, fast, good]) as srv:
            rec = ReplayProvider(path, stands_for=shape, live=get_provider(shape), record=True, note=NOTE)
            out, _, _ = plan_scene(scene, INSTRUCTION, provider=rec, model="fake-model",
                                   settings=Settings(base_url=srv.base_url), simulate=speed_checks)
        assert out.status == "ok" and len(out.attempts) == 3
    return path


@pytest.mark.parametrize("shape", ["openai", "anthropic", "gemini"])
def test_cassette_replays_the_three_attempt_conversation(shape, scenes):
    path = _cassette(shape, scenes["tabletop"])
    data = json.loads(path.read_text())
    assert "fake server" in data["note"] and data["provider"] == shape and len(data["entries"]) == 3
    rp = ReplayProvider(path, stands_for=shape, record=False)
    out, _, _ = plan_scene(scenes["tabletop"], INSTRUCTION, provider=rp, model="fake-model", simulate=speed_checks)
    assert out.status == "ok" and len(out.attempts) == 3
    assert rp.unused() == []


def test_replay_key_miss_says_re_record(scenes):
    rp = ReplayProvider(_cassette("openai", scenes["tabletop"]), stands_for="openai", record=False)
    with pytest.raises(ReplayMiss, match="prompt changed; re-record with PHYSLAYER_RECORD=1"):
        plan_scene(scenes["tabletop"], "push the red ball to the left", provider=rp, model="fake-model")
    with pytest.raises(ReplayMiss):  # the model is part of the key too
        plan_scene(scenes["tabletop"], INSTRUCTION, provider=rp, model="another-model")


def test_replay_flags_unused_recordings(scenes):
    rp = ReplayProvider(_cassette("openai", scenes["tabletop"]), stands_for="openai", record=False)
    out, _, _ = plan_scene(scenes["tabletop"], INSTRUCTION, provider=rp, model="fake-model", max_attempts=1)
    assert out.status == "failed" and len(out.attempts) == 1
    assert len(rp.unused()) == 2


# -- run folders, transcripts ------------------------------------------------------------
def test_plan_run_writes_plan_and_transcript(tmp_path, scenes):
    run = write_run(tmp_path / "run", scenes["tabletop"])
    res = plan_run(run, "gently push the left cup to the left", simulate=False)
    assert res.ok and res.attempts == 1 and res.plan_path == run.file("plan.json")
    plan, probs = validate_plan(run.file("plan.json"), scenes["tabletop"])
    assert plan is not None and not probs and plan.targets == ["cup_0"]
    ev = events(run)
    assert [e["event"] for e in ev] == ["start", "attempt", "end"]
    att = ev[1]
    assert len(att["prompt_sha256"]) == 64 and att["stage"] == "ok" and json.loads(att["reply"])["task_type"] == "control"
    assert {"usage", "elapsed_s", "problems", "checks"} <= set(att)
    assert ev[0]["prompt_version"] == "v1" and ev[-1]["status"] == "ok"
    assert "plan.json" in run.manifest()["artifacts"] and "transcript.jsonl" in run.manifest()["artifacts"]


def test_unsupported_writes_no_plan(tmp_path, scenes):
    run = write_run(tmp_path / "run", scenes["coffee"])
    res = plan_run(run, "make the cup melt", simulate=False)
    assert res.status == "unsupported" and res.plan is None and "rigid" in res.unsupported
    assert not run.exists("plan.json") and events(run)[-1]["status"] == "unsupported"


def test_bad_input_is_a_user_error(tmp_path, scenes):
    from physlayer_agent.errors import UserError

    run = write_run(tmp_path / "run", scenes["coffee"])
    with pytest.raises(UserError, match="instruction is empty"):
        plan_run(run, "   ")
    with pytest.raises(UserError, match="at most 2000"):
        plan_run(run, "push " * 500)
    with pytest.raises(UserError, match="max-attempts 0 is outside 1 to 20"):
        plan_run(run, "push the cup to the left", max_attempts=0)
    with pytest.raises(UserError, match="scene.json"):
        plan_run(RunDir(tmp_path / "empty"), "push the cup")
    assert not run.exists("plan.json")


def test_callable_provider_gets_the_schema_in_the_prompt(scenes):
    seen = []

    def fn(messages):
        seen.append(messages)
        return "```json\n" + plan_instruction(scenes["coffee"], "push the cup to the left").plan.model_dump_json() + "\n```"

    out, _, _ = plan_scene(scenes["coffee"], "push the cup to the left", provider=CallableProvider(fn))
    assert out.status == "ok" and '"additionalProperties":false' in seen[0][0]["content"]


def test_parse_reply_accepts_fences_and_prose():
    assert parse_reply('```json\n{"a": 1}\n```') == {"a": 1}
    assert parse_reply('Here you go: {"a": 1} hope it helps') == {"a": 1}
    with pytest.raises(ValueError):
        parse_reply("no json here")


def test_non_json_reply_is_fed_back(scenes):
    good = plan_instruction(scenes["coffee"], "push the cup to the left").plan.model_dump_json()
    replies = iter(["I think the cup should move left.", good])
    seen = []

    def fn(messages):
        seen.append(messages)
        return next(replies)

    out, _, _ = plan_scene(scenes["coffee"], "push the cup to the left", provider=CallableProvider(fn))
    assert out.status == "ok" and len(out.attempts) == 2 and out.attempts[0].stage == "parse"
    assert "reply is not JSON" in seen[1][-1]["content"] and seen[1][-2]["content"].startswith("I think")


# -- CLI ----------------------------------------------------------------------------------
def test_cli_plan_json_and_exit_codes(tmp_path, scenes, capsys):
    run = write_run(tmp_path / "run", scenes["tabletop"])
    assert cli.main(["plan", str(run.path), "push the blue book away from the camera", "--no-simulate", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "ok" and out["targets"] == ["book_0"] and out["attempts"] == 1
    assert AnimationPlan.model_validate_json(run.file("plan.json").read_text()).task_type == "control"
    assert cli.main(["plan", str(run.path), "push the cup", "--no-simulate"]) == 2
    err = capsys.readouterr().err
    assert "ambiguous" in err and "cup_0" in err
    assert cli.main(["plan", str(tmp_path / "nope"), "push the cup"]) == 2
    assert "no such run folder" in capsys.readouterr().err
    assert cli.main(["plan", str(run.path), "push the ball", "--max-attempts", "99"]) == 2


@pytest.mark.skipif(os.environ.get("PHYSLAYER_RECORD") == "1", reason="the CLI replays; recording is the cassette tests' job")
def test_cli_replay_provider(tmp_path, scenes, capsys):
    run = write_run(tmp_path / "run", scenes["tabletop"])
    cas = _cassette("openai", scenes["tabletop"])
    # the cassette's third reply is valid; replaying without simulation stops at the first schema error
    rc = cli.main(["plan", str(run.path), INSTRUCTION, "--provider", "replay", "--cassette", str(cas),
                   "--model", "fake-model", "--no-simulate", "--max-attempts", "3"])
    # attempt 2 (too fast for the scripted checks) passes without them, so it ends on attempt 2
    assert rc == 0
    assert [e["stage"] for e in events(run) if e["event"] == "attempt"] == ["schema", "ok"]


# -- end to end with the real physics stage ----------------------------------------------
@pytest.mark.skipif(not has_physics(), reason="physics stage not installed")
def test_end_to_end_scripted_llm_with_real_physics(tmp_path, scenes):
    scene = scenes["tabletop"]
    run = write_run(tmp_path / "run", scene)
    good = plan_instruction(scene, "gently push the left cup to the left").plan.model_dump(mode="json")
    bad = json.loads(json.dumps(good))
    bad["objects"][0]["mass_kg"] = 50
    wild = json.loads(json.dumps(good))
    wild["control"]["actions"][0]["vector"]["x"] = -45.0  # far too fast: off the picture, implausible speed
    with FakeLLMServer("openai", [json.dumps(bad), json.dumps(wild), json.dumps(good)]) as srv:
        res = plan_run(run, "gently push the left cup to the left", provider="openai",
                       settings=Settings(base_url=srv.base_url))
        reqs = srv.requests
    assert res.ok and res.attempts == 3 and res.simulated and res.report.passed
    stages = [e["stage"] for e in events(run) if e["event"] == "attempt"]
    assert stages == ["schema", "physics", "ok"]
    phys = [e for e in events(run) if e["event"] == "attempt"][1]
    checks = {v["check"] for v in phys["checks"]["violations"]}
    assert checks & {"left_frame", "explosion", "energy_gain", "penetration"}
    fb = turns("openai", reqs[2].body)[-1][1]
    assert "simulating it broke the physics checks" in fb and any(c in fb for c in checks)
    assert run.exists("trajectory.json") and run.exists("checks.json") and run.exists("plan.json")


@pytest.mark.skipif(not has_physics(), reason="physics stage not installed")
def test_offline_planner_with_real_physics(tmp_path, scenes):
    ok = 0
    cases = [("tabletop", "gently push the left cup to the left"), ("tabletop", "remove the book"),
             ("coffee", "spin the saucer clockwise"), ("rocket", "launch the rocket"),
             ("tabletop", "pull the book toward the camera")]
    for i, (name, text) in enumerate(cases):
        run = write_run(tmp_path / f"run{i}", scenes[name])
        res = plan_run(run, text)
        assert res.status in ("ok", "failed") and res.simulated
        ok += res.ok
        if res.ok:
            assert res.report.passed and run.exists("plan.json")
        else:  # the outcome checks name what the user would miss, with the numbers
            assert {v.check for v in res.report.violations} == {"asked_motion"}
        if res.attempts > 1:
            assert [e for e in events(run) if e["event"] == "attempt"][1]["feedback_sent"] > 0
    # The offline pull moves the book a few mm toward the camera (scale 1.002): the outcome
    # check (>= 5 % of the image along -z) calls it FROZEN; depth forces are the planner issue's.
    assert ok >= len(cases) - 1


def test_cli_exit_3_when_physics_keeps_failing(tmp_path, scenes, capsys, monkeypatch):
    from types import SimpleNamespace

    import physlayer_agent.planning as planning
    from physlayer_agent.schema import CheckReport, Violation

    def always_fails(run, plan):
        v = Violation(check="penetration", object_id=plan.targets[0], frame=5, observed=9.0, allowed="<= 2 px", hint="slower")
        report = CheckReport(passed=False, violations=[v], checks_run=["penetration"])
        return SimpleNamespace(trajectory=None, report=report)  # simulate_run's result, as far as planning reads it

    monkeypatch.setattr(planning, "physics_simulate_run", lambda: always_fails)
    run = write_run(tmp_path / "run", scenes["tabletop"])
    assert cli.main(["plan", str(run.path), "push the red ball to the right", "--max-attempts", "2"]) == 3
    err = capsys.readouterr().err
    assert "no plan passed after 2 attempt(s)" in err and "penetration at frame 5" in err
    # the best attempt (ties: the latest) is still written beside its checks
    assert json.loads(run.file("plan.json").read_text())["simulation"]["substeps"] == 16
    att = [e for e in events(run) if e["event"] == "attempt"]
    # the offline provider repaired attempt 1 as the checks advised: finer sub-steps
    assert json.loads(att[1]["reply"])["simulation"]["substeps"] == 16 and att[1]["feedback_sent"] == 1
