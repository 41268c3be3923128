"""The offline repair reads typed violations -- Violation.check and its numbers -- never the
wording of a message, and solves the next speed factor from them."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_planning_corpus import load_corpus

from physlayer_agent.planning.providers.base import Tried, Turn
from physlayer_agent.planning.providers.offline import OfflineProvider, Repair, repair
from physlayer_agent.planning.rule_planner import plan_instruction
from physlayer_agent.planning.solver import solve_speed
from physlayer_agent.schema.checks import Violation


@pytest.fixture(scope="module")
def scene():
    return load_corpus()[0]["tabletop"]


def tried(scene, strength, *violations, text="push the red ball to the right"):
    plan = plan_instruction(scene, text, strength=strength).plan
    return Tried(plan, list(violations), [v.feedback() for v in violations], Repair(strength))


def left_frame(oid="ball_0", x=650.0, y=300.0):
    return Violation(
        check="left_frame",
        object_id=oid,
        frame=30,
        observed=f"({x}, {y}) px",
        allowed="0..640 x 0..480 px",
        hint="words that do not matter",
    )


def short(oid="ball_0", got=10.0, want=40.0):
    return Violation(check="direction", object_id=oid, observed=got, allowed=f">= {want:g} px along (1.00, 0.00, 0.00)")


def test_solves_from_the_numbers_inside_the_bracket_else_bisects(scene):
    # too strong at 1.0, too weak at 0.25 having covered 10 of 40 px: d ~ v^2 gives 0.25 * 1.2 * 2
    turn = Turn(
        scene, "push the red ball to the right", 3, [tried(scene, 1.0, left_frame()), tried(scene, 0.25, short())]
    )
    assert repair(turn).strength == pytest.approx(0.6)
    # 1 px of 40 would ask for more than the known overshoot: bisect instead
    turn = Turn(
        scene,
        "push the red ball to the right",
        3,
        [tried(scene, 1.0, left_frame()), tried(scene, 0.25, short(got=1.0))],
    )
    assert repair(turn).strength == pytest.approx((1.0 * 0.25) ** 0.5)


def test_an_overshoot_is_solved_from_where_and_when_it_left(scene):
    # pushed at strength 2, the ball left the picture: its exit point and frame give its
    # deceleration, and d ~ v^2 the factor that stops it where the planner meant
    t = tried(scene, 2.0, left_frame(x=641.0, y=330.0))
    res = plan_instruction(scene, "push the red ball to the right", strength=2.0)
    t.raw.travel = res.travel
    nxt = repair(Turn(scene, "push the red ball to the right", 2, [t]))
    assert 0.3 < nxt.strength < 2.0


def test_a_shortfall_grows_by_the_missing_distance(scene):
    # a slide covers d ~ v^2: 10 px of 40 wanted -> sqrt(4) = 2, with a 1.2 margin (capped at 3)
    nxt = repair(Turn(scene, "push the red ball to the right", 2, [tried(scene, 1.0, short(got=10.0, want=40.0))]))
    assert nxt.strength == pytest.approx(min(3.0, 1.2 * 2.0))
    nxt = repair(Turn(scene, "push the red ball to the right", 2, [tried(scene, 1.0, short(got=30.0, want=33.0))]))
    assert nxt.strength == pytest.approx(1.2 * (33 / 30) ** 0.5)


def test_an_overshoot_shrinks(scene):
    nxt = repair(Turn(scene, "push the red ball to the right", 2, [tried(scene, 1.0, left_frame())]))
    assert nxt.strength == pytest.approx(0.55)


def test_the_check_decides_not_the_message(scene):
    # the same numbers under a message that starts with another check's name
    v = short()
    v.hint = "left_frame explosion: this text is not read"
    assert repair(Turn(scene, "x", 2, [tried(scene, 1.0, v)])).strength > 1.0


def test_a_dropped_thing_may_fall_out_below_but_a_push_is_turned_down(scene):
    drop = tried(scene, 1.0, left_frame("new_ball", 300.0, 530.0), text="drop a rubber ball on the book")
    nxt = repair(Turn(scene, "drop a rubber ball on the book", 2, [drop]))
    assert nxt.allow_leave_frame and nxt.strength == 1.0
    push = tried(scene, 1.0, left_frame("ball_0", 300.0, 530.0))
    nxt = repair(Turn(scene, "push the red ball to the right", 2, [push]))
    assert not nxt.allow_leave_frame and nxt.strength < 1.0


def test_sinking_in_doubles_the_substeps(scene):
    pen = Violation(check="penetration", object_id="ball_0", frame=5, observed=4.0, allowed="<= 1 px")
    nxt = repair(Turn(scene, "push the red ball to the right", 2, [tried(scene, 1.0, pen)]))
    assert nxt.substeps == 16


def test_schema_problems_start_over(scene):
    bad = Tried(None, [], [{"loc": "/objects/0/mass_kg", "msg": "too big"}], Repair(1.0))
    assert repair(Turn(scene, "push the red ball to the right", 2, [bad])) is None


def test_solve_speed_steps_then_bisects():
    assert solve_speed(None, None, 1.0) == 1.0
    assert solve_speed(0.5, None, 0.5, grow=2.0) == 1.0
    assert solve_speed(None, 2.0, 2.0) == pytest.approx(1.1)
    assert solve_speed(1.0, 4.0, 4.0) == pytest.approx(2.0)


def test_the_provider_reads_the_scene_object(scene):
    from physlayer_agent.schema.wire import wire_schema

    prov = OfflineProvider()
    reply = prov.complete([], wire_schema("plan", "json"), None, turn=Turn(scene, "push the red ball to the right", 1))
    assert '"task_type":"control"' in reply.text.replace(" ", "")
    with pytest.raises(Exception, match="Scene object"):
        prov.complete([], wire_schema("plan", "json"), None)


def _bench():
    import importlib.util

    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("bench_planning", root / "tools" / "bench_planning.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench


def test_a_pile_to_shove_off_a_shelf_is_pushed_steadily_and_harder_when_short():
    # a crate right in front of the ball: a kick bounces back, so the planner says it is
    # blocked (the repair then pushes steadily); a repair at a higher factor holds more force
    scenes = load_corpus()[0]
    scene = _bench()._blocked(scenes["ball_shelf"], "ball_3", -1.0)
    res = plan_instruction(scene, "push the 3 ball off the shelf")
    assert res.blocked == {"ball_3"}

    def held_force(strength):
        plan = plan_instruction(scene, "push the 3 ball off the shelf", strength=strength, hold=True).plan
        return next(a.vector.x for a in plan.control.actions if a.kind == "force")

    assert held_force(1.0) < 0 and held_force(2.0) < held_force(1.0) * 1.04


# -- the repair benchmark (tools/bench_planning.py) ----------------------------------------------
@pytest.fixture(scope="module")
def seeded():
    """The benchmark's seeded repair runs, once: every control case of the prompt corpus with
    a direction, its first attempt too strong (x6), too weak (x0.1) or blocked by a heavy crate."""
    from physlayer_agent.planning.grading import load_corpus as load

    bench = _bench()
    return bench.seeded_repairs(load(bench.CORPUS))


def test_the_repair_loop_converges_within_three_attempts_at_the_issues_bar(seeded):
    """>= 30 runs whose first attempt fails, every kind seeded; a converged run passed every
    check, the outcome checks included (no plan can relax those). Issue 13 asks >= 95%;
    measured 95.4% (103/108: too strong 39/40, too weak 39/41, blocked 25/27)."""
    assert seeded["failed_first"] >= 30
    assert set(seeded["per"]) == {"too strong", "too weak", "blocked"}
    assert seeded["converged"] / seeded["failed_first"] >= 0.95, seeded["misses"]
