"""Rendered prompts are snapshot-tested: a change to a template, the scene summary or a wire
schema shows up here in review. ``PHYSLAYER_UPDATE_SNAPSHOTS=1`` rewrites the snapshots."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from test_planning_corpus import load_corpus

from physlayer_agent.planning.prompt import PROMPT_VERSION, messages_hash, render_messages, render_repair, scene_summary
from physlayer_agent.schema import Violation
from physlayer_agent.schema.wire import wire_schema

SNAP = Path(__file__).parent / "__snapshots__" / "planning"


def _text(messages) -> str:
    return "".join(f"=== {m.role} ===\n{m.content}" for m in messages)


def check_snapshot(name: str, text: str) -> None:
    path = SNAP / f"{name}.txt"
    if os.environ.get("PHYSLAYER_UPDATE_SNAPSHOTS") == "1" or not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        if os.environ.get("PHYSLAYER_UPDATE_SNAPSHOTS") != "1":
            pytest.fail(f"snapshot {path.name} was missing and has been written; review and commit it")
        return
    want = path.read_text(encoding="utf-8")
    assert text == want, f"rendered prompt {name} changed; if intended, rerun with PHYSLAYER_UPDATE_SNAPSHOTS=1 and review"


@pytest.fixture(scope="module")
def scenes():
    return load_corpus()[0]


@pytest.mark.parametrize("provider", ["openai", "gemini", "json"])
def test_plan_prompt_snapshot(provider, scenes):
    msgs = render_messages(scenes["coffee"], "push the cup to the left", wire_schema("plan", provider))
    check_snapshot(f"plan_{PROMPT_VERSION}_{provider}_coffee", _text(msgs))


def test_repair_prompt_snapshot(scenes):
    wire = wire_schema("plan", "openai")
    base = render_messages(scenes["tabletop"], "push the red ball to the right", wire)
    probs = [
        {"loc": "/objects/0/mass_kg", "msg": "50 is greater than the maximum of 10.0", "observed": 50, "allowed": "0.1 to 10.0"},
        Violation(check="left_frame", object_id="ball_0", frame=33, observed="(-5.1, 393.8) px",
                  allowed="inside the picture", hint="lower its speed or set simulation.allow_leave_frame").feedback(),
    ]
    msgs = render_repair(base, '{"task_type": "control"}', probs, 1, 3, "physics")
    check_snapshot(f"repair_{PROMPT_VERSION}_tabletop", _text(msgs[2:]))


def test_json_wire_carries_the_schema_and_native_wires_do_not(scenes):
    s = scenes["coffee"]
    native = render_messages(s, "push the cup", wire_schema("plan", "openai"))[0].content
    inline = render_messages(s, "push the cup", wire_schema("plan", "json"))[0].content
    assert '"additionalProperties":false' in inline and "additionalProperties" not in native
    assert "attached to this request" in native


def test_summary_is_compact_and_has_what_a_planner_needs(scenes):
    s = scene_summary(scenes["tabletop"])
    o = s["objects"][0]
    assert set(o) >= {"id", "label", "box", "depth", "layer", "movable"}
    assert "mask" not in o and s["view"] == "side" and s["image"] == {"width": 640, "height": 480}
    assert s["supports"][0]["kind"] == "table"


def test_repair_keeps_only_the_last_attempt_and_caps_feedback(scenes):
    wire = wire_schema("plan", "openai")
    base = render_messages(scenes["tabletop"], "push the red ball", wire)
    probs = [{"loc": f"/objects/{i}/mass_kg", "msg": "too big", "observed": 99} for i in range(30)]
    msgs = render_repair(base, "{}", probs, 2, 3, "schema")
    assert len(msgs) == 4 and msgs[:2] == base
    assert msgs[3].content.count('"loc"') == 12 and "and 18 more" in msgs[3].content
    assert messages_hash(msgs) != messages_hash(base)
