"""Synthetic scenes with known objects and known motion, for tests and benchmarks.

A textured backdrop (the ideal "inpainted background"), flat-coloured discs and boxes drawn
on it (the photo), exact masks and normals, and a Trajectory built from a function of time.
No perception or physics is involved, so what a render should look like is known exactly.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..schema.scene import Scene
from ..schema.trajectory import Trajectory
from ..synthesis.inputs import RenderInputs

__all__ = ["Thing", "backdrop", "synthetic_inputs", "linear_motion", "write_run"]


@dataclass
class Thing:
    id: str
    shape: str  # disc | box
    x: float  # centre, photo px
    y: float
    size: float  # diameter or side, px
    color: tuple[int, int, int] = (220, 40, 40)
    depth: float = 2.0
    source: str = "scene"  # scene | inserted


def backdrop(w: int, h: int, seed: int = 0) -> np.ndarray:
    """A smooth gradient with mild texture: flow and codecs see real structure."""
    import cv2

    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    base = np.stack([90 + 60 * xx / w, 110 + 40 * yy / h, 140 - 50 * xx / w], -1)
    noise = cv2.GaussianBlur(rng.normal(0, 18, (h, w, 3)).astype(np.float32), (0, 0), 2.0)
    return np.clip(base + noise, 0, 255).astype(np.uint8)


def _mask(t: Thing, w: int, h: int) -> np.ndarray:
    import cv2

    m = np.zeros((h, w), np.uint8)
    if t.shape == "disc":
        cv2.circle(m, (int(round(t.x * 16)), int(round(t.y * 16))), int(round(t.size / 2 * 16)), 255, -1,
                   cv2.LINE_8, 4)
    else:
        r = t.size / 2
        cv2.rectangle(m, (int(round(t.x - r)), int(round(t.y - r))), (int(round(t.x + r)) - 1, int(round(t.y + r)) - 1),
                      255, -1)
    return m


def linear_motion(vx: float = 2.0, vy: float = 0.0, spin: float = 0.0, dz: float = 0.0):
    """States at frame k: moved by (vx, vy) px and spin rad per frame, depth + dz per frame."""

    def f(thing: Thing, k: int) -> tuple[float, float, float, float]:
        return thing.x + vx * k, thing.y + vy * k, spin * k, thing.depth + dz * k

    return f


def synthetic_inputs(things: list[Thing], width: int = 256, height: int = 192, frames: int = 16, fps: float = 30.0,
                     motion: Callable | dict[str, Callable] | None = None, normals: bool = True,
                     light=None, seed: int = 0) -> RenderInputs:
    """RenderInputs of a scene of ``things``; ``motion(thing, k) -> (x, y, angle, z)`` per id."""
    from ..sprites import primitive_normals

    bg = backdrop(width, height, seed)
    photo = bg.copy()
    masks: dict[str, np.ndarray] = {}
    sprites: dict[str, np.ndarray] = {}
    kinds: dict[str, str] = {}
    nrm = np.zeros((height, width, 3), np.float32)
    nrm[..., 2] = -1.0
    objects, tracks = [], []
    for t in sorted(things, key=lambda t: -t.depth):  # far first, as a photo would show them
        m = _mask(t, width, height)
        ys, xs = np.nonzero(m)
        cx, cy = float(xs.mean()), float(ys.mean())
        if t.source == "inserted":
            n = int(round(t.size))
            yy, xx = np.mgrid[0:n, 0:n]
            a = (np.hypot(xx - (n - 1) / 2, yy - (n - 1) / 2) <= n / 2).astype(np.uint8) * 255 if t.shape == "disc" \
                else np.full((n, n), 255, np.uint8)
            sprites[t.id] = np.dstack([np.broadcast_to(np.array(t.color, np.uint8), (n, n, 3)), a])
            kinds[t.id] = "sphere" if t.shape == "disc" else "box"
            tracks.append({"id": t.id, "source": "inserted", "origin": {"x": t.x, "y": t.y}, "z0": t.depth,
                           "mass_kg": 1.0})
            continue
        photo[m > 0] = t.color
        masks[t.id] = m
        if t.shape == "disc":
            x0, y0 = int(xs.min()), int(ys.min())
            pn = primitive_normals("sphere", int(xs.max()) - x0 + 1, int(ys.max()) - y0 + 1)
            sel = m[y0:y0 + pn.shape[0], x0:x0 + pn.shape[1]] > 0
            nrm[y0:y0 + pn.shape[0], x0:x0 + pn.shape[1]][sel] = pn[sel]
        objects.append({"id": t.id, "label": t.id, "mask": f"masks/{t.id}.png", "area_px": int(len(xs)),
                        "box": {"x0": float(xs.min()), "y0": float(ys.min()), "x1": float(xs.max() + 1),
                                "y1": float(ys.max() + 1)},
                        "centroid": {"x": cx, "y": cy}, "depth": t.depth})
        tracks.append({"id": t.id, "origin": {"x": cx, "y": cy}, "z0": t.depth, "mass_kg": 1.0})
    scene = Scene.model_validate({
        "image": {"path": "image.png", "width": width, "height": height},
        "camera": {"focal_px": 300.0, "horizon_row": -20.0},
        "objects": objects,
        "surfaces": [{"id": "floor", "kind": "floor",
                      "segment": {"a": {"x": 0, "y": height - 4}, "b": {"x": width, "y": height - 4}}}],
        **({"light": light} if light is not None else {}),
    })
    motions = motion if isinstance(motion, dict) else {}
    default = motion if callable(motion) else linear_motion()
    origin = {tr["id"]: tr["origin"] for tr in tracks}
    fr = []
    for k in range(frames):
        states = []
        for t in things:
            o = origin[t.id]
            ref = Thing(t.id, t.shape, o["x"], o["y"], t.size, t.color, t.depth, t.source)
            x, y, ang, z = motions.get(t.id, default)(ref, k)
            states.append({"id": t.id, "x": x, "y": y, "angle": ang, "z": z, "scale": t.depth / z, "layer": 0})
        fr.append({"index": k, "step": k, "time_s": k / fps, "objects": states})
    traj = Trajectory.model_validate({"width": width, "height": height, "dt": 1 / fps, "substeps": 1,
                                      "steps": max(1, frames - 1), "fps": fps, "px_per_m": 100.0,
                                      "gravity_px_s2": 981.0, "tracks": tracks, "frames": fr})
    return RenderInputs(scene=scene, trajectory=traj, photo=photo, background=bg, masks=masks,
                        normals=nrm if normals else None, sprites=sprites, sprite_kinds=kinds)


def write_run(inputs: RenderInputs, run, plan=None) -> None:
    """Write ``inputs`` as a run folder (what perception and physics would have left there)."""
    run.write_json("scene.json", inputs.scene, stage="test")
    run.write_json("trajectory.json", inputs.trajectory, stage="test")
    run.write_image(inputs.scene.image.path, inputs.photo, stage="test")
    run.write_image(inputs.scene.files.background, inputs.background, stage="test")
    for oid, m in inputs.masks.items():
        run.write_image(f"masks/{oid}.png", m, stage="test")
    for oid, rgba in inputs.sprites.items():
        run.write_image(f"sprites/{oid}.png", rgba, stage="test")
    if inputs.normals is not None and inputs.scene.files.normals:
        run.write_npy(inputs.scene.files.normals, inputs.normals, stage="test")
    if plan is not None:
        run.write_json("plan.json", plan, stage="test")
