"""physlayer validate PLAN.json [--scene scene.json] [--json]"""

from __future__ import annotations

import argparse
import json


def register(sub) -> None:
    p = sub.add_parser("validate", help="check a plan: schema, model rules, and ids against a scene",
                       description="Validate an AnimationPlan: jsonschema (every error, with JSON pointers), "
                       "then pydantic, then semantic checks against a scene. Exit 0 valid, 2 invalid.")
    p.add_argument("plan", metavar="PLAN.json")
    p.add_argument("--scene", metavar="scene.json", help="check object ids and positions against this scene "
                   "(or a run folder holding scene.json)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..errors import InputFileError
    from ..schema.scene import Scene
    from ..schema.validate import load_json, pydantic_problems, validate_plan

    scene = None
    if args.scene:
        sp = Path(args.scene)
        if sp.is_dir():
            sp = sp / "scene.json"
        from pydantic import ValidationError

        try:
            scene = Scene.model_validate(load_json(sp))
        except ValidationError as e:
            raise InputFileError(sp, "is not a valid scene: " + "; ".join(map(str, pydantic_problems(e)[:5]))) from None
    plan, problems = validate_plan(args.plan, scene)
    if args.json:
        print(json.dumps({"valid": plan is not None, "file": args.plan,
                          "problems": [{**p.to_dict(), "source": p.source} for p in problems]}, indent=2, default=str))
    elif plan is not None:
        print(f"{args.plan}: valid {plan.task_type} plan for {', '.join(plan.targets)}")
    else:
        lines = [f"{args.plan}: {len(problems)} problem(s)"]
        for i, p in enumerate(problems):
            allowed = f"  allowed: {p.allowed}" if p.allowed else ""
            value = f"  value: {json.dumps(p.value, default=str)}" if p.value is not None else ""
            line = f"  {p.loc}: {p.message}{value}{allowed}"
            if sum(map(len, lines)) + len(line) > 1800:  # a screenful a person can read; --json has them all
                lines.append(f"  ... and {len(problems) - i} more (--json lists every problem)")
                break
            lines.append(line)
        print("\n".join(lines))
    return 0 if plan is not None else 2
