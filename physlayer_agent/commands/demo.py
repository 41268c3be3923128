"""physlayer demo: the README's main job -- one built-in scene, one instruction per task type.

The scene is rendered at run time (physlayer_agent.demo.scene: a table top with a book, a
mug standing on it and a ball), so the project ships no photo. Each task runs the whole
loop on the embedded defaults and writes to ./physlayer-demo/<task>/.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

TASKS = ["insert", "remove", "control"]


def register(sub) -> None:
    p = sub.add_parser("demo", help="run the built-in demo scene for insert, remove and control",
                       description="Render the built-in table-top photo and animate one instruction per task type "
                       "(insert: drop a red rubber ball on the book; remove: remove the book; control: push the cup "
                       "to the right) on the embedded defaults. Writes ./physlayer-demo/<task>/video.mp4 and reports.")
    p.add_argument("-o", "--out", default="physlayer-demo", metavar="DIR", help="output folder (default ./physlayer-demo)")
    p.add_argument("--task", dest="tasks", action="append", choices=TASKS, help="run only this task (repeatable)")
    p.add_argument("--size", type=int, default=512, metavar="N", help="demo photo size in px (default 512)")
    p.add_argument("--frames", type=int, metavar="N", help="sample N frames (16 = the paper); default every step")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..demo import DEMO_TASKS, render_demo_scene
    from ..errors import PhysicsCheckFailed
    from ..perception import AnalyzeOptions, parse_object_hint
    from ..pipeline import animate
    from ..rundir import RunDir
    from .animate import ProgressLines, print_summary

    out = RunDir(args.out)
    scene = render_demo_scene(args.size)
    photo = out.write_image("demo_photo.png", scene.image, stage="demo")
    planner = {"sim_overrides": {"frames": args.frames}} if args.frames else {}
    worst = 0
    for name in args.tasks or TASKS:
        task = DEMO_TASKS[name]
        print(f"== {name}: {task.instruction!r}", flush=True)
        options = AnalyzeOptions(objects=[parse_object_hint(h) for h in scene.hints])
        try:
            summary = animate(photo, task.instruction, Path(args.out) / name, analyze_options=options,
                              progress=ProgressLines(not args.quiet), planner_kwargs=planner)
        except PhysicsCheckFailed as e:
            print(f"physlayer demo: {name}: {e}", file=sys.stderr)
            summary, worst = e.report, max(worst, 3)
        print_summary(summary, as_json=False)
    print(f"demo written to {out.path}/")
    return worst
