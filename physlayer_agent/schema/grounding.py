"""Grounding: the objects and surfaces a vision model names in the photo.

When the user gives no objects, a vision-language planner's reply carries them beside the
plan (``GroundedPlan``): a label, a box or a point in photo pixels, a material. Perception
then segments them like user boxes (objects) and takes the surfaces as ``planner`` surfaces;
``--object`` and ``--surface`` stay the override.
"""

from __future__ import annotations

from enum import StrEnum

from pydantic import Field, model_validator

from .common import Box, Model, Vec2
from .plan import AnimationPlan

__all__ = ["SurfaceKindName", "GroundedObject", "GroundedSurface", "Grounding", "GroundedPlan"]

MAX_GROUNDED = 32


class SurfaceKindName(StrEnum):
    floor = "floor"
    table = "table"
    shelf = "shelf"
    wall = "wall"


class GroundedObject(Model):
    label: str = Field(min_length=1, max_length=80, description="Short noun phrase, e.g. 'white coffee cup'.")
    box: Box | None = Field(default=None, description="Tight box in photo px; give a box or a point.")
    point: Vec2 | None = Field(default=None, description="A point inside the object, photo px; when no box.")
    material: str | None = Field(default=None, max_length=32, description="e.g. ceramic, wood, rubber, metal, paper.")

    @model_validator(mode="after")
    def _box_or_point(self) -> GroundedObject:
        if (self.box is None) == (self.point is None):
            raise ValueError(f"object {self.label!r}: give exactly one of box or point")
        return self


class GroundedSurface(Model):
    label: str = Field(min_length=1, max_length=80, description="e.g. 'wooden shelf', 'table top'.")
    kind: SurfaceKindName
    box: Box = Field(description="Box around the visible top (floor, table, shelf) or face (wall), photo px.")


class Grounding(Model):
    objects: list[GroundedObject] = Field(default_factory=list, max_length=MAX_GROUNDED)
    surfaces: list[GroundedSurface] = Field(default_factory=list, max_length=MAX_GROUNDED)

    def empty(self) -> bool:
        return not self.objects and not self.surfaces


class GroundedPlan(AnimationPlan):
    """A plan plus the grounding it was made with (the reply asked for when no objects are given)."""

    grounding: Grounding = Field(description="The objects the instruction refers to and the surfaces they stand on.")
