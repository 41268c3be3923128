"""The demo scene: a photo-like table top rendered at run time, with its ground truth.

A small pinhole camera looks at a wooden table against a plaster wall, lit from the upper
left; the table's planks run towards the wall, so their seams meet at the vanishing point on
the horizon (the cue a horizon estimator needs). On the table stand a navy book lying flat (spine towards the camera), a teal mug
standing *on* the book (so removing the book makes it fall) and a yellow rubber ball. The
picture is drawn with numpy/OpenCV from fixed seeds -- the same bytes every time, no files
shipped -- and the renderer knows the truth: each object's visible mask and box, the row
the objects rest on (the table-top line) and the horizon row.

>>> scene = render_demo_scene(256)
>>> scene.image.shape, [o.label for o in scene.objects]
((256, 256, 3), ['book', 'cup', 'ball'])
>>> scene.object("cup").rests_on
'book'

Geometry (at 512 px): camera 9 cm above the table top, focal 443.4 px (60 degree field of
view), horizon at row 327.5; the front row of objects stands 0.55 m away, where the table top
line is row 400 and the scale is about 806 px/m. World coordinates inside this module are
metres: X right, Y *up* from the table top, Z away from the camera.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache
from types import MappingProxyType

import numpy as np

__all__ = ["DemoObject", "DemoScene", "DemoTask", "DEMO_TASKS", "render_demo_scene", "BASE_SIZE"]

BASE_SIZE = 512
SEED = 20240801

# Camera and layout, at BASE_SIZE; everything scales with the requested size.
FOCAL = 443.4  # px: 60 degree horizontal field of view at 512 px
CAM_H = 0.09  # m above the table top
HORIZON = 327.5  # image row of the horizon (eye level), px
Z_FRONT_ROW = 0.55  # m: depth of the book's front face and the ball's contact point
TABLE_FRONT_ROW = 448.0  # image row of the table's front edge
WALL_Z = 1.0  # m: the table stands against the wall here
APRON_PX = 28.0  # thickness of the table's front face in px
LIGHT = np.array([-0.65, 0.65, -0.38])  # towards the light: left, up, towards the camera (world)
LIGHT = LIGHT / np.linalg.norm(LIGHT)


@dataclass(frozen=True)
class DemoObject:
    """Ground truth of one object: what a user would type as ``--object label=x0,y0,x1,y1``."""

    label: str
    box: tuple[int, int, int, int]  # x0, y0, x1, y1 in px; x1, y1 exclusive (tight around mask)
    mask: np.ndarray = field(repr=False)  # HxW bool, visible pixels only
    contact_row: float  # image row where it touches what it rests on, px
    rests_on: str | None  # label of the object it stands on; None = the table
    depth_m: float  # distance of its contact point from the camera (Z), m
    color: str
    material: str
    shape: str

    @property
    def hint(self) -> str:
        """The ``--object`` argument for this object: ``label=x0,y0,x1,y1``."""
        return f"{self.label}=" + ",".join(str(v) for v in self.box)


@dataclass(frozen=True)
class DemoScene:
    image: np.ndarray = field(repr=False)  # HxWx3 uint8 RGB
    objects: list[DemoObject]
    table_row: float  # the table-top line at the objects' depth (their support), px
    horizon_row: float  # camera horizon (eye level), px
    focal_px: float
    px_per_m: float  # at the front row of objects (Z_FRONT_ROW)
    table_front_row: float  # the table's front edge, px
    table_back_row: float  # where the table top meets the wall, px
    camera_height_m: float = CAM_H  # above the table top: Z = f * h / (row - horizon)

    @property
    def size(self) -> int:
        return int(self.image.shape[0])

    def object(self, label: str) -> DemoObject:
        for o in self.objects:
            if o.label == label:
                return o
        raise KeyError(label)

    @property
    def hints(self) -> list[str]:
        """``--object`` arguments for every object, in the scene's order."""
        return [o.hint for o in self.objects]

    @property
    def table_segment(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The support the objects rest on, end to end across the picture."""
        return (0.0, self.table_row), (float(self.size), self.table_row)


@dataclass(frozen=True)
class DemoTask:
    """The demo's fixed instruction for one task type and what it should make happen."""

    task_type: str  # insert | remove | control
    instruction: str
    target: str  # label of the object the instruction is about (the inserted one for insert)
    expect: tuple[Mapping[str, object], ...]  # predicates in Expectation's terms, by label


DEMO_TASKS: Mapping[str, DemoTask] = MappingProxyType({
    "insert": DemoTask(
        "insert", "drop a red rubber ball on the book", "red rubber ball",
        ({"kind": "falls", "label": "red rubber ball"}, {"kind": "collides", "label": "red rubber ball", "other": "book"}),
    ),
    "remove": DemoTask(
        "remove", "remove the book", "book",
        ({"kind": "gone", "label": "book"}, {"kind": "falls", "label": "cup"}),
    ),
    "control": DemoTask(
        "control", "push the cup to the right", "cup",
        ({"kind": "moves", "label": "cup", "direction": (1.0, 0.0, 0.0)},),
    ),
})


# -- camera ------------------------------------------------------------------------------
class _Camera:
    """Pinhole camera at height CAM_H looking along +Z, scaled to a render resolution."""

    def __init__(self, res: int):
        self.k = res / BASE_SIZE
        self.f = FOCAL * self.k
        self.u0 = res / 2.0
        self.v0 = HORIZON * self.k

    def project(self, pts) -> np.ndarray:
        p = np.atleast_2d(np.asarray(pts, dtype=np.float64))
        x, y, z = p[:, 0], p[:, 1], p[:, 2]
        return np.stack([self.u0 + self.f * x / z, self.v0 + self.f * (CAM_H - y) / z], axis=1)

    def table_z(self, v):
        """Depth of the table plane seen at image row ``v`` (rows below the horizon)."""
        return self.f * CAM_H / np.maximum(v - self.v0, 1e-6)


# -- small image helpers -----------------------------------------------------------------
def _smooth_noise(rng, shape, sigma_x, sigma_y=None) -> np.ndarray:
    """Gaussian-filtered white noise with unit standard deviation.

    Wide filters are applied on a coarse grid and resized up: same look, a fraction of the
    cost (a sigma-90 blur at full size is most of a second).
    """
    import cv2

    sigma_y = sigma_x if sigma_y is None else sigma_y
    fy, fx = max(1.0, sigma_y / 2.0), max(1.0, sigma_x / 2.0)
    small = (max(2, int(np.ceil(shape[0] / fy))), max(2, int(np.ceil(shape[1] / fx))))
    n = rng.standard_normal(small).astype(np.float32)
    n = cv2.GaussianBlur(n, (0, 0), sigmaX=max(sigma_x / fx, 0.3), sigmaY=max(sigma_y / fy, 0.3), borderType=cv2.BORDER_REFLECT)
    if small != tuple(shape):
        n = cv2.resize(n, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC)
    return n / (n.std() + 1e-8)


def _poly_mask(shape, pts) -> np.ndarray:
    """Filled polygon with sub-pixel vertices (4 fractional bits)."""
    import cv2

    m = np.zeros(shape, np.uint8)
    cv2.fillPoly(m, [np.round(np.asarray(pts) * 16).astype(np.int32)], 1, lineType=cv2.LINE_8, shift=4)
    return m.astype(bool)


def _hull(pts) -> np.ndarray:
    import cv2

    return cv2.convexHull(np.asarray(pts, np.float32)).reshape(-1, 2)


def _soft(mask: np.ndarray, sigma: float) -> np.ndarray:
    import cv2

    return cv2.GaussianBlur(mask.astype(np.float32), (0, 0), sigmaX=sigma, borderType=cv2.BORDER_REPLICATE)


def _shade(base, lambert, ambient=0.38, k=0.75):
    return np.asarray(base, np.float32)[None, :] * (ambient + k * np.clip(lambert, 0, 1))[:, None]


def _cam_light() -> np.ndarray:
    """LIGHT in camera axes (x right, y down, z away)."""
    return np.array([LIGHT[0], -LIGHT[1], LIGHT[2]])


def _shadow_points(pts, plane_y: float) -> np.ndarray:
    """Cast world points along the light onto the horizontal plane Y = plane_y."""
    p = np.asarray(pts, np.float64)
    t = (p[:, 1] - plane_y) / LIGHT[1]
    return p - t[:, None] * LIGHT[None, :]


# -- the scene -----------------------------------------------------------------------------
def _wood_texture(rng, nx: int, nz: int) -> np.ndarray:
    """Planks running from the front edge to the wall: texels are 1 mm; rows are depth Z,
    columns are X. Their seams are ground-parallel lines that meet at the vanishing point,
    the perspective cue a horizon estimator looks for."""
    cols = np.arange(nx, dtype=np.float32)[None, :]
    plank_w = 95.0  # mm
    plank = np.floor(cols / plank_w)
    local = cols / plank_w - plank
    warp = _smooth_noise(rng, (nz, nx), 7, 90)
    streak = _smooth_noise(rng, (nz, nx), 0.7, 45)
    blot = _smooth_noise(rng, (nz, nx), 12, 25)
    phase = (plank * 0.618) % 1.0
    rings = np.sin(2 * np.pi * (local * 6.0 + 0.9 * warp + phase))
    grain = 0.5 + 0.5 * np.sign(rings) * np.abs(rings) ** 0.6
    tone = (0.80 + 0.13 * grain + 0.05 * streak + 0.03 * blot) * (0.92 + 0.16 * ((plank * 0.37) % 1.0))
    seam = np.minimum(local, 1 - local) * plank_w  # mm to the nearest seam
    tone = tone * (1 - 0.5 * np.exp(-(seam / 1.2) ** 2))
    light_oak, dark_oak = np.array([186, 128, 78], np.float32), np.array([128, 80, 44], np.float32)
    col = dark_oak + (light_oak - dark_oak) * np.clip(0.2 + 0.6 * grain, 0, 1)[..., None]
    return (col * tone[..., None]).astype(np.float32)


def _background(rng, cam: _Camera, res: int, wood: np.ndarray) -> tuple[np.ndarray, float, float]:
    import cv2

    k = cam.k
    vv, uu = np.mgrid[0:res, 0:res].astype(np.float32)
    img = np.zeros((res, res, 3), np.float32)
    back_row = cam.v0 + cam.f * CAM_H / WALL_Z
    front_row = TABLE_FRONT_ROW * k
    apron_end = front_row + APRON_PX * k

    # Wall: warm plaster, brighter towards the light, low and high frequency unevenness.
    wall = np.array([216, 206, 190], np.float32)
    b = 1.10 - 0.30 * np.sqrt((uu / res) ** 2 * 0.7 + (vv / res) ** 2 * 0.3)
    b = b + 0.025 * _smooth_noise(rng, (res, res), 40 * k) + 0.012 * _smooth_noise(rng, (res, res), 1.2 * k)
    # Ambient occlusion where the table meets the wall.
    b = b * (1 - 0.35 * np.exp(-np.clip(back_row - vv, 0, None) / (7 * k)))
    img[:] = wall * b[..., None]

    # Table top: wood texture mapped through the ground-plane homography.
    top = (vv >= back_row) & (vv < front_row)
    z = cam.table_z(vv)
    x = (uu - cam.u0) * z / cam.f
    nz, nx = wood.shape[:2]
    mapx = ((x + nx / 2000.0) * 1000.0).astype(np.float32)
    mapy = ((z - 0.25) * 1000.0).astype(np.float32)
    tex = cv2.remap(wood, mapx, mapy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    lit = 1.02 - 0.2 * (uu / res) - 0.08 * ((vv - back_row) / max(front_row - back_row, 1))
    sheen = 28 * np.exp(-(((uu - 0.28 * res) / (0.22 * res)) ** 2 + ((vv - (back_row + 0.35 * (front_row - back_row))) / (0.05 * res)) ** 2))
    ao = 1 - 0.30 * np.exp(-np.clip(vv - back_row, 0, None) / (5 * k))
    table = tex * (lit * ao)[..., None] + sheen[..., None]
    img[top] = table[top]

    # Front face of the table top: same planks seen end-on, darker, a lit bevel on top.
    apron = (vv >= front_row) & (vv < apron_end)
    ax = ((uu - cam.u0) / cam.f * 0.36 + nx / 2000.0) * 1000.0
    ay = np.full_like(vv, 30.0) + (vv - front_row) / k * 0.8
    atex = cv2.remap(wood, ax.astype(np.float32), ay.astype(np.float32), cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    bevel = 1 + 0.35 * np.exp(-np.clip(vv - front_row, 0, None) / (1.5 * k))
    img[apron] = (atex * (0.55 * (1.02 - 0.2 * uu / res) * bevel)[..., None])[apron]

    # Below the table: the floor in the table's shadow.
    below = vv >= apron_end
    floor = np.array([70, 56, 46], np.float32)
    fb = (0.55 + 0.25 * (vv - apron_end) / max(res - apron_end, 1)) * (1.0 - 0.15 * uu / res)
    fb = fb + 0.03 * _smooth_noise(rng, (res, res), 6 * k)
    img[below] = (floor * fb[..., None])[below]
    return img, back_row, front_row


def _book_geometry():
    """World corners of the book: 23 x 15 x 5 cm, front face at Z_FRONT_ROW."""
    x0 = (70 - BASE_SIZE / 2) * Z_FRONT_ROW / FOCAL
    x1 = x0 + 0.231
    z0, z1, h = Z_FRONT_ROW, Z_FRONT_ROW + 0.15, 0.05
    return x0, x1, z0, z1, h


def _draw_book(img, labels, cam: _Camera, rng, oid: int):
    import cv2

    res = img.shape[0]
    x0, x1, z0, z1, h = _book_geometry()
    P = lambda x, y, z: cam.project([(x, y, z)])[0]  # noqa: E731
    front = [P(x0, 0, z0), P(x1, 0, z0), P(x1, h, z0), P(x0, h, z0)]
    top = [P(x0, h, z0), P(x1, h, z0), P(x1, h, z1), P(x0, h, z1)]
    light = _cam_light()
    navy = np.array([34, 50, 98], np.float32)
    cloth = 1 + 0.04 * _smooth_noise(rng, (res, res), 0.8 * cam.k)

    # Top face (front cover), normal up: lit by the light's vertical component.
    m_top = _poly_mask(labels.shape, top)
    c_top = navy * (0.38 + 0.75 * max(0.0, -light[1])) * 1.05
    img[m_top] = c_top * cloth[m_top][:, None]

    # Front face: the spine, slightly rounded (the normal tilts up at the top edge).
    m_front = _poly_mask(labels.shape, front)
    vv = np.nonzero(m_front)[0].astype(np.float32)
    vt, vb = front[3][1], front[0][1]
    s = np.clip((vv - vt) / max(vb - vt, 1) * 2 - 1, -1, 1)  # -1 top .. 1 bottom
    ny = 0.55 * s
    nz = -np.sqrt(1 - ny**2)
    lam = ny * light[1] + nz * light[2]
    spine = _shade(navy, lam) * cloth[m_front][:, None]
    img[m_front] = spine

    # Gilt bands near both ends and a stamped title in the middle of the spine.
    gold = np.array([196, 160, 82], np.float32)
    overlay = np.zeros(labels.shape, np.uint8)
    for xb in (x0 + 0.012, x0 + 0.016, x1 - 0.016, x1 - 0.012):
        a, b = P(xb, 0.006, z0), P(xb, h - 0.006, z0)
        cv2.line(overlay, tuple(np.round(a * 16).astype(int)), tuple(np.round(b * 16).astype(int)), 1, max(1, int(round(1.4 * cam.k))), cv2.LINE_AA, shift=4)
    org = P(x0 + 0.062, 0.017, z0)
    cv2.putText(overlay, "PHYSICS", (int(org[0]), int(org[1])), cv2.FONT_HERSHEY_DUPLEX, 0.62 * cam.k, 1, max(1, int(round(1.2 * cam.k))), cv2.LINE_AA)
    g = (overlay > 0) & m_front
    img[g] = gold * (0.75 + 0.35 * np.clip(1 - (np.nonzero(g)[0] - vt) / max(vb - vt, 1), 0, 1))[:, None]

    # Right side (page edges) when the camera sees it.
    if x1 < 0:
        side = [P(x1, 0, z0), P(x1, 0, z1), P(x1, h, z1), P(x1, h, z0)]
        m_side = _poly_mask(labels.shape, side) & ~m_front & ~m_top
        img[m_side] = np.array([225, 214, 188], np.float32) * 0.45
        m_top |= m_side
    labels[m_top | m_front] = oid
    return (x0, x1, z0, z1, h)


def _cup_geometry(book):
    bx0, bx1, bz0, bz1, bh = book
    r, height = 0.04, 0.095
    # At the book's left end, near its front edge: the middle of the book stays free for the
    # insert demo's ball, and a push to the left soon takes the cup over the edge.
    cx, cz = bx0 + r + 0.006, bz0 + r + 0.012
    return cx, cz, r, height, bh


def _ellipse_pts(cam, cx, y, cz, r, n=96):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = np.stack([cx + r * np.cos(t), np.full(n, y), cz + r * np.sin(t)], axis=1)
    return pts, cam.project(pts)


def _draw_cup(img, labels, cam: _Camera, rng, oid: int, cup):
    import cv2

    res = img.shape[0]
    cx, cz, r, height, y0 = cup
    light = _cam_light()
    teal = np.array([28, 122, 124], np.float32)
    w_bot, p_bot = _ellipse_pts(cam, cx, y0, cz, r)
    w_top, p_top = _ellipse_pts(cam, cx, y0 + height, cz, r)
    body = _hull(np.concatenate([p_bot, p_top]))
    m_body = _poly_mask(labels.shape, body)

    # Per-pixel cylinder normal from the horizontal position across the silhouette.
    vv, uu = np.nonzero(m_body)
    uu = uu.astype(np.float32)
    left = np.full(res, np.inf, np.float32)
    right = np.full(res, -np.inf, np.float32)
    np.minimum.at(left, vv, uu)
    np.maximum.at(right, vv, uu)
    c = (left[vv] + right[vv]) / 2
    hw = np.maximum((right[vv] - left[vv]) / 2, 1)
    nx = np.clip((uu - c) / hw, -1, 1)
    nz = -np.sqrt(1 - nx**2)
    lam = nx * light[0] + nz * light[2]
    half = light + np.array([0, 0, -1.0])
    half /= np.linalg.norm(half)
    spec = np.clip(nx * half[0] + nz * half[2], 0, 1) ** 60
    vb = p_bot[:, 1].max()
    ao = 1 - 0.25 * np.clip((vv - (vb - 10 * cam.k)) / (10 * cam.k), 0, 1)  # darker near the foot
    glaze = 1 + 0.02 * _smooth_noise(rng, (res, res), 1.0 * cam.k)[vv, np.round(uu).astype(int)]
    col = _shade(teal, lam, ambient=0.34, k=0.85) * (ao * glaze)[:, None] + 235 * spec[:, None]
    img[vv, np.round(uu).astype(int)] = col
    # A lighter rim where the glaze thins.
    rim = np.zeros(labels.shape, np.uint8)
    front_arc = p_top[(w_top[:, 2] <= cz + 1e-9)]
    cv2.polylines(rim, [np.round(front_arc * 16).astype(np.int32)], False, 1, max(1, int(round(1.6 * cam.k))), cv2.LINE_AA, shift=4)
    rim = (rim > 0) & m_body
    img[rim] = img[rim] * 0.55 + np.array([200, 225, 220], np.float32) * 0.45

    # Handle: a thick arc in the plane through the cup's axis, on its left (over the book's edge).
    t = np.linspace(-1.45, 1.45, 40)
    hc_y, hr = y0 + height * 0.55, 0.027
    hp = np.stack([cx - r * 0.92 - hr * np.cos(t) * 0.85, hc_y + hr * np.sin(t), np.full_like(t, cz)], axis=1)
    ph = cam.project(hp)
    m_handle = np.zeros(labels.shape, np.uint8)
    thick = max(2, int(round(0.011 * cam.f / cz)))
    cv2.polylines(m_handle, [np.round(ph * 16).astype(np.int32)], False, 1, thick, cv2.LINE_8, shift=4)
    m_handle = (m_handle > 0) & ~m_body
    hv, hu = np.nonzero(m_handle)
    hs = 0.55 + 0.35 * np.clip((ph[:, 1].max() - hv) / max(float(np.ptp(ph[:, 1])), 1), 0, 1)
    img[hv, hu] = teal * hs[:, None]
    labels[m_body | m_handle] = oid
    pts3d = np.concatenate([w_bot, w_top, hp])
    return pts3d, p_bot


def _draw_ball(img, labels, cam: _Camera, rng, oid: int):
    res = img.shape[0]
    r = 0.04
    cx = (400 - BASE_SIZE / 2) * Z_FRONT_ROW / FOCAL
    cz = Z_FRONT_ROW
    centre = cam.project([(cx, r, cz)])[0]
    rad = cam.f * r / cz
    vv, uu = np.mgrid[0:res, 0:res].astype(np.float32)
    dx, dy = (uu - centre[0]) / rad, (vv - centre[1]) / rad
    d2 = dx**2 + dy**2
    m = d2 <= 1.0
    nz = -np.sqrt(np.clip(1 - d2[m], 0, 1))
    light = _cam_light()
    lam = dx[m] * light[0] + dy[m] * light[1] + nz * light[2]
    half = light + np.array([0, 0, -1.0])
    half /= np.linalg.norm(half)
    spec = np.clip(dx[m] * half[0] + dy[m] * half[1] + nz * half[2], 0, 1) ** 30
    bounce = 0.10 * np.clip(dy[m], 0, 1) ** 2  # warm light from the table below
    yellow = np.array([226, 178, 38], np.float32)
    rubber = 1 + 0.03 * _smooth_noise(rng, (res, res), 0.7 * cam.k)[m]
    col = _shade(yellow, lam, ambient=0.30, k=0.85) * rubber[:, None] + 120 * spec[:, None] + np.array([160, 100, 50], np.float32) * bounce[:, None]
    img[m] = col
    labels[m] = oid
    t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    sph = np.stack([cx + r * np.cos(t), r + r * np.sin(t), np.full_like(t, cz)], axis=1)
    sph = np.concatenate([sph, np.stack([cx + r * np.cos(t), np.full_like(t, r), cz + r * np.sin(t)], axis=1)])
    return sph, (cx, cz, r)


def _cast_shadow(img, cam: _Camera, pts3d, plane_y, region, strength, sigma):
    """Darken ``region`` under the soft shadow of the convex hull of ``pts3d``."""
    shadow = _hull(cam.project(_shadow_points(pts3d, plane_y)))
    s = _soft(_poly_mask(img.shape[:2], shadow), sigma) * region
    img *= (1 - strength * s)[..., None]


def _contact(img, cam: _Camera, cx, y, cz, rx, rz, region, strength, sigma):
    """Soft dark ellipse where an object touches its support (ambient occlusion)."""
    t = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    pts = cam.project(np.stack([cx + rx * np.cos(t), np.full_like(t, y), cz + rz * np.sin(t)], axis=1))
    s = _soft(_poly_mask(img.shape[:2], pts), sigma) * region
    img *= (1 - strength * s)[..., None]


def render_demo_scene(size: int = BASE_SIZE) -> DemoScene:
    """Render the demo table top at ``size`` x ``size`` px (64 to 4096) with its ground truth.

    Deterministic: the same size gives the same bytes. The first call per size takes about
    a second on 2 cores at 512 px; later ones copy a cached render.
    """
    from ..errors import UserError

    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or not 64 <= int(size) <= 4096:
        raise UserError(f"demo scene size must be an integer from 64 to 4096, got {size!r}")
    cached = _render(int(size))
    return replace(
        cached,
        image=cached.image.copy(),
        objects=[replace(o, mask=o.mask.copy()) for o in cached.objects],
    )


@lru_cache(maxsize=4)
def _render(size: int) -> DemoScene:
    import cv2

    ss = 2  # supersampling: masks and edges are anti-aliased by area averaging
    res = size * ss
    rng = np.random.default_rng(SEED)
    cam = _Camera(res)
    wood = _wood_texture(rng, 2600, 900)
    img, back_row, front_row = _background(rng, cam, res, wood)
    labels = np.zeros((res, res), np.uint8)
    vv = np.arange(res, dtype=np.float32)[:, None]
    table_region = ((vv >= back_row) & (vv < front_row)).astype(np.float32) * np.ones((1, res), np.float32)

    # Shadows on the table first (the objects are drawn over them).
    bx0, bx1, bz0, bz1, bh = _book_geometry()
    book_corners = np.array([(x, y, z) for x in (bx0, bx1) for y in (0, bh) for z in (bz0, bz1)])
    cup = _cup_geometry((bx0, bx1, bz0, bz1, bh))
    cx, cz, cr, ch, cy0 = cup
    _, cup_ring_bot = _ellipse_pts(cam, cx, cy0, cz, cr)
    cup_pts = np.concatenate([_ellipse_pts(cam, cx, y, cz, cr)[0] for y in (cy0, cy0 + ch)])
    ball_r = 0.04
    ball_cx = (400 - BASE_SIZE / 2) * Z_FRONT_ROW / FOCAL
    t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    ball_pts = np.concatenate([
        np.stack([ball_cx + ball_r * np.cos(t), ball_r + ball_r * np.sin(t), np.full_like(t, Z_FRONT_ROW)], axis=1),
        np.stack([ball_cx + ball_r * np.cos(t), np.full_like(t, ball_r), Z_FRONT_ROW + ball_r * np.sin(t)], axis=1),
    ])
    k = cam.k
    _cast_shadow(img, cam, book_corners, 0.0, table_region, 0.45, 5 * k)
    _cast_shadow(img, cam, cup_pts, 0.0, table_region, 0.35, 8 * k)  # the part that clears the book
    _cast_shadow(img, cam, ball_pts, 0.0, table_region, 0.45, 6 * k)
    _contact(img, cam, (bx0 + bx1) / 2, 0.0, (bz0 + bz1) / 2, (bx1 - bx0) / 2 + 0.004, (bz1 - bz0) / 2 + 0.004, table_region, 0.5, 2.5 * k)
    _contact(img, cam, ball_cx, 0.0, Z_FRONT_ROW, 0.022, 0.012, table_region, 0.6, 2.5 * k)

    _draw_book(img, labels, cam, rng, 1)
    book_top = _poly_mask(labels.shape, cam.project([(bx0, bh, bz0), (bx1, bh, bz0), (bx1, bh, bz1), (bx0, bh, bz1)]))
    book_top = book_top.astype(np.float32) * (labels == 1)
    _cast_shadow(img, cam, cup_pts, bh, book_top, 0.5, 4 * k)
    _contact(img, cam, cx, bh, cz, cr + 0.002, cr + 0.002, book_top, 0.5, 1.5 * k)
    _draw_cup(img, labels, cam, rng, 2, cup)
    _draw_ball(img, labels, cam, rng, 3)

    # Camera: vignette, a touch of lens blur, sensor noise; then area-downsample.
    yy, xx = np.mgrid[0:res, 0:res].astype(np.float32) / res - 0.5
    img *= (1 - 0.22 * (xx**2 + yy**2) * 2)[..., None]
    img = cv2.resize(img, (size, size), interpolation=cv2.INTER_AREA)
    img = cv2.GaussianBlur(img, (0, 0), 0.45)
    img += rng.normal(0, 1.6, img.shape).astype(np.float32)
    image = np.clip(np.round(img), 0, 255).astype(np.uint8)

    s = size / BASE_SIZE
    specs = [
        (1, "book", None, Z_FRONT_ROW, "navy", "paper", "flat",
         cam.project([(bx0, 0.0, bz0)])[0][1] / ss),
        (2, "cup", "book", cz, "teal", "ceramic", "tall",
         float(cup_ring_bot[:, 1].max()) / ss),
        (3, "ball", None, Z_FRONT_ROW, "yellow", "rubber", "round",
         cam.project([(ball_cx, 0.0, Z_FRONT_ROW)])[0][1] / ss),
    ]
    objects = []
    taken = np.zeros((size, size), bool)
    # Later objects are in front: walk front to back so a half-covered edge pixel goes to one.
    masks = {}
    for oid, *_ in reversed(specs):
        cover = cv2.resize((labels == oid).astype(np.float32), (size, size), interpolation=cv2.INTER_AREA)
        masks[oid] = (cover >= 0.5) & ~taken
        taken |= masks[oid]
    for oid, label, on, depth, colour, material, shape, contact in specs:
        mask = masks[oid]
        ys, xs = np.nonzero(mask)
        box = (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1)
        objects.append(DemoObject(label, box, mask, float(contact), on, float(depth), colour, material, shape))
    return DemoScene(
        image=image,
        objects=objects,
        table_row=float(cam.project([(0.0, 0.0, Z_FRONT_ROW)])[0][1] / ss),
        horizon_row=HORIZON * s,
        focal_px=FOCAL * s,
        px_per_m=FOCAL * s / Z_FRONT_ROW,
        table_front_row=TABLE_FRONT_ROW * s,
        table_back_row=float(back_row / ss),
    )
