"""Depth-aware relighting of a moving cut-out.

The photo is albedo x shading. When an object turns, its surface normals turn with it, so
its new colour is ``albedo * shading(R n)`` = ``photo * shading(R n) / shading(n)``. Both
shadings come from the same model ``k * max(n.l, 0) + ambient`` (the Scene's light), so an
unrotated object gets a ratio of exactly 1 and noise in an estimated shading map is never
divided into the picture; the ratio is clamped besides. A gentle depth term ``(z0/z)^gamma``
darkens an object that recedes (a little light fall-off) and brightens one that approaches.

Rotating the normals by R equals rotating the light by R^T, so per frame only a 3-vector
changes and the per-pixel work is one dot product over the object's crop.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["RATIO_RANGE", "DEPTH_GAMMA", "GAIN_RANGE", "light_vector", "base_shading", "light_in_object",
           "depth_gain", "shading_ratio"]

RATIO_RANGE = (0.35, 3.0)  # wide enough to turn a lit side away; bounded so noise is never blown up
DEPTH_GAMMA = 0.2
GAIN_RANGE = (0.85, 1.15)
MIN_SHADING = 0.05  # floor of the denominator: pixels facing away from the light stay finite


def light_vector(light) -> np.ndarray:
    """Unit vector towards the light (camera frame) from a schema Light."""
    l = np.array([light.direction.x, light.direction.y, light.direction.z], np.float64)
    n = float(np.linalg.norm(l))
    return l / n if n > 1e-9 else np.array([0.0, 0.0, -1.0])


def base_shading(normals: np.ndarray, l: np.ndarray, k: float, ambient: float) -> np.ndarray:
    return (k * np.maximum(normals @ l.astype(np.float32), 0.0) + ambient).astype(np.float32)


def light_in_object(l: np.ndarray, angle: float) -> np.ndarray:
    """The light seen from a cut-out turned by ``angle`` (clockwise on screen, y down)."""
    c, s = math.cos(angle), math.sin(angle)
    # R = [[c, -s], [s, c]] turns the normals; the dot product with l equals n . (R^T l)
    return np.array([c * l[0] + s * l[1], -s * l[0] + c * l[1], l[2]])


def depth_gain(z0: float, z: float) -> float:
    if z <= 0 or z0 <= 0:
        return 1.0
    return float(np.clip((z0 / z) ** DEPTH_GAMMA, *GAIN_RANGE))


def shading_ratio(normals: np.ndarray, s_old: np.ndarray, l_obj: np.ndarray, k: float, ambient: float,
                  gain: float) -> np.ndarray:
    """Per-pixel factor (h x w float32) to multiply the cut-out's colour by."""
    s_new = k * np.maximum(normals @ l_obj.astype(np.float32), 0.0) + ambient
    r = s_new / np.maximum(s_old, MIN_SHADING)
    np.clip(r, *RATIO_RANGE, out=r)
    if gain != 1.0:
        r *= np.float32(gain)
    return r.astype(np.float32, copy=False)
