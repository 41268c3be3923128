"""Scoring follow-up conversations: does each turn do what was asked, in the simulated motion?

A case is a photo with its objects, a first instruction and follow-ups, each with what it must
do compared with the turn shown before it (see ``tests/data/followup_corpus.yaml``). Each
conversation runs in its own copy of the analysed scene: the first instruction is planned
and simulated, every follow-up goes through :func:`physlayer_agent.refine.refine` (no video,
for speed), and the target's displacement in the trajectory is compared with the turn before.
"""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["TurnScore", "load_corpus", "load_photo", "run_case", "score_turn"]


@dataclass
class TurnScore:
    case: str
    turn: int
    text: str
    ok: bool
    why: list[str] = field(default_factory=list)
    read_as: str = ""
    checks_passed: bool | None = None


def load_corpus(path: str | Path) -> dict[str, Any]:
    import yaml

    data = yaml.safe_load(Path(path).read_text())
    if not isinstance(data, dict) or "cases" not in data or "scenes" not in data:
        from .errors import InputFileError

        raise InputFileError(Path(path), "is not a corpus: it needs 'scenes' and 'cases'")
    return data


def load_photo(source: str):
    """``skimage:NAME`` (stereo_motorcycle: the left view), ``sklearn:FILE`` or a path."""
    import numpy as np

    if source.startswith("skimage:"):
        import skimage.data

        img = getattr(skimage.data, source.split(":", 1)[1])()
        img = img[0] if isinstance(img, tuple) else img
    elif source.startswith("sklearn:"):
        from sklearn.datasets import load_sample_image

        img = load_sample_image(source.split(":", 1)[1])
    else:
        from .perception.io import load_image

        img = load_image(source)
    img = np.asarray(img)
    return np.repeat(img[..., None], 3, axis=2) if img.ndim == 2 else img[..., :3]


def _analysed(scene_name: str, spec: dict[str, Any], cache: Path) -> Path:
    from .perception import AnalyzeOptions, analyze, parse_object_hint

    folder = cache / f"scene-{scene_name}"
    if not (folder / "scene.json").exists():
        hints = [parse_object_hint(f"{label}={box}") for label, box in spec["objects"].items()]
        analyze(load_photo(spec["photo"]), folder, AnalyzeOptions(view=spec.get("view", "side"), objects=hints,
                                                                  sheet=False))
    return folder


def _path(run: Path, oid: str):
    from .schema.trajectory import Trajectory

    p = run / "trajectory.json"
    if not p.exists():
        return []
    return Trajectory.model_validate_json(p.read_text()).path(oid)


def _displacement(run: Path, oid: str) -> tuple[float, float] | None:
    """Where the object ended up relative to its start, px."""
    path = _path(run, oid)
    if len(path) < 2:
        return None
    return path[-1].x - path[0].x, path[-1].y - path[0].y


def _peak_speed(run: Path, oid: str, side: bool) -> float | None:
    """Fastest the object was pushed, px/s: what 'harder' and 'slower' change even when it
    hits something and comes back (its net displacement need not grow). In a side view only
    the horizontal speed counts: falling off a shelf's end is gravity's speed, not the push's."""
    speeds = [abs(s.vx) if side else math.hypot(s.vx, s.vy) for s in _path(run, oid)]
    return max(speeds) if speeds else None


_DIRS = {"left": (-1.0, 0.0), "right": (1.0, 0.0), "up": (0.0, -1.0), "down": (0.0, 1.0)}


def score_turn(expect: dict[str, Any], plan: dict[str, Any], before: tuple[float, float] | None,
               after: tuple[float, float] | None, size: float, turns_dir: Path, run: Path,
               speeds: tuple[float | None, float | None] = (None, None)) -> list[str]:
    """Every expectation the turn misses (empty = it did what was asked)."""
    why: list[str] = []
    visible = 0.03 * size
    if "targets" in expect and sorted(plan.get("targets", [])) != sorted(expect["targets"]):
        why.append(f"targets {plan.get('targets')} != {expect['targets']}")
    if expect.get("slower") or expect.get("faster"):
        a, b = speeds
        if a is None or b is None:
            why.append("no motion to compare")
        else:
            if expect.get("slower") and not b < 0.9 * a:
                why.append(f"not slower: peak {b:.0f} px/s after {a:.0f} px/s")
            if expect.get("faster") and not b > 1.1 * a:
                why.append(f"not faster: peak {b:.0f} px/s after {a:.0f} px/s")
    if expect.get("reversed"):
        turned = (before is not None and after is not None and before[0] * after[0] + before[1] * after[1] < 0
                  and math.hypot(*after) >= visible)
        if not turned:
            why.append(f"not reversed: {before} then {after}")
    if "moved" in expect:
        ux, uy = _DIRS[expect["moved"]]
        along = after[0] * ux + after[1] * uy if after else 0.0
        if along < visible:
            why.append(f"moved {along:.1f} px {expect['moved']}, needs >= {visible:.1f}")
    if "undo_to" in expect:
        ref = turns_dir / f"{int(expect['undo_to']):03d}" / "trajectory.json"
        if not ref.exists() or json.loads(ref.read_text())["frames"] != json.loads(
                (run / "trajectory.json").read_text())["frames"]:
            why.append(f"the motion is not turn {expect['undo_to']}'s")
    if expect.get("inserted") and not plan.get("insert"):
        why.append("nothing inserted")
    if "keeps" in expect:
        kept = _displacement(run, expect["keeps"])
        if kept is None or math.hypot(*kept) < visible:
            why.append(f"{expect['keeps']} no longer moves ({kept})")
    return why


def _target(expect: dict[str, Any], plan: dict[str, Any]) -> str | None:
    ids = expect.get("targets") or plan.get("targets") or []
    controlled = [a["object_id"] for a in (plan.get("control") or {}).get("actions", [])]
    return next((i for i in ids if i in controlled), ids[0] if ids else None)


def run_case(case: dict[str, Any], scenes: dict[str, Any], work: Path) -> list[TurnScore]:
    """Run one conversation in ``work``; a score per follow-up turn."""
    from .errors import PhysicsCheckFailed, UserError
    from .planning import plan_run
    from .refine import refine

    spec = scenes[case["scene"]]
    template = _analysed(case["scene"], spec, work)
    run = work / case["id"]
    shutil.rmtree(run, ignore_errors=True)
    shutil.copytree(template, run)
    first = plan_run(run, case["text"])
    scene = json.loads((run / "scene.json").read_text())
    size = float(max(scene["image"]["width"], scene["image"]["height"]))
    scores: list[TurnScore] = []
    if first.plan is None:
        return [TurnScore(case["id"], 1, case["text"], False, [f"first instruction refused: {first.unsupported}"])]
    for n, turn in enumerate(case["turns"], start=2):
        expect = turn.get("expect", {})
        passed: bool | None = None
        try:
            summary = refine(run, turn["text"], make_video=False)
            passed = summary.checks_passed
        except PhysicsCheckFailed as e:
            passed = False
            del e
        except UserError as e:
            scores.append(TurnScore(case["id"], n, turn["text"], False, [f"refused: {e}"]))
            break
        plan = json.loads((run / "plan.json").read_text())
        target = _target(expect, plan)
        before = _displacement(run / "turns" / f"{n - 1:03d}", target or "")
        after = _displacement(run, target or "")
        side = scene["view"] == "side"
        speeds = (_peak_speed(run / "turns" / f"{n - 1:03d}", target or "", side), _peak_speed(run, target or "", side))
        why = score_turn(expect, plan, before, after, size, run / "turns", run, speeds)
        conv = json.loads((run / "conversation.json").read_text())
        scores.append(TurnScore(case["id"], n, turn["text"], not why, why, conv["turns"][-1]["read_as"], passed))
    return scores
