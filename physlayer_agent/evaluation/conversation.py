"""Conversation cases: does each follow-up do what was asked, in the simulated motion?

A case is a photo scene, a first sentence and follow-up ``turns``, each with what it must do
compared with the turn shown before it (:class:`.corpus.TurnExpect`). The scene is analysed
once per corpus run (``OUT/scenes/<scene>-<hash of its spec>/``) and copied into the case's run folder; the first
sentence is planned and simulated, every follow-up goes through
:func:`physlayer_agent.refine.refine`, and the target's motion in each turn's trajectory is
compared with the turn before. With ``sheets`` every turn is rendered and its keyframe sheet
kept as ``OUT/sheets/<case>-<turn>.jpg``.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from .corpus import Case, PhotoScene, TurnExpect, analyze_options, load_photo
from .scorecard import save_sheet

__all__ = ["run_conversation", "judge_turn", "launch_speed"]

VISIBLE = 0.03  # of the image size: a move, a reversal or a kept push that shows
RATIO = 0.9  # slower/shorter: at most 0.9x the turn before (faster/further: at least 1/0.9x)


def _analysed(base: str, name: str, spec: PhotoScene, out: Path) -> Path:
    """The scene analysed once per corpus run (per scene spec); a half-written folder is never
    used."""
    from ..perception import analyze

    key = hashlib.sha256(spec.model_dump_json().encode()).hexdigest()[:12]  # a changed box is a new scene
    folder = out / "scenes" / f"{name}-{key}"
    if not (folder / "scene.json").is_file():
        folder.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=folder.parent))
        options = analyze_options(spec)
        options.sheet = False
        analyze(load_photo(spec, base), tmp, options)
        shutil.rmtree(folder, ignore_errors=True)
        os.replace(tmp, folder)
    return folder


def _path(run: Path, oid: str) -> list[tuple[float, Any]]:
    """(time s, state) of the object over the turn's frames."""
    from ..schema.trajectory import Trajectory

    p = run / "trajectory.json"
    if not p.is_file() or not oid:
        return []
    traj = Trajectory.model_validate_json(p.read_text())
    return [(f.time_s, s) for f in traj.frames for s in f.objects if s.id == oid]


def _displacement(run: Path, oid: str) -> tuple[float, float] | None:
    """Where the object ended up relative to its start, px."""
    path = [s for _, s in _path(run, oid)]
    return (path[-1].x - path[0].x, path[-1].y - path[0].y) if len(path) >= 2 else None


def launch_speed(path: list[tuple[float, Any]], side: bool) -> float | None:
    """The fastest the object was sent, px/s: what "harder" and "slower" change even when it
    hits something and comes back. Frames are sampled after a push has begun to slow, so each
    interval's start speed is read back from its displacement too (under a constant
    deceleration ``dx = (v0 + v1) dt / 2``). In a side view only the horizontal speed counts:
    falling off a shelf's end is gravity's speed, not the push's."""
    if len(path) < 2:
        return None

    def speed(vx: float, vy: float) -> float:
        return abs(vx) if side else math.hypot(vx, vy)

    best = max(speed(s.vx, s.vy) for _, s in path)
    for (ta, a), (tb, b) in zip(path, path[1:], strict=False):
        if tb > ta:
            best = max(best, 2 * speed(b.x - a.x, b.y - a.y) / (tb - ta) - speed(b.vx, b.vy))
    return best


_DIRS = {"left": (-1.0, 0.0), "right": (1.0, 0.0), "up": (0.0, -1.0), "down": (0.0, 1.0)}


def _compare(want_less: bool, want_more: bool, a: float | None, b: float | None, what: str) -> list[str]:
    if not (want_less or want_more):
        return []
    if a is None or b is None:
        return [f"no {what} to compare"]
    if want_less and not b <= RATIO * a:
        return [f"not {'slower' if what == 'speed' else 'shorter'}: {what} {b:.0f} after {a:.0f}"]
    if want_more and not b * RATIO >= a:
        return [f"not {'faster' if what == 'speed' else 'further'}: {what} {b:.0f} after {a:.0f}"]
    return []


def judge_turn(expect: TurnExpect, plan: dict[str, Any], before: Path, after: Path, target: str, size: float,
               side: bool, turns: Path) -> list[str]:
    """Every expectation the turn (run folder ``after``) misses against the turn shown before
    it (``before``); empty = it did what was asked."""
    why: list[str] = []
    visible = VISIBLE * size
    d0, d1 = _displacement(before, target), _displacement(after, target)
    if expect.targets is not None and sorted(plan.get("targets", [])) != sorted(expect.targets):
        why.append(f"targets {plan.get('targets')} != {expect.targets}")
    why += _compare(expect.slower, expect.faster, launch_speed(_path(before, target), side),
                    launch_speed(_path(after, target), side), "speed")
    why += _compare(expect.shorter, expect.further, math.hypot(*d0) if d0 else None,
                    math.hypot(*d1) if d1 else None, "travel")
    if expect.reversed and not (d0 and d1 and d0[0] * d1[0] + d0[1] * d1[1] < 0 and math.hypot(*d1) >= visible):
        why.append(f"not reversed: {d0} then {d1}")
    if expect.moved:
        ux, uy = _DIRS[expect.moved]
        along = d1[0] * ux + d1[1] * uy if d1 else 0.0
        if along < visible:
            why.append(f"moved {along:.1f} px {expect.moved}, needs >= {visible:.1f}")
    if expect.undo_to is not None:
        ref = turns / f"{expect.undo_to:03d}" / "trajectory.json"
        if not ref.is_file() or json.loads(ref.read_text())["frames"] != json.loads(
                (after / "trajectory.json").read_text())["frames"]:
            why.append(f"the motion is not turn {expect.undo_to}'s")
    if expect.inserted and not plan.get("insert"):
        why.append("nothing inserted")
    if expect.keeps:
        kept = _displacement(after, expect.keeps)
        if kept is None or math.hypot(*kept) < visible:
            why.append(f"{expect.keeps} no longer moves ({kept})")
    return why


def _target(expect: TurnExpect, plan: dict[str, Any]) -> str:
    ids = expect.targets or plan.get("targets") or []
    controlled = [a["object_id"] for a in (plan.get("control") or {}).get("actions", [])]
    return next((i for i in ids if i in controlled), ids[0] if ids else "")


def _first_turn(run: Path, text: str, provider: str, model: str | None, render_options: Any) -> str | None:
    """Plan (and render) the first sentence; the reason when it was refused."""
    from ..planning import plan_run

    first = plan_run(run, text, provider=provider, model=model)
    if first.plan is None:
        return str(first.unsupported or first.reason)
    if render_options is not None:
        from ..synthesis import render_run

        render_run(run, render_options)
    return None


def run_conversation(base: str, scene_name: str, spec: PhotoScene, c: Case, out: Path, provider: str = "offline",
                     model: str | None = None, sheets: bool = True) -> dict[str, Any]:
    """One conversation case; a row with one entry per turn (the first included)."""
    from ..errors import PhysicsCheckFailed, UserError
    from ..refine import refine
    from ..synthesis import RenderOptions

    run = out / "runs" / c.id
    shutil.rmtree(run, ignore_errors=True)
    shutil.copytree(_analysed(base, scene_name, spec, out), run)
    options = RenderOptions(gif=False, quality=False) if sheets else None
    refused = _first_turn(run, c.text or "", provider, model, options)
    if refused is not None:
        return {"status": "refused", "reason": refused[:300], "turns": [], "turns_ok": 0, "turns_n": len(c.turns),
                "passed": False}
    scene = json.loads((run / "scene.json").read_text())
    size, side = float(max(scene["image"]["width"], scene["image"]["height"])), scene["view"] == "side"
    rows: list[dict[str, Any]] = []
    for n, turn in enumerate(c.turns, start=2):
        checks: bool | None = None
        try:
            checks = refine(run, turn.text, provider=provider, model=model, render_options=options,
                            make_video=sheets).checks_passed
        except PhysicsCheckFailed:
            checks = False
        except UserError as e:
            rows.append({"turn": n, "text": turn.text, "ok": False, "why": [f"refused: {e}"], "read_as": "",
                         "checks_passed": None})
            break
        plan = json.loads((run / "plan.json").read_text())
        why = judge_turn(turn.expect, plan, run / "turns" / f"{n - 1:03d}", run, _target(turn.expect, plan), size,
                         side, run / "turns")
        conv = json.loads((run / "conversation.json").read_text())
        rows.append({"turn": n, "text": turn.text, "ok": not why, "why": why, "read_as": conv["turns"][-1]["read_as"],
                     "checks_passed": checks})
    for r in rows:
        sheet = save_sheet(run / "turns" / f"{r['turn']:03d}" / "sheet.png", out, f"{c.id}-{r['turn']}")
        r["sheet"] = sheet
    first_sheet = save_sheet(run / "turns" / "001" / "sheet.png", out, f"{c.id}-1")
    ok = sum(r["ok"] for r in rows)
    return {"status": "ran", "turns": rows, "turns_ok": ok, "turns_n": len(c.turns), "first_sheet": first_sheet,
            "checks_passed": all(r["checks_passed"] for r in rows) if rows else None,
            "passed": ok == len(c.turns)}
