"""Depth maps: the ground-plane default, a user file, or a Depth Anything V2 / MiDaS ONNX.

Ground plane (Hoiem et al., "Putting Objects in Perspective"): a camera at height ``h``
looking level sees the floor at row ``v`` (below the horizon ``v0``) at distance
``Z = f*h/(v - v0)`` metres. Objects standing on the floor are taken fronto-parallel at
the depth of their contact row. Rows at or above the horizon get ``z_max``.

ONNX models give *relative inverse* depth (larger = nearer, unknown scale and shift); it is
normalised to [0, 1] by robust percentiles and mapped to ``1 / (inv + 0.1)`` -- relative
depth from about 0.9 to 10 that keeps the order and the ratios physics needs for scaling.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .onnx_models import input_names, load_session, static_hw

__all__ = ["ground_plane_depth", "ground_depth_at", "paint_objects", "DepthModel", "inverse_to_depth"]

IMAGENET_MEAN = np.array([0.485, 0.456, 0.406], np.float32)
IMAGENET_STD = np.array([0.229, 0.224, 0.225], np.float32)


def ground_depth_at(row: float, focal_px: float, horizon_row: float, camera_height: float, z_max: float = 100.0) -> float:
    """``f*h/(v - v0)`` for one row, capped at ``z_max`` at/above the horizon."""
    dv = row - horizon_row
    if dv <= focal_px * camera_height / z_max:
        return float(z_max)
    return float(focal_px * camera_height / dv)


def ground_plane_depth(height: int, width: int, focal_px: float, horizon_row: float, camera_height: float = 1.0,
                       z_max: float = 100.0) -> np.ndarray:
    """HxW float32 metres: every pixel on the floor plane (rows above the horizon: z_max)."""
    v = np.arange(height, dtype=np.float64)
    dv = v - horizon_row
    z = np.full(height, z_max, np.float64)
    ok = dv > focal_px * camera_height / z_max
    z[ok] = focal_px * camera_height / dv[ok]
    return np.repeat(z.astype(np.float32)[:, None], width, axis=1)


def paint_objects(depth: np.ndarray, masks: list[np.ndarray], depths: list[float]) -> np.ndarray:
    """Objects as fronto-parallel cut-outs at their depth, far ones painted first."""
    out = depth.copy()
    for i in sorted(range(len(masks)), key=lambda i: -depths[i]):
        out[masks[i]] = depths[i]
    return out


def inverse_to_depth(inv: np.ndarray) -> np.ndarray:
    """Relative inverse depth -> relative depth (robustly normalised, order preserved)."""
    lo, hi = np.percentile(inv, [2, 98])
    n = np.clip((inv - lo) / max(hi - lo, 1e-6), 0.0, 1.0)
    return (1.0 / (n + 0.1)).astype(np.float32)


@dataclass
class DepthModel:
    """A Depth Anything V2 / MiDaS ONNX model.

    ``normalize``: ``imagenet`` (Depth Anything: RGB/255 then ImageNet mean/std), ``unit``
    (MiDaS official exports: RGB/255, normalisation inside the graph) or ``auto`` (``unit``
    when the file name says midas). ``output``: ``inverse`` (relative inverse depth, the
    usual) or ``depth``. ``input_size``: the long side for dynamic exports (rounded to a
    multiple of 14, as ViT patches need); fixed exports use their own size.
    """

    path: str | Path
    normalize: str = "auto"
    output: str = "inverse"
    input_size: int = 518

    def __post_init__(self) -> None:
        self.session = load_session(self.path, "depth")
        names = input_names(self.session)
        if len(names) != 1:
            from ..errors import InputFileError

            raise InputFileError(self.path, f"depth model must have one image input, has {names}")
        self.input_name = names[0]
        if self.normalize == "auto":
            self.normalize = "unit" if "midas" in Path(self.path).name.lower() else "imagenet"
        if self.normalize not in ("imagenet", "unit"):
            from ..errors import UserError

            raise UserError(f"depth model normalize={self.normalize!r}; allowed: imagenet, unit, auto")
        if self.output not in ("inverse", "depth"):
            from ..errors import UserError

            raise UserError(f"depth model output={self.output!r}; allowed: inverse, depth")
        self.name = Path(self.path).name

    def _size(self, h: int, w: int) -> tuple[int, int]:
        fixed = static_hw(self.session, self.input_name)
        if fixed:
            return fixed
        s = self.input_size / max(h, w)
        return max(14, int(round(h * s / 14)) * 14), max(14, int(round(w * s / 14)) * 14)

    def predict(self, rgb: np.ndarray) -> np.ndarray:
        """HxW float32 relative depth (larger = farther) at the photo's size."""
        import cv2

        from ..errors import InputFileError

        h, w = rgb.shape[:2]
        ih, iw = self._size(h, w)
        x = cv2.resize(rgb, (iw, ih), interpolation=cv2.INTER_AREA if ih < h else cv2.INTER_CUBIC).astype(np.float32) / 255.0
        if self.normalize == "imagenet":
            x = (x - IMAGENET_MEAN) / IMAGENET_STD
        x = np.ascontiguousarray(x.transpose(2, 0, 1)[None])
        try:
            out = self.session.run(None, {self.input_name: x})[0]
        except Exception as e:
            raise InputFileError(self.path, f"depth model failed on a {iw}x{ih} input ({str(e).splitlines()[0][:200]})") from None
        pred = np.asarray(out, np.float32)
        while pred.ndim > 2 and pred.shape[0] == 1:
            pred = pred[0]  # [B,H,W] and [B,1,H,W] exports alike
        if pred.ndim != 2:
            raise InputFileError(self.path, f"depth model output has shape {tuple(np.shape(out))}; expected [B,H,W] or [B,1,H,W]")
        if not np.isfinite(pred).all():
            pred = np.nan_to_num(pred, nan=0.0, posinf=0.0, neginf=0.0)
        pred = cv2.resize(pred, (w, h), interpolation=cv2.INTER_LINEAR)
        if self.output == "inverse":
            return inverse_to_depth(pred)
        return np.maximum(pred, 1e-3).astype(np.float32)
