"""Canonical JSON Schemas (Draft 2020-12) of the contract models, by name.

The committed files under ``schema/json/`` are generated from here
(``python -m physlayer_agent.schema.registry``); a test fails when they drift.
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import BaseModel

__all__ = ["MODELS", "DIALECT", "model_for", "json_schema", "schema_names", "write_schema_files"]

DIALECT = "https://json-schema.org/draft/2020-12/schema"
ID_BASE = "https://physlayer.dev/schema/"


def _models() -> dict[str, type[BaseModel]]:
    from .checks import CheckReport
    from .grounding import GroundedPlan
    from .plan import AnimationPlan
    from .scene import Scene
    from .trajectory import Trajectory

    models: dict[str, type[BaseModel]] = {
        "scene": Scene,
        "plan": AnimationPlan,
        "trajectory": Trajectory,
        "checks": CheckReport,
        "grounded_plan": GroundedPlan,
    }
    try:  # the render report is part of the vocabulary once rendering defines it
        from .render import RenderReport

        models["render"] = RenderReport
    except ImportError:
        pass
    return models


MODELS: dict[str, type[BaseModel]] = _models()


def schema_names() -> list[str]:
    return list(MODELS)


def model_for(name: str) -> type[BaseModel]:
    try:
        return MODELS[name]
    except KeyError:
        from ..errors import UserError

        raise UserError(f"unknown schema {name!r}; known: {', '.join(MODELS)}") from None


@cache
def _schema(name: str) -> str:
    model = model_for(name)
    body = model.model_json_schema(mode="validation")
    out = {"$schema": DIALECT, "$id": f"{ID_BASE}{name}.json"}
    out.update(body)
    return json.dumps(out, sort_keys=False)


def json_schema(name: str) -> dict[str, Any]:
    """The canonical schema of ``name`` (a fresh copy; callers may mutate it)."""
    return json.loads(_schema(name))


def committed_schema(name: str) -> dict[str, Any]:
    """The schema file shipped in the package (what clients see)."""
    text = resources.files("physlayer_agent.schema").joinpath("json", f"{name}.json").read_text()
    return json.loads(text)


def write_schema_files(folder: Path | None = None) -> list[Path]:
    folder = folder or Path(__file__).with_name("json")
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name in MODELS:
        p = folder / f"{name}.json"
        p.write_text(json.dumps(json_schema(name), indent=2) + "\n")
        written.append(p)
    return written


if __name__ == "__main__":
    for p in write_schema_files():
        print(p)
