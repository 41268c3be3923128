"""The physics tool: simulate a run's plan and run the checks."""

from typing import Annotated, Any

from pydantic import Field

from .models import SimulationSummary
from .summaries import sim_summary
from .tools_common import WRITES, Ctx, RunId, guard, in_tx, load_scene, stage_fn, state_of
from .tools_plan import parse_plan
from .work import run_stage

__all__ = ["register"]


@guard
async def simulate(
    ctx: Ctx,
    run_id: RunId,
    plan: Annotated[
        dict[str, Any] | None, Field(default=None, description=("An AnimationPlan; null = the run's plan.json."))
    ] = None,
) -> SimulationSummary:
    state = state_of(ctx)
    run = state.runs.get(run_id)
    scene = load_scene(run)
    good = parse_plan(state, run, scene, plan)
    simulate_run = stage_fn("physics", "simulate_run")

    def plan_and_simulate(good: Any, progress: Any = None) -> Any:
        run.write_json("plan.json", good, stage="plan")
        return simulate_run(run, good, progress=progress)

    result = await run_stage(ctx, state.limiter(), in_tx(run, "simulate", plan_and_simulate), good)
    return sim_summary(run, result.trajectory, result.report)


def register(app: Any) -> None:
    app.tool(
        annotations=WRITES,
        description=(
            "Simulate a run's plan with layered rigid-body physics (pymunk) and run the physics checks. Uses the given "
            "plan (validated and saved) or the run's plan.json. Returns per-object motion and the check report; each "
            "violation has a hint naming the plan field to change."
        ),
    )(simulate)
