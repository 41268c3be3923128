"""physlayer plan RUN_DIR "INSTRUCTION" [--provider ...] [--model M] [--base-url URL]
[--max-attempts N] [--no-simulate] [--json]"""

from __future__ import annotations

import argparse
import json
import sys

from .checks import add_wait_argument, check_args

PROVIDER_CHOICES = ["offline", "openai", "anthropic", "gemini", "replay"]


def register(sub) -> None:
    p = sub.add_parser(
        "plan", help="instruction -> validated plan (offline planner or an LLM), with retries on physics failures",
        description="Plan an animation for the scene in RUN_DIR (from 'physlayer analyze'): the offline planner or an "
        "LLM writes an AnimationPlan, which is validated, simulated and checked; failures are fed back and retried. "
        "Writes plan.json and transcript.jsonl. Exit 0 ok, 2 bad input or unsupported instruction, 3 physics checks "
        "still failing after the retries.",
        epilog="Providers: offline (default, no key); openai (OPENAI_API_KEY, or --base-url for vLLM, llama.cpp, "
        "Ollama, LM Studio); anthropic (ANTHROPIC_API_KEY); gemini (GEMINI_API_KEY); replay (--cassette FILE). "
        "PHYSLAYER_MODEL sets the default model.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="run folder holding scene.json")
    p.add_argument("instruction", metavar="INSTRUCTION", help='what should happen, e.g. "push the cup to the left"')
    p.add_argument("--provider", choices=PROVIDER_CHOICES, default="offline")
    p.add_argument("--model", metavar="M", help="model name (default: the provider's; or PHYSLAYER_MODEL)")
    p.add_argument("--base-url", metavar="URL", help="OpenAI-compatible server, e.g. http://127.0.0.1:8000/v1")
    p.add_argument("--max-attempts", metavar="N", type=int, default=3, help="attempts before giving up (1 to 20, default 3)")
    p.add_argument("--cassette", metavar="FILE", help="recorded replies for --provider replay")
    p.add_argument("--replay-as", metavar="PROVIDER", default="openai", choices=["openai", "anthropic", "gemini"],
                   help="which provider the cassette was recorded from (default openai)")
    p.add_argument("--temperature", type=float, default=0.0)
    p.add_argument("--no-simulate", action="store_true", help="validate only; skip the physics checks")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    add_wait_argument(p)
    p.set_defaults(run=run)


class _Refused(Exception):
    def __init__(self, result):
        super().__init__(result.reason or result.unsupported or "refused")
        self.result = result


def run(args: argparse.Namespace) -> int:
    import os

    from ..errors import PhysicsCheckFailed, UserError
    from ..planning import Settings, plan_run
    from ..planning.providers import get_provider
    from ..rundir import RunDir

    check_args(args)
    provider = args.provider
    if provider == "replay":
        provider = get_provider("replay", cassette=args.cassette, stands_for=args.replay_as)
    settings = Settings(model=args.model or os.environ.get("PHYSLAYER_MODEL"), base_url=args.base_url,
                        temperature=args.temperature)
    run = RunDir(args.run_dir, create=False)
    try:
        with run.transaction("plan", wait=args.wait, command="plan"):
            res = plan_run(run, args.instruction, provider=provider, model=settings.model,
                           max_attempts=args.max_attempts, base_url=args.base_url, simulate=not args.no_simulate,
                           settings=settings)
            if res.status == "unsupported" or (res.status != "ok" and (res.report is None or res.report.passed)):
                raise _Refused(res)  # exit 2: the folder's results stay as they were
    except _Refused as e:
        res = e.result
    if args.json:
        print(json.dumps(res.to_dict(), indent=2, default=str))
    if res.status == "unsupported":
        if not args.json:
            print(f"physlayer plan: {res.unsupported}", file=sys.stderr)
        return 2
    if res.status != "ok":
        detail = "; ".join(f"{p.get('loc')}: {p.get('msg')}" for p in res.problems[:5])
        msg = f"{res.reason} ({res.attempts} attempt(s)); last problems: {detail}; see {res.transcript}"
        if res.report is not None and not res.report.passed:
            if args.json:
                return 3
            raise PhysicsCheckFailed(msg, res.report)
        if args.json:
            return 2
        raise UserError(msg)
    if not args.json:
        p = res.plan
        checks = "checks passed" if res.report and res.report.passed else ("not simulated" if not res.simulated else "no checks")
        print(f"{res.plan_path}: {p.task_type} plan for {', '.join(p.targets)} "
              f"({res.attempts} attempt(s), {res.provider}, {checks})")
        print(f"  {p.rationale}")
    return 0
