"""Corpus cassettes replay through each provider's interface and grade like live replies.

They were recorded through the official SDKs against the loopback stand-in server
(tools/record_corpus_cassettes.py), so what they pin is the wire format each SDK really
sends and parses; the scores are those of the plans in them (the offline planner's, there:
no model's judgement is measured without keys)."""

from __future__ import annotations

from pathlib import Path

import pytest

from physlayer_agent.planning import plan_scene
from physlayer_agent.planning.grading import load_corpus, score_plan
from physlayer_agent.planning.providers.replay import ReplayProvider

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("shape", ["openai", "anthropic", "gemini"])
def test_corpus_cassette_replays_and_grades(shape):
    c = load_corpus(ROOT / "tests" / "data" / "prompt_corpus.yaml")
    rec = ReplayProvider(ROOT / "tests" / "cassettes" / f"corpus_{shape}.json", stands_for=shape, record=False)
    picked = [x for x in c.split("test") if x["task"] != "unsupported"][: len(rec.data["entries"])]
    scores = []
    for case in picked:
        out, _, _ = plan_scene(c.scenes[case["scene"]], case["text"], provider=rec, model="stand-in", max_attempts=1)
        scores.append(score_plan(case, out.plan, out.unsupported, c.scenes[case["scene"]]))
    assert rec.unused() == []  # every recording is still asked for: the prompt did not drift
    assert len(scores) == 12 and sum(s.ok for s in scores) >= 11
