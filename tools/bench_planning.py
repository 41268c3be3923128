"""Planning benchmark: the instruction corpus on the offline planner, the control runs through
the real physics, and the repair loop on failures seeded on purpose.

    python tools/bench_planning.py [--split dev|test|all] [--no-physics] [--no-repair] [-v]

1. corpus: task / targets / direction / property rates per split (planning.grading);
2. outcomes: every control case with an ``outcome`` is planned and simulated through the
   agent loop (up to 3 attempts) on its described scene, and the last trajectory is judged
   by ``grading.score_outcome``: moved as asked, visibly, and still in the picture unless
   the case allows leaving;
3. repair: control cases replanned from a seeded first attempt -- too strong (speed x6),
   too weak (x0.1) and blocked (a heavy crate put in the way) -- counting the runs whose first
   attempt failed and how many of them passed within 3 attempts.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "data" / "prompt_corpus.yaml"


def corpus_rates(c, splits, verbose):
    from physlayer_agent.planning.grading import score_plan, summarize
    from physlayer_agent.planning.rule_planner import plan_instruction

    for split in splits:
        t = time.perf_counter()
        scores = []
        for case in c.split(split):
            res = plan_instruction(c.scenes[case["scene"]], case["text"] or "")
            scores.append(score_plan(case, res.plan, res.unsupported, c.scenes[case["scene"]]))
        ms = (time.perf_counter() - t) * 1000 / max(1, len(scores))
        s = summarize(scores)
        print(
            f"corpus {split}: {s['n']} instructions + {s['out_of_scope']} out of scope; task {s['task']:.1%}  "
            f"targets {s['targets']:.1%}  direction {s['direction']:.1%} (of {s['direction_n']})  "
            f"properties {s['properties']:.1%}  valid {s['valid']:.1%}  refusals {s['refused_ok']:.1%}  ({ms:.1f} ms/case)"
        )
        if verbose:
            for f in s["failures"]:
                print("   miss:", *f)


def _run(scene, text, provider=None, extra=None):
    """(loop outcome, last trajectory) of one sentence on a described scene, real physics."""
    from physlayer_agent.physics import simulate
    from physlayer_agent.planning import plan_scene
    from physlayer_agent.planning.grading import described_masks

    masks = described_masks(scene)
    last = {}

    def sim(plan):
        result = simulate(scene, plan, masks)
        last["t"] = result.trajectory
        return result.report

    out, _, _ = plan_scene(scene, text, provider=provider or "offline", simulate=sim)
    return out, last.get("t")


def outcomes(c, splits, verbose):
    from physlayer_agent.planning.grading import score_outcome

    for split in splits:
        cases = [x for x in c.split(split) if x.get("outcome") and x["task"] == "control"]
        ok = first_ok = 0
        walls, misses = [], []
        for case in cases:
            t = time.perf_counter()
            out, traj = _run(c.scenes[case["scene"]], case["text"])
            walls.append(time.perf_counter() - t)
            score = score_outcome(case, traj, out.plan) if traj is not None and out.plan is not None else None
            ok += bool(score and score.ok)
            first_ok += bool(score and score.ok and len(out.attempts) == 1)
            if not (score and score.ok):
                misses.append((case["id"], case["text"], out.status, score.why if score else out.unsupported))
        n = max(1, len(cases))
        print(
            f"outcomes {split}: {ok}/{len(cases)} control runs moved as asked and stayed in the picture unless allowed "
            f"({ok / n:.1%}; {first_ok} on the first attempt); wall median {statistics.median(walls or [0]):.2f} s"
        )
        for m in misses if verbose else []:
            print("   miss:", *m)


def _blocked(scene, target_id, sx):
    """The scene with a heavy crate right in front of ``target_id`` along x (sign sx)."""
    o = scene.object(target_id)
    b = o.box
    w = max(12.0, 0.8 * b.width)
    x0 = b.x1 + 1 if sx > 0 else b.x0 - 1 - w
    crate = o.model_copy(
        update={
            "id": "crate_block",
            "label": "heavy crate",
            "material": "stone",
            "color": "brown",
            "shape": "box",
            "box": b.model_copy(update={"x0": x0, "x1": x0 + w}),
            "centroid": o.centroid.model_copy(update={"x": x0 + w / 2}),
            "mask": "masks/crate_block.png",
        }
    )
    data = scene.model_dump()
    data["objects"].append(crate.model_dump())
    for layer in data["layers"]:
        if o.id in layer["object_ids"]:
            layer["object_ids"].append("crate_block")
    return type(scene).model_validate(data)


def repair_runs(c, verbose):
    from physlayer_agent.planning.providers.offline import OfflineProvider

    cases = [x for x in c.cases if x.get("outcome") and x["task"] == "control" and isinstance(x.get("direction"), list)]
    seeded = failed_first = converged = 0
    attempts = []
    per: dict[str, list[int]] = {}
    misses = []
    for case in cases:
        scene = c.scenes[case["scene"]]
        runs = [
            ("too strong", scene, OfflineProvider(start_strength=6.0)),
            ("too weak", scene, OfflineProvider(start_strength=0.1)),
        ]
        if abs(case["direction"][0]) > 0.5 and len(case["targets"]) == 1:
            runs.append(("blocked", _blocked(scene, case["targets"][0], case["direction"][0]), OfflineProvider()))
        for kind, sc, prov in runs:
            seeded += 1
            out, _ = _run(sc, case["text"], provider=prov)
            if out.status == "unsupported" or not out.attempts or out.attempts[0].stage == "ok":
                continue
            failed_first += 1
            attempts.append(len(out.attempts))
            per.setdefault(kind, [0, 0])[1] += 1
            if out.status == "ok":
                converged += 1
                per[kind][0] += 1
            else:
                misses.append((case["id"], kind, case["text"], sorted({p.get("check", "?") for p in out.problems})))
    print(
        f"repair: {seeded} seeded runs, {failed_first} failed their first attempt; {converged}/{failed_first} passed within "
        f"3 attempts ({converged / max(1, failed_first):.1%}), mean {statistics.mean(attempts or [0]):.2f} attempts; "
        + ", ".join(f"{k} {a}/{b} ({a / max(1, b):.0%})" for k, (a, b) in per.items())
    )
    for m in misses if verbose else []:
        print("   still failing:", *m)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--split", choices=["dev", "test", "all"], default="all")
    ap.add_argument("--no-physics", action="store_true")
    ap.add_argument("--no-repair", action="store_true")
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT))
    from physlayer_agent.planning.grading import load_corpus

    c = load_corpus(CORPUS)
    splits = ["dev", "test"] if args.split == "all" else [args.split]
    print(
        f"corpus: {len(c.cases)} cases on {len(c.specs)} scenes ({', '.join(f'{s} {len(c.split(s))}' for s in ('dev', 'test'))})"
    )
    corpus_rates(c, splits, args.verbose)
    if args.no_physics:
        return 0
    outcomes(c, splits, args.verbose)
    if not args.no_repair:
        repair_runs(c, args.verbose)
    return 0


if __name__ == "__main__":
    sys.exit(main())
