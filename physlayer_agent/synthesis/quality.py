"""Quality figures for every render, without model weights (see schema.render for meanings).

Motion fidelity is gathered while composing (the centroid of each warped alpha, in photo px,
against the trajectory's x, y). The rest is measured on the decoded mp4, so the codec's
loss counts: background PSNR and temporal flicker (VBench ``temporal_flickering``:
``(255 - mean |f_t - f_t+1|) / 255``) on the pixels that no moving object, hole or shadow ever
touched, and the flow warping error over the whole frame: frame t+1 warped onto frame t with
OpenCV DIS optical flow, squared colour error (0..1) over pixels passing a forward-backward
consistency check (Lai et al. 2018), on at most ``max_pairs`` evenly spread pairs at <= 256 px (DIS ultrafast preset).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..schema.render import ObjectFidelity, QualityFigures
from .compose import Composed
from .cutout import Canvas, Layer
from .placement import FrameOps, Placement

__all__ = ["QualityMeter", "flow_warping_error", "vbench_flicker", "ghost_fraction", "smear_ratio"]

GHOST_TOL = 8  # max channel difference that still counts as "the photo, unchanged"
RING_PX = 8

PSNR_CAP = 100.0  # identical pixels: report a finite, clearly-perfect figure
FLOW_SIZE = 256


def vbench_flicker(mean_abs_diffs: list[float]) -> float | None:
    if not mean_abs_diffs:
        return None
    return (255.0 - float(np.mean(mean_abs_diffs))) / 255.0


def flow_warping_error(a: np.ndarray, b: np.ndarray, dis=None) -> float | None:
    """Squared colour error (0..1) of ``b`` warped onto ``a`` by DIS flow a -> b."""
    import cv2

    dis = dis or cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_ULTRAFAST)
    ga, gb = cv2.cvtColor(a, cv2.COLOR_RGB2GRAY), cv2.cvtColor(b, cv2.COLOR_RGB2GRAY)
    fw = dis.calc(ga, gb, None)
    bw = dis.calc(gb, ga, None)
    h, w = ga.shape
    gx, gy = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    mx, my = gx + fw[..., 0], gy + fw[..., 1]
    warped = cv2.remap(b, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    bw_at = cv2.remap(bw, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    s = fw + bw_at
    mag = cv2.magnitude(fw[..., 0], fw[..., 1]) ** 2 + cv2.magnitude(bw_at[..., 0], bw_at[..., 1]) ** 2
    valid = cv2.magnitude(s[..., 0], s[..., 1]) ** 2 < 0.01 * mag + 0.5
    valid &= (mx >= 0) & (mx <= w - 1) & (my >= 0) & (my <= h - 1)
    if not valid.any():
        return None
    d = cv2.absdiff(warped, a).astype(np.float32)
    return float(np.mean(cv2.mean(d * d, valid.astype(np.uint8))[:3])) / 255.0 ** 2


def ghost_fraction(photo: np.ndarray, last: np.ndarray, extent: np.ndarray, final: np.ndarray) -> float | None:
    """Share of the place an object left (``extent`` at t=0 minus ``final``, where it is in the
    last frame; HxW bool) whose pixels in ``last`` still equal the photo: the object's ghost.
    None when it did not leave any place."""
    left = extent & ~final
    n = int(left.sum())
    if n == 0:
        return None
    same = np.abs(last.astype(np.int16) - photo.astype(np.int16)).max(axis=2) <= GHOST_TOL
    return float((same & left).sum() / n)


def smear_ratio(image: np.ndarray, hole: np.ndarray, ring_px: int = RING_PX) -> float | None:
    """Mean |Laplacian| inside ``hole`` over the ring of ``ring_px`` around it (1 = as textured
    as its surroundings, near 0 = a blur). None when there is no hole or no texture around."""
    import cv2

    if not hole.any():
        return None
    g = cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2GRAY)
    lap = np.abs(cv2.Laplacian(g, cv2.CV_32F))
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * ring_px + 1, 2 * ring_px + 1))
    ring = cv2.dilate(hole.astype(np.uint8), k).astype(bool) & ~hole
    outside = float(lap[ring].mean()) if ring.any() else 0.0
    if outside <= 1e-6:
        return None
    return float(lap[hole].mean() / outside)


def _frame_mask(shape: tuple[int, int], rect: tuple[int, int, int, int], crop: np.ndarray) -> np.ndarray:
    m = np.zeros(shape, bool)
    x0, y0, x1, y1 = rect
    m[y0:y1, x0:x1] = crop[: y1 - y0, : x1 - x0]
    return m


class QualityMeter:
    def __init__(self, inputs, canvas: Canvas, layers: list[Layer], placement: Placement, max_pairs: int = 24):
        self.canvas, self.layers, self.placement = canvas, layers, placement
        self.max_pairs = max_pairs
        self.swept = np.zeros((canvas.height, canvas.width), np.uint8)
        self.errors: dict[int, list[float]] = {i: [] for i in placement.moving}
        self.last: tuple[np.ndarray, FrameOps] | None = None
        self.states = []
        for f in inputs.trajectory.frames:
            self.states.append({s.id: s for s in f.objects})

    def add(self, c: Composed, k: int) -> None:
        """Record frame number ``k`` (its ops are placement.frames[k])."""
        ops = self.placement.frames[k]
        for li in ops.holes:
            lay = self.layers[li]
            x0, y0, x1, y1 = lay.hole_rect
            self.swept[y0:y1, x0:x1] |= lay.hole > 0
        for sh in ops.shadows:
            x0, y0, x1, y1 = sh.rect
            self.swept[y0:y1, x0:x1] |= sh.alpha > 0.002
        for d in ops.draws:
            if not d.identity:
                x0, y0, x1, y1 = d.rect
                self.swept[y0:y1, x0:x1] = 1
        if k == len(self.placement.frames) - 1:
            self.last = (c.image.copy(), ops)
        unmoved = set(ops.unmoved)
        states = self.states[k]
        for li, errs in self.errors.items():
            lay = self.layers[li]
            st = states.get(lay.id)
            if st is None or not st.visible:
                continue
            if li in c.centroids:
                q = c.centroids[li]
            elif li in unmoved:
                q = lay.alpha_centroid
            else:
                continue  # partly outside the picture: its centroid is not comparable
            p = self.canvas.to_photo(*q)
            errs.append(float(math.hypot(p[0] - st.x, p[1] - st.y)))

    def finish(self, video: Path | None, frames: list[np.ndarray] | None = None) -> QualityFigures:
        import cv2

        per = []
        all_errs: list[float] = []
        for li, errs in self.errors.items():
            lay = self.layers[li]
            off = self.canvas.to_photo(*lay.alpha_centroid) - self.canvas.to_photo(*lay.origin)
            per.append(ObjectFidelity(id=lay.id, frames=len(errs),
                                      mean_px=float(np.mean(errs)) if errs else None,
                                      max_px=float(np.max(errs)) if errs else None,
                                      origin_offset_px=float(np.hypot(*off))))
            all_errs += errs
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (7, 7))
        static = (cv2.dilate(self.swept, k) == 0).astype(np.uint8)
        n_static = int(static.sum())
        W, H = self.canvas.width, self.canvas.height
        photo = self.canvas.photo
        sse, nf, diffs, warp_errs = 0.0, 0, [], []
        prev = None
        source = self._frames(video, W, H) if video is not None else iter(frames or [])
        sw = min(1.0, FLOW_SIZE / max(W, H))
        fsize = (max(8, round(W * sw)), max(8, round(H * sw)))
        total = len(self.placement.frames)
        pairs = set(np.linspace(0, total - 2, min(self.max_pairs, max(total - 1, 0))).round().astype(int).tolist()) \
            if total > 1 else set()
        dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_ULTRAFAST)
        prev_small = None
        for i, f in enumerate(source):
            if n_static:  # one C pass each: sums over the static pixels, all channels
                f = np.ascontiguousarray(f)
                sse += cv2.norm(f, photo, cv2.NORM_L2SQR, static) / (3 * n_static)
                if prev is not None:
                    diffs.append(cv2.norm(f, prev, cv2.NORM_L1, static) / (3 * n_static))
            small = cv2.resize(f, fsize, interpolation=cv2.INTER_AREA) if sw < 1 else f
            if prev_small is not None and (i - 1) in pairs:
                e = flow_warping_error(prev_small, small, dis)
                if e is not None:
                    warp_errs.append(e)
            prev, prev_small = f, small
            nf += 1
        psnr = None
        if n_static and nf:
            mse = sse / nf
            psnr = PSNR_CAP if mse <= 0 else min(PSNR_CAP, 10 * math.log10(255.0 ** 2 / mse))
        return QualityFigures(
            measured_on="video" if video is not None else "frames",
            motion_mean_px=float(np.mean(all_errs)) if all_errs else None,
            motion_max_px=float(np.max(all_errs)) if all_errs else None,
            motion=per, background_psnr_db=psnr, static_fraction=n_static / (W * H),
            temporal_flicker=vbench_flicker(diffs),
            flow_warping_error=float(np.mean(warp_errs)) if warp_errs else None, flow_pairs=len(warp_errs),
            **self._ghosts_and_smears())

    def _ghosts_and_smears(self) -> dict:
        """GHOST per moved/removed photo object (its own mask as its extent), SMEAR per hole."""
        import cv2

        H, W = self.canvas.height, self.canvas.width
        ghosts: dict[str, float] = {}
        smears: dict[str, float] = {}
        for lay in self.layers:
            if lay.hole is None or lay.hole_rect is None or lay.kind == "static":
                continue
            sm = smear_ratio(self.canvas.background, _frame_mask((H, W), lay.hole_rect, lay.hole > 0.5))
            if sm is not None:
                smears[lay.id] = round(sm, 4)
            if self.last is None:
                continue
            last, ops = self.last
            final = np.zeros((H, W), bool)
            draws = [d for d in ops.draws if d.layer == lay.index]
            if any(d.identity for d in draws):
                continue  # it did not move
            for d in draws:
                x0, y0, x1, y1 = d.rect
                if d.M is not None and x1 > x0 and y1 > y0:
                    a = cv2.warpAffine(lay.premul[..., 3], d.M, (x1 - x0, y1 - y0),
                                       flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP)
                    final[y0:y1, x0:x1] |= a > 0.1
            g = ghost_fraction(self.canvas.photo, last, _frame_mask((H, W), lay.rect, lay.premul[..., 3] > 0.5), final)
            if g is not None:
                ghosts[lay.id] = round(g, 4)
        return dict(ghosts=ghosts, ghost_max=max(ghosts.values()) if ghosts else None,
                    smears=smears, smear_min=min(smears.values()) if smears else None)

    @staticmethod
    def _frames(video: Path, W: int, H: int):
        import imageio_ffmpeg

        gen = imageio_ffmpeg.read_frames(str(video))
        meta = next(gen)
        vw, vh = meta["size"]
        try:
            for buf in gen:
                yield np.frombuffer(buf, np.uint8).reshape(vh, vw, 3)[:H, :W]
        finally:
            gen.close()
