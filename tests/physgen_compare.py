"""Our import of a PhysGen scene against PhysGen's own trajectories (tests/data/physgen_reference.json).

The compared point is each object's initial mask centroid, carried by the body's motion: in
PhysGen's numbers by its ``(center, angle)`` (see tools/physgen_reference.py), in ours by the
trajectory's centre of mass and angle, ``c(t) = x(t) + R(angle(t)) (c_mask - origin)``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

REFERENCE = Path(__file__).parent / "data" / "physgen_reference.json"


def reference() -> dict:
    return json.loads(REFERENCE.read_text())


def simulate_scene(name: str, tmp: Path, substeps: int | None = None, semantics: str = "physgen"):
    """Build scene ``name`` in PhysGen's format, import it, simulate every step; returns (result, trajectory)."""
    from _physgen_scenes import write_scene

    from physlayer_agent.physgen import import_physgen
    from physlayer_agent.physics import simulate_run

    folder = write_scene(name, tmp / "data")
    res = import_physgen(folder, tmp / "run", substeps=substeps, semantics=semantics)
    plan = res.plan.model_copy(deep=True)
    plan.simulation.frames = None  # every step, to compare with PhysGen's full history
    traj = simulate_run(res.run, plan).trajectory
    return res, traj


def centroid_tracks(res, traj) -> dict[int, np.ndarray]:
    """PhysGen id -> (steps + 1, 2) positions of the initial mask centroid."""
    origin = {t.id: (t.origin.x, t.origin.y) for t in traj.tracks}
    out = {}
    for pid, oid in res.id_map.items():
        c = res.scene.object(oid).centroid
        ox, oy = origin[oid]
        pts = []
        for f in traj.frames:
            s = next(o for o in f.objects if o.id == oid)
            ca, sa = math.cos(s.angle), math.sin(s.angle)
            dx, dy = c.x - ox, c.y - oy
            pts.append((s.x + ca * dx - sa * dy, s.y + sa * dx + ca * dy))
        out[pid] = np.array(pts)
    return out


def errors(
    name: str, ref_scene: dict, tmp: Path, substeps: int | None = None, semantics: str = "physgen"
) -> dict[int, np.ndarray]:
    """PhysGen id -> per-step distance (px) between our point and PhysGen's."""
    res, traj = simulate_scene(name, tmp, substeps, semantics)
    ours = centroid_tracks(res, traj)
    out = {}
    for key, obj in ref_scene["objects"].items():
        theirs = np.asarray(obj["centroid"], float)
        mine = ours[int(key)]
        n = min(len(theirs), len(mine))
        out[int(key)] = np.linalg.norm(mine[:n] - theirs[:n], axis=1)
    return out
