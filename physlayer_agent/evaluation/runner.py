"""Run corpus cases: one case is one call with plain inputs and a plain dict out, so a
process pool (batch runs) can call :func:`run_case` as it is.

* ``plan`` cases: the planner alone, graded on task, targets, direction and property ranges;
* ``outcome`` cases: the whole ``animate`` loop on the photo (perception, planning with the
  physics and outcome checks, rendering), graded on the expected outcome, the checks, and the
  person's recorded verdict; the run's keyframe sheet is kept as its contact sheet;
* ``conversation`` cases: the first sentence, then each follow-up through ``refine``, every
  turn judged against the one before (:mod:`.conversation`), a sheet per turn.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path
from typing import Any

from ..planning.grading import direction_ok, speed_of
from .corpus import Case, Corpus, DescribedScene, PhotoScene, analyze_options, described_scene, load_photo, scene_source
from .scorecard import save_sheet

__all__ = ["run_case", "run_corpus", "grade_plan"]


def run_corpus(corpus: Corpus, base: str | Path, out: str | Path, provider: str = "offline", model: str | None = None,
               split: str | None = None, only: list[str] | None = None, progress=None,
               sheets: bool = True) -> list[dict[str, Any]]:
    """Every case (of ``split``, or the ids in ``only``) in order; results as plain dicts.
    ``sheets=False``: conversations are planned and simulated only (no video, no sheets)."""
    cases = [c for c in corpus.cases if (split is None or c.split == split) and (not only or c.id in only)]
    results = []
    for i, c in enumerate(cases):
        spec = corpus.scenes[c.scene]
        results.append(run_case(str(base), c.scene, spec.model_dump(mode="json"), c.model_dump(mode="json"),
                                str(out), provider, model, sheets))
        if progress is not None:
            progress("eval", (i + 1) / len(cases), c.id)
    return results


def run_case(base: str, scene_name: str, scene_spec: dict[str, Any], case: dict[str, Any], out: str,
             provider: str = "offline", model: str | None = None, sheets: bool = True) -> dict[str, Any]:
    """One case. ``scene_spec`` and ``case`` are the corpus's dicts; ``out`` the scorecard
    folder (runs go to ``out/runs/<id>``). Never raises for a case that fails: the failure is
    the result."""
    c = Case.model_validate(case)
    spec: PhotoScene | DescribedScene = (PhotoScene.model_validate(scene_spec) if "photo" in scene_spec
                                         else DescribedScene.model_validate(scene_spec))
    row: dict[str, Any] = {"id": c.id, "scene": scene_name, "source": scene_source(spec), "view": spec.view,
                           "kind": c.kind, "split": c.split, "text": c.text, "task_expected": c.task,
                           "verdict": c.verdict, "appearance": c.appearance, "verdict_commit": c.verdict_commit}
    if c.kind == "conversation":
        row["turns_n"] = len(c.turns)
    t0 = time.perf_counter()
    try:
        if c.kind == "outcome":
            assert isinstance(spec, PhotoScene)
            row.update(_outcome(base, spec, c, Path(out), provider, model))
        elif c.kind == "conversation":
            from .conversation import run_conversation

            assert isinstance(spec, PhotoScene)
            row.update(run_conversation(base, scene_name, spec, c, Path(out), provider, model, sheets))
        else:
            row.update(_plan_only(base, spec, c, Path(out), provider, model))
    except Exception as e:  # a case that crashes is a result, and the next case still runs
        row.update(status="error", error=f"{type(e).__name__}: {e}"[:500])
    row["time_s"] = round(time.perf_counter() - t0, 3)
    return row


# -- plan cases -------------------------------------------------------------------------------
def _plan_only(base: str, spec, c: Case, out: Path, provider: str, model: str | None) -> dict[str, Any]:
    from ..errors import UserError
    from ..planning import plan_scene

    scene = described_scene(spec) if isinstance(spec, DescribedScene) else _analyze(base, spec, out / "runs" / c.id)
    try:
        outcome, _, _ = plan_scene(scene, c.text or "", provider=provider, model=model, max_attempts=1)
    except UserError as e:  # an empty or unreadable instruction is refused, which may be what the case wants
        ok = c.task == "unsupported"
        return {"status": "refused", "task_ok": ok, "targets_ok": None, "direction_ok": None, "props_ok": None,
                "reason": str(e), "passed": ok}
    if outcome.status == "unsupported" or outcome.plan is None:
        ok = c.task == "unsupported"
        return {"status": "refused", "task_ok": ok, "targets_ok": ok, "direction_ok": None, "props_ok": None,
                "reason": outcome.unsupported or outcome.reason, "passed": ok}
    grades = grade_plan(scene, outcome.plan, c)
    grades["status"] = "planned"
    grades["passed"] = all(v is not False for k, v in grades.items() if k.endswith("_ok"))
    return grades


def grade_plan(scene, plan, c: Case) -> dict[str, Any]:
    """Task, targets, direction and property ranges of one plan against a case."""
    new_id = plan.insert.object_id if plan.insert else None
    want = {new_id if t == "$new" else t for t in c.targets}
    out: dict[str, Any] = {"plan_task": str(plan.task_type), "plan_targets": list(plan.targets),
                           "task_ok": plan.task_type == c.task,
                           "targets_ok": set(plan.targets) == want if c.targets else None,
                           "direction_ok": None, "props_ok": None}
    if c.direction is not None:
        out["direction_ok"] = direction_ok(plan, scene, c.direction)
    misses = []
    for key_id, ranges in c.props.items():
        oid = (new_id or "") if key_id == "$new" else key_id
        for key, (lo, hi) in ranges.items():
            val = speed_of(plan, oid) if key == "speed" else getattr(plan.physics_for(oid), key, None)
            if val is None or not lo <= val <= hi:
                misses.append(f"{oid}.{key}={val} not in [{lo}, {hi}]")
    if c.props:
        out["props_ok"] = not misses
        out["props_misses"] = misses
    return out


# -- outcome cases ----------------------------------------------------------------------------
def _analyze(base: str, spec: PhotoScene, run_dir: Path):
    from ..perception import analyze

    if run_dir.exists():
        shutil.rmtree(run_dir)
    return analyze(load_photo(spec, base), run_dir, analyze_options(spec))


def _mask_iou(name: str, run, scene) -> dict[str, float]:
    """Perceived mask vs the built scene's known mask, per object (BAD-MASK below ~0.8)."""
    from ..imageio import read_image
    from .built_scenes import build

    known = {o.label: o.mask for o in build(name).objects}
    out = {}
    for o in scene.objects:
        truth = known.get(o.label)
        if truth is None or not run.exists(o.mask):
            continue
        m = read_image(run.file(o.mask), "gray")
        got = m > 127
        out[o.id] = round(float((got & truth).sum() / max(1, (got | truth).sum())), 3)
    return out


def _outcome(base: str, spec: PhotoScene, c: Case, out: Path, provider: str, model: str | None) -> dict[str, Any]:
    from ..errors import PhysicsCheckFailed, UserError
    from ..pipeline import animate
    from ..rundir import RunDir
    from ..schema.checks import CheckReport
    from ..schema.scene import Scene
    from ..schema.trajectory import Trajectory
    from .expected import judge_expected

    run_dir = out / "runs" / c.id
    if run_dir.exists():
        shutil.rmtree(run_dir)
    res: dict[str, Any] = {}
    try:
        summary = animate(load_photo(spec, base), c.text or "", run_dir, analyze_options=analyze_options(spec),
                          provider=provider, model=model)
    except PhysicsCheckFailed as e:
        summary = e.report
    except UserError as e:
        return {"status": "refused", "reason": str(e)[:300], "checks_passed": False, "passed": c.task == "unsupported"}
    run = RunDir(run_dir, create=False)
    scene = run.read_model("scene.json", Scene)
    traj = run.read_model("trajectory.json", Trajectory)
    report = run.read_model("checks.json", CheckReport)
    misses = judge_expected(c.outcome, scene, traj)
    res.update(status="ran", plan_task=summary.task_type, plan_targets=summary.targets, attempts=summary.attempts,
               checks_passed=report.passed, violations=[f"{v.check}:{v.object_id}" for v in report.violations],
               expected_misses=misses, expected_ok=not misses, timings_s=summary.timings_s,
               settle_repairs=len(scene.settle.repairs) if scene.settle else None)
    res["task_ok"] = c.task is None or summary.task_type == c.task
    if spec.photo.startswith("built:"):
        res["mask_iou"] = _mask_iou(spec.photo.split(":", 1)[1], run, scene)
    sheet = save_sheet(run_dir / "sheet.png", out, c.id)
    if sheet is not None:
        res["sheet"] = sheet
    res["passed"] = bool(report.passed and not misses)
    return res
