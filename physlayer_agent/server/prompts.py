"""The ``animate-photo`` prompt: how an assistant should drive the tools, step by step."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from mcp.server.mcpserver import MCPServer

__all__ = ["register_prompts", "ANIMATE_PHOTO"]

ANIMATE_PHOTO = """\
Animate the photo {image} so that: "{instruction}".

Use the PhysLayer tools; they pass run ids, not arrays.

1. Look at the photo. Call `analyze_scene` with `image` = "{image}" and, for every object
   the instruction is about (and what it rests on), an entry in `objects` with its `label`
   and a `box` {{x0, y0, x1, y1}} in image pixels (x right, y down) -- you can see the photo,
   so ground the objects yourself. The result lists object ids, depths and layers, and shows
   a preview: check that the masks cover the right things. Fix one with `segment_object`.
2. Read the plan schema with `get_plan_schema` (or the resource physlayer://schemas/plan.json).
   Write an AnimationPlan: task_type insert | remove | control; targets by object id;
   mass 0.1-10 kg, friction 0.1-1.0, elasticity 0.1-0.9 per object; forces in N,
   impulses in N*s, velocities in m/s, with y pointing DOWN the image.
3. Call `validate_plan` with the plan and the run id. Fix every problem it lists
   (each names the field, the value and the allowed range) until it is valid.
4. Call `simulate` with the run id. If `passed` is false, each violation has a hint naming
   the plan field to change: change it, validate again, simulate again (at most 3 times).
5. Call `render` with the run id. It returns a keyframe picture and a link to the video
   (physlayer://runs/<run_id>/video.mp4). Describe what happens and give the link.

Shortcut: `animate` with the image and the instruction runs the whole loop (with retries)
in one call{planner_note}.
"""


def register_prompts(app: MCPServer) -> None:
    @app.prompt(name="animate-photo", title="Animate a photo with physics",
                description="Guide through analyze_scene -> validate_plan -> simulate -> render for one instruction.")
    def animate_photo(image: str, instruction: str) -> str:
        note = "; it plans with the server's provider, or with your model through sampling"
        return ANIMATE_PHOTO.format(image=image.strip()[:1000], instruction=instruction.strip()[:2000], planner_note=note)
