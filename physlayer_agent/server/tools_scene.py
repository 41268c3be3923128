"""Scene tools: analyze_scene, segment_object, estimate_depth, build_layers."""

from typing import Annotated, Any, Literal

from mcp.server.mcpserver import Resolve
from mcp_types import CallToolResult, CreateMessageResult
from pydantic import Field

from ..errors import UserError
from ..schema.common import Box
from .analysis import analyze_photo, reanalyze
from .models import DepthSummary, LayersResult, LayerSummary, ObjectHint, ObjectSummary, Point, SceneSummary
from .resources import run_uri
from .summaries import scene_summary, scene_text
from .tools_common import (
    WRITES,
    Ctx,
    Hints,
    ImageB64,
    ImagePath,
    RunId,
    Surfaces,
    client_samples,
    guard,
    hints_from,
    image_part,
    load_scene,
    state_of,
    text_part,
    tool_result,
)
from .work import Span, report

__all__ = ["register", "preview"]

View = Annotated[
    Literal["side", "top"] | None,
    Field(default=None, description=("side: gravity down the image; top: looking down at a table; null (default): "
                                      "side unless an object lies inside another's outline and would drop through "
                                      "it seen from the side (the scene's view_source says which and why).")),
]
HorizonRow = Annotated[
    float | None,
    Field(default=None, ge=-100000, le=100000, description=("Known horizon row in image px; null = estimate.")),
]


def preview(run: Any, scene: Any) -> list:
    from .previews import thumbnail

    for rel in (scene.files.sheet, scene.image.path):
        if rel and run.exists(rel):
            data, mime = thumbnail(run.file(rel))
            return [image_part(data, mime)]
    return []


async def ground_objects(ctx: Ctx, image: str | None = None, image_base64: str | None = None,
                         objects: list | None = None, ground: str = "auto") -> Any:
    """Resolver: with no objects given, ask the client's model (sampling, the photo attached)
    to name the objects in the photo; nothing when objects are given or sampling is off."""
    from mcp.server.mcpserver import Sample

    from ..imageio import decode_image
    from .analysis import image_input
    from .grounding import grounding_request

    if objects or ground == "off" or not client_samples(ctx):
        return None
    state = state_of(ctx)
    try:
        _, img = image_input(state, image, image_base64)
        system, messages = grounding_request(decode_image(img.data, "rgb", max_pixels=state.limits.max_image_pixels))
    except Exception:  # the tool body reports the same problem cleanly
        return None
    return Sample(messages, system_prompt=system, max_tokens=2048, temperature=0.0,
                  metadata={"purpose": "physlayer grounding"})


def grounded_objects(ctx: Any, reply: Any, image: str | None, image_base64: str | None) -> tuple[list, list]:
    """The objects and surfaces the client's model named, as hints (none when its reply holds
    no grounding; read by perception's ``grounded_hints``, as the CLI reads them); its surfaces
    are ``planner`` surfaces, below any the user gave."""
    from ..perception.grounded import grounded_hints
    from .analysis import image_input
    from .grounding import parse_grounding
    from .tools_animate import sample_text

    grounding = parse_grounding(sample_text(reply)) if reply is not None else None
    if grounding is None:
        return [], []
    _, img = image_input(state_of(ctx), image, image_base64)
    found = grounded_hints(grounding, img.width, img.height)
    return found.objects, found.surfaces


@guard
async def analyze_scene(
    ctx: Ctx,
    grounded: Annotated[CreateMessageResult | None, Resolve(ground_objects)],
    image: ImagePath = None, image_base64: ImageB64 = None, objects: Hints = None,
    view: View = None, horizon_row: HorizonRow = None, surfaces: Surfaces = None,
    ground: Annotated[Literal["auto", "off"], Field(default="auto", description=(
        "auto: with no objects given, ask your model (sampling, the photo attached) to name the objects; "
        "off: automatic proposals only."))] = "auto",
) -> Annotated[CallToolResult, SceneSummary]:
    await report(ctx, 0.0, "analyze: starting")
    hints, named = (list(objects), []) if objects else grounded_objects(ctx, grounded, image, image_base64)
    run, scene = await analyze_photo(ctx, image, image_base64, hints, view, Span(0.0, 1.0), horizon_row,
                                     surfaces=[*(surfaces or []), *named])
    summary = scene_summary(run, scene, "next: get_plan_schema, then validate_plan with a plan for this run")
    if not objects:
        summary.grounded = [h.label for h in hints]
    return tool_result(summary, [text_part(scene_text(summary)), *preview(run, scene)])


@guard
async def segment_object(
    ctx: Ctx,
    run_id: RunId,
    label: Annotated[
        str, Field(min_length=1, max_length=200, description="What it is; the object id is made from it.")
    ],
    box: Annotated[Box | None, Field(default=None, description="{x0, y0, x1, y1} in image px.")] = None,
    point: Annotated[Point | None, Field(default=None, description="A click on the object, image px.")] = None,
    replace: Annotated[
        str | None,
        Field(
            default=None,
            max_length=64,
            description=("Id of an object this one replaces (default: the object with the same label, if any)."),
        ),
    ] = None,
    movable: Annotated[
        bool | None, Field(default=None, description="False for a fixed support such as a table.")
    ] = None,
) -> Annotated[CallToolResult, ObjectSummary]:
    run = state_of(ctx).runs.get(run_id)
    scene = load_scene(run)
    hint = ObjectHint(label=label, box=box, point=point, movable=movable)
    if replace is not None and replace not in scene.object_ids:
        raise UserError(
            f"replace={replace!r}: no such object in run {run_id!r}; objects: {', '.join(scene.object_ids) or 'none'}"
        )
    keep = [h for o, h in zip(scene.objects, hints_from(scene), strict=True) if o.id != replace and o.label != label]
    scene = await reanalyze(ctx, run, scene, [*keep, hint])
    obj = [o for o in scene.objects if o.label == label][-1]
    summary = next(o for o in scene_summary(run, scene, "").objects if o.id == obj.id)
    content = [
        text_part(
            f"{obj.id} '{obj.label}': {obj.area_px} px, depth {obj.depth:.3g}, layer {obj.layer}; "
            f"run {run.id} now has {len(scene.objects)} object(s)"
        )
    ]
    content += _mask_overlay(run, scene, obj)
    return tool_result(summary, content)


@guard
async def estimate_depth(
    ctx: Ctx,
    run_id: RunId,
    depth_file: Annotated[
        str | None,
        Field(
            default=None,
            max_length=4096,
            description=("A depth map file under the roots (.npy float, or 16-bit .png)."),
        ),
    ] = None,
    horizon_row: Annotated[
        float | None, Field(default=None, ge=-100000, le=100000, description=("Known horizon row in image px."))
    ] = None,
) -> Annotated[CallToolResult, DepthSummary]:
    import numpy as np

    from .previews import depth_preview, thumbnail

    state = state_of(ctx)
    run = state.runs.get(run_id)
    scene = load_scene(run)
    src = state.roots.resolve(depth_file, "depth_file") if depth_file else None
    scene = await reanalyze(ctx, run, scene, hints_from(scene), horizon_row, src)
    depth = np.load(run.file(scene.files.depth), allow_pickle=False)
    finite = depth[np.isfinite(depth)]
    data, mime = thumbnail(depth_preview(run, scene.files.depth))
    stats = (float(finite.min()), float(np.median(finite)), float(finite.max())) if finite.size else (0.0, 0.0, 0.0)
    summary = DepthSummary(
        run_id=run.id,
        source=scene.depth_source,
        units=scene.depth_units,
        min=stats[0],
        median=stats[1],
        max=stats[2],
        objects={o.id: o.depth for o in scene.objects},
        preview_uri=run_uri(run.id, "depth_preview.png"),
    )
    head = f"depth {summary.min:.3g}..{summary.max:.3g} {summary.units} ({summary.source})"
    return tool_result(summary, [text_part(head), image_part(data, mime)])


@guard
async def build_layers(
    ctx: Ctx,
    run_id: RunId,
    count: Annotated[
        int | None, Field(default=None, ge=1, le=8, description=("Number of layers; null = from the object count."))
    ] = None,
) -> LayersResult:
    run = state_of(ctx).runs.get(run_id)
    scene = load_scene(run)
    before = {o.id: o.layer for o in scene.objects}
    scene = _relayer(scene, count)
    with run.transaction("layering", wait=0, command="mcp build_layers"):
        run.write_json("scene.json", scene, stage="layering")
    layers = [
        LayerSummary(index=l.index, depth_min=l.depth_min, depth_max=l.depth_max, object_ids=l.object_ids)
        for l in scene.layers
    ]
    return LayersResult(
        run_id=run.id, layers=layers, changed=[o.id for o in scene.objects if before.get(o.id) != o.layer]
    )


def register(app: Any) -> None:
    app.tool(
        annotations=WRITES,
        description=(
            "Analyze a photo: segment the objects, estimate depth, split into depth layers, find supports, inpaint the "
            "background. Give the image as a path under the server's roots or as base64. Ground the objects yourself "
            "when "
            "you can see the photo: objects=[{label, box:{x0,y0,x1,y1}} or {label, point:{x,y}}]. Returns a run id, "
            "the "
            "objects (ids, boxes, depths, layers) and a preview picture."
        ),
    )(analyze_scene)
    app.tool(
        annotations=WRITES,
        description=(
            "Add or re-segment one object in a run from a box or a point (image px). Replaces the object with the same "
            "label (or the one named by replace); depths, layers, supports and the background are redone to match. "
            "Returns the object and a picture of its mask over the photo."
        ),
    )(segment_object)
    app.tool(
        annotations=WRITES,
        description=(
            "(Re-)estimate the depth map of a run: from a depth file (npy float or 16-bit PNG in mm, under the "
            "roots) or "
            "from the ground-plane geometry (optionally with a known horizon row). Object depths, layers and "
            "supports are "
            "updated with it. Returns depth statistics and a colour preview (near = warm)."
        ),
    )(estimate_depth)
    app.tool(
        annotations=WRITES,
        description=(
            "Split a run's objects into depth layers (L = clamp(ceil(N/2), 1, 8), boundaries from the object depths); "
            "objects collide only within their layer. Optionally force a number of layers. Updates scene.json."
        ),
    )(build_layers)


def _relayer(scene: Any, count: int | None = None) -> Any:
    """Scene with layers rebuilt from its objects' depths (physics reads them from here)."""
    from ..layering import assign_layers

    layers = assign_layers({o.id: o.depth for o in scene.objects}, count)
    where = {oid: l.index for l in layers for oid in l.object_ids}
    data = scene.model_dump()
    data["layers"] = [l.model_dump() for l in layers]
    for o in data["objects"]:
        o["layer"] = where.get(o["id"], 0)
    return type(scene).model_validate(data)


def _mask_overlay(run: Any, scene: Any, obj: Any) -> list:
    """The object's mask tinted over the photo, as image content."""
    import cv2
    import numpy as np

    from ..imageio import read_image

    try:
        img = cv2.cvtColor(read_image(run.file(scene.image.path), "rgb", exif=False), cv2.COLOR_RGB2BGR)
        mask = read_image(run.file(obj.mask), "gray", exif=False)
    except UserError:
        return []
    if mask.shape != img.shape[:2]:
        return []
    tint = img.copy()
    tint[mask > 127] = (0.5 * tint[mask > 127] + 0.5 * np.array([40, 40, 220])).astype(np.uint8)
    s = 512 / max(img.shape[:2])
    if s < 1:
        tint = cv2.resize(tint, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
    ok, buf = cv2.imencode(".jpg", tint, [cv2.IMWRITE_JPEG_QUALITY, 85])
    return [image_part(buf.tobytes(), "image/jpeg")] if ok else []
