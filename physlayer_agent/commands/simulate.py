"""physlayer simulate RUN_DIR PLAN.json [--json]

Writes trajectory.json and checks.json into the run folder (and, for an insert, the sprite
and its mask; and plan.json when PLAN.json is another file, so render sees the plan that was
simulated). Exit 0 when the checks pass, 3 when they fail (the files are still written),
2 for bad input (nothing written).
"""

from __future__ import annotations

import argparse
import json

from .checks import add_wait_argument, check_args


def register(sub) -> None:
    p = sub.add_parser("simulate", help="plan -> trajectory + physics checks (layered pymunk)",
                       description="Simulate a plan on an analysed run folder: layered pymunk with depth motion and "
                       "perspective scale. Writes trajectory.json and checks.json. Exit 0 checks pass, 3 checks fail, "
                       "2 bad input.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="run folder written by 'physlayer analyze' (holds scene.json)")
    p.add_argument("plan", metavar="PLAN.json", help="the AnimationPlan to simulate")
    p.add_argument("--json", action="store_true", help="print the check report and timings as JSON")
    add_wait_argument(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..physics import simulate_run
    from ..physics.inputs import load_plan
    from ..rundir import RunDir
    from ..schema.scene import Scene

    check_args(args)
    rd = RunDir(args.run_dir, create=False)
    scene = rd.read_model("scene.json", Scene)
    plan = load_plan(args.plan, scene)
    with rd.transaction("simulate", wait=args.wait, command="simulate"):
        if Path(args.plan).resolve() != (rd.path / "plan.json").resolve():
            rd.write_json("plan.json", plan, stage="plan")
        result = simulate_run(rd, plan)
        traj, report = result.trajectory, result.report
    if args.json:
        print(json.dumps({"passed": report.passed, "trajectory": str(rd.file("trajectory.json")),
                          "checks": str(rd.file("checks.json")), "frames": len(traj.frames), "events": len(traj.events),
                          "timings_ms": traj.timings_ms, "report": report.model_dump(mode="json")}, indent=2))
    else:
        print(f"{rd.path}: {len(traj.frames)} frames, {len(traj.tracks)} objects, {len(traj.events)} contacts, "
              f"{traj.timings_ms.get('total', 0):.0f} ms -> trajectory.json, checks.json")
        if report.passed:
            print(f"checks passed ({', '.join(map(str, report.checks_run))})")
        else:
            print(f"checks failed: {len(report.violations)} violation(s)")
            for v in report.violations:
                where = f" {v.object_id}" if v.object_id else ""
                when = f" frame {v.frame}" if v.frame is not None else ""
                print(f"  {v.check}{where}{when}: observed {v.observed}, allowed {v.allowed}. {v.hint}")
    return 0 if report.passed else 3
