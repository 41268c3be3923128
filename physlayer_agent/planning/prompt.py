"""Prompt rendering: a compact scene summary plus the versioned templates in ``prompts/``.

Templates are plain ``string.Template`` files (``$name`` placeholders) so no template engine
is needed at run time; ``PROMPT_VERSION`` names the set and goes into every transcript line
and replay key, so a template edit shows up as a new version, not a silent change.

>>> from physlayer_agent.schema.wire import wire_schema
>>> PROMPT_VERSION
'v1'
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cache
from importlib import resources
from string import Template
from typing import Any

from ..schema.plan import ELASTICITY_RANGE, FRICTION_RANGE, MASS_RANGE, SimSettings
from ..schema.scene import Scene
from ..schema.wire import WireSchema
from .vision import ImagePart

__all__ = [
    "PROMPT_VERSION",
    "Message",
    "scene_summary",
    "render_messages",
    "render_repair",
    "messages_hash",
    "template",
    "MAX_FEEDBACK",
]

from ..prompts import PROMPT_VERSION  # noqa: E402  (prompts/ ships as physlayer_agent.prompts)

MAX_FEEDBACK = 12  # problems fed back per attempt; more only drown the useful ones
# Providers whose API enforces the schema natively; the rest get it in the prompt text.
NATIVE_SCHEMA = {"openai", "anthropic", "gemini"}


@dataclass(frozen=True)
class Message:
    role: str  # system | user | assistant
    content: str
    images: tuple[ImagePart, ...] = ()  # sent with the text by providers that see images

    def to_dict(self) -> dict[str, Any]:
        """Text and a description of each image (size, digest): what transcripts and replay
        keys hold. Providers build their own wire form with the image bytes."""
        d: dict[str, Any] = {"role": self.role, "content": self.content}
        if self.images:
            d["images"] = [i.describe() for i in self.images]
        return d


@cache
def template(name: str, version: str = PROMPT_VERSION) -> Template:
    text = resources.files("physlayer_agent.prompts").joinpath(f"{name}_{version}.txt").read_text(encoding="utf-8")
    return Template(text)


def _r(x: float) -> float | int:
    x = round(float(x), 3)
    return int(x) if x == int(x) else x


def scene_summary(scene: Scene) -> dict[str, Any]:
    """What a planner needs to know about the photo, nothing it does not (no file paths)."""
    objs = []
    for o in scene.objects:
        d: dict[str, Any] = {
            "id": o.id,
            "label": o.label,
            "box": [_r(o.box.x0), _r(o.box.y0), _r(o.box.x1), _r(o.box.y1)],
            "centroid": [_r(o.centroid.x), _r(o.centroid.y)],
            "depth": _r(o.depth),
            "layer": o.layer,
            "movable": o.movable,
        }
        for key in ("material", "color", "shape"):
            if getattr(o, key):
                d[key] = getattr(o, key)
        objs.append(d)
    supports = [
        {"id": s.id, "kind": s.kind, "from": [_r(s.segment.a.x), _r(s.segment.a.y)], "to": [_r(s.segment.b.x), _r(s.segment.b.y)]}
        for s in scene.surfaces
    ]
    return {
        "image": {"width": scene.image.width, "height": scene.image.height},
        "view": scene.view,
        "camera": {"focal_px": _r(scene.camera.focal_px), "horizon_row": _r(scene.camera.horizon_row)},
        "depth_units": scene.depth_units,
        "objects": objs,
        "supports": supports,
        "layers": [{"index": l.index, "depth": [_r(l.depth_min), _r(l.depth_max)], "objects": l.object_ids} for l in scene.layers],
    }


def summary_json(summary: dict[str, Any]) -> str:
    """One line per key and per list item: readable in review, cheap in tokens."""
    lines = []
    for i, (k, v) in enumerate(summary.items()):
        comma = "," if i < len(summary) - 1 else ""
        if isinstance(v, list) and v:
            items = ",\n".join("  " + json.dumps(x, ensure_ascii=False) for x in v)
            lines.append(f' {json.dumps(k)}: [\n{items}\n ]{comma}')
        else:
            lines.append(f" {json.dumps(k)}: {json.dumps(v, ensure_ascii=False)}{comma}")
    return "{\n" + "\n".join(lines) + "\n}"


def _range(r: tuple[float, float]) -> str:
    return f"{_r(r[0])} to {_r(r[1])}"


def render_messages(scene: Scene, instruction: str, wire: WireSchema, image: ImagePart | None = None,
                    ground: bool = False) -> list[Message]:
    """The base prompt: a system message (task + rules [+ schema]) and a user message.

    ``image``: the photo, attached to the user message for a provider that sees images.
    ``ground``: ask the reply to also name the objects and surfaces it sees (the user gave
    none); the text for both lives in its own templates, so prompts without them are
    unchanged (and so are their recordings)."""
    sim = SimSettings()
    if wire.provider in NATIVE_SCHEMA:
        schema_block = template("structured").substitute(schema_name=wire.name)
    else:
        schema_block = template("schema").substitute(
            schema_name=wire.name, schema_json=json.dumps(wire.schema, separators=(",", ":"), sort_keys=True)
        )
    scale = (
        f"Near an object at depth d, about {_r(scene.camera.focal_px)}/d image px is one metre."
        if scene.depth_units == "m"
        else "Depth is relative (not metres): keep depth changes to a fraction of an object's depth."
    )
    system = template("plan").substitute(
        scale_hint=scale,
        mass_range=_range(MASS_RANGE),
        friction_range=_range(FRICTION_RANGE),
        elasticity_range=_range(ELASTICITY_RANGE),
        steps=sim.steps,
        dt=_r(sim.dt),
        view=scene.view,
        gravity_note=("gravity pulls down the image" if scene.view == "side"
                      else "seen from above, no gravity in the image plane"),
        schema_block=schema_block,
    )
    user = template("scene").substitute(
        depth_units=scene.depth_units,
        scene_json=summary_json(scene_summary(scene)),
        instruction_json=json.dumps(instruction, ensure_ascii=False),
    )
    if image is not None:
        w0, h0 = image.source_size
        user = template("photo").substitute(width=w0, height=h0, sent_width=image.width, sent_height=image.height) + user
    if ground:
        size = {"width": scene.image.width, "height": scene.image.height}
        user = user.rstrip() + "\n\n" + template("grounding").substitute(size)
    images = (image,) if image is not None else ()
    return [Message("system", system.rstrip() + "\n"), Message("user", user.rstrip() + "\n", images)]


def render_repair(
    base: list[Message], last_reply: str, problems: Iterable[dict[str, Any]], attempt: int, max_attempts: int, stage: str
) -> list[Message]:
    """Base prompt + the last reply + its problems; never the whole history."""
    probs = list(problems)
    shown = probs[:MAX_FEEDBACK]
    lines = "\n".join(json.dumps(_compact(p), ensure_ascii=False, default=str) for p in shown)
    if len(probs) > len(shown):
        lines += f"\n(and {len(probs) - len(shown)} more of the same kinds)"
    note = {
        "parse": "It was not a JSON object.",
        "schema": "It did not match the schema or the scene.",
        "physics": "It was valid, but simulating it broke the physics checks.",
    }.get(stage, "")
    text = template("repair").substitute(attempt=attempt, max_attempts=max_attempts, stage_note=note, problems=lines)
    return [*base, Message("assistant", last_reply), Message("user", text.rstrip() + "\n")]


def _compact(p: dict[str, Any]) -> dict[str, Any]:
    out = {"loc": p.get("loc", "/"), "msg": p.get("msg", "")}
    if p.get("observed") is not None:
        out["observed"] = p["observed"]
    if p.get("allowed"):
        out["allowed"] = p["allowed"]
    return out


def messages_hash(messages: Iterable[Message]) -> str:
    data = json.dumps([m.to_dict() for m in messages], sort_keys=True, ensure_ascii=False)
    return hashlib.sha256(data.encode("utf-8")).hexdigest()
