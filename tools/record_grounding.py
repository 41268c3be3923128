"""Record grounding cassettes from a real vision model (for people who have keys).

    OPENAI_API_KEY=... python tools/record_grounding.py openai [--model gpt-4.1-mini] [-o FILE]

Runs the same call as tests/test_planning_vision.py::test_grounding_cassette_replays -- the
coffee photo, no objects given, "push the cup to the left" -- through the official SDK and
writes the reply to a cassette (default tests/cassettes/ground_<provider>_coffee_live.json).
Nothing here runs in CI; CI replays the cassettes recorded from the loopback stand-in server.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]


def main(argv: list[str] | None = None) -> int:
    import skimage.data
    from test_planning_vision import empty_scene

    from physlayer_agent.planning import Settings, plan_scene
    from physlayer_agent.planning.providers import get_provider
    from physlayer_agent.planning.providers.replay import ReplayProvider

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("provider", choices=["openai", "anthropic", "gemini"])
    ap.add_argument("--model", help="model name (default: the provider's)")
    ap.add_argument("-o", "--out", help="cassette file")
    args = ap.parse_args(argv)
    out = Path(args.out or ROOT / "tests" / "cassettes" / f"ground_{args.provider}_coffee_live.json")
    rec = ReplayProvider(out, stands_for=args.provider, live=get_provider(args.provider), record=True,
                         note=f"Recorded from the real {args.provider} API by tools/record_grounding.py.")
    res, _, _ = plan_scene(empty_scene(), "push the cup to the left", provider=rec, model=args.model,
                           settings=Settings(timeout_s=120), photo=skimage.data.coffee())
    print(f"{args.provider}: {res.status}; grounding: {res.grounding.model_dump() if res.grounding else None}")
    print(f"cassette: {out}")
    return 0 if res.status == "grounded" else 1


if __name__ == "__main__":
    sys.exit(main())
