"""Planning benchmark: the prompt-regression corpus on the offline planner, then the whole
agent loop with the real physics stage on every supported sentence.

    python tools/bench_planning.py [--no-physics]

Prints the corpus rates, the planner's time per sentence, and for the loop: how many plans
passed the physics checks, in how many attempts, and the wall time per instruction.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-physics", action="store_true")
    args = ap.parse_args()

    from test_planning_corpus import grade, load_corpus  # the corpus and its grader live with the tests

    from physlayer_agent.planning import physics_simulate_run, plan_run
    from physlayer_agent.planning.offline import plan_instruction

    scenes, entries = load_corpus()
    t = time.perf_counter()
    s = grade(scenes, entries)
    dt = (time.perf_counter() - t) / len(entries)
    print(f"corpus: {s['n']} instructions + {s['oos_n']} out of scope on {len(scenes)} scenes")
    print(f"  task type {s['task'] / s['n']:.1%}  targets {s['targets'] / s['n']:.1%}  direction {s['dir'] / s['dir_n']:.1%}  "
          f"properties {s['props'] / max(1, s['props_n']):.1%}  valid {s['valid'] / s['n']:.1%}  unsupported {s['oos'] / s['oos_n']:.1%}")
    times = []
    for e in entries:
        t = time.perf_counter()
        plan_instruction(scenes[e["scene"]], e["text"] or "")
        times.append((time.perf_counter() - t) * 1000)
    print(f"  offline planner: median {statistics.median(times):.2f} ms, max {max(times):.2f} ms per sentence (grading {dt * 1000:.1f} ms)")
    if args.no_physics or physics_simulate_run() is None:
        print("loop with physics: skipped" + ("" if args.no_physics else " (physics stage not installed)"))
        return 0
    from test_planning_loop import write_run

    ok = attempts = 0
    walls, failures = [], []
    with tempfile.TemporaryDirectory() as tmp:
        supported = [e for e in entries if e["task"] != "unsupported"]
        for i, e in enumerate(supported):
            run = write_run(Path(tmp) / f"r{i}", scenes[e["scene"]])
            t = time.perf_counter()
            res = plan_run(run, e["text"])
            walls.append(time.perf_counter() - t)
            ok += res.ok
            attempts += res.attempts
            if not res.ok:
                failures.append((e["scene"], e["text"], sorted({p["msg"].split(" ")[0].rstrip(":") for p in res.problems})))
    print(f"loop with real physics: {ok}/{len(supported)} plans passed the checks, {attempts / len(supported):.2f} attempts on "
          f"average; wall median {statistics.median(walls):.2f} s, max {max(walls):.2f} s per instruction")
    for f in failures:
        print("  still failing:", *f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
