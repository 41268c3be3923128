"""The render tool, and the video parts every result that has a video carries."""

from typing import Annotated, Any

from mcp_types import CallToolResult
from pydantic import Field

from ..errors import UserError
from .models import RenderSummary
from .resources import run_uri
from .tools_common import (
    WRITES,
    Ctx,
    RunId,
    guard,
    image_part,
    in_tx,
    link_part,
    stage_fn,
    state_of,
    text_part,
    tool_result,
)
from .work import Span, run_stage

__all__ = ["register", "render_summary", "render_content", "do_render"]


def render_summary(run: Any, rep: Any) -> RenderSummary:
    res = {}
    for key, rel in (("video", "video.mp4"), ("gif", "preview.gif"), ("sheet", "sheet.png"), ("report", "render.json")):
        if run.exists(rel):
            res[key] = run_uri(run.id, rel)
    report_dict = rep.model_dump(mode="json") if hasattr(rep, "model_dump") else dict(rep or {})
    return RenderSummary(run_id=run.id, video_uri=run_uri(run.id, "video.mp4"), resources=res, report=report_dict)


async def do_render(ctx: Ctx, run: Any, size: int | None, gif: bool, frames: bool, span: Span) -> RenderSummary:
    render_run = stage_fn("synthesis", "render_run")
    opts = stage_fn("synthesis", "RenderOptions")(size=size, gif=gif, frames_png=frames)
    rep = await run_stage(ctx, state_of(ctx).limiter(), in_tx(run, "render", render_run), run, opts, span=span)
    return render_summary(run, rep)


def render_content(run: Any, summary: RenderSummary) -> list:
    """A link to the video (and GIF), its 512 KiB parts, and the keyframe sheet as a picture."""
    from .previews import thumbnail
    from .resources import part_uris

    out = [link_part(summary.video_uri, f"{run.id}/video.mp4", "video/mp4", "The rendered video (H.264).")]
    for rel in ("video.mp4", "preview.gif"):
        parts = part_uris(run.id, rel, run.file(rel).stat().st_size) if run.exists(rel) else []
        for i, uri in enumerate(parts):  # a client whose transport caps one message reads these
            out.append(
                link_part(
                    uri,
                    f"{run.id}/{rel} part {i + 1} of {len(parts)}",
                    "application/octet-stream",
                    f"{rel} bytes from {i * 512 * 1024}; concatenate the parts in order",
                )
            )
    if "gif" in summary.resources:
        out.append(link_part(summary.resources["gif"], f"{run.id}/preview.gif", "image/gif", "The animation as a GIF."))
    if run.exists("sheet.png"):
        data, mime = thumbnail(run.file("sheet.png"), max_side=768)
        out.append(image_part(data, mime))
    return out


@guard
async def render(
    ctx: Ctx,
    run_id: RunId,
    size: Annotated[
        int | None, Field(default=None, ge=16, le=4096, description="Longest side in px; null = the plan's.")
    ] = None,
    gif: Annotated[bool, Field(default=True, description="Also write preview.gif.")] = True,
    frames: Annotated[bool, Field(default=False, description="Also write frames/*.png.")] = False,
) -> Annotated[CallToolResult, RenderSummary]:
    state = state_of(ctx)
    run = state.runs.get(run_id)
    if size is not None:
        state.limits.check_count("size", size, state.limits.max_video_size)
    if not run.exists("trajectory.json"):
        raise UserError(f"run {run_id!r} has no trajectory.json; call simulate first")
    summary = await do_render(ctx, run, size, gif, frames, Span(0, 1))
    return tool_result(
        summary, [text_part(f"rendered run {run.id}: {summary.video_uri}"), *render_content(run, summary)]
    )


def register(app: Any) -> None:
    app.tool(
        annotations=WRITES,
        description=(
            "Render a simulated run: composite the moving layers over the inpainted background with relighting and "
            "shadows, encode an H.264 video (and a GIF). Returns a resource link to the video and a keyframe picture."
        ),
    )(render)
