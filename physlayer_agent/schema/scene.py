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
    "SurfaceSource",
    "ImageInfo",
    "Camera",
    "SceneObject",
    "Surface",
    "Support",
    "SettleAction",
    "SettleRepair",
    "SettleReport",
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
    floor = "floor"  # the floor a scene stands on (detected boundary, or the guessed image bottom)
    ground = "ground"  # old scene.json files: a per-layer ground line
    table = "table"
    shelf = "shelf"
    wall = "wall"
    frame = "frame"  # image border
    edge = "edge"  # any other static edge


class SurfaceSource(StrEnum):
    """Where a surface comes from, in order of trust."""

    user = "user"  # --surface LABEL=x0,y0,x1,y1 | LABEL=mask.png, or MCP analyze_scene(surfaces=...)
    planner = "planner"  # named by a (vision-language) planner
    detected = "detected"  # a long near-horizontal image edge with a surface below it, a depth wall
    guessed = "guessed"  # the image bottom, as a last resort
    frame = "frame"  # the picture's border
    imported = "imported"  # read from another format (PhysGen)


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
    held_by: list[str] = Field(default_factory=list, description="Ids of the surfaces and/or objects under this one's "
                               "base (mask contact); [] = airborne (it falls once the plan lets it).")
    held_static: bool = Field(default=False, description="Held still by the t=0 settle (perception could not explain "
                              "its rest) until something touches it or what holds it changes.")
    rest_pose: list[float] | None = Field(default=None, min_length=5, max_length=5, description="The t=0 settle's "
                                          "reseat: [dx, dy, angle_rad, cx, cy], the collision outline moved (turned "
                                          "about (cx, cy), then shifted) to where it came to rest; the cut-out is "
                                          "drawn where the photo has it.")
    top_profile: list[float] = Field(default_factory=list, description="The mask's top row (px) in evenly spaced "
                                     "columns across the box (column i at x0 + (i + 0.5) * width / n; -1 = empty): "
                                     "where something dropped on it lands.")
    layer: int = Field(default=0, ge=0, le=7)
    movable: bool = True
    material: str | None = Field(default=None, description="Material guess, e.g. 'ceramic', 'wood', 'rubber'.")
    color: str | None = Field(default=None, description="Dominant colour name.")
    shape: str | None = Field(default=None, description="Shape word: round | tall | flat | box | irregular.")
    source: ObjectSource = ObjectSource.segmented
    score: float | None = Field(default=None, ge=0, le=1, description="Segmentation confidence.")


    @model_validator(mode="before")
    @classmethod
    def _old_rests_on(cls, data):
        # scene.json before surfaces: one ``rests_on`` object id (None = a ground line).
        if isinstance(data, dict) and "rests_on" in data:
            data = dict(data)
            old = data.pop("rests_on")
            data.setdefault("held_by", [old] if old else [])
        return data

    @property
    def rests_on(self) -> str | None:
        """The first object-or-surface id that holds this one (None when airborne)."""
        return self.held_by[0] if self.held_by else None


_OLD_SOURCE = {"estimated": "detected", "given": "user"}


class Surface(Model):
    """Static geometry that objects rest on or bounce off: a floor, a table or shelf top (its
    top edge, with the x-extent the surface really has), a wall (vertical), the frame.

    A surface is never moved and never inpainted; it supports what stands on it in every
    layer that holds such an object (``layers``), not objects in front of or behind it.
    """

    id: str
    kind: SupportKind
    label: str | None = Field(default=None, description="The user's or planner's name for it, e.g. 'shelf'.")
    segment: Segment
    mask: str | None = Field(default=None, description="Mask PNG of the surface, relative to the run folder.")
    source: SurfaceSource = SurfaceSource.detected
    layers: list[int] = Field(default_factory=list, description="Layers it supports; empty = every layer.")
    depth: float | None = Field(default=None, gt=0, description="Depth of the surface where objects stand on it.")
    friction: float = Field(default=0.6, ge=0, le=2)
    elasticity: float = Field(default=0.3, ge=0, le=1)

    @model_validator(mode="before")
    @classmethod
    def _old_source(cls, data):
        if isinstance(data, dict) and data.get("source") in _OLD_SOURCE:
            data = dict(data, source=_OLD_SOURCE[data["source"]])
        return data

    @property
    def horizontal(self) -> bool:
        return abs(self.segment.b.x - self.segment.a.x) >= abs(self.segment.b.y - self.segment.a.y)

    def y_at(self, x: float) -> float | None:
        """Row of a horizontal surface's top at column ``x`` (None outside its extent)."""
        a, b = self.segment.a, self.segment.b
        lo, hi = min(a.x, b.x), max(a.x, b.x)
        if not self.horizontal or not lo <= x <= hi:
            return None
        return a.y if hi == lo else a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x)


Support = Surface  # the old name, for code and files written before surfaces


class SettleAction(StrEnum):
    add_support = "add_support"
    extend_support = "extend_support"
    merge_layers = "merge_layers"
    separate_outlines = "separate_outlines"
    reseat_outline = "reseat_outline"
    hold_static = "hold_static"


class SettleRepair(Model):
    object_id: str
    action: SettleAction
    detail: str = ""


class SettleReport(Model):
    """The t=0 settle: the perceived scene simulated with no action; whatever moved more than
    ``limit_px`` revealed a perception error, repaired (or held static) as listed."""

    duration_s: float = Field(ge=0)
    limit_px: float = Field(default=2.0, ge=0)
    moved_px: dict[str, float] = Field(default_factory=dict, description="Per object, before any repair.")
    repairs: list[SettleRepair] = Field(default_factory=list)
    residual_px: dict[str, float] = Field(default_factory=dict, description="Per object, after the repairs.")
    passed: bool = Field(description="Every residual within limit_px.")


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
    background_on_supports: str | None = Field(
        default=None,
        description="The background where each object resting on another object has its hole over that support "
        "filled from the support's own pixels (a saucer under a cup); used while the support stays put. None: "
        "no object rests on another.")
    normals: str | None = "normals.npy"
    albedo: str | None = "albedo.png"
    shading: str | None = "shading.npy"
    sheet: str | None = Field(default="scene_sheet.png", description="Diagnostic picture of the analysis.")


class Scene(Model):
    version: str = SCHEMA_VERSION
    image: ImageInfo
    view: View = View.side
    view_source: str = Field(default="given", description="given | estimated: <why> (the view was not given: "
                             "side unless the side view cannot stand at t=0)")
    camera: Camera
    depth_units: str = Field(default="m", description="m (metric) | relative")
    depth_source: str = Field(default="ground_plane", description="ground_plane | file | onnx:<model> | imported")
    objects: list[SceneObject] = Field(default_factory=list, max_length=256)
    surfaces: list[Surface] = Field(default_factory=list)
    contact_groups: list[list[str]] = Field(default_factory=list, description="Object ids that touch or stand side "
                                            "by side on one surface; a layer boundary never splits one.")
    touching: list[list[str]] = Field(default_factory=list, description="Pairs of object ids whose outlines touch "
                                      "side to side at t=0 (a real contact, not an occlusion overlap).")
    settle: SettleReport | None = None
    layers: list[Layer] = Field(default_factory=list)
    light: Light = Field(default_factory=Light)
    files: SceneFiles = Field(default_factory=SceneFiles)
    timings_ms: dict[str, float] = Field(default_factory=dict, description="Per-stage wall time of analyze.")

    @model_validator(mode="before")
    @classmethod
    def _old_supports(cls, data):
        # scene.json before surfaces called them ``supports``.
        if isinstance(data, dict) and "supports" in data:
            data = dict(data)
            old = data.pop("supports")
            data.setdefault("surfaces", old)
        return data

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

    def surface(self, surface_id: str) -> Surface:
        for s in self.surfaces:
            if s.id == surface_id:
                return s
        raise KeyError(surface_id)

    @property
    def supports(self) -> list[Surface]:
        """The old name of :attr:`surfaces`."""
        return self.surfaces

    def contacts_at_rest(self) -> set[frozenset[str]]:
        """Pairs really in contact at t=0: an object and each object or surface that holds
        it, and the pairs in :attr:`touching`. Pairs that only overlap in the photo (one in
        front of the other) are not listed: physics deliberately does not collide them."""
        out: set[frozenset[str]] = set()
        for o in self.objects:
            out.update(frozenset((o.id, h)) for h in o.held_by if h != o.id)
        out.update(frozenset(pair) for pair in self.touching if len(set(pair)) == 2)
        return out
