"""PhysGen-format scene folders built in code, for the import tests and the reference tool.

Each scene reproduces a semantic of one of the five scenes PhysGen ships (its binary PNG/NPY
files cannot be read here): ``pig_ball`` (a polygon pushed by ``init_acc`` far from its
image origin, so it spins, next to a ball on a shelf that ends), ``pool`` (a break of 16
circle primitives whose masks overlap slightly, 59.9 m/s cue ball), ``domino`` (a row that
falls right to left, elasticity 0.01), ``car`` (a polygon sliding on a bouncy ground, with a
shadow in the photo that the inpainted background removes) and ``balls`` (top-view pucks).

The photos are textured from real photographs shipped in scikit-image / scikit-learn; only
the masks and sim.yaml matter to the physics. ``tools/physgen_reference.py`` runs PhysGen's
own simulation on these folders; ``tests/data/physgen_reference.json`` holds what it
produced. Keep the geometry here unchanged, or regenerate that file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

SIZE = 512
SCENES = ("pig_ball", "pool", "domino", "car", "balls")


def _photo(name: str) -> np.ndarray:
    """A 512x512 RGB texture from a real photo bundled with a package."""
    import cv2

    if name == "china":
        from sklearn.datasets import load_sample_image

        img = load_sample_image("china.jpg")
    else:
        import skimage.data

        img = getattr(skimage.data, name)()
    h, w = img.shape[:2]
    s = min(h, w)
    img = img[(h - s) // 2 : (h - s) // 2 + s, (w - s) // 2 : (w - s) // 2 + s]
    return cv2.resize(np.ascontiguousarray(img[..., :3]), (SIZE, SIZE), interpolation=cv2.INTER_AREA)


def _grid():
    return np.mgrid[0:SIZE, 0:SIZE]


def _disk(cx: float, cy: float, r: float) -> np.ndarray:
    yy, xx = _grid()
    return (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r


def _ellipse(cx: float, cy: float, a: float, b: float) -> np.ndarray:
    yy, xx = _grid()
    return ((xx - cx) / a) ** 2 + ((yy - cy) / b) ** 2 <= 1.0


def _rect(x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
    m = np.zeros((SIZE, SIZE), bool)
    m[y0:y1, x0:x1] = True
    return m


def _circle_obj(label: str, mass: float, friction: float, elasticity: float) -> dict:
    return {
        "label": label,
        "mass": mass,
        "density": None,
        "friction": friction,
        "elasticity": elasticity,
        "primitive": "circle",
    }


def _poly_obj(label: str, density: float, friction: float, elasticity: float) -> dict:
    return {
        "label": label,
        "mass": None,
        "density": density,
        "friction": friction,
        "elasticity": elasticity,
        "primitive": "polygon",
    }


def _sim(
    cat: str, steps: int, gravity: float, edges, obj_info: dict, init_velocity=None, init_acc=None, **extra
) -> dict:
    sim = {
        "cat": cat,
        "animation_frames": 16,
        "size": [SIZE, SIZE],
        "num_steps": steps,
        "display": False,
        "save_snapshot": False,
        "gravity": gravity,
        "init_velocity": init_velocity or {},
        "init_acc": init_acc,
        "edge_list": edges,
        "obj_info": obj_info,
    }
    sim.update(extra)
    return sim


def pig_ball() -> tuple[dict[int, np.ndarray], dict]:
    """A toy on a book at the right end of a shelf, pushed left; a ball on the shelf, whose end is at x=182."""
    toy = _ellipse(462, 122, 36, 20) | _disk(428, 108, 14) | _rect(444, 130, 452, 154) | _rect(472, 130, 480, 154)
    toy |= _disk(494, 112, 5)  # the tail
    masks = {1: _disk(300, 163, 22), 2: _rect(409, 154, 512, 186), 3: toy}  # 2: the book, not simulated
    info = {1: _circle_obj("ball", 100, 0.7, 0.8), 3: _poly_obj("toy", 1.0, 0.5, 0.3)}
    edges = [[[409, 154], [512, 154]], [[182, 186], [512, 186]], [[0, 512], [512, 512]]]
    return masks, _sim("pig_ball", 220, 980, edges, info, init_acc={3: [-100, 0]})


def pool() -> tuple[dict[int, np.ndarray], dict]:
    """A rack of 15 balls whose outlines overlap by ~1 px, and the cue ball (id 1) shot at it."""
    r = 14.0
    masks: dict[int, np.ndarray] = {1: _disk(420, 256, r)}
    dx, dy = 2 * r * 0.95 * np.cos(np.pi / 6), 2 * r * 0.95
    k = 2
    for row in range(5):
        for j in range(row + 1):
            masks[k] = _disk(240 - row * dx, 256 + (j - row / 2) * dy, r)
            k += 1
    # PhysGen's pool lists its ids in this order (1, 10..16, 2..9): the space is built in it.
    order = [1, *range(10, 17), *range(2, 10)]
    info = {i: _circle_obj("billiard", 170, 0.3, 0.7) for i in order}
    edges = [[[1, 1], [1, 511]], [[1, 511], [511, 511]], [[511, 511], [511, 1]], [[511, 1], [1, 1]]]
    return masks, _sim("pool", 100, 0, edges, info, init_velocity={1: [-100, 0]}, init_acc={1: [-5882.35, 0.0]})


def domino() -> tuple[dict[int, np.ndarray], dict]:
    """Six standing cuboids on the ground line y=457; the rightmost (6) is pushed left."""
    masks = {i + 1: _rect(150 + 42 * i, 387, 166 + 42 * i, 457) for i in range(6)}
    info = {i: _poly_obj("white cuboid", 2.5, 0.5, 0.01) for i in range(1, 7)}
    return masks, _sim("domino", 160, 980, [[[0, 457], [512, 457]]], info, init_velocity={6: [-80, 0]})


def car() -> tuple[dict[int, np.ndarray], dict]:
    """A toy car on the ground line y=303, rolling left at 400 px/s; its shadow is in the photo only."""
    body = _rect(300, 262, 420, 290) | _ellipse(365, 262, 38, 18)
    body |= _disk(325, 289, 13) | _disk(395, 289, 13)
    body[303:] = False
    info = {1: _poly_obj("toy car", 0.003, 0.2, 0.05)}
    return {1: body}, _sim(
        "car",
        100,
        980,
        [[[0, 303], [512, 303]]],
        info,
        init_velocity={1: [-400, 0]},
        ground_friction=0.9,
        ground_elasticity=1.0,
    )


def balls() -> tuple[dict[int, np.ndarray], dict]:
    """Six pucks seen from above; one (6) is sent up and right into the others."""
    centres = [(150, 120), (330, 110), (420, 260), (260, 250), (120, 330), (200, 430)]
    masks = {i + 1: _disk(x, y, 24) for i, (x, y) in enumerate(centres)}
    info = {i: _circle_obj("puck", 1900, 0.1, 0.05) for i in range(1, 7)}
    edges = [[[1, 1], [1, 511]], [[1, 511], [511, 511]], [[511, 511], [511, 1]], [[511, 1], [1, 1]]]
    return masks, _sim("balls", 200, 0, edges, info, init_velocity={6: [40, -150]})


BUILDERS = {"pig_ball": pig_ball, "pool": pool, "domino": domino, "car": car, "balls": balls}
BACKGROUND = {"pig_ball": "china", "pool": "coffee", "domino": "rocket", "car": "astronaut", "balls": "coffee"}
TEXTURE = {"pig_ball": "chelsea", "pool": "astronaut", "domino": "coffee", "car": "chelsea", "balls": "rocket"}


def id_mask(masks: dict[int, np.ndarray]) -> np.ndarray:
    """mask.png: uint8 ids, later ids painted over earlier ones where outlines overlap."""
    out = np.zeros((SIZE, SIZE), np.uint8)
    for k in sorted(masks):
        out[masks[k]] = k
    return out


def write_scene(name: str, root: Path) -> Path:
    """Write scene ``name`` as a PhysGen folder ``root/name`` (original, inpaint, mask, depth,
    normal, shading, sim.yaml) and return the folder."""
    import cv2
    import yaml

    masks, sim = BUILDERS[name]()
    folder = Path(root) / name
    folder.mkdir(parents=True, exist_ok=True)
    ids = id_mask(masks)
    inpaint = _photo(BACKGROUND[name])
    texture = _photo(TEXTURE[name])
    original = inpaint.copy()
    fg = ids > 0
    original[fg] = texture[fg]
    if name == "car":  # a contact shadow and an outline the inpainting removed: only in the photo
        near = cv2.dilate(fg.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool) & ~fg
        original[near] = (original[near] * 0.35).astype(np.uint8)
    yy, xx = _grid()
    depth = (0.3 + 0.5 * yy / SIZE).astype(np.float32)
    depth[fg] = 0.2
    normal = np.zeros((SIZE, SIZE, 3), np.float32)
    normal[..., 2] = 1.0  # facing the viewer (PhysGen's frame)
    shading = np.full((SIZE, SIZE), 0.8, np.float32)
    cv2.imwrite(str(folder / "original.png"), cv2.cvtColor(original, cv2.COLOR_RGB2BGR))
    cv2.imwrite(str(folder / "inpaint.png"), cv2.cvtColor(inpaint, cv2.COLOR_RGB2BGR))
    cv2.imwrite(str(folder / "mask.png"), ids)
    np.save(folder / "depth.npy", depth)
    np.save(folder / "normal.npy", normal)
    np.save(folder / "shading.npy", shading)
    (folder / "sim.yaml").write_text(yaml.safe_dump(sim, sort_keys=False))
    return folder
