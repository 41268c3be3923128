"""Depth-aware layered physics: pymunk per depth layer, depth motion, perspective scale, checks.

>>> from physlayer_agent.physics import simulate            # doctest: +SKIP
>>> trajectory, report = simulate(scene, plan, masks)      # doctest: +SKIP

* :func:`simulate` -- scene + plan + masks -> (Trajectory, CheckReport); nothing written;
* :func:`simulate_run` -- the same on a run folder: reads scene.json and masks/, writes the
  inserted sprite (sprites/<id>.png, masks/<id>.png), trajectory.json and checks.json;
* :func:`check` -- the physics checks on a trajectory.

Modules, one idea each: ``shapes`` (mask -> convex pieces), ``layers`` (depth layers as
collision filters), ``depth`` (depth motion, scale, horizon slide), ``inputs`` (validation,
units, per-object properties), ``tasks`` (insert / remove / control), ``world`` (the pymunk
space), ``engine`` (the time loop), ``checks``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .checks import check

__all__ = ["simulate", "simulate_run", "check", "load_masks"]


def simulate(scene, plan, masks: Mapping[str, Any], sprites: Mapping[str, Any] | None = None, *,
             run_path: str | Path | None = None, progress=None, return_diagnostics: bool = False):
    """Simulate a plan on a scene. ``masks`` maps every scene object id to its full-size mask
    (bool or uint8 0/255); ``sprites`` optionally maps the inserted id to a
    :class:`~physlayer_agent.sprites.Sprite` (else it is made from the plan). Raises
    :class:`~physlayer_agent.errors.UserError` for bad input before simulating anything.
    Returns ``(Trajectory, CheckReport)`` (plus the Diagnostics with ``return_diagnostics``)."""
    from .engine import run_world
    from .inputs import prepare

    t0 = time.perf_counter()
    setup = prepare(scene, plan, masks, sprites, run_path)
    t1 = time.perf_counter()
    traj, diag = run_world(setup, progress)
    t2 = time.perf_counter()
    report = check(setup.scene, setup.plan, traj, diag)
    t3 = time.perf_counter()
    traj.timings_ms = {"prepare": (t1 - t0) * 1000, **traj.timings_ms, "checks": (t3 - t2) * 1000,
                       "total": (t3 - t0) * 1000}
    if return_diagnostics:
        return traj, report, diag, setup
    return traj, report


def load_masks(run, scene) -> dict[str, Any]:
    """Every scene object's mask from the run folder (InputFileError when missing/unreadable)."""
    from ..errors import InputFileError
    from ..imageio import read_image

    out = {}
    for o in scene.objects:
        p = run.file(o.mask)
        if not p.is_file():
            raise InputFileError(p, f"mask of object {o.id!r} is missing")
        out[o.id] = read_image(p, "gray", exif=False, what=f"{p} (mask of object {o.id!r})")
    return out


def simulate_run(run, plan, progress=None):
    """Simulate in a run folder; writes sprites/<id>.png + masks/<id>.png for an inserted
    object, then trajectory.json and checks.json (all after validation succeeded).

    ``plan`` is an AnimationPlan, a dict or a path to plan.json."""
    import numpy as np

    from ..rundir import RunDir
    from ..schema.scene import Scene
    from .inputs import load_plan

    run = run if isinstance(run, RunDir) else RunDir(run, create=False)
    scene = run.read_model("scene.json", Scene)
    plan = load_plan(plan, scene)
    masks = load_masks(run, scene)
    traj, report, diag, setup = simulate(scene, plan, masks, run_path=run, progress=progress, return_diagnostics=True)
    if setup.inserted is not None and setup.sprite is not None:
        sprite = setup.sprite
        run.write_image(f"sprites/{setup.inserted}.png", sprite.rgba, stage="simulate")
        H, W = scene.image.height, scene.image.width
        full = np.zeros((H, W), np.uint8)
        ox, oy = setup.sprite_origin
        oy -= diag.insert_lift_px
        x0, y0 = int(round(ox)), int(round(oy))
        sm = sprite.mask.astype(np.uint8) * 255
        h, w = sm.shape
        ys0, xs0 = max(0, -y0), max(0, -x0)
        ys1, xs1 = min(h, H - y0), min(w, W - x0)
        if ys1 > ys0 and xs1 > xs0:
            full[y0 + ys0:y0 + ys1, x0 + xs0:x0 + xs1] = sm[ys0:ys1, xs0:xs1]
        run.write_image(f"masks/{setup.inserted}.png", full, stage="simulate")
    run.write_json("trajectory.json", traj, stage="simulate")
    run.write_json("checks.json", report, stage="simulate")
    return traj, report
