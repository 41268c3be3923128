"""AnimationPlan: what should happen, with which physics (``plan.json``).

Written by a planner (an LLM through a wire schema, or the offline planner) and validated
before anything is simulated. Units are SI (kg, m, s, N); positions are image pixels;
axes are the image's: x right, y *down*, z away from the camera.
"""

from __future__ import annotations

from enum import StrEnum

from pydantic import Field, ValidationInfo, field_validator, model_validator

from .common import SCHEMA_VERSION, Model, Vec2, Vec3

__all__ = [
    "TaskType",
    "MASS_RANGE",
    "FRICTION_RANGE",
    "ELASTICITY_RANGE",
    "ObjectPhysics",
    "ActionKind",
    "Action",
    "SpriteKind",
    "Primitive",
    "InsertSpec",
    "RemoveSpec",
    "ControlSpec",
    "ExpectKind",
    "Expectation",
    "SimSettings",
    "Semantics",
    "SourcePhysics",
    "SAFE_SPEED",
    "SAFE_SPIN",
    "AnimationPlan",
]

# The paper's ranges for inferred properties.
MASS_RANGE = (0.1, 10.0)
FRICTION_RANGE = (0.1, 1.0)
ELASTICITY_RANGE = (0.1, 0.9)

MAX_SPEED = 50.0  # m/s
MAX_SPIN = 100.0  # rad/s
# Safety limits for values an imported scene brings (PhysGen's pool break is 59.9 m/s): far
# beyond anything a scene ships, they only keep non-physical numbers out of the solver.
SAFE_SPEED = 1000.0  # m/s
SAFE_SPIN = 1000.0  # rad/s
ID_PATTERN = r"^[A-Za-z0-9_.-]+$"


class TaskType(StrEnum):
    insert = "insert"  # add a new object (a ball, a box) and let physics act on it
    remove = "remove"  # take an object away; what it supported falls
    control = "control"  # push, pull, throw, spin existing objects


class ObjectPhysics(Model):
    """Physical properties and initial state of one simulated object."""

    object_id: str = Field(pattern=ID_PATTERN, description="Id of a scene object, or of the inserted object.")
    mass_kg: float = Field(ge=MASS_RANGE[0], le=MASS_RANGE[1], description="Mass in kg, 0.1 to 10.")
    friction: float = Field(ge=FRICTION_RANGE[0], le=FRICTION_RANGE[1], description="Coulomb friction coefficient, 0.1 to 1.0.")
    elasticity: float = Field(ge=ELASTICITY_RANGE[0], le=ELASTICITY_RANGE[1], description="Restitution, 0.1 to 0.9.")
    material: str | None = Field(default=None, max_length=64, description="Material name the properties came from.")
    initial_velocity: Vec3 = Field(default_factory=Vec3, description="m/s at t=0; x right, y down, z away from camera; each component within +-50.")
    angular_velocity: float = Field(default=0.0, ge=-MAX_SPIN, le=MAX_SPIN, description="rad/s at t=0, positive turns clockwise on screen; within +-100.")
    static: bool = Field(default=False, description="True: the object stays fixed (acts as a support).")

    @model_validator(mode="after")
    def _speed(self) -> ObjectPhysics:
        v = self.initial_velocity
        for axis in ("x", "y", "z"):
            if abs(getattr(v, axis)) > MAX_SPEED:
                raise ValueError(f"initial_velocity.{axis}={getattr(v, axis)} m/s is outside -{MAX_SPEED}..{MAX_SPEED}")
        return self


class ActionKind(StrEnum):
    force = "force"  # vector in N, applied at the centre of mass for duration_s
    impulse = "impulse"  # vector in N*s, applied once at start_s
    velocity = "velocity"  # vector in m/s, set at start_s (held for duration_s if > 0)
    torque = "torque"  # amount in N*m for duration_s
    spin = "spin"  # amount in rad/s, set at start_s


class Action(Model):
    """Something done to an object during the animation (control tasks)."""

    object_id: str = Field(pattern=ID_PATTERN)
    kind: ActionKind
    vector: Vec3 = Field(default_factory=Vec3, description="force N | impulse N*s | velocity m/s; x right, y down, z away from camera.")
    amount: float = Field(default=0.0, ge=-1000, le=1000, description="torque N*m or spin rad/s (positive = clockwise on screen); within +-1000.")
    start_s: float = Field(default=0.0, ge=0, le=600, description="Start time in seconds, 0 to 600.")
    duration_s: float = Field(default=0.0, ge=0, le=600, description="Duration in seconds (0 = a single step), 0 to 600.")

    @model_validator(mode="after")
    def _bounded(self) -> Action:
        limit = {"force": 10000.0, "impulse": 1000.0, "velocity": MAX_SPEED}.get(self.kind)
        if limit is not None:
            for axis in ("x", "y", "z"):
                val = getattr(self.vector, axis)
                if abs(val) > limit:
                    raise ValueError(f"vector.{axis}={val} is outside -{limit}..{limit} for a {self.kind}")
        return self


class SpriteKind(StrEnum):
    primitive = "primitive"  # a procedurally shaded sphere/box/cylinder
    cutout = "cutout"  # a copy of another object in the photo
    image = "image"  # an RGBA image file


class Primitive(StrEnum):
    sphere = "sphere"
    box = "box"
    cylinder = "cylinder"


class InsertSpec(Model):
    """A new object for an insert task."""

    object_id: str = Field(pattern=ID_PATTERN, min_length=1, max_length=64, description="New id, not used by the scene.")
    label: str = Field(min_length=1, max_length=200, description="What it is, e.g. 'red rubber ball'.")
    sprite: SpriteKind = SpriteKind.primitive
    primitive: Primitive | None = Field(default=Primitive.sphere, description="For sprite=primitive.")
    color: str | None = Field(default=None, max_length=32, description="Colour name or #rrggbb.")
    size_px: float = Field(default=60.0, ge=2, le=4096, description="Diameter (sphere) or width (box, cylinder) in image px, 2 to 4096.")
    aspect: float = Field(default=1.0, ge=0.05, le=20, description="Height / width for box and cylinder, 0.05 to 20.")
    image_file: str | None = Field(default=None, description="RGBA sprite file for sprite=image.")
    source_object_id: str | None = Field(default=None, description="Scene object to copy for sprite=cutout.")
    position: Vec2 = Field(description="Centre at t=0, image px.")
    depth: float | None = Field(default=None, gt=0, description="Depth at t=0 in scene depth units; null = depth of the scene at the position's support.")


class RemoveSpec(Model):
    object_ids: list[str] = Field(min_length=1, max_length=64, description="Scene objects to remove.")


class ControlSpec(Model):
    actions: list[Action] = Field(default_factory=list, max_length=256)


class ExpectKind(StrEnum):
    moves = "moves"  # object_id travels >= min_distance_px along direction
    gone = "gone"  # object_id is absent from the video
    collides = "collides"  # object_id touches other_id at some point
    stays = "stays"  # object_id moves less than min_distance_px
    falls = "falls"  # object_id moves down >= min_distance_px


class Expectation(Model):
    """A predicate the instruction implies; the physics checks verify it."""

    kind: ExpectKind
    object_id: str = Field(pattern=ID_PATTERN)
    direction: Vec3 | None = Field(default=None, description="For moves: direction in image axes (need not be unit).")
    min_distance_px: float = Field(default=10.0, ge=0, le=100000)
    other_id: str | None = Field(default=None, description="For collides: the other object.")


class Semantics(StrEnum):
    physlayer = "physlayer"  # ours: traced shapes, t=0 overlaps settled or ghosted, leapfrog start
    physgen = "physgen"  # PhysGen's: its primitives, overlaps left to pymunk, plain Euler start, its frame sampling


class SourcePhysics(Model):
    """One object's physics as an imported scene states it, kept as given.

    The paper's ranges bound what a planner may propose; an imported scene (PhysGen's
    sim.yaml) keeps its own values, bounded only by safety limits."""

    object_id: str = Field(pattern=ID_PATTERN)
    primitive: str | None = Field(
        default=None, pattern=r"^(circle|polygon)$",
        description="Collision shape as the source builds it: circle = the mask's minimum enclosing circle, "
        "polygon = the convex hull of its largest outline; null = traced from the mask.")
    friction: float = Field(ge=0, le=10, description="Coulomb friction coefficient as given, 0 to 10.")
    elasticity: float = Field(ge=0, le=1, description="Restitution as given, 0 to 1.")
    initial_velocity: Vec3 = Field(default_factory=Vec3,
                                   description=f"m/s at t=0, each component within +-{SAFE_SPEED:g}.")
    angular_velocity: float = Field(default=0.0, ge=-SAFE_SPIN, le=SAFE_SPIN,
                                    description="rad/s at t=0, positive clockwise on screen.")

    @model_validator(mode="after")
    def _speed(self) -> SourcePhysics:
        v = self.initial_velocity
        for axis in ("x", "y", "z"):
            if abs(getattr(v, axis)) > SAFE_SPEED:
                raise ValueError(f"initial_velocity.{axis}={getattr(v, axis)} m/s "
                                 f"is outside -{SAFE_SPEED:g}..{SAFE_SPEED:g}")
        return self


class SimSettings(Model):
    steps: int = Field(default=160, ge=1, le=20000, description="Simulation steps, 1 to 20000.")
    dt: float = Field(default=1 / 30, gt=0, le=0.1, description="Seconds per step (0 < dt <= 0.1).")
    substeps: int = Field(default=8, ge=1, le=64, description="Physics sub-steps per step, 1 to 64.")
    frames: int | None = Field(default=None, ge=2, le=20000, description="Frames sampled uniformly; null = every step (smooth real time); 16 = the paper.")
    size: int | None = Field(default=512, ge=16, le=4096, description="Longest side of the video in px; null = the photo's size.")
    gravity: bool | None = Field(default=None, description="Gravity down the image; null = from the view (side: on, top: off).")
    gravity_m_s2: float = Field(default=9.81, ge=0, le=100)
    px_per_m: float | None = Field(default=None, gt=0, le=1e6, description="Scale at the objects' depth; null = from the camera.")
    bounds: bool = Field(default=False, description="Close the frame with walls.")
    allow_leave_frame: bool = Field(default=False, description="True when the instruction wants objects to leave the picture.")
    semantics: Semantics = Field(default=Semantics.physlayer,
                                 description="physlayer (planners): our world; physgen: an imported PhysGen scene "
                                 "as PhysGen simulates it.")

    @field_validator("frames")
    @classmethod
    def _frames_fit(cls, frames: int | None, info: ValidationInfo) -> int | None:
        steps = info.data.get("steps")
        if frames is not None and steps is not None and frames > steps + 1:
            raise ValueError(f"frames={frames} is more than steps + 1 = {steps + 1} (the states there are); "
                             "lower frames or raise steps")
        return frames


class AnimationPlan(Model):
    version: str = SCHEMA_VERSION
    instruction: str = Field(default="", max_length=2000)
    task_type: TaskType
    targets: list[str] = Field(min_length=1, max_length=64, description="Ids of the objects the instruction is about.")
    objects: list[ObjectPhysics] = Field(default_factory=list, max_length=256, description="Physics for every simulated object.")
    insert: InsertSpec | None = Field(default=None, description="Required when task_type is insert, else null.")
    remove: RemoveSpec | None = Field(default=None, description="Required when task_type is remove, else null.")
    control: ControlSpec | None = Field(default=None, description="Required when task_type is control, else null.")
    expectations: list[Expectation] = Field(default_factory=list, max_length=64)
    simulation: SimSettings = Field(default_factory=SimSettings)
    rationale: str = Field(default="", max_length=4000, description="One or two sentences: why these choices.")
    source_physics: list[SourcePhysics] = Field(
        default_factory=list, max_length=256,
        description="Imported scenes only (planners leave it empty): values the source states, used by the "
        "simulation instead of objects[]' friction, elasticity and initial motion.")

    @model_validator(mode="after")
    def _task_matches(self) -> AnimationPlan:
        chosen = {"insert": self.insert, "remove": self.remove, "control": self.control}
        if chosen[self.task_type] is None:
            raise ValueError(f"task_type is {self.task_type!r} but '{self.task_type}' is null; it is required")
        # Another task's part may come along: a follow-up's "also drop a ball" keeps the push
        # of the turn before. task_type names the task the instruction leads with.
        ids = [o.object_id for o in self.objects]
        dup = {i for i in ids if ids.count(i) > 1}
        if dup:
            raise ValueError(f"objects lists {sorted(dup)} more than once")
        return self

    def physics_for(self, object_id: str) -> ObjectPhysics | None:
        for o in self.objects:
            if o.object_id == object_id:
                return o
        return None
