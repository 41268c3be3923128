"""Sprites for inserted objects: an RGBA picture and its mask, from an InsertSpec.

Physics takes the mask (the collision shape) and the renderer takes the picture, so both
see the same object. Primitives are shaded from the scene's light (Lambert plus a faint
highlight) with analytic normals; the renderer uses the same normals to re-shade them as
they turn, so a rolling ball keeps its lit side towards the light.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputFileError, UserError
from .schema.plan import InsertSpec

__all__ = ["Sprite", "COLORS", "parse_color", "make_sprite", "primitive_normals", "shade"]

COLORS: dict[str, tuple[int, int, int]] = {
    "red": (205, 40, 40), "green": (50, 160, 70), "blue": (45, 90, 200), "yellow": (235, 200, 40),
    "orange": (240, 130, 30), "purple": (130, 60, 170), "pink": (235, 120, 170), "white": (235, 235, 230),
    "black": (30, 30, 32), "grey": (128, 128, 128), "gray": (128, 128, 128), "brown": (120, 75, 40),
    "cyan": (40, 190, 210), "magenta": (200, 40, 160), "gold": (212, 175, 55), "silver": (190, 190, 198),
    "beige": (225, 205, 170), "navy": (30, 40, 100), "teal": (30, 128, 128), "lime": (140, 210, 50),
}


def parse_color(text: str | None, default: tuple[int, int, int] = (205, 40, 40)) -> tuple[int, int, int]:
    """A colour name ('red'), a phrase containing one ('bright red'), or '#rrggbb'."""
    if not text:
        return default
    t = text.strip().lower()
    if t.startswith("#") and len(t) == 7:
        try:
            return tuple(int(t[i : i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]
        except ValueError:
            raise UserError(f"insert.color: {text!r} is not a #rrggbb colour") from None
    for word in t.replace("-", " ").split():
        if word in COLORS:
            return COLORS[word]
    return default


@dataclass
class Sprite:
    rgba: np.ndarray  # HxWx4 uint8, RGB order, alpha 0..255
    shape: str  # circle | box | polygon: how physics should model it

    @property
    def mask(self) -> np.ndarray:
        return self.rgba[..., 3] >= 128

    @property
    def size(self) -> tuple[int, int]:
        return self.rgba.shape[1], self.rgba.shape[0]


def primitive_normals(kind: str, w: int, h: int) -> np.ndarray:
    """Unit normals (h x w x 3, camera frame: x right, y down, z away) of a primitive's picture.

    A sphere bulges towards the camera (z < 0), an upright cylinder curves left-right, a box
    shows its flat front face.
    """
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    dx = (xx - (w - 1) / 2) / (w / 2)
    n = np.zeros((h, w, 3), np.float32)
    if kind == "sphere":
        dy = (yy - (h - 1) / 2) / (h / 2)
        d2 = np.minimum(dx * dx + dy * dy, 1.0)
        n[..., 0], n[..., 1], n[..., 2] = dx, dy, -np.sqrt(1.0 - d2)
    elif kind == "cylinder":
        dx = np.clip(dx, -1.0, 1.0)
        n[..., 0], n[..., 2] = dx, -np.sqrt(1.0 - dx * dx)
    else:
        n[..., 2] = -1.0
    return n / np.maximum(np.linalg.norm(n, axis=2, keepdims=True), 1e-6)


def shade(normals: np.ndarray, light=None, gloss: float = 0.18) -> np.ndarray:
    """Shading (h x w) of unit normals under a Light: ``k*(n.l) + ambient`` plus a faint
    Blinn-Phong highlight. ``light`` is a schema Light (default: the schema's default)."""
    from .schema.scene import Light

    light = light or Light()
    l = np.array([light.direction.x, light.direction.y, light.direction.z], np.float32)
    l /= max(float(np.linalg.norm(l)), 1e-6)
    ndotl = np.maximum(normals @ l, 0.0)
    half = l + np.array([0, 0, -1], np.float32)  # the camera looks along +z
    half /= max(float(np.linalg.norm(half)), 1e-6)
    spec = np.maximum(normals @ half, 0.0) ** 40 * gloss
    return (light.intensity * ndotl + light.ambient + spec).astype(np.float32)


def _in(run: Any, rel: str) -> Path:
    """``rel`` inside a run: a RunDir (whose transaction may hold a newer staged copy) or a path."""
    return run.file(rel) if hasattr(run, "file") else Path(run) / rel


def _scene_light(run_path: Any):
    if run_path is None or not _in(run_path, "scene.json").is_file():
        return None
    from .schema.scene import Scene

    try:
        return Scene.model_validate_json(_in(run_path, "scene.json").read_text()).light
    except ValueError:
        return None  # an unreadable scene is reported by the stage that needs it


def _primitive(spec: InsertSpec, light=None) -> Sprite:
    w = max(2, int(round(spec.size_px)))
    kind = spec.primitive or "sphere"
    h = w if kind == "sphere" else max(2, int(round(spec.size_px * spec.aspect)))
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    cx, cy = (w - 1) / 2, (h - 1) / 2
    if kind == "sphere":
        r = w / 2
        dist = np.hypot(xx - cx, yy - cy)
        alpha = np.clip(r - dist + 0.5, 0, 1)  # one-pixel anti-aliased edge
        shape = "circle"
    else:
        alpha = np.ones((h, w), np.float32)
        shape = "box"
    look = _look(spec.label)
    base = np.array(parse_color(spec.color or spec.label, look[1] if look else (205, 40, 40)), np.float32)
    albedo = np.broadcast_to(base, (h, w, 3)).astype(np.float32).copy()
    gloss = 0.18
    if look is not None:
        dx, dy = (xx - cx) / max(w / 2, 1), (yy - cy) / max(h / 2, 1)
        gloss = _pattern(look[0], albedo, dx, dy, alpha)
    s = shade(primitive_normals(str(kind), w, h), light, gloss)
    rgba = np.zeros((h, w, 4), np.uint8)
    rgba[..., :3] = np.clip(albedo * s[..., None], 0, 255).round().astype(np.uint8)
    rgba[..., 3] = (alpha * 255).round().astype(np.uint8)
    return Sprite(rgba, shape)


def _look(label: str | None) -> tuple[str, tuple[int, int, int]] | None:
    """(pattern, colour) of the everyday thing a label names ('red tennis ball' -> tennis)."""
    from .materials import THINGS, thing

    words = (label or "").lower().replace("-", " ").split()
    for i in range(len(words), 0, -1):
        t = thing(words[: i - 1], words[i - 1])
        if t is not None:
            return t.look, t.color
    t = THINGS.get(" ".join(words))
    return (t.look, t.color) if t else None


def _band(v: np.ndarray, width: float) -> np.ndarray:
    return np.clip(1.0 - np.abs(v) / width, 0.0, 1.0)[..., None]


def _paint(albedo: np.ndarray, where: np.ndarray, rgb: tuple[int, int, int]) -> None:
    albedo[:] = albedo * (1 - where) + np.array(rgb, np.float32) * where


def _look_tennis(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    seam = np.minimum(np.abs(np.hypot(dx - 1.15, dy) - 0.8), np.abs(np.hypot(dx + 1.15, dy) - 0.8))
    _paint(
        albedo,
        _band(seam, 0.07 if look == "tennis" else 0.05),
        (245, 245, 240) if look == "tennis" else (200, 30, 40),
    )
    albedo *= 1.0 + 0.05 * fine  # felt / leather
    return 0.05 if look == "tennis" else 0.12


def _look_basketball(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    lines = np.minimum(
        np.minimum(np.abs(dx), np.abs(dy)),
        np.minimum(np.abs(np.hypot(dx - 1.25, dy) - 0.9), np.abs(np.hypot(dx + 1.25, dy) - 0.9)),
    )
    albedo *= 1.0 + 0.06 * fine
    _paint(albedo, _band(lines, 0.05), (25, 20, 20))
    return 0.1


def _look_football(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    patch = np.zeros_like(dx)
    for k in range(6):
        px, py = (0.0, 0.0) if k == 0 else (0.78 * np.cos(k * 1.2566 - 1.5708), 0.78 * np.sin(k * 1.2566 - 1.5708))
        ang = np.arctan2(dy - py, dx - px)
        rad = 0.27 if k == 0 else 0.2
        pent = np.hypot(dx - px, dy - py) * np.cos((ang + 1.5708) % 1.2566 - 0.6283) < rad
        patch = np.maximum(patch, pent.astype(np.float32))
    _paint(albedo, patch[..., None], (28, 28, 30))
    return 0.2


def _look_beachball(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    colours = [(220, 40, 40), (245, 245, 240), (40, 90, 210), (245, 210, 40), (245, 245, 240), (40, 170, 80)]
    seg = ((np.arctan2(dy, dx) + np.pi) / (2 * np.pi) * 6).astype(int) % 6
    for i, c in enumerate(colours):
        _paint(albedo, ((seg == i) & (r > 0.18)).astype(np.float32)[..., None], c)
    return 0.3


def _look_dimples(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    amp = {"dimples": 0.06, "speckle": 0.18, "grain": 0.08, "yarn": 0.2}[look]
    albedo *= 1.0 + amp * fine
    return 0.15 if look == "dimples" else 0.02


def _look_apple(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    _paint(albedo, np.clip(0.6 - np.hypot(dx - 0.35, dy + 0.25), 0, 0.6)[..., None] * 0.6, (235, 180, 60))
    _paint(albedo, ((np.abs(dx - 0.05 * (dy + 1)) < 0.06) & (dy < -0.68)).astype(np.float32)[..., None], (90, 55, 25))
    _paint(albedo, (np.hypot((dx - 0.22) * 1.6, dy + 0.78) < 0.16).astype(np.float32)[..., None], (60, 150, 50))
    return 0.3


def _look_lemon(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    albedo *= 1.0 + 0.05 * fine
    _paint(albedo, _band(np.hypot(dx - 0.92, dy), 0.12), (190, 175, 40))  # its tips
    _paint(albedo, _band(np.hypot(dx + 0.92, dy), 0.12), (190, 175, 40))
    return 0.25


def _look_marble(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    swirl = np.sin(np.arctan2(dy, dx) * 2 + r * 6.0)
    _paint(albedo, _band(swirl, 0.25) * (r < 0.8)[..., None], (245, 245, 250))
    return 0.6


def _look_wood(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    albedo *= 1.0 + 0.12 * np.sin(dy[..., None] * 30.0 + 2.5 * np.sin(dx[..., None] * 4.0))
    return 0.05


def _look_brick(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    albedo *= 1.0 + 0.12 * fine
    edge = np.minimum(1 - np.abs(dx), 1 - np.abs(dy))
    albedo *= (0.75 + 0.25 * np.clip(edge * 8, 0, 1))[..., None]
    return 0.02


def _look_can(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    rims = (np.abs(dy) > 0.86).astype(np.float32)[..., None]
    _paint(albedo, _band(dy + 0.1, 0.12), (245, 245, 245))
    _paint(albedo, rims, (200, 200, 205))
    return 0.5


def _look_bottle(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    shoulder = np.clip((dy + 0.4) / 0.25, 0.0, 1.0)
    alpha[(dy < -0.15) & (np.abs(dx) > 0.35 + 0.65 * shoulder)] = 0.0
    _paint(albedo, _band(dy - 0.2, 0.2), (235, 230, 210))  # its label
    return 0.6


def _look_dice(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    pips = np.zeros_like(dx)
    for px, py in ((0, 0), (-0.5, -0.5), (0.5, 0.5), (-0.5, 0.5), (0.5, -0.5)):
        pips = np.maximum(pips, (np.hypot(dx - px, dy - py) < 0.16).astype(np.float32))
    _paint(albedo, pips[..., None], (20, 20, 20))
    return 0.2


def _look_cardboard(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    _paint(albedo, (np.abs(dx) < 0.12).astype(np.float32)[..., None], (205, 180, 130))  # tape
    albedo *= 1.0 + 0.04 * fine
    return 0.02


def _look_book(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    _paint(albedo, (dx > 0.85).astype(np.float32)[..., None], (240, 235, 220))  # the pages' edge
    return 0.1


def _look_coin(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    _paint(albedo, (np.abs(dy) > 0.7).astype(np.float32)[..., None], (170, 140, 40))
    return 0.6


def _look_bowling(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    for px, py in ((-0.2, -0.35), (0.15, -0.4), (-0.02, -0.05)):
        _paint(albedo, (np.hypot(dx - px, dy - py) < 0.1).astype(np.float32)[..., None], (10, 10, 12))
    return 0.5


def _look_glossy(
    look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, fine: np.ndarray, alpha: np.ndarray
) -> float:
    return 0.6


_LOOKS = {
    "tennis": _look_tennis,
    "baseball": _look_tennis,
    "basketball": _look_basketball,
    "football": _look_football,
    "beachball": _look_beachball,
    "dimples": _look_dimples,
    "speckle": _look_dimples,
    "grain": _look_dimples,
    "yarn": _look_dimples,
    "apple": _look_apple,
    "lemon": _look_lemon,
    "marble": _look_marble,
    "wood": _look_wood,
    "brick": _look_brick,
    "can": _look_can,
    "bottle": _look_bottle,
    "dice": _look_dice,
    "cardboard": _look_cardboard,
    "book": _look_book,
    "coin": _look_coin,
    "bowling": _look_bowling,
    "glossy": _look_glossy,
}


def _pattern(look: str, albedo: np.ndarray, dx: np.ndarray, dy: np.ndarray, alpha: np.ndarray) -> float:
    """Paint ``look`` into ``albedo`` (in place, coordinates -1..1 across the sprite); the
    gloss of its surface."""
    fn = _LOOKS.get(look)
    if fn is None:
        return 0.18
    r = np.hypot(dx, dy)
    fine = (np.sin(dx * 37.0 + np.sin(dy * 23.0) * 2.0) * np.sin(dy * 41.0 + dx * 7.0))[..., None]
    return fn(look, albedo, dx, dy, r, fine, alpha)


def _from_file(spec: InsertSpec, base: Any) -> Sprite:
    import cv2

    from .imageio import read_image
    from .roots import current_roots

    # A plan may come from a model: the file it names is confined like every other input.
    extra = [Path(base.path if hasattr(base, "path") else base)] if base is not None else []
    path = current_roots().resolve(spec.image_file or "", "insert.image_file", relative_to=extra)
    rgba = read_image(path, "rgba", what=f"insert.image_file {spec.image_file!r}",
                      max_pixels=current_roots().max_pixels)
    scale = spec.size_px / rgba.shape[1]
    size = (max(2, round(rgba.shape[1] * scale)), max(2, round(rgba.shape[0] * scale)))
    rgba = cv2.resize(rgba, size, interpolation=cv2.INTER_AREA)
    if not (rgba[..., 3] >= 128).any():
        raise InputFileError(path, "insert.image_file: the image is fully transparent")
    return Sprite(rgba, "polygon")


def _cutout(spec: InsertSpec, run_path: Any) -> Sprite:
    import cv2

    from .imageio import read_image
    from .schema.scene import Scene

    scene = Scene.model_validate_json(_in(run_path, "scene.json").read_text())
    try:
        obj = scene.object(spec.source_object_id or "")
    except KeyError:
        raise UserError(f"insert.source_object_id: {spec.source_object_id!r} is not in the scene; "
                        f"one of {', '.join(scene.object_ids)}") from None
    photo = read_image(_in(run_path, scene.image.path), "rgb", exif=False)
    mask = read_image(_in(run_path, obj.mask), "gray", exif=False)
    x0, y0, x1, y1 = (int(v) for v in (obj.box.x0, obj.box.y0, np.ceil(obj.box.x1), np.ceil(obj.box.y1)))
    rgba = np.dstack([photo[y0:y1, x0:x1], mask[y0:y1, x0:x1]])
    scale = spec.size_px / rgba.shape[1]
    size = (max(2, round(rgba.shape[1] * scale)), max(2, round(rgba.shape[0] * scale)))
    return Sprite(cv2.resize(rgba, size, interpolation=cv2.INTER_AREA), "polygon")


def make_sprite(spec: InsertSpec, run_path: Any = None, light=None) -> Sprite:
    """The inserted object's picture; ``run_path`` resolves cut-outs and relative files and
    gives the scene's light for primitives (``light``, a schema Light, overrides it)."""
    base = run_path if hasattr(run_path, "file") else (Path(run_path) if run_path is not None else None)
    if spec.sprite == "image":
        return _from_file(spec, base)
    if spec.sprite == "cutout":
        if base is None:
            raise UserError("insert.sprite=cutout needs a run folder with scene.json")
        return _cutout(spec, base)
    return _primitive(spec, light if light is not None else _scene_light(base))
