"""The tools' typed inputs and results (their JSON Schemas are what clients see).

Results are summaries a model can read in one glance plus resource URIs for the full
artifacts; the arrays themselves (masks, depth, trajectories) stay in the run folder.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..schema.checks import Violation
from ..schema.common import Box, Vec2

__all__ = [
    "Point",
    "ObjectHint",
    "ObjectSummary",
    "LayerSummary",
    "SceneSummary",
    "DepthSummary",
    "LayersResult",
    "SchemaResult",
    "ProblemOut",
    "ValidationResult",
    "TrackSummary",
    "SimulationSummary",
    "RenderSummary",
    "AnimateResult",
    "RefineResult",
]


class _Out(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Point(BaseModel):
    """A click on the photo, image px (x right, y down)."""

    model_config = ConfigDict(extra="forbid")
    x: float = Field(ge=0, le=100000)
    y: float = Field(ge=0, le=100000)


class ObjectHint(BaseModel):
    """Where an object is, as the assistant sees it in the photo: a label with a box or a point."""

    model_config = ConfigDict(extra="forbid")
    label: str = Field(min_length=1, max_length=200, description="What it is, e.g. 'coffee cup'; the object id is made from it.")
    box: Box | None = Field(default=None, description="Bounding box in image px (x0, y0, x1, y1); give a box or a point.")
    point: Point | None = Field(default=None, description="A click on the object, image px.")
    mask: str | None = Field(default=None, max_length=4096, description="Path (under the server's roots) of a mask "
                             "image of the photo's size, non-zero = the object (SAM output, a painted mask); "
                             "give one of box, point or mask.")
    movable: bool | None = Field(default=None, description="False for things that stay put (a table); null = movable.")

    @model_validator(mode="after")
    def _one_locator(self) -> ObjectHint:
        if sum(v is not None for v in (self.box, self.point, self.mask)) != 1:
            raise ValueError(f"object {self.label!r}: give exactly one of box, point or mask")
        return self


class ObjectSummary(_Out):
    id: str
    label: str
    box: Box
    area_px: int
    centroid: Vec2
    depth: float
    layer: int
    movable: bool
    material: str | None = None
    source: str
    score: float | None = None
    mask_uri: str


class LayerSummary(_Out):
    index: int
    depth_min: float
    depth_max: float
    object_ids: list[str]


class SurfaceHint(BaseModel):
    """A surface the assistant sees (a shelf, a table top, the floor, a wall): its box; the
    top edge is where things stand, the x-range its real extent."""

    model_config = ConfigDict(extra="forbid")
    label: str = Field(min_length=1, max_length=200, description="What it is: 'shelf', 'table', 'floor', 'wall'...")
    box: Box = Field(description="Box in image px; its top edge is the surface (a wall: its side facing the middle).")


class SceneSummary(_Out):
    run_id: str
    width: int
    height: int
    view: str
    depth_source: str
    depth_units: str
    horizon_row: float
    focal_px: float
    objects: list[ObjectSummary]
    layers: list[LayerSummary]
    supports: list[str] = Field(description="Surface ids, kinds and sources, e.g. 'shelf_1 (shelf, user)'.")
    settle: str | None = Field(default=None, description="The t=0 settle: at rest, or what was repaired.")
    resources: dict[str, str] = Field(description="Artifact name -> physlayer:// URI to read.")
    next: str = Field(description="What to call next.")
    grounded: list[str] = Field(default_factory=list, description=(
        "Objects your model named in the photo (sampling; no objects given), segmented from its boxes."))


class DepthSummary(_Out):
    run_id: str
    source: str
    units: str
    min: float
    median: float
    max: float
    objects: dict[str, float] = Field(description="Object id -> median depth under its mask.")
    preview_uri: str


class LayersResult(_Out):
    run_id: str
    layers: list[LayerSummary]
    changed: list[str] = Field(description="Objects whose layer changed.")


class SchemaResult(_Out):
    name: str
    form: str = Field(description="canonical, or the provider whose wire form this is.")
    schema_: dict[str, Any] = Field(alias="schema")
    stripped: list[dict[str, Any]] = Field(default_factory=list, description="What the wire form leaves out (enforced after the reply).")
    uri: str

    model_config = ConfigDict(extra="forbid", populate_by_name=True, serialize_by_alias=True)


class ProblemOut(_Out):
    loc: str
    msg: str
    observed: bool | int | float | str | None = Field(default=None, description="The value found (lists/objects as JSON text).")
    allowed: str | None = None
    source: str = "schema"


class ValidationResult(_Out):
    valid: bool
    task_type: str | None = None
    targets: list[str] = Field(default_factory=list)
    problems: list[ProblemOut] = Field(default_factory=list)
    saved: str | None = Field(default=None, description="URI of the saved plan.json when valid and run_id was given.")


class TrackSummary(_Out):
    id: str
    removed: bool
    start: Vec2
    end: Vec2
    distance_px: float
    max_speed_px_s: float
    final_angle_rad: float
    final_scale: float


class SimulationSummary(_Out):
    run_id: str
    passed: bool
    violations: list[Violation]
    steps: int
    frames: int
    duration_s: float
    fps: float
    px_per_m: float
    gravity_px_s2: float
    tracks: list[TrackSummary]
    collisions: int
    resources: dict[str, str]


class RenderSummary(_Out):
    run_id: str
    video_uri: str
    resources: dict[str, str]
    report: dict[str, Any] = Field(default_factory=dict, description="render.json as written by the renderer.")


class AnimateResult(_Out):
    run_id: str
    instruction: str
    planner: Literal["provider", "sampling", "offline"]
    provider: str
    model: str | None = None
    status: Literal["rendered", "planned", "checks_failed", "unsupported"] = Field(
        description="rendered: checks passed, video made; planned: render_video=false; checks_failed: the last attempt "
        "is rendered but its violations remain; unsupported: the planner cannot do this instruction.")
    attempts: int
    unsupported: str | None = None
    note: str | None = Field(default=None, description="How the planner changed on the way, if it did.")
    task_type: str | None = None
    targets: list[str] = Field(default_factory=list)
    rationale: str | None = None
    checks_passed: bool | None = None
    violations: list[Violation] = Field(default_factory=list)
    video_uri: str | None = None
    resources: dict[str, str] = Field(default_factory=dict)
    timings_ms: dict[str, float] = Field(default_factory=dict)
    questions: list[dict[str, Any]] = Field(default_factory=list,
                                            description="What the server asked (elicitation) and the answers.")
    choices: list[dict[str, str]] = Field(default_factory=list, description=(
        "When checks still fail and the user could not be asked: the values for on_checks_failed."))
    choice: str | None = Field(default=None,
                               description="The remedy applied after failed checks (keep | leave_frame | slower).")
    grounded: list[str] = Field(default_factory=list, description=(
        "Objects your model named in the photo (sampling; no objects given), segmented before planning."))


class RefineResult(AnimateResult):
    """A follow-up turn on a run: the same result as animate, plus the turn it made."""

    turn: int = Field(ge=1, description="This turn's number (the run's first video is turn 1).")
    read_as: str = Field(description="How the follow-up was understood, e.g. 'slower: speed x0.6'.")
    turn_folder: str = Field(description="The run folder holding this turn's plan, video and reports (turns/<n>).")
    turns: list[dict[str, Any]] = Field(default_factory=list, description=(
        "Every turn so far: number, instruction, how it was read, status."))
