"""Scene: what perception learned about the photo (``scene.json``).

Arrays live beside it in the run folder (``masks/<id>.png``, ``depth.npy``,
``normals.npy``, ``albedo.png``, ``shading.npy``, ``background.png``); the JSON names
them by path relative to the run folder.
"""

from __future__ import annotations

from enum import StrEnum

from pydantic import Field, model_validator

from .common import SCHEMA_VERSION, Box, Model, Segment, Vec2, Vec3

__all__ = [
    "View",
    "ObjectSource",
    "SupportKind",
    "ImageInfo",
    "Camera",
    "SceneObject",
    "Support",
    "Light",
    "Layer",
    "SceneFiles",
    "Scene",
]


class View(StrEnum):
    side = "side"  # gravity pulls down the image
    top = "top"  # looking down at a table: no gravity in the image plane


class ObjectSource(StrEnum):
    segmented = "segmented"  # found by segmentation (a given box/point, or a proposal)
    proposed = "proposed"  # automatic proposal, no user hint
    inserted = "inserted"  # added by an insert plan
    imported = "imported"  # read from another format (PhysGen)
    given_mask = "given_mask"  # the user's own mask (--object LABEL=mask.png)


class SupportKind(StrEnum):
    ground = "ground"
    table = "table"
    shelf = "shelf"
    wall = "wall"
    frame = "frame"  # image border
    edge = "edge"  # any other static edge


class ImageInfo(Model):
    path: str = Field(description="Photo copied into the run folder, relative path.")
    width: int = Field(ge=1)
    height: int = Field(ge=1)
    source: str | None = Field(default=None, description="Where the photo came from (path as given).")


class Camera(Model):
    focal_px: float = Field(gt=0, description="Focal length in pixels.")
    focal_source: str = Field(default="fov", description="given | fov | imported")
    fov_deg: float | None = Field(default=None, gt=0, lt=180)
    horizon_row: float = Field(description="Image row of the horizon (may lie outside the image).")
    horizon_source: str = Field(default="estimated", description="given | vanishing_lines | ground_fit | default | imported")
    height_m: float = Field(default=1.0, gt=0, description="Camera height above the ground plane, m.")
    height_source: str = Field(default="default", description="given | size_prior:<n objects> | default | imported")


class SceneObject(Model):
    id: str = Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.-]+$")
    label: str = Field(min_length=1, max_length=200, description="Words a planner can match, e.g. 'red round object'.")
    box: Box
    mask: str = Field(description="Mask PNG, relative to the run folder (255 = object).")
    area_px: int = Field(ge=1)
    centroid: Vec2
    depth: float = Field(gt=0, description="Median depth under the mask, in the scene's depth units.")
    depth_source: str = Field(default="median", description="median | contact | given | imported")
    contact_row: float | None = Field(default=None, description="Lowest mask row (ground contact), px.")
    rests_on: str | None = Field(default=None, description="Id of the object this one stands on (it falls if that goes).")
    layer: int = Field(default=0, ge=0, le=7)
    movable: bool = True
    material: str | None = Field(default=None, description="Material guess, e.g. 'ceramic', 'wood', 'rubber'.")
    color: str | None = Field(default=None, description="Dominant colour name.")
    shape: str | None = Field(default=None, description="Shape word: round | tall | flat | box | irregular.")
    source: ObjectSource = ObjectSource.segmented
    score: float | None = Field(default=None, ge=0, le=1, description="Segmentation confidence.")


class Support(Model):
    """Static geometry that objects rest on or bounce off."""

    id: str
    kind: SupportKind
    segment: Segment
    layers: list[int] = Field(default_factory=list, description="Layers it bounds; empty = every layer.")
    friction: float = Field(default=0.6, ge=0, le=2)
    elasticity: float = Field(default=0.3, ge=0, le=1)
    source: str = Field(default="estimated", description="estimated | given | frame | imported")


class Light(Model):
    direction: Vec3 = Field(default_factory=lambda: Vec3(x=0.0, y=-1.0, z=-1.0), description="Unit vector towards the light, camera frame (x right, y down, z away).")
    ambient: float = Field(default=0.3, ge=0, le=1)
    intensity: float = Field(default=0.7, ge=0, le=10, description="k in shading = k*(n.l) + ambient.")
    residual: float | None = Field(default=None, ge=0, description="RMS of the least-squares fit.")


class Layer(Model):
    index: int = Field(ge=0, le=7)
    depth_min: float
    depth_max: float
    object_ids: list[str] = Field(default_factory=list)


class SceneFiles(Model):
    """Arrays beside scene.json, relative to the run folder; None where not computed."""

    depth: str = "depth.npy"
    background: str = "background.png"
    background_full: bool = Field(
        default=False,
        description="True: the background replaces the whole photo in every frame with motion (an imported "
        "scene's inpainting also removed shadows and outlines); false: it only fills the holes moved objects leave.")
    normals: str | None = "normals.npy"
    albedo: str | None = "albedo.png"
    shading: str | None = "shading.npy"
    sheet: str | None = Field(default="scene_sheet.png", description="Diagnostic picture of the analysis.")


class Scene(Model):
    version: str = SCHEMA_VERSION
    image: ImageInfo
    view: View = View.side
    camera: Camera
    depth_units: str = Field(default="m", description="m (metric) | relative")
    depth_source: str = Field(default="ground_plane", description="ground_plane | file | onnx:<model> | imported")
    objects: list[SceneObject] = Field(default_factory=list, max_length=256)
    supports: list[Support] = Field(default_factory=list)
    layers: list[Layer] = Field(default_factory=list)
    light: Light = Field(default_factory=Light)
    files: SceneFiles = Field(default_factory=SceneFiles)
    timings_ms: dict[str, float] = Field(default_factory=dict, description="Per-stage wall time of analyze.")

    @model_validator(mode="after")
    def _unique_ids(self) -> Scene:
        seen: set[str] = set()
        for o in self.objects:
            if o.id in seen:
                raise ValueError(f"duplicate object id {o.id!r}")
            seen.add(o.id)
        return self

    def object(self, object_id: str) -> SceneObject:
        for o in self.objects:
            if o.id == object_id:
                return o
        raise KeyError(object_id)

    @property
    def object_ids(self) -> list[str]:
        return [o.id for o in self.objects]
