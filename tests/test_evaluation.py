"""physlayer eval: one corpus schema for planner regression and real-photo outcome runs.

Given the corpus files, when they are loaded, then both the version-1 form and the old
``entries`` form read, and a bad field is a clear error naming it. Given a case, when it runs,
then the result is a plain dict (a process pool can carry it). Given results with verdicts,
then the scorecard counts right-on-motion, agreement and false passes, and diffs against a
previous scorecard. And on a fast subset of tests/data/real_scenes.yaml, run now, no run
whose checks pass carries a verdict that names a failure.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from physlayer_agent import cli
from physlayer_agent.errors import UserError
from physlayer_agent.evaluation.built_scenes import BUILDERS, build
from physlayer_agent.evaluation.corpus import load_corpus
from physlayer_agent.evaluation.runner import run_case
from physlayer_agent.evaluation.scorecard import diff, totals, write_scorecard

DATA = Path(__file__).parent / "data"
REAL = DATA / "real_scenes.yaml"
# one real photo per view and built scenes of each task: the CI subset (the full corpus is
# `python tools/bench_eval.py`)
FAST = ["coffee-remove-spoon", "chelsea-drop-ball", "bookball-push-book", "candle-remove-blue"]


def test_both_corpus_files_load_and_the_old_form_becomes_plan_cases():
    old = load_corpus(DATA / "prompt_corpus.yaml")
    assert old.cases and all(c.kind == "plan" for c in old.cases)
    assert len({c.id for c in old.cases}) == len(old.cases)
    real = load_corpus(REAL)
    outcome = [c for c in real.cases if c.kind == "outcome"]
    assert len(outcome) >= 40 and len({c.scene for c in outcome}) >= 12
    assert {c.task for c in outcome} >= {"insert", "remove", "control"}
    assert {real.scenes[c.scene].view for c in outcome} == {"side", "top"}
    sources = {real.scenes[c.scene].photo.split(":")[0] for c in outcome}
    assert {"skimage", "sklearn", "built"} <= sources


def test_every_outcome_run_carries_a_verdict_judged_at_a_commit():
    real = load_corpus(REAL)
    for c in real.cases:
        assert c.verdict is not None and c.verdict_commit, f"{c.id}: no verdict (look at its sheet and record one)"
    # The share judged right on motion (target >= 90 %) is a benchmark figure, reported by
    # tools/bench_eval.py; here: every verdict names only failure words of the vocabulary.
    assert all(c.verdict == "right" or set(c.verdict) <= {"THROUGH", "FROZEN", "NONSENSE", "LEFT-FRAME", "REFUSED",
                                                          "WRONG-ORDER"} for c in real.cases)


@pytest.mark.parametrize("bad, words", [
    ({"version": 1, "scenes": {}, "cases": [{"id": "a", "scene": "nope", "text": "x"}]},
     "scene 'nope' is not in scenes"),
    ({"version": 1, "scenes": {"s": {"photo": "skimage:coffee"}},
      "cases": [{"id": "a", "scene": "s", "kind": "outcome", "verdict": ["WOBBLY"]}]}, "allowed 'right' or a list of"),
    ({"version": 2, "scenes": {}, "cases": []}, "version 2"),
    ({"version": 1, "scenes": {"s": {"photo": "skimage:coffee"}},
      "cases": [{"id": "a", "scene": "s", "kind": "conversation", "text": "push the cup"}]}, "1 to 3 follow-up turns"),
    ({"version": 1, "scenes": {"s": {"photo": "skimage:coffee"}},
      "cases": [{"id": "a", "scene": "s", "kind": "conversation", "text": "push the cup",
                 "turns": [{"text": "slower", "expect": {"quicker": True}}]}]}, "quicker"),
])
def test_a_bad_corpus_names_the_field(tmp_path, bad, words):
    import yaml

    p = tmp_path / "c.yaml"
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(UserError, match=words):
        load_corpus(p)
    assert cli.main(["eval", str(p), "-o", str(tmp_path / "out")]) == 2


def test_a_plan_case_is_one_call_with_plain_data(tmp_path):
    corpus = load_corpus(DATA / "prompt_corpus.yaml")
    case = next(c for c in corpus.cases if c.text == "push the red ball to the right")
    spec = corpus.scenes[case.scene].model_dump(mode="json")
    row = run_case(str(DATA), case.scene, spec, case.model_dump(mode="json"), str(tmp_path))
    assert json.loads(json.dumps(row)) == row
    assert row["task_ok"] and row["targets_ok"] and row["direction_ok"] and row["passed"]
    wrong = case.model_dump(mode="json") | {"direction": [-1, 0, 0]}
    assert run_case(str(DATA), case.scene, spec, wrong, str(tmp_path))["direction_ok"] is False


def _row(cid, source, checks, verdict, passed=True):
    return {"id": cid, "scene": cid.split("-")[0], "source": source, "kind": "outcome", "split": "dev",
            "checks_passed": checks, "expected_ok": passed, "verdict": verdict, "passed": passed and checks}


def test_scorecard_counts_false_passes_and_diffs():
    rows = [_row("a-1", "real", True, "right"), _row("b-1", "real", True, ["GHOST"]),
            _row("c-1", "built", False, ["THROUGH"]), _row("d-1", "built", False, "right")]
    t = totals(rows)
    assert t["outcome_real"]["false_passes"] == ["b-1"] and t["outcome_real"]["right_on_motion"] == 0.5
    assert t["outcome_built"]["agreement"] == 0.5 and t["outcome_built"]["false_passes"] == []
    later = [dict(r) for r in rows]
    later[3]["checks_passed"] = later[3]["passed"] = True
    d = diff(later, {"results": rows, "totals": t})
    assert {"id": "d-1", "field": "checks_passed", "was": False, "now": True} in d["changed"]
    assert d["totals"]["outcome_built.checks_passed"] == {"was": 0, "now": 1}


def test_built_scenes_have_known_masks_on_real_textures():
    for name in BUILDERS:
        s = build(name)
        assert s.rgb.shape == (480, 640, 3) and s.rgb.dtype == np.uint8
        for o in s.objects:
            x0, y0, x1, y1 = (int(v) for v in o.hint().split(","))
            assert o.mask[y0:y1, x0:x1].sum() == o.mask.sum() > 0
        masks = [o.mask for o in s.objects]
        assert not np.any(np.sum(masks, axis=0) > 1), f"{name}: outlines overlap"
        for under in s.held_by.values():
            assert all(u in s.surfaces or u in {o.label for o in s.objects} for u in under)
    # texture, not flat colour: every block carries the photo's detail
    b = build("pyramid").objects[0]
    assert build("pyramid").rgb[b.mask].std() > 10


def test_fast_subset_checks_agree_with_the_verdicts(tmp_path):
    """The real-photo corpus on a CI subset: a run whose checks pass must have been judged
    right (a pass on a wrong video is a bug in the checks)."""
    assert cli.main(["eval", str(REAL), "-o", str(tmp_path), *sum((["--case", c] for c in FAST), [])]) in (0, 1)
    card = json.loads((tmp_path / "scorecard.json").read_text())
    assert [r["id"] for r in card["results"]] == FAST
    for r in card["results"]:
        assert r["status"] == "ran", r
        if r["checks_passed"]:
            assert r["verdict"] == "right", f"{r['id']}: checks passed on a run judged {r['verdict']}"
        assert (tmp_path / r["sheet"]).is_file()
    assert card["totals"]["outcome_all"]["false_passes"] == []
    md = (tmp_path / "scorecard.md").read_text()
    assert "Outcome runs, real" in md and "Outcome runs, built" in md
    # the diff to itself is empty
    again = write_scorecard(tmp_path / "again", str(REAL), "offline", card["results"], tmp_path / "scorecard.json")
    assert again["diff"]["changed"] == [] and again["diff"]["new"] == []
