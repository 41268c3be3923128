"""Plan tools: get_plan_schema, validate_plan; and the plan checks simulate shares."""

import functools
import json
from typing import Annotated, Any, Literal

from pydantic import Field

from ..errors import InvalidPlan, UserError
from .models import SchemaResult, ValidationResult
from .resources import run_uri, schema_uri
from .summaries import problems_out
from .tools_common import READONLY, WRITES, Ctx, Provider, check_plan_limits, guard, load_scene, state_of

__all__ = ["register", "parse_plan", "server_problems"]


@guard
async def get_plan_schema(
    ctx: Ctx,
    form: Annotated[Provider, Field(default="canonical")] = "canonical",
    name: Annotated[Literal["plan", "scene", "trajectory", "checks", "render"], Field(default="plan")] = "plan",
) -> SchemaResult:
    schema, stripped = _schema_payload(name, form)
    return SchemaResult(name=name, form=form, schema=schema, stripped=stripped, uri=schema_uri(name))


@guard
async def validate_plan(
    ctx: Ctx,
    plan: Annotated[dict[str, Any], Field(description="The AnimationPlan as a JSON object.")],
    run_id: Annotated[str | None, Field(default=None, max_length=64)] = None,
    save: bool = True,
) -> ValidationResult:
    from ..schema.validate import validate_plan as check
    from ..schema.wire import normalize_reply

    state = state_of(ctx)
    run = state.runs.get(run_id) if run_id else None
    scene = load_scene(run) if run else None
    if len(json.dumps(plan, default=str)) > 1_000_000:
        raise UserError("plan is over 1 MB of JSON; a plan is a few kB")
    good, problems = check(normalize_reply(plan), scene)
    problems = list(problems) + server_problems(state, plan, run)
    if problems:
        good = None
    saved = None
    if good is not None and run is not None and save:
        with run.transaction("plan", wait=0, command="mcp validate_plan"):
            run.write_json("plan.json", good, stage="plan")
        saved = run_uri(run.id, "plan.json")
    return ValidationResult(
        valid=good is not None,
        task_type=str(good.task_type) if good else None,
        targets=list(good.targets) if good else [],
        problems=problems_out(problems),
        saved=saved,
    )


def _limit_problems(state: Any, plan: dict) -> list:
    from ..errors import Problem

    limits = state.limits
    out = []
    sim = plan.get("simulation")
    sim = sim if isinstance(sim, dict) else {}
    for key, limit in (("steps", limits.max_steps), ("frames", limits.max_frames), ("size", limits.max_video_size)):
        v = sim.get(key)
        if isinstance(v, int) and not isinstance(v, bool) and v > limit:
            out.append(
                Problem(f"/simulation/{key}", f"over this server's limit of {limit}", v, f"at most {limit}", "server")
            )
    objs = plan.get("objects")
    if isinstance(objs, list) and len(objs) > limits.max_objects:
        out.append(Problem("/objects", f"{len(objs)} objects", len(objs), f"at most {limits.max_objects}", "server"))
    return out


def server_problems(state: Any, plan: Any, run: Any) -> list:
    """This server's limits and roots, reported with the plan's other problems in one pass."""
    from ..errors import Problem
    from ..roots import current_roots

    if not isinstance(plan, dict):
        return []
    out = _limit_problems(state, plan)
    ins = plan.get("insert")
    f = ins.get("image_file") if isinstance(ins, dict) else None
    if f is not None:
        try:
            current_roots().resolve(f, "insert.image_file", relative_to=[run.path] if run else [])
        except UserError as e:
            out.append(
                Problem(
                    "/insert/image_file",
                    str(e).split(": ", 1)[-1],
                    None,
                    f"a file under the server's roots ({state.roots.describe()})",
                    "server",
                )
            )
    return out


def parse_plan(state: Any, run: Any, scene: Any, plan: Any) -> Any:
    """The given plan (or the run's plan.json) checked like validate_plan; raises InvalidPlan."""
    from ..schema.validate import validate_plan as check
    from ..schema.wire import normalize_reply

    if plan is None:
        if not run.exists("plan.json"):
            raise UserError(f"run {run.id!r} has no plan.json; pass plan, or call validate_plan with run_id first")
        plan = run.read_json("plan.json")
    good, problems = check(normalize_reply(plan), scene)
    problems = list(problems) + server_problems(state, plan, run)
    if problems:
        raise InvalidPlan(problems, source="plan")
    check_plan_limits(state.limits, good)
    return good


@functools.lru_cache(maxsize=32)
def _schema_cached(name: str, form: str) -> str:
    from ..schema.registry import json_schema, model_for

    model_for(name)
    if form == "canonical":
        return json.dumps([json_schema(name), []])
    from ..schema.wire import wire_schema

    w = wire_schema(name, form)
    return json.dumps([w.schema, [{"path": s.path or "/", "keyword": s.keyword, "value": s.value} for s in w.stripped]])


def _schema_payload(name: str, form: str) -> Any:
    """(schema, stripped) -- built once per form; a fresh copy each call."""
    return json.loads(_schema_cached(name, form))


def register(app: Any) -> None:
    app.tool(
        annotations=READONLY,
        description=(
            "The JSON Schema of an AnimationPlan (or another contract document): canonical (Draft 2020-12, with "
            "ranges) or "
            "the wire form a provider's structured output accepts (closed objects, all fields required, ranges in the "
            "descriptions). Also readable as physlayer://schemas/<name>.json."
        ),
    )(get_plan_schema)
    app.tool(
        annotations=WRITES,
        description=(
            "Validate an AnimationPlan: JSON Schema (every error with a JSON pointer), model rules, this server's "
            "limits, "
            "and -- with run_id -- object ids and positions against the run's scene. A valid plan is saved as the "
            "run's "
            "plan.json (save=false to only check). Each problem names the field, the value and what is allowed."
        ),
    )(validate_plan)
