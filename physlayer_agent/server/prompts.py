"""The prompts: ``animate-photo`` (drive the tools step by step) and ``animate-object`` (one object of a run)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from mcp.server.mcpserver import MCPServer

__all__ = ["register_prompts", "ANIMATE_PHOTO", "ANIMATE_OBJECT"]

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


ANIMATE_OBJECT = """\
In PhysLayer run {run_id}, animate the object {object}: "{instruction}".

1. Read physlayer://runs/{run_id}/scene.json (or look at physlayer://runs/{run_id}/sheet.png)
   to see where {object} is, what it rests on, and its depth layer.
2. Call `animate` with `run_id` = "{run_id}" and an instruction that names {object}
   (the server may ask you or the user which object, where it is, or what to do when the
   physics checks keep failing -- answer from what you see).
3. Give back the video link (physlayer://runs/{run_id}/video.mp4) and say what happens.
"""


def register_prompts(app: MCPServer) -> None:
    @app.prompt(name="animate-photo", title="Animate a photo with physics",
                description="Guide through analyze_scene -> validate_plan -> simulate -> render for one instruction.")
    def animate_photo(image: str, instruction: str) -> str:
        note = "; it plans with the server's provider, or with your model through sampling"
        return ANIMATE_PHOTO.format(image=image.strip()[:1000], instruction=instruction.strip()[:2000], planner_note=note)

    @app.prompt(name="animate-object", title="Animate one object of an analyzed run",
                description="Animate one object of a run (run_id and object complete from the server's runs).")
    def animate_object(run_id: str, object: str, instruction: str = "push it to the left") -> str:
        return ANIMATE_OBJECT.format(run_id=run_id.strip()[:64], object=object.strip()[:200],
                                     instruction=instruction.strip()[:2000])
