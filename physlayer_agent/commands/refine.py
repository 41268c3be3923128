"""physlayer refine RUN_DIR "FOLLOW-UP": change the last video of a run by a follow-up.

"slower", "harder", "a bit further", "the other way", "now push it to the right", "not the
cup, the saucer", "also drop a ball on the book", "undo". Every turn's plan and video stay in
RUN_DIR/turns/<n>/; conversation.json lists them. Exit codes as for animate: 0, 2 (bad input,
nothing changed), 3 (checks still failing; the best attempt is the turn).
"""

from __future__ import annotations

import argparse
import sys

from . import animate as _animate
from . import render as _render


def register(sub) -> None:
    p = sub.add_parser("refine", help="follow-up on a run: slower, the other way, also drop a ball, undo",
                       description="Refine the last video of RUN_DIR with a follow-up instruction instead of starting "
                       "over. Each turn's plan and video are kept in RUN_DIR/turns/<n>/ (conversation.json lists "
                       "them). Exit 0 success, 2 bad input (nothing changed), 3 physics checks still failing.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="a run folder written by 'physlayer animate'")
    p.add_argument("instruction", metavar="FOLLOW-UP", help='e.g. "slower", "the other way", "also drop a ball"')
    g = p.add_argument_group("planning")
    _animate.add_planning_arguments(g)
    r = p.add_argument_group("rendering")
    _render.add_render_arguments(r)
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--json", action="store_true", help="print summary.json instead of the text summary")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from .. import conversation
    from ..errors import PhysicsCheckFailed
    from ..refine import refine
    from ..rundir import RunDir

    progress = _animate.ProgressLines(not args.quiet and not args.json)
    try:
        summary = refine(args.run_dir, args.instruction, provider=args.provider, model=args.model,
                         max_attempts=args.max_attempts, render_options=_render.render_options(args),
                         progress=progress, planner_kwargs=_animate.planner_kwargs(args))
        code = 0
    except PhysicsCheckFailed as e:
        summary, code = e.report, 3
        print(f"physlayer refine: {e}", file=sys.stderr)
    if not args.json:
        last = conversation.load(RunDir(args.run_dir, create=False)).last()
        if last is not None:
            print(f"turn {last.number}: {last.read_as} (kept in {args.run_dir}/{last.folder})")
    _animate.print_summary(summary, args.json)
    return code


__all__ = ["register", "run"]
