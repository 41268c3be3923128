"""Where every layer goes in every frame: warps, draw order, holes and shadows.

Pure geometry, computed before any pixel is touched and shared by both compositing
backends (OpenCV and torch), so they differ only in how they resample.

Per frame and object the trajectory gives ``p -> (x, y) + S R(angle) (p - origin)`` in photo
px; in output px (scale ``D = diag(sx, sy)``) the linear part is ``A = D S R D^-1``. An
object whose crop corners all move less than ``STILL_PX`` is *unmoved*: it is not warped
and its photo pixels stay as they are, so frame 0 (and any frame where nothing moved) is the
photo itself. Moved objects leave a hole (the inpainted background shows through), get a
shadow, and are drawn far-to-near by their current depth; unmoved objects that overlap
anything that changed are re-drawn from the photo in their depth order, so a near object
that stays put still hides a far one that passes behind it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .cutout import Canvas, Layer
from .order import draw_key, stack_rank
from .relight import depth_gain, light_in_object, light_vector
from .shadows import Shadow, contact_shadow, silhouette_shadow, strength_for, support_lines

__all__ = ["Draw", "FrameOps", "Placement", "place", "STILL_PX"]

STILL_PX = 0.02  # below this the warp would only blur the photo
FADE_PX = 4.0  # a scene object's new shadow fades in over this much motion (no pop at frame 1)
MIN_TURN = 1e-4  # rad: below this the shading does not change


@dataclass
class Draw:
    layer: int
    identity: bool
    rect: tuple[int, int, int, int]  # destination x0, y0, x1, y1 (clipped to the frame)
    z: float
    M: np.ndarray | None = None  # 2x3 inverse map: destination rect pixel -> crop pixel
    inside: bool = True  # the whole warped crop lies inside the frame
    l_obj: np.ndarray | None = None  # light in the object's frame; None: shading unchanged
    gain: float = 1.0  # depth term of the relighting


@dataclass
class FrameOps:
    index: int
    holes: list[int] = field(default_factory=list)
    shadows: list[Shadow] = field(default_factory=list)
    draws: list[Draw] = field(default_factory=list)
    unmoved: list[int] = field(default_factory=list)  # tracked layers shown as in the photo


@dataclass
class Placement:
    frames: list[FrameOps]
    moving: list[int]  # layer indices that moved in some frame
    light: np.ndarray  # unit vector towards the light
    k: float
    ambient: float


def linear_part(scale: float, angle: float, sx: float, sy: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return scale * np.array([[c, -s * sx / sy], [s * sy / sx, c]])


def _corners(lay: Layer) -> np.ndarray:
    w, h = lay.w, lay.h
    return lay.offset + np.array([[-0.5, -0.5], [w - 0.5, -0.5], [-0.5, h - 0.5], [w - 0.5, h - 0.5]])


def _overlaps(a: tuple[int, int, int, int], rects: list[tuple[int, int, int, int]]) -> bool:
    ax0, ay0, ax1, ay1 = a
    return any(ax0 < bx1 and bx0 < ax1 and ay0 < by1 and by0 < ay1 for bx0, by0, bx1, by1 in rects)


def place(inputs, canvas: Canvas, layers: list[Layer], relight: bool = True, shadows: bool = True) -> Placement:
    placer = _Placer(inputs.scene, canvas, layers, relight, shadows)
    traj = inputs.trajectory
    geo = [placer.geometry(frame) for frame in traj.frames]
    frames: list[FrameOps] = []
    moving: set[int] = set()
    for frame, g in zip(traj.frames, geo, strict=True):
        frames.append(placer.frame_ops(frame.index, g, moving))
    light = inputs.scene.light
    return Placement(frames, sorted(moving), placer.l, light.intensity, light.ambient)


class _Placer:
    """What every frame's placement shares: the canvas, the layers, the light and the supports."""

    def __init__(self, scene, canvas: Canvas, layers: list[Layer], relight: bool, shadows: bool) -> None:
        self.canvas, self.layers, self.relight, self.shadows = canvas, layers, relight, shadows
        self.l = light_vector(scene.light)
        self.W, self.H = canvas.width, canvas.height
        self.lines = support_lines(scene, canvas.sx, canvas.sy)
        self.strength = strength_for(scene.light.ambient)
        self.side = scene.view != "top"
        self.corners = {lay.index: _corners(lay) for lay in layers}
        self.by_id = {lay.id: lay for lay in layers}
        ranks = stack_rank(scene)
        self.rank = {lay.index: ranks.get(lay.id, 0) for lay in layers}
        self.lowest: dict[int, float] = {}  # the lowest row each object reaches (the fallback support)

    def geometry(self, frame) -> dict[int, tuple]:
        """First pass, one frame: each drawn object's transform, how far it moved, its hull."""
        canvas = self.canvas
        g: dict[int, tuple] = {}
        for st in frame.objects:
            lay = self.by_id.get(st.id)
            if lay is None or lay.kind == "static" or lay.removed or not st.visible:
                continue
            A = linear_part(st.scale, st.angle, canvas.sx, canvas.sy)
            t = canvas.to_out(st.x, st.y)
            c = self.corners[lay.index]
            disp = float(np.abs((c - lay.origin) @ A.T + t - c).max())
            pts = lay.hull @ A.T + t
            g[lay.index] = (st, A, t, disp, pts)
            bottom = float(pts[:, 1].max())
            self.lowest[lay.index] = max(self.lowest.get(lay.index, -1e9), bottom)
        return g

    def frame_ops(self, index: int, g: dict[int, tuple], moving: set[int]) -> FrameOps:
        """Second pass, one frame: holes, warped draws, shadows, redraws of what they cover."""
        ops = FrameOps(index)
        unmoved: list[tuple[Layer, float]] = []
        for lay in self.layers:
            if lay.kind == "static":
                unmoved.append((lay, lay.z0))
                continue
            if lay.index not in g:  # removed, hidden or absent: only its hole shows
                if lay.kind == "scene":
                    ops.holes.append(lay.index)
                continue
            st, A, t, disp, pts = g[lay.index]
            if lay.kind != "inserted" and disp < STILL_PX:
                unmoved.append((lay, st.z))
                ops.unmoved.append(lay.index)
                continue
            moving.add(lay.index)
            if lay.kind == "scene":
                ops.holes.append(lay.index)
            draw = self.draw(lay, st, A, t)
            if draw is not None:
                ops.draws.append(draw)
            sh = self.shadow(lay, t, disp, pts) if self.shadows else None
            if sh is not None:
                ops.shadows.append(sh)
        dirty = ([self.layers[i].hole_rect for i in ops.holes] + [s.rect for s in ops.shadows]
                 + [d.rect for d in ops.draws])
        if dirty:
            for lay, z in unmoved:
                if _overlaps(lay.rect, dirty):
                    ops.draws.append(Draw(lay.index, True, lay.rect, z))
        # painter's order from the support graph: far first; what rests on another after it
        ops.draws.sort(key=lambda d: draw_key(not self.side, d.z, self.rank.get(d.layer, 0), d.layer))
        return ops

    def draw(self, lay: Layer, st, A: np.ndarray, t: np.ndarray) -> Draw | None:
        """The warp of a moving layer into its output rectangle (None when it is off the picture)."""
        W, H = self.W, self.H
        fwd = (self.corners[lay.index] - lay.origin) @ A.T + t
        ux0, uy0 = int(math.floor(fwd[:, 0].min())) - 1, int(math.floor(fwd[:, 1].min())) - 1
        ux1, uy1 = int(math.ceil(fwd[:, 0].max())) + 2, int(math.ceil(fwd[:, 1].max())) + 2
        rect = (max(0, ux0), max(0, uy0), min(W, ux1), min(H, uy1))
        if not (rect[2] > rect[0] and rect[3] > rect[1]):
            return None
        Ai = np.linalg.inv(A)
        b = Ai @ (np.array(rect[:2], np.float64) - t) + lay.origin - lay.offset
        M = np.hstack([Ai, b[:, None]])
        l_obj = None
        gain = 1.0
        if self.relight:
            gain = depth_gain(lay.z0, st.z)
            if lay.normals is not None and abs(st.angle) > MIN_TURN:
                l_obj = light_in_object(self.l, st.angle)
        inside = ux0 >= 0 and uy0 >= 0 and ux1 <= W and uy1 <= H
        return Draw(lay.index, False, rect, st.z, M, inside, l_obj, gain)

    def shadow(self, lay: Layer, t: np.ndarray, disp: float, pts: np.ndarray) -> Shadow | None:
        """A contact shadow on the support below (side views) or the silhouette's (top views)."""
        W, H = self.W, self.H
        fade = 1.0 if lay.kind == "inserted" else min(1.0, disp / FADE_PX)
        left, right = float(pts[:, 0].min()), float(pts[:, 0].max())
        bottom = float(pts[:, 1].max())
        if not self.side:
            return silhouette_shadow(pts, self.l, max(right - left, bottom - float(pts[:, 1].min())),
                                     self.strength * fade, W, H)
        tol = 2.0 + 0.05 * (bottom - float(pts[:, 1].min()))
        sup = self.lines.below(float(t[0]), bottom, tol)
        if sup is None:
            sup = max(self.lowest[lay.index], bottom)
        return contact_shadow(float(t[0]), left, right, bottom, sup, self.l, self.strength * fade, W, H)
