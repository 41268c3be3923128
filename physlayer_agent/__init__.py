"""PhysLayer: animate a still photo with real physics from one sentence.

The pipeline flows one way: perception -> layering -> planning -> physics -> synthesis
(the render stage). Every arrow is a model from :mod:`physlayer_agent.schema`, written to a run folder.

The stage functions and the main models are exported here, and imported only when first
used (PEP 562), so ``import physlayer_agent`` and ``physlayer --help`` stay fast:

>>> import physlayer_agent as pl
>>> sorted(n for n in pl.__all__ if n.islower() and not n.startswith("_"))
['analyze', 'animate', 'plan', 'render', 'simulate']
>>> pl.AnimationPlan.__name__
'AnimationPlan'
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

# name -> (module, attribute); one line per public name, read by __getattr__ and __dir__.
_EXPORTS: dict[str, tuple[str, str]] = {
    # the stages, each on a run folder
    "analyze": (".perception.scene_builder", "analyze"),
    "plan": (".planning", "plan_run"),
    "simulate": (".physics", "simulate_run"),
    "render": (".synthesis", "render_run"),
    "animate": (".pipeline", "animate"),
    # their options and results
    "AnalyzeOptions": (".perception.options", "AnalyzeOptions"),
    "ObjectHint": (".perception.options", "ObjectHint"),
    "RenderOptions": (".synthesis", "RenderOptions"),
    "PlanResult": (".planning", "PlanResult"),
    "SimulationResult": (".physics", "SimulationResult"),
    "AnimateSummary": (".pipeline", "AnimateSummary"),
    "RunDir": (".rundir", "RunDir"),
    # the contract models
    "Scene": (".schema.scene", "Scene"),
    "AnimationPlan": (".schema.plan", "AnimationPlan"),
    "Trajectory": (".schema.trajectory", "Trajectory"),
    "CheckReport": (".schema.checks", "CheckReport"),
    "RenderReport": (".schema.render", "RenderReport"),
    # errors a caller catches
    "PhysLayerError": (".errors", "PhysLayerError"),
    "UserError": (".errors", "UserError"),
    "PhysicsCheckFailed": (".errors", "PhysicsCheckFailed"),
}

__all__ = [  # a literal list, so linters see what the TYPE_CHECKING imports are for
    "__version__",
    "analyze", "plan", "simulate", "render", "animate",
    "AnalyzeOptions", "ObjectHint", "RenderOptions", "PlanResult", "SimulationResult", "AnimateSummary", "RunDir",
    "Scene", "AnimationPlan", "Trajectory", "CheckReport", "RenderReport",
    "PhysLayerError", "UserError", "PhysicsCheckFailed",
]

if TYPE_CHECKING:  # for type checkers and IDEs; at run time __getattr__ imports on demand
    from .errors import PhysicsCheckFailed, PhysLayerError, UserError
    from .perception.options import AnalyzeOptions, ObjectHint
    from .perception.scene_builder import analyze
    from .physics import SimulationResult
    from .physics import simulate_run as simulate
    from .pipeline import AnimateSummary, animate
    from .planning import PlanResult
    from .planning import plan_run as plan
    from .rundir import RunDir
    from .schema.checks import CheckReport
    from .schema.plan import AnimationPlan
    from .schema.render import RenderReport
    from .schema.scene import Scene
    from .schema.trajectory import Trajectory
    from .synthesis import RenderOptions
    from .synthesis import render_run as render


def __getattr__(name: str) -> Any:
    try:
        module, attr = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module, __name__), attr)
    globals()[name] = value  # the next lookup is a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
