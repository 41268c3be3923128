"""physlayer animate IMAGE "INSTRUCTION": the whole loop, photo + sentence -> video.

Exit codes: 0 success; 2 bad input or an unsupported instruction; 3 physics checks still
failing after the retries (the best attempt, its video and every report are still written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import analyze as _analyze
from . import checks as _checks
from . import render as _render


def register(sub) -> None:
    p = sub.add_parser("animate", help="photo + instruction -> video, the whole loop",
                       description="Analyze the photo, plan the instruction (retrying when physics checks fail), "
                       "simulate and render. Exit 0 success, 2 bad input or unsupported instruction, "
                       "3 physics checks still failing after the retries (best attempt written).")
    p.add_argument("image", metavar="IMAGE", help="the photo (PNG, JPEG, ...)")
    p.add_argument("instruction", metavar="INSTRUCTION", help='e.g. "drop a red rubber ball on the book"')
    p.add_argument("-o", "--out", metavar="RUN_DIR", help="run folder (default: runs/<image name>)")
    _analyze.add_perception_arguments(p)
    g = p.add_argument_group("planning")
    add_planning_arguments(g)
    r = p.add_argument_group("rendering")
    _render.add_render_arguments(r)
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--json", action="store_true", help="print summary.json instead of the text summary")
    _checks.add_wait_argument(p)
    p.set_defaults(run=run)


def add_planning_arguments(p) -> None:
    p.add_argument("--provider", default="offline", choices=["offline", "openai", "anthropic", "gemini", "replay"],
                   help="planner (default: offline, deterministic, no key)")
    p.add_argument("--model", metavar="M", help="model name for an LLM provider")
    p.add_argument("--base-url", metavar="URL", help="OpenAI-compatible server (vLLM, llama.cpp, Ollama, LM Studio)")
    p.add_argument("--max-attempts", type=int, default=3, metavar="N", help="plan attempts when checks fail (default 3)")
    p.add_argument("--frames", type=int, metavar="N", help="sample N frames (16 = the paper); default every step")
    p.add_argument("--steps", type=int, metavar="N", help="simulation steps (default 160 at 30 Hz)")
    p.add_argument("--no-vision", action="store_true",
                   help="do not send the photo to an LLM provider (it then reads the text summary only)")


def planner_kwargs(args: argparse.Namespace) -> dict:
    """What the planning arguments mean for plan_run: server, vision, fixed settings."""
    planner: dict = {"base_url": args.base_url}
    if getattr(args, "no_vision", False):
        from ..planning import Settings

        planner["settings"] = Settings(vision=False)
    overrides = sim_overrides(args)
    if overrides:
        planner["sim_overrides"] = overrides
    return planner


def sim_overrides(args: argparse.Namespace) -> dict:
    out = {}
    if args.frames is not None:
        out["frames"] = args.frames
    if args.steps is not None:
        out["steps"] = args.steps
    return out


class ProgressLines:
    """Progress on stderr, readable in a terminal and in CI logs: a line when a stage starts,
    then one per quarter of it."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.stage: str | None = None
        self.next_mark = 0.0

    def __call__(self, stage: str, fraction: float, message: str = "") -> None:
        if not self.enabled:
            return
        if stage != self.stage:
            self.stage, self.next_mark = stage, 0.0
        if fraction + 1e-9 >= self.next_mark:
            while self.next_mark <= fraction + 1e-9:
                self.next_mark += 0.25
            print(f"[{stage}] {100 * min(fraction, 1.0):3.0f}% {message}".rstrip(), file=sys.stderr, flush=True)


def run(args: argparse.Namespace) -> int:
    from ..errors import PhysicsCheckFailed
    from ..pipeline import animate

    options = _analyze.analyze_options(args)  # every option, the instruction and the key: before the folder
    render_options = _render.render_options(args)
    render_options.check()
    out = Path(args.out) if args.out else Path("runs") / (Path(args.image).stem or "run")
    progress = ProgressLines(not args.quiet and not args.json)
    planner = planner_kwargs(args)
    try:
        summary = animate(args.image, args.instruction, out, analyze_options=options, provider=args.provider,
                          model=args.model, max_attempts=args.max_attempts, render_options=render_options,
                          progress=progress, planner_kwargs=planner, wait=args.wait)
        code = 0
    except PhysicsCheckFailed as e:
        summary, code = e.report, 3
        print(f"physlayer animate: {e}", file=sys.stderr)
    print_summary(summary, args.json)
    return code


def _scene_lines(run_dir: str) -> list[str]:
    """The estimated view and the t=0 settle of the run's scene, for people."""
    from ..perception.settle import settle_summary
    from ..schema.scene import Scene

    path = Path(run_dir) / "scene.json"
    if not path.is_file():
        return []
    try:
        scene = Scene.model_validate_json(path.read_text())
    except ValueError:
        return []
    # a side view is what one expects; a top view read from the photo is worth a line
    lines = [view_line(scene)] if scene.view_source != "given" and str(scene.view) == "top" else []
    settle = settle_summary(scene.settle)
    return lines + ([f"settle (t=0): {settle}"] if settle else [])


def view_line(scene) -> str:
    other = "side" if str(scene.view) == "top" else "top"
    return f"view: {scene.view} ({scene.view_source}; --view {other} to change)"


def print_summary(summary, as_json: bool) -> None:
    if as_json:
        print(summary.model_dump_json(indent=2))
        return
    checks = "passed" if summary.checks_passed else f"FAILED ({len(summary.violations)} violation(s))"
    print(f"task: {summary.task_type} {', '.join(summary.targets)} -- {summary.instruction!r}")
    for line in _scene_lines(summary.run_dir):
        print(line)
    if summary.grounded:
        print(f"objects named by the planner (no --object given): {', '.join(summary.grounded)}")
    print(f"attempts: {summary.attempts}; physics checks {checks}")
    for v in summary.violations[:5]:
        seen = f" (observed {v['observed']}, allowed {v.get('allowed', '')})" if v.get("observed") is not None else ""
        print(f"  - {v.get('loc', '/')}: {v.get('msg', '')}{seen}")
    print("time: " + ", ".join(f"{k} {v:.2f} s" for k, v in summary.timings_s.items()))
    q = summary.quality
    if q:
        bits = [f"{k} {q[k]:.3g}" for k in ("motion_mean_px", "background_psnr_db", "temporal_flicker") if q.get(k) is not None]
        if bits:
            print("quality: " + ", ".join(bits))
    for name, path in summary.outputs.items():
        print(f"{name}: {path}")
    sys.stdout.flush()


__all__ = ["register", "run", "add_planning_arguments", "planner_kwargs", "sim_overrides", "print_summary",
           "ProgressLines"]
