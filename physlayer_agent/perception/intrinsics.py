"""Intrinsic images: surface normals from depth, Retinex shading/albedo, the light.

* Normals: back-project every pixel ``P = Z * ((u-cx)/f, (v-cy)/f, 1)``; the normal is
  ``dP/dv x dP/du`` (that order points it towards the camera, ``n.z < 0``), smoothed.
* Shading/albedo (Retinex): reflectance changes are sharp, illumination is smooth, so the
  shading is a strongly smoothed log-luminance; a guided filter (edge-aware) keeps it from
  bleeding across object outlines. ``albedo = image / shading``.
* Light: ``shading ~ k*(n.l) + c`` is linear in ``w = k*l`` and ``c``; least squares, with a
  weak pull towards the default light because a ground-plane scene has only two normal
  directions and would leave the fit under-determined.
"""

from __future__ import annotations

import numpy as np

from ..schema.common import Vec3
from ..schema.scene import Light

__all__ = ["normals_from_depth", "shading_albedo", "fit_light"]


def normals_from_depth(depth: np.ndarray, focal_px: float, smooth_px: float = 2.0, work_side: int = 256) -> np.ndarray:
    """HxWx3 float32 unit normals, camera frame (x right, y down, z away), facing the camera.

    Computed at ``work_side`` (normals are smooth; the cost is the full-size cross products)
    and resized back.
    """
    import cv2

    H, W = depth.shape
    s = min(1.0, work_side / max(H, W))
    z = depth.astype(np.float32)
    if s < 1:
        z = cv2.resize(z, (max(2, round(W * s)), max(2, round(H * s))), interpolation=cv2.INTER_NEAREST)
    h, w = z.shape
    f = focal_px * w / W
    v, u = np.mgrid[0:h, 0:w].astype(np.float32)
    P = np.stack([(u - w / 2) * z / f, (v - h / 2) * z / f, z], axis=-1)
    Pu = np.gradient(P, axis=1)
    Pv = np.gradient(P, axis=0)
    n = np.cross(Pv, Pu)
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    flat = norm[..., 0] < 1e-12
    n = n / np.maximum(norm, 1e-12)
    n[flat] = (0.0, 0.0, -1.0)
    if smooth_px > 0:
        n = cv2.GaussianBlur(n.astype(np.float32), (0, 0), max(0.5, smooth_px * s))
    if s < 1:
        n = cv2.resize(n.astype(np.float32), (W, H), interpolation=cv2.INTER_LINEAR)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
    return n.astype(np.float32)


def shading_albedo(rgb: np.ndarray, work_side: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """(shading HxW float32 in (0, 1], albedo HxWx3 uint8)."""
    import cv2

    h, w = rgb.shape[:2]
    s = min(1.0, work_side / max(h, w))
    small = cv2.resize(rgb, (max(1, round(w * s)), max(1, round(h * s))), interpolation=cv2.INTER_AREA) if s < 1 else rgb
    lum = cv2.cvtColor(small, cv2.COLOR_RGB2GRAY).astype(np.float32) / 255.0
    log_l = np.log(lum + 1e-3)
    r = max(4, int(0.06 * max(small.shape[:2])))
    log_s = cv2.ximgproc.guidedFilter(log_l, log_l, r, 0.5)
    log_s = cv2.GaussianBlur(log_s, (0, 0), r / 3)
    shading = np.exp(log_s)
    shading = shading / max(float(np.percentile(shading, 99)), 1e-6)
    shading = np.clip(shading, 0.02, 1.0).astype(np.float32)
    if s < 1:
        shading = cv2.resize(shading, (w, h), interpolation=cv2.INTER_LINEAR)
    albedo = np.clip(rgb.astype(np.float32) / shading[..., None], 0, 255).astype(np.uint8)
    return shading, albedo


def fit_light(normals: np.ndarray, shading: np.ndarray, prior: Light | None = None, samples: int = 20000,
              prior_weight: float = 0.05) -> Light:
    """Least-squares light direction, intensity and ambient from normals and shading."""
    prior = prior or Light()
    n = normals.reshape(-1, 3).astype(np.float64)
    s = shading.reshape(-1).astype(np.float64)
    step = max(1, len(s) // samples)
    n, s = n[::step], s[::step]
    A = np.c_[n, np.ones(len(s))]
    d = np.array([prior.direction.x, prior.direction.y, prior.direction.z])
    d = d / max(np.linalg.norm(d), 1e-12)
    w0 = np.r_[prior.intensity * d, prior.ambient]
    lam = np.sqrt(prior_weight * len(s))
    A_aug = np.r_[A, lam * np.eye(4)]
    b_aug = np.r_[s, lam * w0]
    w, *_ = np.linalg.lstsq(A_aug, b_aug, rcond=None)
    k = float(np.linalg.norm(w[:3]))
    resid = float(np.sqrt(np.mean((A @ w - s) ** 2)))
    if k < 1e-6:
        return Light(direction=prior.direction, ambient=float(np.clip(w[3], 0, 1)), intensity=0.0, residual=resid)
    l = w[:3] / k
    return Light(direction=Vec3(x=float(l[0]), y=float(l[1]), z=float(l[2])), ambient=float(np.clip(w[3], 0.0, 1.0)),
                 intensity=float(np.clip(k, 0.0, 10.0)), residual=resid)
