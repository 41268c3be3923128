"""Grounding by the client's model: the photo goes out in a sampling request, the objects
come back in the planners' grounding schema (:class:`~physlayer_agent.schema.grounding.Grounding`).

When the user names no objects and the client offers sampling, ``analyze_scene`` asks the
client's model what is in the photo and segments the boxes it names, like boxes a user drew
(read by :func:`physlayer_agent.perception.grounded.grounded_hints`, as the CLI reads them);
``animate``'s sampling planner gets the photo with its prompt and may ground the same way.
The image is an MCP ``ImageContent`` part (every sampling client must accept one; whether
its model sees it is up to the client -- see docs/mcp.md).
"""

from __future__ import annotations

from typing import Any

from ..planning.vision import ImageLimits, ImagePart, encode_image

__all__ = ["SAMPLING_IMAGE", "image_content", "grounding_request", "parse_grounding"]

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
