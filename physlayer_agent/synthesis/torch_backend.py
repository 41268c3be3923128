"""Composition with torch: every object's warps for a chunk of frames in one ``grid_sample``.

Same placement, same premultiplied crops, same relighting formula as the OpenCV path; only
the resampling differs (``grid_sample`` bilinear with ``align_corners=True`` puts pixel
centres where ``cv2.warpAffine`` does), so frames agree within 1/255 mean absolute difference.
On CUDA (``device="cuda"``) large and long videos compose on the GPU; torch is imported only
here, only when asked for.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from ..errors import UserError
from .compose import Composed
from .cutout import Canvas, Layer, on_still_supports
from .placement import Placement
from .relight import MIN_SHADING, RATIO_RANGE

__all__ = ["compose_torch", "torch_device"]


def torch_device(device: str):
    try:
        import torch
    except ImportError:
        raise UserError("render backend='torch' needs PyTorch (pip install torch); or use --backend opencv") from None

    if device == "cuda" and not torch.cuda.is_available():
        raise UserError("render device='cuda': torch sees no CUDA device here; use --device cpu")
    return torch.device(device)


def compose_torch(canvas: Canvas, layers: list[Layer], placement: Placement, device: str = "cpu",
                  chunk: int = 32) -> Iterator[Composed]:
    import torch
    import torch.nn.functional as F

    dev = torch_device(device)
    tt = lambda a: torch.from_numpy(np.ascontiguousarray(a)).to(dev)  # noqa: E731
    with torch.inference_mode():
        photo = tt(canvas.photo).permute(2, 0, 1).float()
        stage = photo if canvas.stage is None else tt(canvas.stage).permute(2, 0, 1).float()
        bg = tt(canvas.background).permute(2, 0, 1).float()
        bg_sup = bg if canvas.on_supports is None else tt(canvas.on_supports).permute(2, 0, 1).float()
        premul = {l.index: tt(l.premul).permute(2, 0, 1).contiguous() for l in layers}  # 4,h,w
        holes = {l.index: tt(l.hole) for l in layers if l.hole is not None}
        normals = {l.index: tt(l.normals) for l in layers if l.normals is not None}
        l = torch.tensor(placement.light, dtype=torch.float32, device=dev)
        s_old = {i: placement.k * torch.clamp(n @ l, min=0) + placement.ambient for i, n in normals.items()}

        frames = placement.frames
        for c0 in range(0, len(frames), chunk):
            part = frames[c0:c0 + chunk]
            warped: dict[tuple[int, int], torch.Tensor] = {}
            cents: dict[tuple[int, int], np.ndarray] = {}
            for lay in layers:
                jobs = [(k, j, d) for k, ops in enumerate(part) for j, d in enumerate(ops.draws)
                        if d.layer == lay.index and not d.identity]
                if not jobs:
                    continue
                B = len(jobs)
                hm = max(d.rect[3] - d.rect[1] for _, _, d in jobs)
                wm = max(d.rect[2] - d.rect[0] for _, _, d in jobs)
                src = premul[lay.index].unsqueeze(0).expand(B, -1, -1, -1)
                gain = torch.tensor([d.gain for _, _, d in jobs], dtype=torch.float32, device=dev)
                if lay.index in normals:
                    lo = torch.tensor(np.stack([d.l_obj if d.l_obj is not None else placement.light
                                                for _, _, d in jobs]), dtype=torch.float32, device=dev)
                    turned = torch.tensor([d.l_obj is not None for _, _, d in jobs], device=dev)
                    s_new = placement.k * torch.clamp(torch.einsum("hwc,bc->bhw", normals[lay.index], lo), min=0) \
                        + placement.ambient
                    r = torch.clamp(s_new / torch.clamp(s_old[lay.index], min=MIN_SHADING), *RATIO_RANGE)
                    r = torch.where(turned[:, None, None], r, torch.ones_like(r)) * gain[:, None, None]
                else:
                    r = gain[:, None, None].expand(B, lay.h, lay.w)
                src = torch.cat([src[:, :3] * r[:, None], src[:, 3:]], 1)
                M = torch.tensor(np.stack([d.M for _, _, d in jobs]), dtype=torch.float64, device=dev)
                v, u = torch.meshgrid(torch.arange(hm, dtype=torch.float64, device=dev),
                                      torch.arange(wm, dtype=torch.float64, device=dev), indexing="ij")
                sx = M[:, 0, 0, None, None] * u + M[:, 0, 1, None, None] * v + M[:, 0, 2, None, None]
                sy = M[:, 1, 0, None, None] * u + M[:, 1, 1, None, None] * v + M[:, 1, 2, None, None]
                grid = torch.stack([2 * sx / max(lay.w - 1, 1) - 1, 2 * sy / max(lay.h - 1, 1) - 1], -1).float()
                out = F.grid_sample(src, grid, mode="bilinear", padding_mode="zeros", align_corners=True)
                a = out[:, 3]
                mass = a.sum((1, 2))
                mx = (a * u.float()).sum((1, 2)) / torch.clamp(mass, min=1e-9)
                my = (a * v.float()).sum((1, 2)) / torch.clamp(mass, min=1e-9)
                mass, mx, my = mass.cpu().numpy(), mx.cpu().numpy(), my.cpu().numpy()
                for b, (k, j, d) in enumerate(jobs):
                    rh, rw = d.rect[3] - d.rect[1], d.rect[2] - d.rect[0]
                    warped[(k, j)] = out[b, :, :rh, :rw]
                    if d.inside and mass[b] > 1e-6:
                        cents[(k, j)] = np.array([d.rect[0] + mx[b], d.rect[1] + my[b]])
            for k, ops in enumerate(part):
                img = (stage if ops.holes else photo).clone()
                for li in ops.holes:
                    x0, y0, x1, y1 = layers[li].hole_rect
                    a = holes[li]
                    under = bg_sup if on_still_supports(canvas, layers[li], ops.holes) else bg
                    img[:, y0:y1, x0:x1] += a * (under[:, y0:y1, x0:x1] - img[:, y0:y1, x0:x1])
                for sh in ops.shadows:
                    x0, y0, x1, y1 = sh.rect
                    img[:, y0:y1, x0:x1] *= 1.0 - tt(sh.alpha)
                centroids: dict[int, np.ndarray] = {}
                for j, d in enumerate(ops.draws):
                    x0, y0, x1, y1 = d.rect
                    src = premul[d.layer] if d.identity else warped[(k, j)]
                    roi = img[:, y0:y1, x0:x1]
                    img[:, y0:y1, x0:x1] = roi * (1.0 - src[3:4]) + src[:3]
                    if (k, j) in cents:
                        centroids[d.layer] = cents[(k, j)]
                frame = torch.round(torch.clamp(img, 0, 255)).to(torch.uint8).permute(1, 2, 0).contiguous()
                yield Composed(ops.index, frame.cpu().numpy(), centroids)
