"""Depth motion beside the planar simulation: integration, perspective scale, horizon slide.

pymunk moves bodies in the image plane; the depth ``z`` of each body (away from the camera)
is integrated here with the same semi-implicit Euler sub-steps, ``v_z += (F_z / M) h``,
``z += v_z h``. Two rules keep it smooth and physical ("regulated"):

* a body resting on something (a support or another body, with gravity on) feels Coulomb
  friction against its depth velocity, ``|dv_z| <= mu g h`` per sub-step, never reversing it;
* the collision shape follows the scale only in steps of ``RESCALE_EPS`` (relative), so a
  slow recession does not rebuild shapes every sub-step.

Perspective: an object of reference distance ``f`` (its depth at t=0, ``z0``) displaced by
``d`` in depth appears at ``S(d) = S0 * f / (f + d)``; with ``S0 = 1`` that is the pinhole
ratio ``S = z0 / z``. An object on the ground at contact row ``v_c0`` (horizon row ``v0``)
appears with its contact at ``v_c = v0 + (v_c0 - v0) * S``: the ground point at depth z
projects ``f_px * h_cam / z`` below the horizon, and that is proportional to ``1/z``.
pymunk keeps such a body on its layer's ground line; the trajectory adds
:func:`horizon_offset` to its row (side views; every moving body, since for one in the air it
is the slide of the ground point beneath it), and the energy check undoes it.

>>> scale_at(0.0, 2.0), scale_at(2.0, 2.0)
(1.0, 0.5)
>>> contact_row(0.5, horizon=100.0, contact0=300.0)
200.0
"""

from __future__ import annotations

import math

__all__ = ["scale_at", "contact_row", "horizon_offset", "DepthState", "RESCALE_EPS", "S_MIN", "S_MAX"]

RESCALE_EPS = 0.01  # rebuild a collision shape when S has changed by more than 1 %
S_MIN, S_MAX = 0.2, 5.0  # the checks' plausible scale range


def scale_at(d: float, f: float, s0: float = 1.0) -> float:
    """``S(d) = S0 * f / (f + d)``: the scale after moving ``d`` away from reference distance ``f``.

    Returns ``inf`` at or behind the camera (``f + d <= 0``); callers treat that as invisible.
    """
    z = f + d
    return s0 * f / z if z > 0 else math.inf


def contact_row(s: float, horizon: float, contact0: float) -> float:
    """Image row of a ground contact at scale ``s``: ``v0 + (v_c0 - v0) * s``."""
    return horizon + (contact0 - horizon) * s


def horizon_offset(s: float, horizon: float, contact0: float) -> float:
    """Vertical image offset of a receding ground object relative to where pymunk keeps it."""
    return (contact0 - horizon) * (s - 1.0)


class DepthState:
    """Depth, depth velocity and the scale the collision shape was last built for."""

    __slots__ = ("z0", "z", "vz", "shape_scale", "units_per_m")

    def __init__(self, z0: float, vz: float = 0.0, units_per_m: float = 1.0):
        self.z0 = float(z0)
        self.z = float(z0)
        self.vz = float(vz) * units_per_m  # plan m/s -> depth units / s
        self.shape_scale = 1.0
        self.units_per_m = units_per_m

    @property
    def scale(self) -> float:
        return self.z0 / self.z if self.z > 0 else math.inf

    def step(self, accel_m_s2: float, h: float, friction_decel_m_s2: float = 0.0) -> None:
        """One semi-implicit Euler sub-step with an applied acceleration (m/s^2)."""
        self.vz += accel_m_s2 * self.units_per_m * h
        if friction_decel_m_s2 > 0 and self.vz != 0.0:
            dv = friction_decel_m_s2 * self.units_per_m * h
            self.vz = 0.0 if abs(self.vz) <= dv else self.vz - math.copysign(dv, self.vz)
        self.z += self.vz * h

    def add_impulse(self, dv_m_s: float) -> None:
        self.vz += dv_m_s * self.units_per_m

    def set_velocity(self, v_m_s: float) -> None:
        self.vz = v_m_s * self.units_per_m

    def needs_rescale(self) -> bool:
        s = self.scale
        if not math.isfinite(s) or s <= 0:
            return False
        s = min(max(s, 0.05), 20.0)  # shapes stay sane even where the checks will complain
        return abs(s / self.shape_scale - 1.0) > RESCALE_EPS

    def shape_target(self) -> float:
        return min(max(self.scale, 0.05), 20.0)
