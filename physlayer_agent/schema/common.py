"""Small shared value types: vectors, points, boxes, segments.

Image coordinates everywhere: x to the right, y *down*, in pixels of the original photo;
z is depth, away from the camera. Every vector is an object ``{x, y, z}`` so that a model
never has to guess the order of a list.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = ["Model", "Vec2", "Vec3", "Box", "Segment", "SCHEMA_VERSION"]

SCHEMA_VERSION = "1"


class Model(BaseModel):
    """Base of every contract model: closed, finite numbers, no silent coercion of junk."""

    model_config = ConfigDict(
        extra="forbid",
        allow_inf_nan=False,
        validate_assignment=True,
        populate_by_name=True,
        use_enum_values=True,
    )


class Vec2(Model):
    """A point or 2-D vector in image pixels (x right, y down)."""

    x: float = 0.0
    y: float = 0.0


class Vec3(Model):
    """A 3-D vector: x right, y down (image axes), z away from the camera."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0

    def norm(self) -> float:
        return (self.x**2 + self.y**2 + self.z**2) ** 0.5


class Box(Model):
    """An axis-aligned box in image pixels; x1 > x0, y1 > y0 (exclusive right/bottom)."""

    x0: float
    y0: float
    x1: float
    y1: float

    @model_validator(mode="after")
    def _ordered(self) -> Box:
        if not (self.x1 > self.x0 and self.y1 > self.y0):
            raise ValueError(
                f"box must have x1 > x0 and y1 > y0, got ({self.x0}, {self.y0}, {self.x1}, {self.y1})"
            )
        return self

    @property
    def width(self) -> float:
        return self.x1 - self.x0

    @property
    def height(self) -> float:
        return self.y1 - self.y0

    @property
    def center(self) -> Vec2:
        return Vec2(x=(self.x0 + self.x1) / 2, y=(self.y0 + self.y1) / 2)


class Segment(Model):
    """A straight segment from ``a`` to ``b`` in image pixels."""

    a: Vec2
    b: Vec2
    radius: float = Field(default=1.0, ge=0.0, description="Thickness radius in px.")
