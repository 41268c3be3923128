"""Scenes built from real photo textures, with known masks and supports.

Every pixel comes from a photo a package ships: the wall is the motorcycle photo's garage
door, shelves and tables are the coffee photo's wooden table, the floor is the motorcycle
photo's concrete; objects are cut from real photos with hand-drawn masks (coins from
``skimage.data.coins`` as balls, blocks of the cat's fur, the temple roof and the flower,
books, a candle, dominoes, the coffee cup seen from above). Because the masks and the
surfaces are known, a run on them tests physics and the outcome checks, not segmentation:
each object's box (its mask's, 3 px wider) and each surface go to perception like a user's
``--object`` and ``--surface``.

>>> scene = build("pyramid")                   # doctest: +SKIP
>>> scene.rgb.shape, [o.label for o in scene.objects][:2]   # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import UserError

__all__ = ["BuiltObject", "BuiltScene", "build", "BUILDERS"]

W, H = 640, 480
FLOOR = 430  # floor row of the side-view room


@dataclass
class BuiltObject:
    label: str
    mask: np.ndarray  # HxW bool, the exact outline drawn on the picture

    @property
    def box(self) -> tuple[int, int, int, int]:
        ys, xs = np.nonzero(self.mask)
        return int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1

    def hint(self, margin: int = 3) -> str:
        x0, y0, x1, y1 = self.box
        return f"{max(0, x0 - margin)},{max(0, y0 - margin)},{min(W, x1 + margin)},{min(H, y1 + margin)}"


@dataclass
class BuiltScene:
    name: str
    rgb: np.ndarray
    view: str = "side"
    objects: list[BuiltObject] = field(default_factory=list)
    surfaces: dict[str, str] = field(default_factory=dict)  # label -> "x0,y0,x1,y1", the --surface syntax
    held_by: dict[str, list[str]] = field(default_factory=dict)  # label -> labels/surfaces under it (truth)

    def object_hints(self) -> dict[str, str]:
        return {o.label: o.hint() for o in self.objects}


# -- textures from the packages' photos -------------------------------------------------------
def _photos() -> dict[str, np.ndarray]:
    import skimage.data as data
    from sklearn.datasets import load_sample_image

    coins = data.coins()
    return {"moto": data.stereo_motorcycle()[0], "coffee": data.coffee(), "chelsea": data.chelsea(),
            "china": load_sample_image("china.jpg"), "flower": load_sample_image("flower.jpg"),
            "astronaut": data.astronaut(), "coins": np.dstack([coins] * 3), "rocket": data.rocket()}


def _tex(img: np.ndarray, x0: int, y0: int, x1: int, y1: int, w: int, h: int) -> np.ndarray:
    import cv2

    return cv2.resize(np.ascontiguousarray(img[y0:y1, x0:x1, :3]), (w, h), interpolation=cv2.INTER_AREA)


class _Canvas:
    def __init__(self, p: dict[str, np.ndarray], view: str = "side"):
        self.p = p
        self.view = view
        if view == "side":
            self.rgb = _tex(p["moto"], 180, 0, 300, 95, W, H)  # the garage door as the wall
            self.rgb[FLOOR:] = _tex(p["moto"], 0, 420, 741, 500, W, H - FLOOR)  # concrete floor
        else:  # a wooden table seen from above
            wood = _tex(p["coffee"], 540, 0, 600, 400, H, W)  # right of the saucer
            self.rgb = np.ascontiguousarray(np.rot90(wood))
        self.objects: list[BuiltObject] = []
        self.surfaces: dict[str, str] = {"floor": f"0,{FLOOR},{W},{FLOOR + 4}"} if view == "side" else {}
        self.held: dict[str, list[str]] = {}

    def board(self, label: str, x0: int, x1: int, top: int, thick: int = 16) -> None:
        """A shelf or table top of wood from the coffee photo: its top edge is the surface."""
        wood = np.ascontiguousarray(np.rot90(_tex(self.p["coffee"], 470, 20, 600, 380, thick, x1 - x0)))
        self.rgb[top:top + thick, x0:x1] = (wood * 0.8).astype(np.uint8)
        self.rgb[top:top + 2, x0:x1] = np.minimum(255, wood[:2] * 1.2).astype(np.uint8)  # the lit front edge
        self.surfaces[label] = f"{x0},{top},{x1},{top + 3}"

    def legs(self, x: int, top: int, bottom: int, w: int = 10) -> None:
        leg = _tex(self.p["coffee"], 500, 50, 520, 350, w, bottom - top)
        self.rgb[top:bottom, x:x + w] = (leg * 0.6).astype(np.uint8)

    def paste(self, label: str, patch: np.ndarray, mask: np.ndarray, x: int, y: int,
              on: list[str] | None = None) -> None:
        """Put a cut-out whose top-left corner is (x, y); ``mask`` is its hand-drawn outline."""
        h, w = mask.shape
        full = np.zeros((H, W), bool)
        full[y:y + h, x:x + w] = mask
        region = self.rgb[y:y + h, x:x + w]
        region[mask] = patch[mask]
        self.objects.append(BuiltObject(label, full))
        self.held[label] = list(on or [])

    def block(self, label: str, src: str, crop: tuple[int, int, int, int], x: int, y: int, w: int, h: int,
              on: list[str] | None = None) -> None:
        patch = _tex(self.p[src], *crop, w, h)
        patch[:2], patch[-2:], patch[:, :2], patch[:, -2:] = 30, 30, 30, 30  # a dark edge: blocks of one texture
        self.paste(label, patch, np.ones((h, w), bool), x, y, on)

    def coin(self, label: str, cx: int, cy: int, r: int, x: int, y: int, size: int,
             on: list[str] | None = None) -> None:
        """Coin ``(cx, cy, r)`` of the coins photo, scaled to a ``size`` px ball at (x, y)."""
        patch = _tex(self.p["coins"], cx - r, cy - r, cx + r, cy + r, size, size)
        yy, xx = np.mgrid[0:size, 0:size]
        c = (size - 1) / 2
        self.paste(label, patch, (xx - c) ** 2 + (yy - c) ** 2 <= (size / 2 - 0.5) ** 2, x, y, on)

    def done(self, name: str) -> BuiltScene:
        return BuiltScene(name, self.rgb, self.view, self.objects, self.surfaces, self.held)


# coins of skimage.data.coins(): (cx, cy, r), hand-measured, r a little inside the rim
COINS = [(155, 50, 21), (100, 195, 20), (45, 125, 19), (270, 120, 23), (210, 190, 23), (300, 262, 22)]
FUR, ROOF, PETALS, SUIT = (100, 100, 250, 250), (200, 60, 460, 200), (150, 80, 450, 350), (200, 300, 330, 500)


def _stack(p) -> BuiltScene:
    c = _Canvas(p)
    c.block("bottom block", "chelsea", FUR, 250, FLOOR - 50, 90, 50, ["floor"])
    c.block("middle block", "china", ROOF, 260, FLOOR - 95, 70, 45, ["bottom block"])
    c.block("top block", "flower", PETALS, 270, FLOOR - 135, 50, 40, ["middle block"])
    c.coin("ball", *COINS[0], 470, FLOOR - 44, 44, ["floor"])
    return c.done("stack")


def _row(p) -> BuiltScene:
    c = _Canvas(p)
    c.board("table", 120, 560, 300)
    c.legs(140, 316, FLOOR)
    c.legs(530, 316, FLOOR)
    for i, (src, crop) in enumerate([("chelsea", FUR), ("china", ROOF), ("flower", PETALS)]):
        c.block(f"block {i + 1}", src, crop, 220 + i * 60, 300 - 55, 60, 55, ["table"])
    return c.done("row")


def _pyramid(p) -> BuiltScene:
    c = _Canvas(p)
    srcs = [("chelsea", FUR), ("china", ROOF), ("flower", PETALS)]
    w, h, n = 56, 40, 0
    for level, count in enumerate((3, 2, 1)):
        for k in range(count):
            n += 1
            x = 236 + level * w // 2 + k * w
            under = ["floor"] if level == 0 else [f"block {n - count - 1}", f"block {n - count}"]
            src, crop = srcs[n % 3]
            c.block(f"block {n}", src, crop, x, FLOOR - (level + 1) * h, w, h, under)
    return c.done("pyramid")


def _dominoes(p) -> BuiltScene:
    c = _Canvas(p)
    c.board("shelf", 60, 600, 330)
    for i in range(5):
        c.block(f"domino {i + 1}", "astronaut" if i % 2 else "rocket", SUIT if i % 2 else (250, 100, 330, 380),
                150 + i * 70, 330 - 70, 16, 70, ["shelf"])
    return c.done("dominoes")


def _balls_shelf(p) -> BuiltScene:
    c = _Canvas(p)
    c.board("shelf", 0, 420, 250)  # ends at x = 420: what rolls past it falls to the floor
    for i, coin in enumerate(COINS[1:4]):
        c.coin(f"ball {i + 1}", *coin, 120 + i * 90, 250 - 40, 40, ["shelf"])
    return c.done("balls_shelf")


def _book_ball(p) -> BuiltScene:
    c = _Canvas(p)
    c.board("shelf", 80, 560, 280)
    c.block("book", "china", ROOF, 170, 280 - 34, 130, 34, ["shelf"])
    c.coin("ball", *COINS[4], 400, 280 - 46, 46, ["shelf"])
    return c.done("book_ball")


def _candle_books(p) -> BuiltScene:
    c = _Canvas(p)
    c.board("table", 100, 580, 320)
    c.legs(120, 336, FLOOR)
    c.legs(550, 336, FLOOR)
    c.block("red book", "flower", PETALS, 230, 320 - 30, 170, 30, ["table"])
    c.block("blue book", "china", ROOF, 250, 320 - 58, 130, 28, ["red book"])
    c.block("candle", "astronaut", SUIT, 300, 320 - 58 - 80, 26, 80, ["blue book"])
    return c.done("candle_books")


def _table_top(p) -> BuiltScene:
    """Top view: the coffee cup (cut with a circle) and two coins on a wooden table."""
    c = _Canvas(p, view="top")
    cup = _tex(p["coffee"], 176, 44, 410, 278, 150, 150)
    yy, xx = np.mgrid[0:150, 0:150]
    c.paste("cup", cup, (xx - 74.5) ** 2 + (yy - 74.5) ** 2 <= 73.5**2, 120, 160)
    c.coin("coin", *COINS[5], 400, 120, 70)
    c.coin("big coin", *COINS[3], 430, 300, 90)
    return c.done("table_top")


BUILDERS: dict[str, Callable[[dict], BuiltScene]] = {
    "stack": _stack, "row": _row, "pyramid": _pyramid, "dominoes": _dominoes, "balls_shelf": _balls_shelf,
    "book_ball": _book_ball, "candle_books": _candle_books, "table_top": _table_top,
}
_CACHE: dict[str, BuiltScene] = {}


def build(name: str) -> BuiltScene:
    """The built scene ``name`` (one of :data:`BUILDERS`)."""
    if name not in BUILDERS:
        raise UserError(f"photo 'built:{name}': no such builder; allowed {', '.join(sorted(BUILDERS))}")
    if name not in _CACHE:
        _CACHE[name] = BUILDERS[name](_photos())
    return _CACHE[name]
