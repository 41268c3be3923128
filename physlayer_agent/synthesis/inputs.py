"""What the renderer needs, loaded from a run folder (or built in memory) and checked.

Everything is validated before a single output byte is written, so a bad run folder fails
with a message naming the file, the field and the value, and earlier outputs stay intact.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputFileError, UserError
from ..rundir import RunDir
from ..schema.plan import AnimationPlan
from ..schema.scene import Scene
from ..schema.trajectory import Trajectory

__all__ = ["RenderInputs", "load_inputs", "read_rgb", "read_mask"]


@dataclass
class RenderInputs:
    """Arrays are in photo pixels, RGB uint8; masks HxW (nonzero = object)."""

    scene: Scene
    trajectory: Trajectory
    photo: np.ndarray
    background: np.ndarray
    masks: dict[str, np.ndarray]
    plan: AnimationPlan | None = None
    normals: np.ndarray | None = None  # HxWx3, camera frame (x right, y down, z away)
    sprites: dict[str, np.ndarray] = field(default_factory=dict)  # inserted id -> RGBA uint8
    sprite_kinds: dict[str, str] = field(default_factory=dict)  # inserted id -> sphere | box | cylinder
    source: str = "memory"  # where the inputs came from, for messages
    # the background with holes over a resting object's support filled from that support
    on_supports: np.ndarray | None = None

    @property
    def size(self) -> tuple[int, int]:
        return self.photo.shape[1], self.photo.shape[0]

    def validate(self) -> None:
        """Raise UserError on anything the renderer cannot draw faithfully."""
        self._check_pictures()
        if not self.trajectory.frames:
            raise UserError(f"{self.source}: trajectory.json has no frames")
        self._check_tracks()
        self._check_masks()
        self._check_frames()

    def _check_pictures(self) -> None:
        """The photo, background and normals match scene.json's size, and so does the trajectory."""
        src = self.source
        H, W = self.scene.image.height, self.scene.image.width
        photo = np.asarray(self.photo)
        if photo.ndim != 3 or photo.shape[2] != 3 or photo.dtype != np.uint8:
            raise UserError(f"{src}: the photo must be HxWx3 uint8, got shape {photo.shape} {photo.dtype}")
        if photo.shape[:2] != (H, W):
            raise UserError(f"{src}: the photo is {photo.shape[1]}x{photo.shape[0]} but scene.json image is {W}x{H}")
        t = self.trajectory
        if (t.width, t.height) != (W, H):
            raise UserError(f"{src}: trajectory.json width x height = {t.width}x{t.height} does not match "
                            f"the photo ({W}x{H}); simulate again from this scene")
        bg = np.asarray(self.background)
        if bg.shape != photo.shape:
            raise UserError(f"{src}: background is {bg.shape[1]}x{bg.shape[0]}, expected the photo's size {W}x{H}")
        if self.normals is not None and self.normals.shape != (H, W, 3):
            raise UserError(f"{src}: normals have shape {self.normals.shape}, expected ({H}, {W}, 3)")

    def _check_tracks(self) -> None:
        """Every track is a scene object with a mask, or an inserted one with a sprite."""
        src = self.source
        scene_ids = set(self.scene.object_ids)
        for tr in self.trajectory.tracks:
            if tr.source == "inserted":
                if tr.id not in self.sprites:
                    raise UserError(f"{src}: inserted object {tr.id!r} has no sprite (sprites/{tr.id}.png) "
                                    "and the plan has no insert spec to draw one")
                a = self.sprites[tr.id]
                if a.ndim != 3 or a.shape[2] != 4 or not (a[..., 3] > 0).any():
                    raise UserError(f"{src}: sprite of {tr.id!r} must be a non-empty RGBA image, got shape {a.shape}")
                continue
            if tr.id not in scene_ids:
                raise UserError(f"{src}: trajectory.json tracks[{tr.id!r}] is not an object of scene.json; "
                                f"objects: {', '.join(sorted(scene_ids)) or 'none'}")
            if tr.id not in self.masks:
                raise UserError(f"{src}: no mask for tracked object {tr.id!r} (masks/{tr.id}.png)")

    def _check_masks(self) -> None:
        src = self.source
        H, W = self.scene.image.height, self.scene.image.width
        tracks = {tr.id: tr for tr in self.trajectory.tracks}
        for oid, m in self.masks.items():
            if m.shape[:2] != (H, W):
                raise UserError(f"{src}: mask of {oid!r} is {m.shape[1]}x{m.shape[0]}, expected {W}x{H}")
            if oid in tracks and not tracks[oid].removed and not np.any(m):
                raise UserError(f"{src}: mask of tracked object {oid!r} is empty")

    def _check_frames(self) -> None:
        """Each frame's object states name a track, with a positive scale and depth."""
        src = self.source
        tracks = dict.fromkeys(tr.id for tr in self.trajectory.tracks)  # ordered, for the message
        for f in self.trajectory.frames:
            for j, s in enumerate(f.objects):
                if s.id not in tracks:
                    raise UserError(f"{src}: trajectory.json frames[{f.index}].objects[{j}].id = {s.id!r} is not a "
                                    f"track; tracks: {', '.join(tracks) or 'none'}")
                if s.scale <= 0:
                    raise UserError(f"{src}: trajectory.json frames[{f.index}].objects[{j}].scale = {s.scale}; "
                                    "allowed: > 0")
                if s.z <= 0:
                    raise UserError(f"{src}: trajectory.json frames[{f.index}].objects[{j}].z = {s.z}; allowed: > 0")


def read_rgb(path: Path) -> np.ndarray:
    from ..imageio import read_image

    if not path.is_file():
        raise InputFileError(path, "no such image")
    return read_image(path, "rgb", exif=False)


def read_mask(path: Path) -> np.ndarray:
    from ..imageio import read_image

    if not path.is_file():
        raise InputFileError(path, "no such mask")
    return read_image(path, "gray", exif=False)


def _read_rgba(path: Path) -> np.ndarray:
    from ..imageio import read_image

    return read_image(path, "rgba", exif=False)


def _full_size(normals: np.ndarray, height: int, width: int) -> np.ndarray:
    """Normals stored at a working resolution, scaled up to the photo (unit length again)."""
    import cv2

    if normals.ndim != 3 or normals.shape[2] != 3 or normals.shape[:2] == (height, width):
        return normals  # the wrong shape is reported by validate()
    big = cv2.resize(normals, (width, height), interpolation=cv2.INTER_LINEAR)
    return big / np.maximum(np.linalg.norm(big, axis=2, keepdims=True), 1e-6)


def _read_npy(path: Path, what: str) -> np.ndarray:
    try:
        return np.load(path, allow_pickle=False)
    except (OSError, ValueError) as e:
        raise InputFileError(path, f"cannot read {what} ({e})") from None


def load_inputs(run: RunDir) -> RenderInputs:
    """Read scene.json, trajectory.json, plan.json (optional), the photo, background, masks,
    normals and sprites from a run folder; validate them together."""
    scene = run.read_model("scene.json", Scene)
    traj = run.read_model("trajectory.json", Trajectory)
    plan = run.read_model("plan.json", AnimationPlan) if run.exists("plan.json") else None
    photo = read_rgb(run.file(scene.image.path))
    bg_path = run.file(scene.files.background) if scene.files.background else None
    background = read_rgb(bg_path) if bg_path is not None and bg_path.exists() else photo.copy()
    sup = scene.files.background_on_supports
    on_supports = read_rgb(run.file(sup)) if sup and run.exists(sup) else None
    if on_supports is not None and on_supports.shape != background.shape:
        on_supports = None  # a stale file from another photo: the plain background serves
    tracks = {t.id: t for t in traj.tracks}
    masks: dict[str, np.ndarray] = {}
    for obj in scene.objects:
        p = run.file(obj.mask)
        if obj.id in tracks and tracks[obj.id].source != "inserted":
            masks[obj.id] = read_mask(p)  # required: a tracked object is drawn from it
        elif p.is_file() and obj.source != "inserted":
            masks[obj.id] = read_mask(p)  # a static object: re-drawn over moving ones in front of it
    normals = None
    if scene.files.normals and run.exists(scene.files.normals):
        normals = _full_size(_read_npy(run.file(scene.files.normals), "normals").astype(np.float32, copy=False),
                             scene.image.height, scene.image.width)
    sprites: dict[str, np.ndarray] = {}
    kinds: dict[str, str] = {}
    for tr in traj.tracks:
        if tr.source != "inserted":
            continue
        spec = plan.insert if plan is not None and plan.insert is not None and plan.insert.object_id == tr.id else None
        if spec is not None and spec.sprite == "primitive":
            kinds[tr.id] = str(spec.primitive or "sphere")
        p = run.file(f"sprites/{tr.id}.png")
        if p.is_file():
            sprites[tr.id] = _read_rgba(p)
        elif spec is not None:
            from ..sprites import make_sprite

            sprites[tr.id] = make_sprite(spec, run).rgba
    inputs = RenderInputs(scene=scene, trajectory=traj, photo=photo, background=background, masks=masks,
                          plan=plan, normals=normals, sprites=sprites, sprite_kinds=kinds, source=str(run.path),
                          on_supports=on_supports)
    inputs.validate()
    return inputs
