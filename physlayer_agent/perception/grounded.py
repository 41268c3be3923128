"""What a vision model named (a :class:`~physlayer_agent.schema.grounding.Grounding`) as
perception's hints: objects to segment like user boxes, surfaces as ``planner`` surfaces.

One function for every caller -- the CLI and Python ``animate`` (``pipeline``), and the MCP
server's ``analyze_scene`` and ``animate`` (client sampling) -- so a grounded box is read the
same way everywhere: clipped to the photo (a model's box may overhang it), dropped when
nothing of it is left, labels kept unique. What the user named stays the override: their
objects come first, and their surfaces outrank ``planner`` ones where both describe one
(perception's order of trust, ``surfaces.py``).

>>> from physlayer_agent.schema.grounding import Grounding
>>> g = Grounding.model_validate({"objects": [{"label": "cup", "box": {"x0": -20, "y0": 10, "x1": 90, "y1": 500}}],
...                               "surfaces": [{"label": "table top", "kind": "table",
...                                             "box": {"x0": 0, "y0": 380, "x1": 700, "y1": 420}}]})
>>> found = grounded_hints(g, 600, 400)
>>> found.objects[0].box, found.surfaces[0].box, found.surfaces[0].source
((0.0, 10.0, 90.0, 400.0), (0.0, 380.0, 600.0, 400.0), 'planner')
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from .options import AnalyzeOptions, ObjectHint
from .surfaces import SurfaceHint

__all__ = ["GroundedHints", "grounded_hints", "with_grounding"]

MIN_SIDE = 2.0  # px: a box thinner than this after clipping holds nothing to segment


@dataclass
class GroundedHints:
    objects: list[ObjectHint] = field(default_factory=list)
    surfaces: list[SurfaceHint] = field(default_factory=list)


def _clipped(box: Any, width: int, height: int) -> tuple[float, float, float, float] | None:
    x0, x1 = sorted(min(max(v, 0.0), float(width)) for v in (box.x0, box.x1))
    y0, y1 = sorted(min(max(v, 0.0), float(height)) for v in (box.y0, box.y1))
    return (x0, y0, x1, y1) if x1 - x0 >= MIN_SIDE and y1 - y0 >= MIN_SIDE else None


def _object(o: Any, width: int, height: int) -> ObjectHint | None:
    if o.box is not None:
        box = _clipped(o.box, width, height)
        return ObjectHint(label=o.label, box=box) if box is not None else None
    if o.point is not None and 0 <= o.point.x < width and 0 <= o.point.y < height:
        return ObjectHint(label=o.label, point=(float(o.point.x), float(o.point.y)))
    return None


def grounded_hints(grounding: Any, width: int, height: int) -> GroundedHints:
    """The grounding's objects and surfaces as hints for a ``width`` x ``height`` photo."""
    out = GroundedHints()
    seen: set[str] = set()
    for o in grounding.objects:
        hint = _object(o, width, height) if o.label not in seen else None
        if hint is not None:
            out.objects.append(hint)
            seen.add(o.label)
    for s in grounding.surfaces:
        box = _clipped(s.box, width, height)
        if box is not None:  # the kind in the label, so perception files it as a table, a shelf...
            label = s.label if str(s.kind) in s.label.lower() else f"{s.kind} ({s.label})"
            out.surfaces.append(SurfaceHint(label=label, box=box, source="planner"))
    return out


def with_grounding(options: AnalyzeOptions | None, grounding: Any, width: int, height: int) -> AnalyzeOptions:
    """``options`` with the grounded objects added after the user's own (a grounded label the
    user already named is left out) and the grounded surfaces after the user's."""
    base = options or AnalyzeOptions()
    found = grounded_hints(grounding, width, height)
    taken = {h.label for h in base.objects}
    objects = [*base.objects, *(h for h in found.objects if h.label not in taken)]
    return replace(base, objects=objects, surfaces=[*base.surfaces, *found.surfaces])
