"""Benchmark: the whole real-photo outcome corpus (tests/data/real_scenes.yaml) through
`physlayer eval`, then the checks against the recorded verdicts.

Prints the scorecard totals for real photos and built scenes apart, the runs still wrong
(their verdict's failure words and note), and every run whose checks passed on a video a
person judged wrong (must be none). Exit 1 when there is such a false pass.

    python tools/bench_eval.py [-o runs/eval-real] [--previous OLD/scorecard.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("-o", "--out", default="runs/eval-real")
    ap.add_argument("--previous")
    ap.add_argument("--corpus", default=str(ROOT / "tests" / "data" / "real_scenes.yaml"))
    args = ap.parse_args()
    from physlayer_agent import cli

    t0 = time.perf_counter()
    argv = ["eval", args.corpus, "-o", args.out] + (["--previous", args.previous] if args.previous else [])
    cli.main(argv)
    wall = time.perf_counter() - t0
    card = json.loads((Path(args.out) / "scorecard.json").read_text())
    print(f"\n{len(card['results'])} runs in {wall:.0f} s")
    for key in ("outcome_real", "outcome_built", "outcome_all"):
        t = card["totals"].get(key)
        if t:
            print(f"{key}: {t['n']} runs / {t['scenes']} scenes, checks passed {t['checks_passed']}, expected met "
                  f"{t['expected_ok']}, right on motion {t['right_on_motion']}, agreement {t['agreement']}, "
                  f"false passes {t['false_passes']}")
    from physlayer_agent.evaluation.corpus import load_corpus

    notes = {c.id: c.verdict_note for c in load_corpus(args.corpus).cases}
    print("\nruns judged wrong:")
    for r in card["results"]:
        if r.get("verdict") not in (None, "right"):
            print(f"  {r['id']}: {r['verdict']} -- {notes.get(r['id'], '')} (checks: {r.get('violations')})")
    false = card["totals"].get("outcome_all", {}).get("false_passes", [])
    right = card["totals"].get("outcome_all", {}).get("right_on_motion") or 0.0
    print(f"\nright on motion {100 * right:.1f}% (target >= 90%: {'met' if right >= 0.9 else 'MISSED'}); "
          f"false passes {len(false)} (target 0: {'met' if not false else 'MISSED'})")
    return 1 if false else 0


if __name__ == "__main__":
    sys.exit(main())
