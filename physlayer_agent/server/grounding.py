"""Grounding by the client's model: the photo goes out in a sampling request, the objects
come back in the planners' grounding schema (:class:`~physlayer_agent.schema.grounding.Grounding`).

When the user names no objects and the client offers sampling, ``analyze_scene`` asks the
client's model what is in the photo and segments the boxes it names, like boxes a user drew;
``animate``'s sampling planner gets the photo with its prompt and may ground the same way.
The image is an MCP ``ImageContent`` part (every sampling client must accept one; whether
its model sees it is up to the client -- see docs/mcp.md).
"""

from __future__ import annotations

from typing import Any

from ..planning.vision import ImageLimits, ImagePart, encode_image
from .models import ObjectHint

__all__ = ["SAMPLING_IMAGE", "image_content", "grounding_request", "parse_grounding", "grounded_hints",
           "grounded_surfaces"]

# No MCP limit on images exists; 1568 px is what Claude models take without rescaling, and a
# few MB keeps one message under the transports' caps once base64 adds a third.
SAMPLING_IMAGE = ImageLimits(max_side=1568, max_bytes=3 * 1024 * 1024)

PROMPT = """Look at the attached photo and name the objects in it that someone could ask to move, and the \
surfaces they stand on. Reply with JSON only, one object: {"objects": [{"label": "white coffee cup", "box": \
{"x0": 0, "y0": 0, "x1": 10, "y1": 10}, "material": "ceramic"}], "surfaces": [{"label": "table top", "kind": "table", \
"box": {"x0": 0, "y0": 0, "x1": 10, "y1": 10}}]}. Labels are short noun phrases; boxes are tight, in the ORIGINAL \
photo's pixels ($width x $height; the attachment is $sent_width x $sent_height, so scale what you read off it by \
$width/$sent_width); kind is floor, table, shelf or wall. At most 16 objects, most prominent first."""


def image_content(part: ImagePart) -> Any:
    from mcp_types import ImageContent

    return ImageContent(type="image", data=part.b64(), mime_type=part.mime)


def photo_part(rgb: Any) -> ImagePart:
    """The photo (an RGB array or a path) as it goes to the client's model."""
    return encode_image(rgb, SAMPLING_IMAGE)


def grounding_request(rgb: Any) -> tuple[str, list[Any]]:
    """(system prompt, sampling messages) asking the client's model to ground the photo."""
    from string import Template

    from mcp_types import SamplingMessage, TextContent

    part = photo_part(rgb)
    w, h = part.source_size
    text = Template(PROMPT).substitute(width=w, height=h, sent_width=part.width, sent_height=part.height)
    message = SamplingMessage(role="user", content=[image_content(part), TextContent(type="text", text=text)])
    return "You ground objects in photos for a physics animation tool. Reply with JSON only.", [message]


def _json(text: str) -> Any:
    """The JSON object in a reply, read as the agent loop reads one (bare, fenced, or the
    outermost braces); None when there is none."""
    from ..planning.loop import parse_reply

    try:
        return parse_reply(text)
    except ValueError:  # json.JSONDecodeError is a ValueError
        return None


def parse_grounding(text: str) -> Any:
    """The reply's Grounding (bare, or a plan's ``grounding``), or None when it has none."""
    from pydantic import ValidationError

    from ..schema.grounding import Grounding

    data = _json(text)
    if isinstance(data, dict) and isinstance(data.get("grounding"), dict):
        data = data["grounding"]
    if not isinstance(data, dict) or not ({"objects", "surfaces"} & data.keys()):
        return None
    try:
        grounding = Grounding.model_validate({k: data.get(k) or [] for k in ("objects", "surfaces")})
    except ValidationError:
        return None
    return None if grounding.empty() else grounding


def grounded_hints(grounding: Any, width: int, height: int) -> list[ObjectHint]:
    """The grounded objects as user hints, boxes clipped to the photo (a model's box may
    overhang it); objects left with no area are dropped, labels kept unique."""
    from ..schema.common import Box
    from .models import Point

    hints: list[ObjectHint] = []
    seen: set[str] = set()
    for o in grounding.objects:
        if o.label in seen:
            continue
        if o.box is not None:
            b = o.box
            x0, x1 = sorted((min(max(b.x0, 0.0), float(width)), min(max(b.x1, 0.0), float(width))))
            y0, y1 = sorted((min(max(b.y0, 0.0), float(height)), min(max(b.y1, 0.0), float(height))))
            if x1 - x0 < 2 or y1 - y0 < 2:
                continue
            hints.append(ObjectHint(label=o.label, box=Box(x0=x0, y0=y0, x1=x1, y1=y1)))
        elif o.point is not None and 0 <= o.point.x < width and 0 <= o.point.y < height:
            hints.append(ObjectHint(label=o.label, point=Point(x=o.point.x, y=o.point.y)))
        else:
            continue
        seen.add(o.label)
    return hints


def grounded_surfaces(grounding: Any, width: int, height: int) -> list:
    """The grounded surfaces as perception's ``planner`` surfaces, boxes clipped to the photo."""
    from ..perception.surfaces import SurfaceHint as StageSurface

    out = []
    for s in grounding.surfaces:
        b = s.box
        x0, x1 = min(max(b.x0, 0.0), float(width)), min(max(b.x1, 0.0), float(width))
        y0, y1 = min(max(b.y0, 0.0), float(height)), min(max(b.y1, 0.0), float(height))
        if x1 - x0 >= 2 and y1 - y0 >= 2:
            label = s.label if str(s.kind) in s.label.lower() else f"{s.kind} ({s.label})"
            out.append(StageSurface(label=label, box=(x0, y0, x1, y1), source="planner"))
    return out
