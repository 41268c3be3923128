"""Trajectory: where every object is at every sampled frame (``trajectory.json``).

A frame's transform maps a pixel ``p`` of an object's cut-out (taken from the photo at t=0)
to ``(x, y) + scale * R(angle) * (p - origin)``, with ``origin`` the object's centre of mass
at t=0. So frame 0 of an unmoved object is the identity, and a renderer needs nothing else.
"""

from __future__ import annotations

from pydantic import Field

from .common import SCHEMA_VERSION, Model, Vec2

__all__ = ["Track", "ObjectState", "Frame", "CollisionEvent", "Trajectory"]


class Track(Model):
    """Per-object facts that do not change over time."""

    id: str
    source: str = Field(default="scene", description="scene | inserted")
    origin: Vec2 = Field(description="Centre of mass at t=0 in image px: the cut-out's reference point.")
    z0: float = Field(gt=0, description="Depth at t=0 (scene depth units).")
    mass_kg: float
    removed: bool = Field(default=False, description="Removed by the plan: absent from every frame.")


class ObjectState(Model):
    id: str
    x: float = Field(description="Centre of mass, image px.")
    y: float
    angle: float = Field(description="Radians since t=0, positive clockwise on screen.")
    z: float = Field(description="Depth, scene depth units.")
    scale: float = Field(description="Perspective scale S = z0 / z.")
    layer: int
    vx: float = 0.0  # px/s
    vy: float = 0.0
    vz: float = 0.0  # depth units / s
    omega: float = 0.0  # rad/s
    visible: bool = True


class Frame(Model):
    index: int = Field(ge=0)
    step: int = Field(ge=0, description="Simulation step this frame shows (0 = initial state).")
    time_s: float = Field(ge=0)
    objects: list[ObjectState]


class CollisionEvent(Model):
    step: int
    time_s: float
    a: str
    b: str = Field(description="Other object id, or a support id.")
    impulse: float = Field(description="Total impulse magnitude, N*s.")
    point: Vec2 | None = None


class Trajectory(Model):
    version: str = SCHEMA_VERSION
    width: int = Field(ge=1, description="Image width the pixel coordinates refer to.")
    height: int = Field(ge=1)
    dt: float = Field(gt=0, description="Seconds per simulation step.")
    substeps: int = Field(ge=1)
    steps: int = Field(ge=1)
    fps: float = Field(gt=0, description="Playback rate that shows the motion in real time.")
    px_per_m: float = Field(gt=0)
    gravity_px_s2: float = Field(description="Gravity along +y (down), px/s^2; 0 for top views.")
    tracks: list[Track]
    frames: list[Frame]
    events: list[CollisionEvent] = Field(default_factory=list)
    timings_ms: dict[str, float] = Field(default_factory=dict)

    def track(self, object_id: str) -> Track:
        for t in self.tracks:
            if t.id == object_id:
                return t
        raise KeyError(object_id)

    def path(self, object_id: str) -> list[ObjectState]:
        """The states of one object over the frames (frames where it is absent skipped)."""
        return [s for f in self.frames for s in f.objects if s.id == object_id]
