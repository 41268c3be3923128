"""The contract every stage speaks: pydantic models, their JSON Schemas, wire schemas."""

from __future__ import annotations

from .checks import CheckName, CheckReport, Violation
from .common import SCHEMA_VERSION, Box, Model, Segment, Vec2, Vec3
from .plan import (
    ELASTICITY_RANGE,
    FRICTION_RANGE,
    MASS_RANGE,
    Action,
    ActionKind,
    AnimationPlan,
    ControlSpec,
    Expectation,
    ExpectKind,
    InsertSpec,
    ObjectPhysics,
    Primitive,
    RemoveSpec,
    SimSettings,
    SpriteKind,
    TaskType,
)
from .scene import (
    Camera,
    ImageInfo,
    Layer,
    Light,
    ObjectSource,
    Scene,
    SceneFiles,
    SceneObject,
    SettleAction,
    SettleRepair,
    SettleReport,
    Support,
    SupportKind,
    Surface,
    SurfaceSource,
    View,
)
from .trajectory import CollisionEvent, Frame, ObjectState, Track, Trajectory

__all__ = [
    "SCHEMA_VERSION", "Model", "Vec2", "Vec3", "Box", "Segment",
    "Scene", "SceneObject", "Camera", "ImageInfo", "Layer", "Light", "ObjectSource", "SceneFiles", "Support", "SupportKind", "View",
    "Surface", "SurfaceSource", "SettleAction", "SettleRepair", "SettleReport",
    "AnimationPlan", "TaskType", "ObjectPhysics", "Action", "ActionKind", "InsertSpec", "RemoveSpec", "ControlSpec",
    "Expectation", "ExpectKind", "SimSettings", "SpriteKind", "Primitive", "MASS_RANGE", "FRICTION_RANGE", "ELASTICITY_RANGE",
    "Trajectory", "Track", "Frame", "ObjectState", "CollisionEvent",
    "CheckReport", "CheckName", "Violation",
]
