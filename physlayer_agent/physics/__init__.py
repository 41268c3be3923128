"""Depth-aware layered physics: pymunk per depth layer, depth motion, perspective scale, checks.

>>> from physlayer_agent.physics import simulate            # doctest: +SKIP
>>> result = simulate(scene, plan, masks)                  # doctest: +SKIP
>>> result.trajectory.frames[-1], result.report.passed     # doctest: +SKIP

* :func:`simulate` -- scene + plan + masks -> a :class:`SimulationResult`; nothing written;
* :func:`simulate_run` -- the same on a run folder: reads scene.json and masks/, writes the
  inserted sprite (sprites/<id>.png, masks/<id>.png), trajectory.json and checks.json;
* :func:`check` -- the physics checks on a trajectory.

Modules, one idea each: ``shapes`` (mask -> convex pieces), ``collision_filters`` (depth
layers as collision filters), ``depth`` (depth motion, scale, horizon slide), ``inputs``
(validation, units, per-object properties), ``tasks`` (insert / remove / control), ``world``
(the pymunk space), ``engine`` (the time loop), ``checks``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .checks import check

if TYPE_CHECKING:
    from ..schema.checks import CheckReport
    from ..schema.trajectory import Trajectory
    from .engine import Diagnostics
    from .inputs import Setup

__all__ = ["SimulationResult", "simulate", "simulate_run", "check", "load_masks"]


@dataclass(frozen=True)
class SimulationResult:
    """What one simulation gives back: the motion, its checks, and how it was set up.

    ``trajectory`` (trajectory.json) and ``report`` (checks.json) are the contract models;
    ``diagnostics`` (the engine's contact and energy figures the checks read) and ``setup``
    (the validated bodies, the inserted sprite and where it starts) are physics internals
    for tests and for writing the inserted sprite."""

    trajectory: Trajectory
    report: CheckReport
    diagnostics: Diagnostics
    setup: Setup

    @property
    def passed(self) -> bool:
        return self.report.passed


def simulate(scene, plan, masks: Mapping[str, Any], sprites: Mapping[str, Any] | None = None, *,
             run_path: str | Path | None = None, progress=None) -> SimulationResult:
    """Simulate a plan on a scene. ``masks`` maps every scene object id to its full-size mask
    (bool or uint8 0/255); ``sprites`` optionally maps the inserted id to a
    :class:`~physlayer_agent.sprites.Sprite` (else it is made from the plan). Raises
    :class:`~physlayer_agent.errors.UserError` for bad input before simulating anything.
    Returns a :class:`SimulationResult` (trajectory, check report, diagnostics, setup)."""
    from .engine import run_world
    from .inputs import prepare

    t0 = time.perf_counter()
    setup = prepare(scene, plan, masks, sprites, run_path)
    t1 = time.perf_counter()
    traj, diag = run_world(setup, progress)
    import numpy as np

    diag.masks = {oid: np.asarray(m) > 0 for oid, m in masks.items()}
    t2 = time.perf_counter()
    report = check(setup.scene, setup.plan, traj, diag)
    t3 = time.perf_counter()
    traj.timings_ms = {"prepare": (t1 - t0) * 1000, **traj.timings_ms, "checks": (t3 - t2) * 1000,
                       "total": (t3 - t0) * 1000}
    return SimulationResult(traj, report, diag, setup)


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


def simulate_run(run, plan, progress=None) -> SimulationResult:
    """Simulate in a run folder; writes sprites/<id>.png + masks/<id>.png for an inserted
    object, then trajectory.json and checks.json (all after validation succeeded).

    ``plan`` is an AnimationPlan, a dict or a path to plan.json; ``progress(stage, fraction,
    message)`` is called as the simulation advances. Returns the :class:`SimulationResult`
    (``.trajectory``, ``.report``); raises UserError for a bad plan before writing anything.
    This is ``physlayer_agent.simulate``."""
    import numpy as np

    from ..rundir import RunDir
    from ..schema.scene import Scene
    from .inputs import load_plan

    run = run if isinstance(run, RunDir) else RunDir(run, create=False)
    scene = run.read_model("scene.json", Scene)
    plan = load_plan(plan, scene)
    masks = load_masks(run, scene)
    result = simulate(scene, plan, masks, run_path=run, progress=progress)
    setup, diag = result.setup, result.diagnostics
    if setup.inserted is not None and setup.sprite is not None and setup.sprite_origin is not None:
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
    run.write_json("trajectory.json", result.trajectory, stage="simulate")
    run.write_json("checks.json", result.report, stage="simulate")
    return result
