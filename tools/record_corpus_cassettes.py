"""Record corpus cassettes through each provider's official SDK.

    python tools/record_corpus_cassettes.py [--provider openai|anthropic|gemini|all] [--split test]
                                            [--limit 12] [--live --model MODEL]

Without ``--live`` the SDK talks to the loopback stand-in server
(``physlayer_agent.testing.fake_llm``), which answers each case with the offline planner's
plan: the cassette then pins the wire format each SDK really sends and parses, not a model's
judgement (what CI replays, tests/test_planning_corpus_replay.py). With ``--live`` and a key
in the environment (OPENAI_API_KEY, ANTHROPIC_API_KEY, GEMINI_API_KEY) the same cases go to
the real API and the cassette holds that model's replies; grade them with
``python tools/bench_planning.py`` style scoring (planning.grading.score_plan).
Cassettes go to tests/cassettes/corpus_<provider>.json.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHAPES = ("openai", "anthropic", "gemini")
NOTE = (
    "Recorded through the official SDK from the loopback stand-in server (physlayer_agent.testing.fake_llm), "
    "which answers with the offline planner's plan: the wire format, not a model. Re-record with "
    "python tools/record_corpus_cassettes.py (add --live and a key for a real model)."
)


def cases(split: str, limit: int):
    from physlayer_agent.planning.grading import load_corpus

    c = load_corpus(ROOT / "tests" / "data" / "prompt_corpus.yaml")
    picked = [x for x in c.split(split) if x["task"] != "unsupported"][:limit]
    return c, picked


def record(shape: str, split: str, limit: int, live: bool, model: str | None) -> Path:
    from physlayer_agent.planning import Settings, plan_scene
    from physlayer_agent.planning.providers import get_provider
    from physlayer_agent.planning.providers.replay import ReplayProvider
    from physlayer_agent.planning.rule_planner import plan_instruction
    from physlayer_agent.testing.fake_llm import FakeLLMServer

    path = ROOT / "tests" / "cassettes" / f"corpus_{shape}.json"
    c, picked = cases(split, limit)
    rec = ReplayProvider(path, stands_for=shape, live=get_provider(shape), record=True, note=None if live else NOTE)
    if live:
        for case in picked:
            plan_scene(c.scenes[case["scene"]], case["text"], provider=rec, model=model, max_attempts=1)
        return path
    replies = {
        case["text"]: plan_instruction(c.scenes[case["scene"]], case["text"]).plan.model_dump_json() for case in picked
    }

    def answer(body) -> str:
        # the stand-in reads which case this is from the rendered prompt the SDK sent
        sent = json.dumps(body)
        hits = [t for t in replies if json.dumps(json.dumps(t))[1:-1] in sent]
        return replies[max(hits, key=len)] if hits else json.dumps({"unsupported": "not a corpus case"})

    with FakeLLMServer(shape, answer) as srv:
        for case in picked:
            plan_scene(
                c.scenes[case["scene"]],
                case["text"],
                provider=rec,
                model="stand-in",
                settings=Settings(base_url=srv.base_url),
                max_attempts=1,
            )
    return path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--provider", choices=[*SHAPES, "all"], default="all")
    ap.add_argument("--split", default="test")
    ap.add_argument("--limit", type=int, default=12)
    ap.add_argument("--live", action="store_true")
    ap.add_argument("--model")
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT))
    for shape in SHAPES if args.provider == "all" else [args.provider]:
        print("recorded", record(shape, args.split, args.limit, args.live, args.model))
    return 0


if __name__ == "__main__":
    sys.exit(main())
