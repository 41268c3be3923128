"""Follow-ups refine the last video of a run instead of starting over.

Given a run (coffee, the cup pushed to the left), when the user says "slower", "the other
way", "not the cup, the saucer", "also drop a ball on the saucer" or "undo", then the next
plan changes exactly that, every turn's plan and video are kept, and a follow-up that cannot
apply is refused with exit 2 and nothing changed. The follow-up corpus (>= 40 conversations on
real photos) is scored on the simulated motion: >= 90% of turns do what was asked.
"""

from __future__ import annotations

import hashlib
import json
import math
import shutil
from pathlib import Path

import pytest

from physlayer_agent.planning.followup import (
    FASTER,
    SLOWER,
    FollowUp,
    keep_for,
    merge_plans,
    mirror_words,
    read_followup,
    restrength_words,
    reverse_plan,
    scale_plan,
)
from physlayer_agent.schema.plan import AnimationPlan
from physlayer_agent.schema.scene import Scene

CORPUS = Path(__file__).parent / "data" / "followup_corpus.yaml"
BOXES = ["cup=170,15,415,305", "saucer=75,90,485,392", "spoon=320,62,428,328"]  # as in real_scenes.yaml


@pytest.fixture(scope="module")
def coffee_run(tmp_path_factory, coffee):
    """coffee analysed once, the cup pushed hard to the left (plan + trajectory, no video):
    far enough that a slower push is still a visible one."""
    from physlayer_agent.perception import AnalyzeOptions, analyze, parse_object_hint
    from physlayer_agent.planning import plan_run

    run = tmp_path_factory.mktemp("coffee") / "run"
    analyze(coffee, run, AnalyzeOptions(view="top", objects=[parse_object_hint(b) for b in BOXES], sheet=False))
    res = plan_run(run, "push the cup hard to the left")
    assert res.ok
    return run


@pytest.fixture()
def run(coffee_run, tmp_path):
    dst = tmp_path / "run"
    shutil.copytree(coffee_run, dst)
    return dst


def _scene(run: Path) -> Scene:
    return Scene.model_validate_json((run / "scene.json").read_text())


def _plan(run: Path) -> AnimationPlan:
    return AnimationPlan.model_validate_json((run / "plan.json").read_text())


def _push(plan: AnimationPlan, oid: str):
    # the push itself (a top view's table slows it by friction in the physics)
    (a,) = [a for a in plan.control.actions if a.object_id == oid and a.kind == "velocity" and a.start_s == 0]
    return a.vector


@pytest.mark.parametrize("text,kind,factor", [
    ("slower", "scale", SLOWER), ("a bit slower", "scale", round(math.sqrt(SLOWER), 2)),
    ("much slower", "scale", round(SLOWER**2, 2)), ("harder", "scale", FASTER), ("that was too fast", "scale", SLOWER),
    ("not hard enough", "scale", FASTER), ("a bit further", "scale", round(2**0.25, 2)),
    ("not so far", "scale", round(math.sqrt(0.5), 2)), ("the other way", "reverse", None),
    ("ok now in the opposite direction", "reverse", None), ("undo", "undo", None), ("go back", "undo", None),
])
def test_common_followups_are_read(run, text, kind, factor):
    fu = read_followup(text, "push the cup to the left", ["cup"], _scene(run))
    assert fu.kind == kind
    if factor is not None:
        assert fu.factor == pytest.approx(factor)


@pytest.mark.parametrize("text,targets,says", [
    ("not the cup, the saucer", ["saucer"], "push the saucer to the left"),
    ("the saucer, not the cup", ["saucer"], "push the saucer to the left"),
    ("the spoon instead", ["spoon"], "push the spoon to the left"),
    ("now the saucer", ["saucer"], "push the saucer to the left"),
    ("do it to the spoon", ["spoon"], "push the spoon to the left"),
    ("now push it to the right", ["cup"], "push the cup to the right"),
    ("to the right instead", ["cup"], "push the cup to the right"),
])
def test_retargets_pronouns_and_directions_restate_the_instruction(run, text, targets, says):
    fu = read_followup(text, "push the cup to the left", ["cup"], _scene(run))
    assert fu.kind == "restate" and fu.targets == targets and fu.text == says


def test_also_adds_a_task(run):
    fu = read_followup("also drop a ball on the saucer", "push the cup to the left", ["cup"], _scene(run))
    assert fu.kind == "add" and fu.text == "drop a ball on the saucer"
    fu = read_followup("the spoon too", "push the cup to the left", ["cup"], _scene(run))
    assert fu.kind == "add" and fu.text == "push the spoon to the left" and fu.targets == ["spoon"]


def test_scale_and_reverse_change_only_the_motion(run):
    plan = _plan(run)
    v = _push(plan, "cup")
    slow = scale_plan(plan, 0.5)
    assert _push(slow, "cup").x == pytest.approx(v.x * 0.5, abs=1e-4) and slow.targets == plan.targets
    assert [o.mass_kg for o in slow.objects] == [o.mass_kg for o in plan.objects]
    back = reverse_plan(plan)
    assert _push(back, "cup").x == pytest.approx(-v.x) and back.instruction == "push the cup hard to the right"
    assert slow.instruction == "push the cup to the left"  # no longer a hard push, and not yet a gentle one
    assert restrength_words("gently push the cup", 1.6) == "push the cup"
    assert mirror_words("spin it clockwise towards the camera") == "spin it counterclockwise away from the camera"
    # a direction word inside a name stays: "the left coin" is still the left coin
    assert mirror_words("push the left coin to the right", {"coin"}) == "push the left coin to the left"


def _repaired(run: Path, seed: AnimationPlan, violation, keep) -> AnimationPlan:
    """The offline planner's repair of a follow-up's revised plan after one failed attempt."""
    from physlayer_agent.planning.providers.base import Settings, Tried, Turn
    from physlayer_agent.planning.providers.offline import OfflineProvider
    from physlayer_agent.schema.wire import wire_schema

    turn = Turn(_scene(run), seed.instruction, 2, [Tried(seed, [violation], [], None)], keep=keep)
    reply = OfflineProvider().complete([], wire_schema("plan", "json"), Settings(), turn=turn)
    return AnimationPlan.model_validate_json(reply.text)


def test_a_repair_does_not_undo_slower(run):
    """A slowed push that falls short: the repair may push harder again, but not past half
    the asked change (in log) -- the turn stays slower than the one before."""
    from physlayer_agent.schema.checks import Violation

    prev = _plan(run)
    v0 = abs(_push(prev, "cup").x)
    slow = scale_plan(prev, SLOWER)
    short = Violation(check="asked_motion", object_id="cup", frame=20, observed=4.0,
                      allowed=">= 30 px (5% of the image) along (-1.00, 0.00, 0.00), ending on that side")
    free = abs(_push(_repaired(run, slow, short, None), "cup").x)
    kept = abs(_push(_repaired(run, slow, short, keep_for(FollowUp("scale", factor=SLOWER), prev, SLOWER)), "cup").x)
    assert free > v0  # unbounded, the shortfall's numbers ask for more than the turn before had
    assert kept == pytest.approx(v0 * SLOWER**0.5, rel=0.01) and kept < 0.8 * v0
    fast = scale_plan(prev, FASTER)
    over = Violation(check="left_frame", object_id="cup", frame=30, observed="(-5.0, 150.0) px", allowed="0..600 px")
    kept = abs(_push(_repaired(run, fast, over, keep_for(FollowUp("scale", factor=FASTER), prev, FASTER)), "cup").x)
    assert kept == pytest.approx(v0 * FASTER**0.5, rel=0.01)  # harder stays harder


def test_a_repair_of_also_leaves_the_earlier_push(run):
    from physlayer_agent.planning import plan_scene
    from physlayer_agent.schema.checks import Violation

    prev = _plan(run)
    out, _, _ = plan_scene(_scene(run), "push the spoon to the right")
    merged = merge_plans(prev, out.plan)
    over = Violation(check="pass_through", object_id="spoon", frame=12, observed=9.0, allowed="<= 2 px")
    fixed = _repaired(run, merged, over, keep_for(FollowUp("add"), prev))
    assert _push(fixed, "cup") == _push(prev, "cup")  # the earlier turn's push, exactly
    assert abs(_push(fixed, "spoon").x) < abs(_push(merged, "spoon").x)  # the added push was turned down
    loose = _repaired(run, merged, over, None)
    assert abs(_push(loose, "cup").x) < abs(_push(prev, "cup").x)  # what an unbounded repair did before


def test_a_slower_push_that_would_vanish_is_held_longer(run):
    """'much slower' (speed x0.36) twice on a hard push: the second time a shove would travel
    a third as far again, hardly visible; the hand keeps pushing at the slower speed instead,
    so the cup still travels a visible distance -- launched at about a third of the speed,
    never further than before."""
    from physlayer_agent.evaluation.conversation import launch_speed
    from physlayer_agent.refine import refine
    from physlayer_agent.schema.trajectory import Trajectory

    def motion(folder: Path) -> tuple[float, float]:
        traj = Trajectory.model_validate_json((folder / "trajectory.json").read_text())
        path = [(f.time_s, s) for f in traj.frames for s in f.objects if s.id == "cup"]
        return abs(path[-1][1].x - path[0][1].x), launch_speed(path, side=False) or 0.0

    refine(run, "much slower", make_video=False)
    d0, v0 = motion(run)
    refine(run, "much slower", make_video=False)
    d1, v1 = motion(run)
    held = [a for a in _plan(run).control.actions if a.object_id == "cup" and a.kind == "velocity" and a.duration_s]
    assert held and max(a.duration_s for a in held) > 0.2, "the slower push is held longer"
    assert v1 < 0.5 * v0
    assert 0.05 * 600 <= d1 <= d0  # visible (the checks' 5%), not further than before


def test_an_also_turn_is_judged_clause_by_clause(run):
    """'push the spoon to the right; also push the cup to the left': the cup is asked to go
    left (its own clause), not right (the first clause's direction), and the spoon moving by
    its own push is no bystander of the cup's clause."""
    from physlayer_agent.physics import simulate_run
    from physlayer_agent.physics.outcome import clauses
    from physlayer_agent.planning import plan_scene

    assert clauses("push the spoon to the right; also push the cup to the left") == [
        "push the spoon to the right", "push the cup to the left"]
    assert clauses("push the cup, and also drop a ball") == ["push the cup", "drop a ball"]
    scene = _scene(run)
    spoon, _, _ = plan_scene(scene, "push the spoon to the right")
    cup, _, _ = plan_scene(scene, "push the cup to the left")
    merged = merge_plans(spoon.plan, cup.plan)
    assert merged.instruction == "push the spoon to the right; also push the cup to the left"
    from physlayer_agent.rundir import RunDir

    report = simulate_run(RunDir(run, create=False), merged).report
    wrong = [v for v in report.violations if v.object_id == "cup" and "(1.00, 0.00" in (v.allowed or "")]
    assert not wrong, wrong
    assert not [v for v in report.violations if v.check == "bystander" and v.object_id in ("cup", "spoon")]


def test_a_ball_dropped_on_the_saucer_seen_from_above_lies_beside_the_cup(run):
    """Seen from above a thing is placed on what it is dropped on: on the saucer's free rim,
    not into the cup standing in its middle, and it stays there (no bounce out of an overlap)."""
    from physlayer_agent.planning import plan_run
    from physlayer_agent.schema.trajectory import Trajectory

    res = plan_run(run, "drop a ball on the saucer")
    assert res.ok, [v.feedback() for v in res.report.violations]
    scene, pos, half = _scene(run), res.plan.insert.position, res.plan.insert.size_px / 2
    cup, saucer = scene.object("cup").box, scene.object("saucer").box
    assert saucer.x0 < pos.x < saucer.x1 and saucer.y0 < pos.y < saucer.y1
    assert not (cup.x0 - half < pos.x < cup.x1 + half and cup.y0 - half < pos.y < cup.y1 + half)
    path = Trajectory.model_validate_json((run / "trajectory.json").read_text()).path(res.plan.insert.object_id)
    assert math.hypot(path[-1].x - path[0].x, path[-1].y - path[0].y) < 2.0


def test_merge_keeps_the_previous_push(run):
    from physlayer_agent.planning import plan_scene

    prev = _plan(run)
    out, _, _ = plan_scene(_scene(run), "drop a ball on the saucer")
    merged = merge_plans(prev, out.plan)
    assert merged.task_type == "insert" and merged.insert is not None
    assert {a.object_id for a in merged.control.actions} == {"cup"}
    assert set(merged.targets) >= {"cup"} and "also" in merged.instruction


def test_refine_cli_keeps_every_turn_and_undo_goes_back(run, capsys):
    from physlayer_agent.cli import main
    from physlayer_agent.schema.trajectory import Trajectory

    def x_travel(folder: Path) -> float:
        path = Trajectory.model_validate_json((folder / "trajectory.json").read_text()).path("cup")
        return path[-1].x - path[0].x

    first = x_travel(run)
    assert main(["refine", str(run), "slower", "--quiet", "--frames", "16"]) == 0
    out = capsys.readouterr().out
    assert "turn 2: slower: speed x0.6" in out
    second = x_travel(run)
    assert first < second < 0  # still left, less far
    assert (run / "video.mp4").stat().st_size > 0 and (run / "turns" / "002" / "video.mp4").is_file()
    assert main(["refine", str(run), "the other way", "--quiet", "--frames", "16"]) == 0
    assert x_travel(run) > 0
    assert main(["refine", str(run), "undo", "--quiet"]) == 0
    assert x_travel(run) == pytest.approx(second)  # back to turn 2, exactly
    conv = json.loads((run / "conversation.json").read_text())
    assert [t["instruction"] for t in conv["turns"]] == ["push the cup hard to the left", "slower", "the other way",
                                                          "undo"]
    assert conv["turns"][-1]["restores"] == 2
    assert [p.name for p in sorted((run / "turns").iterdir())] == ["001", "002", "003", "004"]
    # each kept turn's plan is its own
    plans = [json.loads((run / "turns" / f"00{n}" / "plan.json").read_text()) for n in (1, 2, 3)]
    assert len({json.dumps(p["control"]) for p in plans}) == 3


def _hashes(run: Path) -> dict[str, str]:
    return {p.relative_to(run).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in run.rglob("*") if p.is_file()}


@pytest.mark.parametrize("text,message", [
    ("undo", "no earlier turn"),
    ("   ", "empty"),
    ("not the cup, the elephant", "elephant"),
])
def test_a_followup_that_cannot_apply_changes_nothing(run, capsys, text, message):
    from physlayer_agent.cli import main

    before = _hashes(run)
    assert main(["refine", str(run), text, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert _hashes(run) == before


def test_refine_needs_a_run_with_a_plan(tmp_path, capsys):
    from physlayer_agent.cli import main

    (tmp_path / "empty").mkdir()
    assert main(["refine", str(tmp_path / "empty"), "slower"]) == 2
    assert "scene.json" in capsys.readouterr().err


def test_the_followup_corpus(tmp_path):
    """>= 40 two- to four-turn conversations on real photos, scored on the simulated motion by
    the corpus runner ``physlayer eval`` uses (here without videos and sheets, for CI time):
    >= 90% of the follow-up turns do what was asked."""
    from physlayer_agent.evaluation.corpus import load_corpus
    from physlayer_agent.evaluation.runner import run_corpus
    from physlayer_agent.evaluation.scorecard import totals

    corpus = load_corpus(CORPUS)
    assert len(corpus.cases) >= 40 and {c.kind for c in corpus.cases} == {"conversation"}
    assert all(2 <= 1 + len(c.turns) <= 4 for c in corpus.cases)
    rows = run_corpus(corpus, CORPUS.parent, tmp_path, sheets=False)
    t = totals(rows)["conversation"]
    misses = "\n".join(f"{r['id']} turn {turn['turn']} {turn['text']!r}: {'; '.join(turn['why'])}"
                       for r in rows for turn in r.get("turns", []) if not turn["ok"])
    errors = [(r["id"], r.get("error")) for r in rows if r.get("status") != "ran"]
    print(f"\nfollow-up corpus: {t['turns_ok']}/{t['turns']} turns did what was asked "
          f"({t['did_what_was_asked']:.1%}), checks passed on {t['checks_passed']}\n{misses}")
    assert not errors, errors
    assert t["turns"] == sum(len(c.turns) for c in corpus.cases)
    assert t["did_what_was_asked"] >= 0.90, misses


def test_physlayer_eval_writes_a_row_and_a_sheet_per_turn(tmp_path, capsys):
    """`physlayer eval` on the follow-up corpus (one case here, for CI time): the scorecard's
    table has the first instruction and each follow-up, and every turn has its keyframe sheet."""
    from physlayer_agent.cli import main

    out = tmp_path / "card"
    assert main(["eval", str(CORPUS), "-o", str(out), "--case", "coffee-slower-reverse"]) == 0
    assert "did_what_was_asked 1.0" in capsys.readouterr().out
    md = (out / "scorecard.md").read_text()
    assert "| coffee-slower-reverse | 2 | slower | slower: speed x0.6 | yes |" in md
    assert "| coffee-slower-reverse | 3 | the other way | reverse every push | yes |" in md
    card = json.loads((out / "scorecard.json").read_text())
    assert card["totals"]["conversation"]["turns"] == 2
    for n in (1, 2, 3):
        assert (out / "sheets" / f"coffee-slower-reverse-{n}.jpg").stat().st_size > 10_000
