"""The tools' results as a model reads them: summaries of a run's artifacts and their text forms."""

from __future__ import annotations

import json
from typing import Any

from ..schema.common import Vec2
from .models import LayerSummary, ObjectSummary, ProblemOut, SceneSummary, SimulationSummary, TrackSummary
from .resources import run_uri


def scene_summary(run: Any, scene: Any, next_hint: str) -> SceneSummary:
    objs = [
        ObjectSummary(
            id=o.id,
            label=o.label,
            box=o.box,
            area_px=o.area_px,
            centroid=o.centroid,
            depth=o.depth,
            layer=o.layer,
            movable=o.movable,
            material=o.material,
            source=str(o.source),
            score=o.score,
            mask_uri=run_uri(run.id, o.mask),
        )
        for o in scene.objects
    ]
    layers = [
        LayerSummary(index=l.index, depth_min=l.depth_min, depth_max=l.depth_max, object_ids=l.object_ids)
        for l in scene.layers
    ]
    res = {"scene": run_uri(run.id, "scene.json"), "image": run_uri(run.id, "image.png")}
    for key, rel in (
        ("background", scene.files.background),
        ("sheet", scene.files.sheet),
        ("albedo", scene.files.albedo),
    ):
        if rel and run.exists(rel):
            res[key] = run_uri(run.id, rel)
    if run.exists(scene.files.depth):
        res["depth_preview"] = run_uri(run.id, "depth_preview.png")
    return SceneSummary(
        run_id=run.id,
        width=scene.image.width,
        height=scene.image.height,
        view=str(scene.view),
        depth_source=scene.depth_source,
        depth_units=scene.depth_units,
        horizon_row=scene.camera.horizon_row,
        focal_px=scene.camera.focal_px,
        objects=objs,
        layers=layers,
        supports=[f"{s.id} ({s.kind}, {s.source})" for s in scene.surfaces],
        settle=settle_line(scene),
        resources=res,
        next=next_hint,
    )


def settle_line(scene: Any) -> str | None:
    from ..perception.settle import settle_summary

    return settle_summary(scene.settle)


def scene_text(s: SceneSummary) -> str:
    lines = [
        f"run {s.run_id}: {s.width}x{s.height} px, {s.view} view, {len(s.objects)} object(s), {len(s.layers)} layer(s)"
    ]
    for o in s.objects:
        b = o.box
        lines.append(
            f"- {o.id} '{o.label}' box ({b.x0:.0f},{b.y0:.0f})-({b.x1:.0f},{b.y1:.0f}) depth {o.depth:.3g} "
            f"layer {o.layer}{'' if o.movable else ' static'}{f' {o.material}' if o.material else ''}"
        )
    lines.append(s.next)
    return "\n".join(lines)


def sim_summary(run: Any, traj: Any, report_: Any) -> SimulationSummary:
    import math

    tracks = []
    for t in traj.tracks:
        path = [st for f in traj.frames for st in f.objects if st.id == t.id]
        if path:
            a, b = path[0], path[-1]
            start, end = Vec2(x=a.x, y=a.y), Vec2(x=b.x, y=b.y)
            vmax = max(math.hypot(s.vx, s.vy) for s in path)
            ang, sc = b.angle, b.scale
        else:
            start = end = Vec2(x=t.origin.x, y=t.origin.y)
            vmax, ang, sc = 0.0, 0.0, 1.0
        tracks.append(
            TrackSummary(
                id=t.id,
                removed=t.removed,
                start=start,
                end=end,
                distance_px=math.hypot(end.x - start.x, end.y - start.y),
                max_speed_px_s=vmax,
                final_angle_rad=ang,
                final_scale=sc,
            )
        )
    duration = traj.frames[-1].time_s if traj.frames else 0.0
    return SimulationSummary(
        run_id=run.id,
        passed=report_.passed,
        violations=report_.violations,
        steps=traj.steps,
        frames=len(traj.frames),
        duration_s=duration,
        fps=traj.fps,
        px_per_m=traj.px_per_m,
        gravity_px_s2=traj.gravity_px_s2,
        tracks=tracks,
        collisions=len(traj.events),
        resources={
            "trajectory": run_uri(run.id, "trajectory.json"),
            "checks": run_uri(run.id, "checks.json"),
            "plan": run_uri(run.id, "plan.json"),
        },
    )


def sim_text(s: SimulationSummary) -> str:
    checks = "passed" if s.passed else "FAILED"
    head = f"run {s.run_id}: {s.steps} steps, {s.frames} frames, {s.duration_s:.2f} s; checks {checks}"
    lines = [head]
    for t in s.tracks:
        lines.append(
            f"- {t.id}: {'removed' if t.removed else f'moved {t.distance_px:.0f} px to ({t.end.x:.0f},{t.end.y:.0f})'}"
        )
    for v in s.violations:
        lines.append(
            f"! {v.check} {v.object_id or ''} frame {v.frame}: observed {v.observed}, allowed {v.allowed}. {v.hint}"
        )
    lines.append(
        "next: render" if s.passed else "next: change the plan as the hints say, validate_plan, simulate again"
    )
    return "\n".join(lines)


def problems_out(problems: Any) -> list[ProblemOut]:
    out = []
    for p in problems:
        d = p.to_dict()
        obs = d.get("observed")
        if not isinstance(obs, (bool, int, float, str, type(None))):
            obs = json.dumps(obs, default=repr)[:200]
        out.append(ProblemOut(loc=d["loc"], msg=d["msg"], observed=obs, allowed=d.get("allowed"), source=p.source))
    return out
