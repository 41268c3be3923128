"""Every stage as a tool. Tools pass run ids; results are summaries, previews and resource links.

One module per concern registers its tools: :mod:`.tools_scene` (analyze, segment, depth,
layers), :mod:`.tools_plan` (schema, validate), :mod:`.tools_physics` (simulate),
:mod:`.tools_render` (render) and :mod:`.tools_animate` (the whole loop) and
:mod:`.tools_refine` (a follow-up on a run). They reach the
server's state through the SDK's lifespan context (:data:`.tools_common.Ctx`).
"""

from __future__ import annotations

from typing import Any

from .tools_common import client_message

__all__ = ["register_tools", "client_message"]


def register_tools(app: Any) -> None:
    from . import tools_animate, tools_physics, tools_plan, tools_refine, tools_render, tools_scene

    for module in (tools_scene, tools_plan, tools_physics, tools_render, tools_animate, tools_refine):
        module.register(app)
