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


def _room_for(scene, sx) -> bool:
    """Whether the crate put in the way can be pushed the visible 5% of the image and stay in
    the picture (a crate at the picture's edge makes a seed no push can pass)."""
    from physlayer_agent.physics.outcome import MOTION_FRAC

    box = scene.object("crate_block").box
    room = scene.image.width - box.x1 if sx > 0 else box.x0
    return room >= MOTION_FRAC * max(scene.image.width, scene.image.height) and _crate_stands(scene, box)


def _crate_stands(scene, box) -> bool:
    """Whether the crate stands on what the target stands on (a crate overhanging a book's
    end falls at once, and knocks things about before anything is pushed)."""
    if str(scene.view) == "top":
        return True
    cx, base = (box.x0 + box.x1) / 2, box.y1
    spans = [(min(s.segment.a.x, s.segment.b.x), max(s.segment.a.x, s.segment.b.x)) for s in scene.surfaces
             if str(s.kind) not in ("frame", "wall") and abs((s.segment.a.y + s.segment.b.y) / 2 - base) <= 4]
    spans += [(o.box.x0, o.box.x1) for o in scene.objects if o.id != "crate_block" and abs(o.box.y0 - base) <= 4]
    return not spans or any(x0 <= cx <= x1 for x0, x1 in spans)


def seeded_repairs(c) -> dict:
    """The repair runs: for each control case with a direction, a first attempt seeded too
    strong (x6), too weak (x0.1) and blocked (a heavy crate in the way); returns the counts
    of the runs whose first attempt failed and of those that passed within 3 attempts."""
    from physlayer_agent.planning.providers.offline import OfflineProvider

    cases = [x for x in c.cases if x.get("outcome") and x["task"] == "control" and isinstance(x.get("direction"), list)]
    res: dict = {"seeded": 0, "failed_first": 0, "converged": 0, "attempts": [], "per": {}, "misses": [],
                 "no_room": []}
    for case in cases:
        scene = c.scenes[case["scene"]]
        runs = [
            ("too strong", scene, OfflineProvider(start_strength=6.0)),
            ("too weak", scene, OfflineProvider(start_strength=0.1)),
        ]
        if abs(case["direction"][0]) > 0.5 and len(case["targets"]) == 1:
            blocked = _blocked(scene, case["targets"][0], case["direction"][0])
            if _room_for(blocked, case["direction"][0]):
                runs.append(("blocked", blocked, OfflineProvider()))
            else:
                res["no_room"].append(case["id"])
        for kind, sc, prov in runs:
            res["seeded"] += 1
            out, _ = _run(sc, case["text"], provider=prov)
            if out.status == "unsupported" or not out.attempts or out.attempts[0].stage == "ok":
                continue
            res["failed_first"] += 1
            res["attempts"].append(len(out.attempts))
            res["per"].setdefault(kind, [0, 0])[1] += 1
            if out.status == "ok":
                res["converged"] += 1
                res["per"][kind][0] += 1
            else:
                res["misses"].append((case["id"], kind, case["text"], sorted({p.get("check", "?") for p in out.problems})))
    return res


def repair_runs(c, verbose):
    r = seeded_repairs(c)
    n, ok = r["failed_first"], r["converged"]
    print(
        f"repair: {r['seeded']} seeded runs, {n} failed their first attempt; {ok}/{n} passed within "
        f"3 attempts ({ok / max(1, n):.1%}), mean {statistics.mean(r['attempts'] or [0]):.2f} attempts; "
        + ", ".join(f"{k} {a}/{b} ({a / max(1, b):.0%})" for k, (a, b) in r["per"].items())
    )
    if r["no_room"]:
        print(f"   not seeded blocked ({len(r['no_room'])}): the crate would stand less than the visible move (5% of "
              f"the image) from the picture's edge, or off the target's support, so no push can pass: "
              f"{', '.join(r['no_room'])}")
    for m in r["misses"] if verbose else []:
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
