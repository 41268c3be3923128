"""physlayer eval CORPUS.yaml: run a corpus (planner regression and/or outcome runs) and
write a scorecard (markdown + JSON, totals, the diff to a previous one, contact sheets).

Exit codes: 0 every case passed; 1 some case failed (the scorecard says which); 2 bad input.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("eval", help="run a corpus of instructions and write a scorecard",
                       description="Run every case of a corpus YAML (version 1; the old 'entries' form reads too): "
                       "plan cases run the planner alone, outcome cases the whole animate loop on their photo, "
                       "conversation cases a first instruction and its follow-ups (physlayer refine), each turn "
                       "judged against the one before. Writes OUT/scorecard.md, OUT/scorecard.json, "
                       "OUT/sheets/<case>.jpg (conversations: <case>-<turn>.jpg) and OUT/runs/<case>/. "
                       "Exit 0 all passed, 1 some failed, 2 bad input.")
    p.add_argument("corpus", metavar="CORPUS.yaml")
    p.add_argument("--provider", default="offline", choices=["offline", "openai", "anthropic", "gemini", "replay"],
                   help="planner (default: offline)")
    p.add_argument("--model", metavar="M", help="model name for an LLM provider")
    p.add_argument("-o", "--out", metavar="DIR", help="scorecard folder (default: runs/eval-<corpus name>)")
    p.add_argument("--previous", metavar="OLD/scorecard.json", help="a previous scorecard to diff against")
    p.add_argument("--split", choices=["dev", "test"], help="only the cases of this split")
    p.add_argument("--case", dest="cases", action="append", default=[], metavar="ID", help="only this case (repeat)")
    p.add_argument("--kind", choices=["plan", "outcome", "conversation"], help="only the cases of this kind")
    p.set_defaults(run=run)


def _commit() -> str | None:
    try:
        r = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=5,
                           cwd=Path(__file__).resolve().parent)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.strip() or None if r.returncode == 0 else None


def run(args: argparse.Namespace) -> int:
    from ..errors import InputFileError
    from ..evaluation.corpus import load_corpus
    from ..evaluation.runner import run_corpus
    from ..evaluation.scorecard import write_scorecard

    corpus = load_corpus(args.corpus)
    if args.previous and not Path(args.previous).is_file():
        raise InputFileError(args.previous, "previous scorecard not found")
    if args.kind:
        corpus.cases = [c for c in corpus.cases if c.kind == args.kind]
    unknown = [c for c in args.cases if c not in {x.id for x in corpus.cases}]
    if unknown:
        from ..errors import UserError

        raise UserError(f"--case {', '.join(unknown)}: not in {args.corpus}")
    out = Path(args.out) if args.out else Path("runs") / f"eval-{Path(args.corpus).stem}"

    def progress(stage: str, fraction: float, message: str) -> None:
        print(f"[eval] {100 * fraction:3.0f}% {message}", file=sys.stderr, flush=True)

    results = run_corpus(corpus, Path(args.corpus).resolve().parent, out, args.provider, args.model, args.split,
                         args.cases or None, progress)
    card = write_scorecard(out, str(args.corpus), args.provider, results, args.previous, _commit())
    _print(card, out)
    return 0 if all(r.get("passed") for r in results) else 1


def _print(card: dict, out: Path) -> None:
    t = card["totals"]
    for key, v in t.items():
        if isinstance(v, dict):
            print(f"{key}: " + ", ".join(f"{k} {x}" for k, x in v.items()))
    failed = [r["id"] for r in card["results"] if not r.get("passed")]
    print(f"failed: {', '.join(failed) if failed else 'none'}")
    print(f"scorecard: {out / 'scorecard.md'}")


__all__ = ["register", "run"]
