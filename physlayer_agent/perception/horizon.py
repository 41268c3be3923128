"""The horizon row: from vanishing lines, from a fitted ground plane, or a stated prior.

The ground-plane depth ``Z = f*h/(v_b - v0)`` is only as good as ``v0``; the horizon of a
real photo is rarely at the image centre (the motorcycle photo's is near row -10 of 500),
so it is estimated:

1. vanishing lines -- line segments that are neither horizontal nor vertical and meet in
   one point (a vanishing point of ground-parallel lines) put the horizon through that
   point's row;
2. ground fit -- when a depth map is known, ``1/Z`` over the floor is a plane in (u, v)
   that is zero on the horizon;
3. a prior that keeps every object's contact row below the horizon (``default``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["HorizonEstimate", "vanishing_horizon", "ground_fit_horizon", "prior_horizon"]


@dataclass
class HorizonEstimate:
    row: float
    source: str  # vanishing_lines | ground_fit | default
    support: float = 0.0  # inlier count / fraction behind the estimate
    camera_height: float | None = None  # from a metric ground fit


def vanishing_horizon(rgb: np.ndarray, min_inliers: int = 4, angle_tol_deg: float = 1.5,
                      segments: np.ndarray | None = None, max_row: float | None = None) -> HorizonEstimate | None:
    """Horizon through the strongest finite vanishing point of oblique segments, or None.

    ``segments``: precomputed :func:`~.lines.line_segments` of ``rgb`` (detected if None).
    ``max_row``: only vanishing points above this row count (objects standing on the floor
    touch it below the horizon, so their contact rows bound it).
    """
    from .lines import line_segments

    h, w = rgb.shape[:2]
    seg = line_segments(rgb) if segments is None else segments
    if len(seg) < min_inliers:
        return None
    d = seg[:, 2:] - seg[:, :2]
    length = np.hypot(d[:, 0], d[:, 1])
    ang = np.degrees(np.arctan2(np.abs(d[:, 1]), np.abs(d[:, 0])))  # 0 = horizontal, 90 = vertical
    keep = (length > 0.04 * np.hypot(h, w)) & (ang > 8) & (ang < 80)
    seg, d, length = seg[keep], d[keep], length[keep]
    if len(seg) < min_inliers:
        return None
    top = np.argsort(-length)[:60]
    seg, d, length = seg[top], d[top], length[top]
    # Homogeneous lines through each segment; pairwise cross products are the candidates.
    p1 = np.c_[seg[:, :2], np.ones(len(seg))]
    p2 = np.c_[seg[:, 2:], np.ones(len(seg))]
    lines = np.cross(p1, p2)
    mid = (seg[:, :2] + seg[:, 2:]) / 2
    dirs = d / length[:, None]
    tol = np.cos(np.radians(angle_tol_deg))

    # Every pairwise intersection is a candidate; score them all at once (n^2/2 x n).
    i, j = np.triu_indices(len(seg), 1)
    cand = np.cross(lines[i], lines[j])
    ok = np.abs(cand[:, 2]) > 1e-9
    cand = cand[ok]
    vps = cand[:, :2] / cand[:, 2:3]
    top_row = h if max_row is None else min(float(h), max_row)
    ok = (vps[:, 1] > -2.0 * h) & (vps[:, 1] < top_row) & (np.abs(vps[:, 0] - w / 2) < 3 * w)
    vps = vps[ok]
    if len(vps) == 0:
        return None
    v = vps[:, None, :] - mid[None, :, :]
    nv = np.hypot(v[..., 0], v[..., 1]) + 1e-9
    inl_all = np.abs((v[..., 0] * dirs[None, :, 0] + v[..., 1] * dirs[None, :, 1]) / nv) > tol
    scores = inl_all @ length
    scores[inl_all.sum(axis=1) < min_inliers] = 0.0
    k = int(np.argmax(scores))
    best, best_in = (vps[k], inl_all[k]) if scores[k] > 0 else (None, None)
    if best is None:
        return None
    # Lines from one straight edge broken into pieces "meet" anywhere: ask for a real spread
    # of directions among the inliers.
    theta = np.degrees(np.arctan2(dirs[best_in, 1], dirs[best_in, 0])) % 180.0
    spread = float(np.ptp(theta))
    if spread < 6:
        return None
    # Least-squares point closest to every inlier line (lines normalised to unit normals).
    L = lines[best_in]
    L = L / np.hypot(L[:, 0], L[:, 1])[:, None]
    A, b = L[:, :2], -L[:, 2]
    vp, *_ = np.linalg.lstsq(A * length[best_in, None], b * length[best_in], rcond=None)
    return HorizonEstimate(row=float(vp[1]), source="vanishing_lines", support=float(best_in.sum()))


def ground_fit_horizon(depth: np.ndarray, focal_px: float, exclude: np.ndarray | None = None,
                       seed: int = 0) -> HorizonEstimate | None:
    """Fit ``1/Z = a*u + b*v + c`` on the lower image (RANSAC); horizon where it is zero.

    With metric depth the slope also gives the camera height ``h = 1 / (f * b)``.
    """
    h, w = depth.shape
    ys, xs = np.mgrid[int(h * 0.6):h:2, 0:w:2]
    ys, xs = ys.ravel(), xs.ravel()
    z = depth[ys, xs]
    ok = np.isfinite(z) & (z > 0)
    if exclude is not None:
        ok &= ~exclude[ys, xs]
    ys, xs, inv = ys[ok], xs[ok], 1.0 / z[ok]
    if len(inv) < 50:
        return None
    A = np.c_[xs, ys, np.ones(len(xs))].astype(np.float64)
    rng = np.random.default_rng(seed)
    tol = 0.03 * float(np.median(inv))
    best_in = None
    for _ in range(200):
        pick = rng.choice(len(inv), 3, replace=False)
        try:
            coef = np.linalg.solve(A[pick], inv[pick])
        except np.linalg.LinAlgError:
            continue
        inl = np.abs(A @ coef - inv) < tol
        if best_in is None or inl.sum() > best_in.sum():
            best_in = inl
    if best_in is None or best_in.mean() < 0.3:
        return None
    coef, *_ = np.linalg.lstsq(A[best_in], inv[best_in], rcond=None)
    a, b, c = coef
    if b <= 0:  # inverse depth must grow towards the bottom of the image on a floor
        return None
    row = -(a * (w / 2) + c) / b
    return HorizonEstimate(row=float(row), source="ground_fit", support=float(best_in.mean()),
                           camera_height=float(1.0 / (focal_px * b)))


def prior_horizon(height: int, contact_rows: list[float]) -> HorizonEstimate:
    """No evidence: a third of the way down, but above every object's contact row."""
    row = height / 3.0
    if contact_rows:
        row = min(row, min(contact_rows) - 0.1 * height)
    return HorizonEstimate(row=float(row), source="default", support=0.0)
