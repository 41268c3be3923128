"""Prompt-regression corpus on the offline planner: the rates are computed, printed, asserted.

Given the described scenes of tests/data/prompt_corpus.yaml (one synthetic, the others real
photos with their boxes), when each sentence is planned offline, then the task type, targets,
direction and property ranges match at the rates issue 13 sets -- on the dev part (tuned on)
and on the test part (written before the resolver changed, never tuned on) -- every plan
validates, and out-of-scope sentences come back 'unsupported' with a reason.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from physlayer_agent.planning.grading import load_corpus as load
from physlayer_agent.planning.grading import score_plan, summarize
from physlayer_agent.planning.rule_planner import plan_instruction
from physlayer_agent.schema import Scene

CORPUS = Path(__file__).parent / "data" / "prompt_corpus.yaml"


def load_corpus() -> tuple[dict[str, Scene], list[dict]]:
    c = load(CORPUS)
    return c.scenes, c.cases


def grade(split: str):
    c = load(CORPUS)
    scores = []
    for case in c.split(split):
        res = plan_instruction(c.scenes[case["scene"]], case["text"] or "")
        scores.append(score_plan(case, res.plan, res.unsupported, c.scenes[case["scene"]]))
    return summarize(scores)


def test_corpus_is_big_enough():
    c = load(CORPUS)
    assert c.version == 1
    assert len(c.cases) >= 200 and len({x["scene"] for x in c.cases}) >= 12
    assert len({x["id"] for x in c.cases}) == len(c.cases)
    test = [x for x in c.split("test") if x["task"] != "unsupported"]
    assert len(test) >= 80
    assert len([x for x in c.cases if x["task"] == "unsupported"]) >= 5


@pytest.mark.parametrize("split,floor", [("dev", 0.95), ("test", 0.95)])
def test_offline_planner_meets_the_corpus_rates(split, floor, capsys):
    s = grade(split)
    with capsys.disabled():
        print(
            f"\ncorpus {split}: task {s['task']:.1%}, targets {s['targets']:.1%}, direction {s['direction']:.1%} "
            f"({s['direction_n']}), properties {s['properties']:.1%}, refusals {s['refused_ok']:.1%} "
            f"({s['n']} instructions, {s['out_of_scope']} out of scope)"
        )
        for f in s["failures"]:
            print("  miss:", f)
    assert s["task"] >= floor and s["targets"] >= floor
    assert s["direction"] >= 0.90
    assert s["valid"] == 1.0, "every plan must validate"
    assert s["refused_ok"] == 1.0
    assert s["properties"] >= 0.9


@pytest.mark.parametrize("text", ["push the cup", "make the cup melt", "", "what is this?", "push the elephant"])
def test_unsupported_says_why(text):
    scenes, _ = load_corpus()
    res = plan_instruction(scenes["tabletop"], text)
    assert res.plan is None
    assert res.unsupported.startswith("unsupported: ")
    assert len(res.unsupported) > 25


def test_ambiguity_names_the_candidates_and_phrases_that_tell_them_apart():
    scenes, _ = load_corpus()
    res = plan_instruction(scenes["tabletop"], "push the cup")
    assert "cup_0" in res.unsupported and "cup_1" in res.unsupported
    assert "'the left cup' (cup_0)" in res.unsupported and "'the right cup' (cup_1)" in res.unsupported


def test_adverbs_scale_the_speed():
    from physlayer_agent.planning.grading import speed_of

    scenes, _ = load_corpus()
    s = scenes["tabletop"]
    gentle = speed_of(plan_instruction(s, "gently push the book to the right").plan, "book_0")
    plain = speed_of(plan_instruction(s, "push the book to the right").plan, "book_0")
    hard = speed_of(plan_instruction(s, "push the book hard to the right").plan, "book_0")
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
