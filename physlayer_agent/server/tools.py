"""Every stage as a tool. Tools pass run ids; results are summaries, previews and resource links.

No ``from __future__ import annotations`` here: the SDK builds each tool's input and output
schema from its real annotations, and the tools are closures over the server state.

Every tool is wrapped by :func:`_guard`: a :class:`UserError` (bad input, named field and
allowed range) becomes an ``isError`` result with that message; anything unexpected is
logged with its traceback and also becomes an ``isError`` result that says what failed, so
no input can take the server down.
"""

import base64
import functools
import hashlib
import json
import logging
import re
import threading
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError

from ..errors import InvalidPlan, PhysLayerError, UserError
from ..schema.common import Box
from .models import (
    AnimateResult,
    DepthSummary,
    LayersResult,
    LayerSummary,
    ObjectHint,
    ObjectSummary,
    Point,
    ProblemOut,
    RenderSummary,
    SceneSummary,
    SchemaResult,
    SimulationSummary,
    SurfaceHint,
    TrackSummary,
    ValidationResult,
)
from .resources import run_uri, schema_uri
from .work import Cancelled, Span, report, run_stage

__all__ = ["register_tools"]

log = logging.getLogger("physlayer.server")

RunId = Annotated[str, Field(min_length=1, max_length=64, description="A run id from analyze_scene.")]
ImagePath = Annotated[str | None, Field(default=None, max_length=4096, description="Path of a photo under the server's roots (relative paths resolve against the first root).")]
ImageB64 = Annotated[str | None, Field(default=None, description="The photo's file bytes in base64 (or a data: URL), instead of a path.")]
Hints = Annotated[list[ObjectHint] | None, Field(default=None, max_length=64, description="Objects you can see: label plus a box, a point (image px, x right, y down) or a mask file of the photo's size.")]
Surfaces = Annotated[list[SurfaceHint] | None, Field(
    default=None, max_length=64,
    description="Surfaces you can see (shelf, table, floor, wall) by box; they win over detected ones.")]
Provider = Literal["canonical", "openai", "anthropic", "gemini", "json"]


# What a CLI message calls a flag is a parameter here (a client has no command line).
_FLAGS = {"--object": "objects", "--horizon": "horizon_row", "--depth-model": "the server's depth model",
          "--depth": "depth_file", "--max-pixels": "the server's pixel limit", "--frames": "simulation.frames",
          "--steps": "simulation.steps", "--size": "size", "--view": "view", "--provider": "the server's provider",
          "--max-attempts": "max_attempts", "--wait": "a later call"}
_FLAG = re.compile("|".join(sorted(map(re.escape, _FLAGS), key=len, reverse=True)) + r"(?![A-Za-z-])")
MAX_MESSAGE = 2000


def client_message(text: str) -> str:
    """A stage's message as a client should read it: parameter names, bounded length."""
    text = _FLAG.sub(lambda m: _FLAGS[m.group(0)], text)
    if len(text) > MAX_MESSAGE:
        text = text[: MAX_MESSAGE - 60] + f"... (message cut; {len(text)} characters)"
    return text


def _check_text(value: Any, where: str = "") -> None:
    """JSON can carry lone surrogates ("\\udcff") that no file or log can hold: refuse them by name."""
    if isinstance(value, str):
        try:
            value.encode("utf-8")
        except UnicodeEncodeError as e:
            raise UserError(f"{where or 'argument'}: not valid UTF-8 (character {e.start} of {len(value)}); "
                            "allowed: UTF-8 text") from None
    elif isinstance(value, dict):
        for k, v in value.items():
            _check_text(v, f"{where}.{k}" if where else str(k))
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _check_text(v, f"{where}[{i}]")
    elif hasattr(value, "model_dump") and not hasattr(value, "session"):
        _check_text(value.model_dump(), where)


def _guard(fn, roots=None):
    name = fn.__name__

    @functools.wraps(fn)
    async def wrapper(*args, **kwargs):
        from mcp.server.mcpserver.exceptions import ToolError
        from mcp.shared.exceptions import MCPError

        from ..roots import using_roots

        try:
            _check_text(kwargs)
            if roots is None:
                return await fn(*args, **kwargs)
            with using_roots(roots):  # every file a stage reads in this call is confined to them
                return await fn(*args, **kwargs)
        except (ToolError, MCPError):
            raise
        except InvalidPlan as e:
            raise ToolError(client_message(str(e))) from None
        except UserError as e:
            raise ToolError(client_message(str(e))) from None
        except RecursionError:
            raise ToolError("input is nested too deeply; allowed: at most 64 levels of JSON nesting") from None
        except ValidationError as e:
            from ..schema.validate import pydantic_problems

            probs = "; ".join(str(p) for p in pydantic_problems(e)[:8])
            raise ToolError(client_message(f"invalid input: {probs}")) from None
        except Cancelled as e:
            raise ToolError(str(e)) from None
        except PhysLayerError as e:
            raise ToolError(client_message(str(e))) from None
        except MemoryError:
            raise ToolError("ran out of memory; use a smaller image or fewer steps/frames") from None
        except Exception as e:  # a bug: keep the traceback in the server log, tell the client what failed
            log.exception("tool %s failed", name)
            raise ToolError(f"internal error ({type(e).__name__}: {str(e)[:300]}); the server is still running. "
                            "This is a bug in PhysLayer; the server log has the traceback.") from e

    return wrapper


def _text(text: str):
    from mcp_types import TextContent

    return TextContent(type="text", text=text)


def _image(data: bytes, mime: str):
    from mcp_types import ImageContent

    return ImageContent(type="image", data=base64.b64encode(data).decode("ascii"), mime_type=mime)


def _link(uri: str, name: str, mime: str, description: str | None = None):
    from mcp_types import ResourceLink

    return ResourceLink(type="resource_link", uri=uri, name=name, mime_type=mime, description=description)


def _result(model, content: list):
    from mcp_types import CallToolResult

    data = model.model_dump(mode="json", by_alias=True)
    return CallToolResult(content=[*content, _text(json.dumps(data, indent=1, default=str))], structured_content=data)


def _stage(module: str, attr: str):
    """Import a stage function on first use; a clear error while the stage is missing."""
    import importlib

    try:
        mod = importlib.import_module(f"physlayer_agent.{module}")
    except ImportError as e:
        raise PhysLayerError(f"the {module} stage is not available in this installation ({e})") from None
    fn = getattr(mod, attr, None)
    if fn is None:
        raise PhysLayerError(f"the {module} stage has no {attr}() in this installation")
    return fn


# -- summaries ------------------------------------------------------------------------------

def _scene_summary(run, scene, next_hint: str) -> SceneSummary:
    objs = [ObjectSummary(id=o.id, label=o.label, box=o.box, area_px=o.area_px, centroid=o.centroid, depth=o.depth,
                          layer=o.layer, movable=o.movable, material=o.material, source=str(o.source), score=o.score,
                          mask_uri=run_uri(run.id, o.mask)) for o in scene.objects]
    layers = [LayerSummary(index=l.index, depth_min=l.depth_min, depth_max=l.depth_max, object_ids=l.object_ids) for l in scene.layers]
    res = {"scene": run_uri(run.id, "scene.json"), "image": run_uri(run.id, "image.png")}
    for key, rel in (("background", scene.files.background), ("sheet", scene.files.sheet), ("albedo", scene.files.albedo)):
        if rel and run.exists(rel):
            res[key] = run_uri(run.id, rel)
    if run.exists(scene.files.depth):
        res["depth_preview"] = run_uri(run.id, "depth_preview.png")
    return SceneSummary(run_id=run.id, width=scene.image.width, height=scene.image.height, view=str(scene.view),
                        depth_source=scene.depth_source, depth_units=scene.depth_units, horizon_row=scene.camera.horizon_row,
                        focal_px=scene.camera.focal_px, objects=objs, layers=layers,
                        supports=[f"{s.id} ({s.kind}, {s.source})" for s in scene.surfaces],
                        settle=settle_line(scene), resources=res, next=next_hint)


def settle_line(scene) -> str | None:
    from ..perception.settle import settle_summary

    return settle_summary(scene.settle)


def _scene_text(s: SceneSummary) -> str:
    lines = [f"run {s.run_id}: {s.width}x{s.height} px, {s.view} view, {len(s.objects)} object(s), {len(s.layers)} layer(s)"]
    for o in s.objects:
        b = o.box
        lines.append(f"- {o.id} '{o.label}' box ({b.x0:.0f},{b.y0:.0f})-({b.x1:.0f},{b.y1:.0f}) depth {o.depth:.3g} "
                     f"layer {o.layer}{'' if o.movable else ' static'}{f' {o.material}' if o.material else ''}")
    lines.append(s.next)
    return "\n".join(lines)


def _sim_summary(run, traj, report_) -> SimulationSummary:
    import math

    tracks = []
    for t in traj.tracks:
        path = [st for f in traj.frames for st in f.objects if st.id == t.id]
        if path:
            a, b = path[0], path[-1]
            start, end = {"x": a.x, "y": a.y}, {"x": b.x, "y": b.y}
            vmax = max(math.hypot(s.vx, s.vy) for s in path)
            ang, sc = b.angle, b.scale
        else:
            start = end = {"x": t.origin.x, "y": t.origin.y}
            vmax, ang, sc = 0.0, 0.0, 1.0
        tracks.append(TrackSummary(id=t.id, removed=t.removed, start=start, end=end,
                                   distance_px=math.hypot(end["x"] - start["x"], end["y"] - start["y"]),
                                   max_speed_px_s=vmax, final_angle_rad=ang, final_scale=sc))
    duration = traj.frames[-1].time_s if traj.frames else 0.0
    return SimulationSummary(run_id=run.id, passed=report_.passed, violations=report_.violations, steps=traj.steps,
                             frames=len(traj.frames), duration_s=duration, fps=traj.fps, px_per_m=traj.px_per_m,
                             gravity_px_s2=traj.gravity_px_s2, tracks=tracks, collisions=len(traj.events),
                             resources={"trajectory": run_uri(run.id, "trajectory.json"), "checks": run_uri(run.id, "checks.json"),
                                        "plan": run_uri(run.id, "plan.json")})


def _sim_text(s: SimulationSummary) -> str:
    head = f"run {s.run_id}: {s.steps} steps, {s.frames} frames, {s.duration_s:.2f} s; checks {'passed' if s.passed else 'FAILED'}"
    lines = [head]
    for t in s.tracks:
        lines.append(f"- {t.id}: {'removed' if t.removed else f'moved {t.distance_px:.0f} px to ({t.end.x:.0f},{t.end.y:.0f})'}")
    for v in s.violations:
        lines.append(f"! {v.check} {v.object_id or ''} frame {v.frame}: observed {v.observed}, allowed {v.allowed}. {v.hint}")
    lines.append("next: render" if s.passed else "next: change the plan as the hints say, validate_plan, simulate again")
    return "\n".join(lines)


def _problems(problems) -> list[ProblemOut]:
    out = []
    for p in problems:
        d = p.to_dict()
        obs = d.get("observed")
        if not isinstance(obs, (bool, int, float, str, type(None))):
            obs = json.dumps(obs, default=repr)[:200]
        out.append(ProblemOut(loc=d["loc"], msg=d["msg"], observed=obs, allowed=d.get("allowed"), source=p.source))
    return out


# -- registration ---------------------------------------------------------------------------

def register_tools(app, state) -> None:  # noqa: C901 - one closure per tool reads best together
    from mcp.server.mcpserver import Context, ElicitationResult, Resolve, Sample
    from mcp_types import CallToolResult, CreateMessageResult, SamplingMessage, TextContent, ToolAnnotations

    limits = state.limits
    state.roots.max_pixels = limits.max_image_pixels
    guard = functools.partial(_guard, roots=state.roots)
    analyze_lock = threading.Lock()
    analyzed: dict[str, str] = {}  # input digest -> run id: a retried round reuses the analysis

    def check_plan_limits(plan) -> None:
        sim = plan.simulation
        limits.check_count("simulation.steps", sim.steps, limits.max_steps)
        frames = sim.frames if sim.frames is not None else sim.steps + 1
        limits.check_count("simulation.frames", frames, limits.max_frames)
        if sim.size is not None:
            limits.check_count("simulation.size", sim.size, limits.max_video_size)
        limits.check_count("objects", len(plan.objects), limits.max_objects)

    def load_scene(run):
        from ..schema.scene import Scene

        if not run.exists("scene.json"):
            raise UserError(f"run {run.id!r} has no scene.json yet; call analyze_scene first")
        return run.read_model("scene.json", Scene)

    def image_input(image: str | None, image_base64: str | None):
        from .safety import decode_base64_image, read_image_file

        if (image is None) == (image_base64 is None):
            raise UserError("give exactly one of image (a path under the roots) or image_base64 "
                            f"(roots: {state.roots.describe()})")
        if image is not None:
            path = state.roots.resolve(image, "image")
            return path, read_image_file(path, limits, "image")
        return None, decode_base64_image(image_base64, limits)

    def analyze_options(hints, view=None, horizon_row=None, depth_file=None, surfaces=None):
        """The perception stage's options from the tool's inputs (checked against the limits)."""
        from ..perception import AnalyzeOptions
        from ..perception import ObjectHint as StageHint

        hints = list(hints or [])
        limits.check_count("objects", len(hints), limits.max_objects)
        objs = []
        for h in hints:
            if h.mask is not None:
                objs.append(StageHint(label=h.label, mask=str(state.roots.resolve(h.mask, f"mask of {h.label!r}"))))
            elif h.box is not None:
                objs.append(StageHint(label=h.label, box=(h.box.x0, h.box.y0, h.box.x1, h.box.y1)))
            else:
                objs.append(StageHint(label=h.label, point=(h.point.x, h.point.y)))
        kw: dict[str, Any] = {"objects": objs, "max_pixels": limits.max_image_pixels}
        if view:
            kw["view"] = view
        if horizon_row is not None:
            kw["horizon_row"] = float(horizon_row)
        if depth_file is not None:
            kw["depth_file"] = str(depth_file)
        if surfaces:
            from ..perception.surfaces import SurfaceHint as StageSurface

            limits.check_count("surfaces", len(surfaces), limits.max_objects)
            kw["surfaces"] = [StageSurface(label=s.label, box=(s.box.x0, s.box.y0, s.box.x1, s.box.y1))
                              for s in surfaces]
        return AnalyzeOptions(**kw)

    def apply_movable(run, scene, hints):
        """Hints may mark an object as fixed (a table): record it in scene.json."""
        fixed = {h.label: h.movable for h in hints or [] if h.movable is not None}
        if not fixed:
            return scene
        data = scene.model_dump()
        for o in data["objects"]:
            if o["label"] in fixed:
                o["movable"] = fixed[o["label"]]
        scene = type(scene).model_validate(data)
        run.write_json("scene.json", scene, stage="analyze")
        return scene

    async def reanalyze(ctx, run, scene, hints, horizon_row=None, depth_file=None):
        """Run perception again on the run's own photo with new hints/depth: every artifact
        (masks, depth, layers, supports, background) stays consistent with the others."""
        if horizon_row is None and scene.camera.horizon_source == "given":
            horizon_row = scene.camera.horizon_row
        if depth_file is None and scene.depth_source == "file":
            depth_file = run.file(scene.files.depth)
        options = analyze_options(hints, str(scene.view), horizon_row, depth_file)
        analyze = _stage("perception", "analyze")

        def redo(*args, progress=None):
            return apply_movable(run, analyze(*args, progress=progress), hints)

        return await run_stage(ctx, state.limiter(), in_tx(run, "analyze", redo), str(run.file(scene.image.path)), run,
                               options)

    def in_tx(run, stage, fn):
        """``fn`` inside a transaction on ``run``, opened in the worker thread: a cancelled or
        refused call leaves the run's results as they were, and the lock is held until the
        thread really stops (a cancel returns to the client at once)."""
        def call(*args, **kwargs):
            with run.transaction(stage, wait=0, command=f"mcp {stage}"):
                return fn(*args, **kwargs)

        return call

    def hints_from(scene):
        return [ObjectHint(label=o.label, box=o.box, movable=None if o.movable else False) for o in scene.objects]

    def digest(*parts) -> str:
        h = hashlib.sha256()
        for p in parts:
            h.update(repr([o.model_dump() if hasattr(o, "model_dump") else o for o in p] if isinstance(p, list) else p).encode())
        return h.hexdigest()

    key_locks: dict[str, Any] = {}

    async def do_analyze(ctx, image, image_base64, objects, view, span: Span, horizon_row=None, reuse_key=None,
                         surfaces=None):
        """Analyze a photo into a new run. With ``reuse_key`` (animate: the whole request),
        a second round of the same request -- the sampling resolver runs again when the
        client retries -- reuses the run instead of analyzing twice. Two identical requests
        at once take turns here, so the second finds the first's run instead of racing it."""
        if reuse_key is None:
            return await analyze_once(ctx, image, image_base64, objects, view, span, horizon_row, None, surfaces)
        import anyio

        with analyze_lock:
            lock = key_locks.setdefault(reuse_key, anyio.Lock())
        try:
            async with lock:
                return await analyze_once(ctx, image, image_base64, objects, view, span, horizon_row, reuse_key,
                                          surfaces)
        finally:
            with analyze_lock:
                if not lock.locked() and lock.statistics().tasks_waiting == 0:
                    key_locks.pop(reuse_key, None)

    async def analyze_once(ctx, image, image_base64, objects, view, span: Span, horizon_row, reuse_key, surfaces=None):
        if reuse_key is not None:
            with analyze_lock:
                known = analyzed.get(reuse_key)
            if known:
                try:
                    run = state.runs.get(known)
                    if run.exists("scene.json"):
                        return run, load_scene(run)
                except UserError:
                    pass
        path, img = image_input(image, image_base64)
        options = analyze_options(objects, view, horizon_row, surfaces=surfaces)
        run = state.runs.new()
        try:
            src = path
            if src is None:  # base64: the checked bytes become a file in the run, analyze copies it
                src = run.write_bytes(f"upload{img.suffix}", img.data, stage="server")
            analyze = _stage("perception", "analyze")

            def first(*args, progress=None):
                return apply_movable(run, analyze(*args, progress=progress), objects)

            scene = await run_stage(ctx, state.limiter(), in_tx(run, "analyze", first), str(src), run, options,
                                    span=span)
        except BaseException:
            import shutil

            shutil.rmtree(run.path, ignore_errors=True)  # a failed analysis leaves no run behind
            raise
        if reuse_key is not None:
            with analyze_lock:
                analyzed[reuse_key] = run.id
                while len(analyzed) > 64:
                    analyzed.pop(next(iter(analyzed)))
        return run, scene

    def preview(run, scene):
        from .previews import thumbnail

        for rel in (scene.files.sheet, scene.image.path):
            if rel and run.exists(rel):
                data, mime = thumbnail(run.file(rel))
                return [_image(data, mime)]
        return []

    readonly = ToolAnnotations(read_only_hint=True, destructive_hint=False, idempotent_hint=True, open_world_hint=False)
    writes = ToolAnnotations(read_only_hint=False, destructive_hint=False, idempotent_hint=False, open_world_hint=False)

    # -- analyze_scene ------------------------------------------------------------------------
    @app.tool(annotations=writes, description=(
        "Analyze a photo: segment the objects, estimate depth, split into depth layers, find supports, inpaint the "
        "background. Give the image as a path under the server's roots or as base64. Ground the objects yourself when "
        "you can see the photo: objects=[{label, box:{x0,y0,x1,y1}} or {label, point:{x,y}}]. Returns a run id, the objects (ids, "
        "boxes, depths, layers) and a preview picture."))
    @guard
    async def analyze_scene(ctx: Context, image: ImagePath = None, image_base64: ImageB64 = None, objects: Hints = None,
                            view: Annotated[Literal["side", "top"] | None, Field(default=None, description="side (default): gravity down the image; top: looking down at a table.")] = None,
                            horizon_row: Annotated[float | None, Field(default=None, ge=-100000, le=100000, description="Known horizon row in image px; null = estimate.")] = None,
                            surfaces: Surfaces = None,
                            ) -> Annotated[CallToolResult, SceneSummary]:
        await report(ctx, 0.0, "analyze: starting")
        run, scene = await do_analyze(ctx, image, image_base64, objects, view, Span(0.0, 1.0), horizon_row,
                                      surfaces=surfaces)
        summary = _scene_summary(run, scene, "next: get_plan_schema, then validate_plan with a plan for this run")
        return _result(summary, [_text(_scene_text(summary)), *preview(run, scene)])

    # -- segment_object -------------------------------------------------------------------------
    @app.tool(annotations=writes, description=(
        "Add or re-segment one object in a run from a box or a point (image px). Replaces the object with the same "
        "label (or the one named by replace); depths, layers, supports and the background are redone to match. "
        "Returns the object and a picture of its mask over the photo."))
    @guard
    async def segment_object(ctx: Context, run_id: RunId,
                             label: Annotated[str, Field(min_length=1, max_length=200, description="What it is; the object id is made from it.")],
                             box: Annotated[Box | None, Field(default=None, description="{x0, y0, x1, y1} in image px.")] = None,
                             point: Annotated[Point | None, Field(default=None, description="A click on the object, image px.")] = None,
                             replace: Annotated[str | None, Field(default=None, max_length=64, description="Id of an object this one replaces (default: the object with the same label, if any).")] = None,
                             movable: Annotated[bool | None, Field(default=None, description="False for a fixed support such as a table.")] = None,
                             ) -> Annotated[CallToolResult, ObjectSummary]:
        run = state.runs.get(run_id)
        scene = load_scene(run)
        hint = ObjectHint(label=label, box=box, point=point, movable=movable)
        if replace is not None and replace not in scene.object_ids:
            raise UserError(f"replace={replace!r}: no such object in run {run_id!r}; objects: {', '.join(scene.object_ids) or 'none'}")
        keep = [h for o, h in zip(scene.objects, hints_from(scene)) if o.id != replace and o.label != label]
        scene = await reanalyze(ctx, run, scene, [*keep, hint])
        obj = [o for o in scene.objects if o.label == label][-1]
        summary = next(o for o in _scene_summary(run, scene, "").objects if o.id == obj.id)
        content = [_text(f"{obj.id} '{obj.label}': {obj.area_px} px, depth {obj.depth:.3g}, layer {obj.layer}; "
                         f"run {run.id} now has {len(scene.objects)} object(s)")]
        content += _mask_overlay(run, scene, obj)
        return _result(summary, content)

    # -- estimate_depth -------------------------------------------------------------------------
    @app.tool(annotations=writes, description=(
        "(Re-)estimate the depth map of a run: from a depth file (npy float or 16-bit PNG in mm, under the roots) or "
        "from the ground-plane geometry (optionally with a known horizon row). Object depths, layers and supports are "
        "updated with it. Returns depth statistics and a colour preview (near = warm)."))
    @guard
    async def estimate_depth(ctx: Context, run_id: RunId,
                             depth_file: Annotated[str | None, Field(default=None, max_length=4096, description="A depth map file under the roots (.npy float, or 16-bit .png).")] = None,
                             horizon_row: Annotated[float | None, Field(default=None, ge=-100000, le=100000, description="Known horizon row in image px.")] = None,
                             ) -> Annotated[CallToolResult, DepthSummary]:
        import numpy as np

        from .previews import depth_preview, thumbnail

        run = state.runs.get(run_id)
        scene = load_scene(run)
        src = state.roots.resolve(depth_file, "depth_file") if depth_file else None
        scene = await reanalyze(ctx, run, scene, hints_from(scene), horizon_row, src)
        depth = np.load(run.file(scene.files.depth), allow_pickle=False)
        finite = depth[np.isfinite(depth)]
        out = depth_preview(run, scene.files.depth)
        data, mime = thumbnail(out)
        summary = DepthSummary(run_id=run.id, source=scene.depth_source, units=scene.depth_units,
                               min=float(finite.min()) if finite.size else 0.0, median=float(np.median(finite)) if finite.size else 0.0,
                               max=float(finite.max()) if finite.size else 0.0, objects={o.id: o.depth for o in scene.objects},
                               preview_uri=run_uri(run.id, "depth_preview.png"))
        return _result(summary, [_text(f"depth {summary.min:.3g}..{summary.max:.3g} {summary.units} ({summary.source})"), _image(data, mime)])

    # -- build_layers ---------------------------------------------------------------------------
    @app.tool(annotations=writes, description=(
        "Split a run's objects into depth layers (L = clamp(ceil(N/2), 1, 8), boundaries from the object depths); "
        "objects collide only within their layer. Optionally force a number of layers. Updates scene.json."))
    @guard
    async def build_layers(ctx: Context, run_id: RunId,
                           count: Annotated[int | None, Field(default=None, ge=1, le=8, description="Number of layers; null = from the object count.")] = None,
                           ) -> LayersResult:
        run = state.runs.get(run_id)
        scene = load_scene(run)
        before = {o.id: o.layer for o in scene.objects}
        scene = _relayer(scene, count)
        with run.transaction("layering", wait=0, command="mcp build_layers"):
            run.write_json("scene.json", scene, stage="layering")
        return LayersResult(run_id=run.id, layers=[LayerSummary(index=l.index, depth_min=l.depth_min, depth_max=l.depth_max,
                                                                object_ids=l.object_ids) for l in scene.layers],
                            changed=[o.id for o in scene.objects if before.get(o.id) != o.layer])

    # -- get_plan_schema ------------------------------------------------------------------------
    @app.tool(annotations=readonly, description=(
        "The JSON Schema of an AnimationPlan (or another contract document): canonical (Draft 2020-12, with ranges) or "
        "the wire form a provider's structured output accepts (closed objects, all fields required, ranges in the "
        "descriptions). Also readable as physlayer://schemas/<name>.json."))
    @guard
    async def get_plan_schema(form: Annotated[Provider, Field(default="canonical")] = "canonical",
                              name: Annotated[Literal["plan", "scene", "trajectory", "checks", "render"], Field(default="plan")] = "plan",
                              ) -> SchemaResult:
        schema, stripped = _schema_payload(name, form)
        return SchemaResult(name=name, form=form, schema=schema, stripped=stripped, uri=schema_uri(name))

    # -- validate_plan --------------------------------------------------------------------------
    @app.tool(annotations=writes, description=(
        "Validate an AnimationPlan: JSON Schema (every error with a JSON pointer), model rules, this server's limits, "
        "and -- with run_id -- object ids and positions against the run's scene. A valid plan is saved as the run's "
        "plan.json (save=false to only check). Each problem names the field, the value and what is allowed."))
    @guard
    async def validate_plan(plan: Annotated[dict[str, Any], Field(description="The AnimationPlan as a JSON object.")],
                            run_id: Annotated[str | None, Field(default=None, max_length=64)] = None,
                            save: bool = True) -> ValidationResult:
        from ..schema.validate import validate_plan as check
        from ..schema.wire import normalize_reply

        run = state.runs.get(run_id) if run_id else None
        scene = load_scene(run) if run else None
        if len(json.dumps(plan, default=str)) > 1_000_000:
            raise UserError("plan is over 1 MB of JSON; a plan is a few kB")
        good, problems = check(normalize_reply(plan), scene)
        problems = list(problems) + server_problems(plan, run)
        if problems:
            good = None
        saved = None
        if good is not None and run is not None and save:
            with run.transaction("plan", wait=0, command="mcp validate_plan"):
                run.write_json("plan.json", good, stage="plan")
            saved = run_uri(run.id, "plan.json")
        return ValidationResult(valid=good is not None, task_type=str(good.task_type) if good else None,
                                targets=list(good.targets) if good else [], problems=_problems(problems), saved=saved)

    def server_problems(plan, run) -> list:
        """This server's limits and roots, reported with the plan's other problems in one pass."""
        from ..errors import Problem
        from ..roots import current_roots

        out = []
        sim = plan.get("simulation") if isinstance(plan, dict) else None
        sim = sim if isinstance(sim, dict) else {}
        for key, limit in (("steps", limits.max_steps), ("frames", limits.max_frames), ("size", limits.max_video_size)):
            v = sim.get(key)
            if isinstance(v, int) and not isinstance(v, bool) and v > limit:
                out.append(Problem(f"/simulation/{key}", f"over this server's limit of {limit}", v, f"at most {limit}",
                                   "server"))
        objs = plan.get("objects") if isinstance(plan, dict) else None
        if isinstance(objs, list) and len(objs) > limits.max_objects:
            out.append(Problem("/objects", f"{len(objs)} objects", len(objs), f"at most {limits.max_objects}",
                               "server"))
        ins = plan.get("insert") if isinstance(plan, dict) else None
        f = ins.get("image_file") if isinstance(ins, dict) else None
        if f is not None:
            try:
                current_roots().resolve(f, "insert.image_file", relative_to=[run.path] if run else [])
            except UserError as e:
                out.append(Problem("/insert/image_file", str(e).split(": ", 1)[-1], None,
                                   f"a file under the server's roots ({state.roots.describe()})", "server"))
        return out

    # -- simulate -------------------------------------------------------------------------------
    def parse_plan(run, scene, plan):
        from ..schema.validate import validate_plan as check
        from ..schema.wire import normalize_reply

        if plan is None:
            if not run.exists("plan.json"):
                raise UserError(f"run {run.id!r} has no plan.json; pass plan, or call validate_plan with run_id first")
            plan = run.read_json("plan.json")
        good, problems = check(normalize_reply(plan), scene)
        problems = list(problems) + server_problems(plan, run)
        if problems:
            raise InvalidPlan(problems, source="plan")
        check_plan_limits(good)
        return good

    @app.tool(annotations=writes, description=(
        "Simulate a run's plan with layered rigid-body physics (pymunk) and run the physics checks. Uses the given plan "
        "(validated and saved) or the run's plan.json. Returns per-object motion and the check report; each violation "
        "has a hint naming the plan field to change."))
    @guard
    async def simulate(ctx: Context, run_id: RunId,
                       plan: Annotated[dict[str, Any] | None, Field(default=None, description="An AnimationPlan; null = the run's plan.json.")] = None,
                       ) -> SimulationSummary:
        run = state.runs.get(run_id)
        scene = load_scene(run)
        good = parse_plan(run, scene, plan)
        simulate_run = _stage("physics", "simulate_run")

        def plan_and_simulate(good, progress=None):
            run.write_json("plan.json", good, stage="plan")
            return simulate_run(run, good, progress=progress)

        traj, rep = await run_stage(ctx, state.limiter(), in_tx(run, "simulate", plan_and_simulate), good)
        summary = _sim_summary(run, traj, rep)
        return summary

    # -- render ---------------------------------------------------------------------------------
    async def do_render(ctx, run, size, gif, frames, span):
        render_run = _stage("render", "render_run")
        opts = _stage("render", "RenderOptions")(size=size, gif=gif, frames_png=frames)
        rep = await run_stage(ctx, state.limiter(), in_tx(run, "render", render_run), run, opts, span=span)
        res = {}
        for key, rel in (("video", "video.mp4"), ("gif", "preview.gif"), ("sheet", "sheet.png"), ("report", "render.json")):
            if run.exists(rel):
                res[key] = run_uri(run.id, rel)
        report_dict = rep.model_dump(mode="json") if hasattr(rep, "model_dump") else {}
        return RenderSummary(run_id=run.id, video_uri=run_uri(run.id, "video.mp4"), resources=res, report=report_dict)

    def render_content(run, summary: RenderSummary) -> list:
        from .previews import thumbnail
        from .resources import part_uris

        out = [_link(summary.video_uri, f"{run.id}/video.mp4", "video/mp4", "The rendered video (H.264).")]
        for rel in ("video.mp4", "preview.gif"):
            parts = part_uris(run.id, rel, run.file(rel).stat().st_size) if run.exists(rel) else []
            for i, uri in enumerate(parts):  # a client whose transport caps one message reads these
                out.append(_link(uri, f"{run.id}/{rel} part {i + 1} of {len(parts)}", "application/octet-stream",
                                 f"{rel} bytes from {i * 512 * 1024}; concatenate the parts in order"))
        if "gif" in summary.resources:
            out.append(_link(summary.resources["gif"], f"{run.id}/preview.gif", "image/gif", "The animation as a GIF."))
        if run.exists("sheet.png"):
            data, mime = thumbnail(run.file("sheet.png"), max_side=768)
            out.append(_image(data, mime))
        return out

    @app.tool(annotations=writes, description=(
        "Render a simulated run: composite the moving layers over the inpainted background with relighting and "
        "shadows, encode an H.264 video (and a GIF). Returns a resource link to the video and a keyframe picture."))
    @guard
    async def render(ctx: Context, run_id: RunId,
                     size: Annotated[int | None, Field(default=None, ge=16, le=4096, description="Longest side in px; null = the plan's.")] = None,
                     gif: Annotated[bool, Field(default=True, description="Also write preview.gif.")] = True,
                     frames: Annotated[bool, Field(default=False, description="Also write frames/*.png.")] = False,
                     ) -> Annotated[CallToolResult, RenderSummary]:
        run = state.runs.get(run_id)
        if size is not None:
            limits.check_count("size", size, limits.max_video_size)
        if not run.exists("trajectory.json"):
            raise UserError(f"run {run_id!r} has no trajectory.json; call simulate first")
        summary = await do_render(ctx, run, size, gif, frames, Span(0, 1))
        return _result(summary, [_text(f"rendered run {run.id}: {summary.video_uri}"), *render_content(run, summary)])

    # -- animate --------------------------------------------------------------------------------
    def client_samples(ctx) -> bool:
        caps = ctx.client_capabilities
        return caps is not None and caps.sampling is not None

    def wants_sampling(ctx, planner) -> bool:
        if planner == "sampling":
            return True
        return planner == "auto" and state.config.provider == "offline" and client_samples(ctx)

    def first_messages(scene, instruction):
        """What the planning loop sends on its first attempt (the wire schema travels in the prompt)."""
        from ..planning.prompt import render_messages
        from ..schema.wire import wire_schema

        return render_messages(scene, instruction, wire_schema("plan", "json"))

    def to_sampling(messages):
        system = "\n\n".join(m.content for m in messages if m.role == "system") or None
        turns = [SamplingMessage(role=m.role, content=TextContent(type="text", text=m.content))
                 for m in messages if m.role in ("user", "assistant")]
        return system, turns

    async def request_run(ctx, instruction, image, image_base64, run_id, objects, view):
        """(run, scene) a resolver reasons about: the given run, or the photo analyzed once per
        request -- keyed by the request as sent, so the questions, the sampling round, the
        retried rounds of the 2026-07-28 protocol and the tool body share one analysis."""
        if run_id:
            run = state.runs.get(run_id)
            return run, load_scene(run)
        hints = [ObjectHint.model_validate(o) if isinstance(o, dict) else o for o in objects or []]
        key = digest(image, image_base64, hints, view, instruction)
        return await do_analyze(ctx, image, image_base64, hints, view, Span(0.0, 0.4), reuse_key=key)

    def offline_plans(ctx, planner) -> bool:
        auto_offline = planner == "auto" and state.config.provider == "offline" and not client_samples(ctx)
        return planner == "offline" or auto_offline

    async def ask_user(ctx: Context, instruction: str, image: str | None = None, image_base64: str | None = None,
                       run_id: str | None = None, objects: list | None = None, view: str | None = None,
                       planner: str = "auto"):
        """Resolver: the question a person would ask before animating, when the client can answer."""
        from .elicitation import can_elicit, question_for

        if not can_elicit(ctx):
            return None
        try:
            _, scene = await request_run(ctx, instruction, image, image_base64, run_id, objects, view)
        except Exception:  # the tool body reports the same problem cleanly
            return None
        q = question_for(scene, instruction.strip(), task_questions=offline_plans(ctx, planner))
        return q.elicit() if q is not None else None

    async def clarify(ctx: Context, answer: Annotated[ElicitationResult[Any], Resolve(ask_user)], instruction: str,
                      image: str | None = None, image_base64: str | None = None, run_id: str | None = None,
                      objects: list | None = None, view: str | None = None, planner: str = "auto"):
        """Resolver: what the answer changes (a Clarification; nothing when nothing was asked)."""
        from .elicitation import Clarification, answer_question, can_elicit, question_for

        text = instruction.strip()
        if not can_elicit(ctx) or getattr(answer, "data", "asked") is None:
            return Clarification(text)
        try:
            _, scene = await request_run(ctx, instruction, image, image_base64, run_id, objects, view)
        except Exception:
            return Clarification(text)
        q = question_for(scene, text, task_questions=offline_plans(ctx, planner))
        return answer_question(q, answer, scene, text)

    async def sample_plan(ctx: Context, clarified: Annotated[Any, Resolve(clarify)], instruction: str,
                          image: str | None = None, image_base64: str | None = None,
                          run_id: str | None = None, objects: list | None = None, view: str | None = None,
                          planner: str = "auto"):
        """Resolver: ask the client's model for the first plan when that is the planner to use.

        The scene must exist to write the prompt, so an image is analyzed here (with the object
        the user pointed at, if asked); the body and later rounds reuse that run.
        """
        if not wants_sampling(ctx, planner) or not client_samples(ctx):
            return None
        try:
            run, scene = await request_run(ctx, instruction, image, image_base64, run_id, objects, view)
            scene = await ensure_hint(ctx, run, scene, clarified.hint)
            system, turns = to_sampling(first_messages(scene, clarified.instruction))
        except Exception:  # the tool body reports the same problem cleanly
            return None
        return Sample(turns, system_prompt=system, max_tokens=4096, temperature=0.0,
                      metadata={"purpose": "physlayer animation plan"})

    async def ensure_hint(ctx, run, scene, hint):
        """An existing run with the object the user pointed at (analyzed once)."""
        if hint is None or any(o.label == hint.label for o in scene.objects):
            return scene
        return await reanalyze(ctx, run, scene, [*hints_from(scene), hint])

    def sampling_provider(ctx, sampled):
        """A planning provider whose first reply is the resolver's sample. Later replies
        (retries after a failed check) sample again mid-call where the protocol allows it
        (<= 2025-11-25); on 2026-07-28 there is one sample per call, so it stops there."""
        from mcp_types.version import is_version_at_least

        from ..planning.providers.base import ProviderError
        from ..planning.providers.callable import CallableProvider

        first = [_sample_text(sampled)]
        legacy = not is_version_at_least(ctx.protocol_version or "2025-11-25", "2026-07-28")

        def complete(messages):
            if first:
                return first.pop()
            if not legacy:
                raise ProviderError("client sampling gives one reply per call on this protocol version")
            import anyio.from_thread

            from ..planning.prompt import Message

            system, turns = to_sampling([Message(m["role"], m["content"]) for m in messages])

            async def ask():
                import warnings

                from mcp.shared.exceptions import MCPDeprecationWarning

                with warnings.catch_warnings():  # deprecated in 2026-07-28, still the legacy way mid-call
                    warnings.simplefilter("ignore", MCPDeprecationWarning)
                    return await ctx.session.create_message(turns, max_tokens=4096, system_prompt=system, temperature=0.0)

            return _sample_text(anyio.from_thread.run(ask))

        return CallableProvider(complete, name="sampling")

    @app.tool(annotations=writes, description=(
        "The whole loop in one call: photo (path or base64, or an existing run_id) + one sentence -> analysis, a plan "
        "(from the server's provider, your model through sampling, or the offline planner), physics with checks and "
        "retries, and the rendered video (a resource link) with a keyframe picture."))
    @guard
    async def animate(ctx: Context,
                      instruction: Annotated[str, Field(min_length=1, max_length=2000, description="What should happen, e.g. 'push the cup off the table'.")],
                      sampled: Annotated[CreateMessageResult | None, Resolve(sample_plan)],
                      clarified: Annotated[Any, Resolve(clarify)],
                      image: ImagePath = None, image_base64: ImageB64 = None,
                      run_id: Annotated[str | None, Field(default=None, max_length=64, description="Reuse an analyzed run instead of an image.")] = None,
                      objects: Hints = None,
                      view: Annotated[Literal["side", "top"] | None, Field(default=None)] = None,
                      planner: Annotated[Literal["auto", "provider", "sampling", "offline"], Field(default="auto", description="auto: the server's provider if configured, else your model via sampling if you support it, else offline.")] = "auto",
                      max_attempts: Annotated[int, Field(default=3, ge=1, le=5)] = 3,
                      render_video: Annotated[bool, Field(default=True, description="Render the video when a plan exists.")] = True,
                      on_checks_failed: Annotated[Literal["ask", "keep", "leave_frame", "slower"], Field(
                          default="ask", description="When the physics checks still fail after the retries: ask the "
                          "user (where the client and protocol allow; else the result lists the choices), keep the "
                          "best attempt, let objects leave the frame, or try slower.")] = "ask",
                      ) -> Annotated[CallToolResult, AnimateResult]:
        import time

        limits.check_count("max_attempts", max_attempts, limits.max_attempts)
        if not instruction.strip():
            raise UserError("instruction is blank; say what should happen, e.g. 'push the cup to the left'")
        if planner == "provider" and state.config.provider == "offline":
            raise UserError("planner='provider' but this server has no provider configured (start it with --provider)")
        if planner == "sampling" and not client_samples(ctx):
            raise UserError("planner='sampling' but this client does not offer sampling; use planner='auto' or 'offline'")
        t0 = time.perf_counter()
        timings = {}
        asked = clarified.events()
        request_key = digest(image, image_base64, list(objects or []), view, instruction)  # the request as sent
        instruction = clarified.instruction or instruction
        if run_id:
            if image is not None or image_base64 is not None:
                raise UserError("give run_id or an image, not both")
            run = state.runs.get(run_id)
            scene = load_scene(run)
        else:
            run, scene = await do_analyze(ctx, image, image_base64, objects, view, Span(0.0, 0.4),
                                          reuse_key=request_key)
            with analyze_lock:
                analyzed.pop(request_key, None)  # this request has its run; a new request analyzes afresh
        scene = await ensure_hint(ctx, run, scene, clarified.hint)  # the object the user pointed at
        timings["analyze"] = round(1000 * (time.perf_counter() - t0), 1)
        await report(ctx, 0.4, "plan: starting")

        t1 = time.perf_counter()
        used, res, note = await plan_with(ctx, run, instruction.strip(), planner, sampled, max_attempts)
        after = await settle_failure(ctx, run, res, on_checks_failed)
        timings["plan_and_simulate"] = round(1000 * (time.perf_counter() - t1), 1)
        from .elicitation import record_dialogue

        record_dialogue(run, asked, after.events)
        rep = res.report
        plan = res.plan
        status = {"ok": "rendered", "unsupported": "unsupported"}.get(res.status, "checks_failed")
        result = AnimateResult(run_id=run.id, instruction=instruction, planner=used, provider=res.provider, model=res.model,
                               status=status, attempts=res.attempts, unsupported=res.unsupported or (res.reason if status == "unsupported" else None),
                               note=note, task_type=str(plan.task_type) if plan else None,
                               targets=list(plan.targets) if plan else [], rationale=plan.rationale if plan else None,
                               checks_passed=rep.passed if rep is not None else None,
                               violations=list(rep.violations) if rep is not None else [],
                               resources={"scene": run_uri(run.id, "scene.json")},
                               questions=[q for q in (clarified.summary(), after.summary) if q],
                               choices=after.choices, choice=after.choice)
        content = []
        if status != "unsupported" and render_video and run.exists("trajectory.json"):
            t2 = time.perf_counter()
            rs = await do_render(ctx, run, None, True, False, Span(0.7, 1.0))
            timings["render"] = round(1000 * (time.perf_counter() - t2), 1)
            result.video_uri = rs.video_uri
            result.resources.update(rs.resources)
            content = render_content(run, rs)
        elif status == "rendered":
            result.status = "planned"
        for key, rel in (("plan", "plan.json"), ("trajectory", "trajectory.json"), ("checks", "checks.json")):
            if run.exists(rel):
                result.resources[key] = run_uri(run.id, rel)
        result.timings_ms = timings
        await report(ctx, 1.0, "animate: done")
        head = {"rendered": f"animated run {run.id} ({result.task_type} {', '.join(result.targets)}): {result.video_uri}",
                "planned": f"run {run.id}: planned and simulated (render_video=false)",
                "checks_failed": f"run {run.id}: physics checks still fail after {res.attempts} attempt(s); "
                                 + ("choose one of choices and call animate again with run_id and on_checks_failed"
                                    if after.choices else "see violations (each hint names the plan field to change)"),
                "unsupported": f"run {run.id}: cannot animate this: {result.unsupported}"}[result.status]
        return _result(result, [_text(head), *content])

    async def settle_failure(ctx, run, res, on_checks_failed):
        """Physics still failing after the retries: ask (mid-call, where the protocol allows),
        apply the chosen remedy, or list the choices in the result."""
        from .elicitation import Settled, apply_failure_choice, can_elicit, mid_call_allowed, physics_question

        if res.status != "failed" or res.plan is None or res.report is None:
            return Settled()
        q = physics_question(res.attempts, list(res.report.violations))
        settled = Settled(question=q, choice=None if on_checks_failed == "ask" else on_checks_failed)
        if settled.choice is None:
            if not (can_elicit(ctx) and mid_call_allowed(ctx)):
                return settled.offer()
            try:
                outcome = await ctx.elicit(q.message, q.schema)
            except ValueError as e:  # an answer outside the form: nothing is simulated from it
                raise UserError(f"the answer to {q.message!r} does not fit its form ({e}); "
                                f"choices: {', '.join(q.options)}") from None
            settled.answered(outcome)
            if settled.choice is None:
                return settled
        plan = apply_failure_choice(res.plan, settled.choice)
        check_plan_limits(plan)
        run.write_json("plan.json", plan, stage="plan")
        simulate_run = _stage("physics", "simulate_run")
        _traj, rep = await run_stage(ctx, state.limiter(), simulate_run, run, plan, span=Span(0.6, 0.7))
        res.plan, res.report, res.status = plan, rep, ("ok" if rep.passed else "failed")
        return settled

    async def plan_with(ctx, run, instruction, planner, sampled, max_attempts):
        """The planning loop with the chosen planner -> (planner used, PlanResult, note)."""
        plan_run = _stage("planning", "plan_run")
        configured = state.config.provider
        note = None
        if sampled is not None:
            try:
                res = await run_stage(ctx, state.limiter(), in_tx(run, "plan", plan_run), run, instruction,
                                      span=Span(0.4, 0.7), provider=sampling_provider(ctx, sampled),
                                      max_attempts=max_attempts)
                if res.status in ("ok", "unsupported"):
                    return "sampling", res, None
                note = (f"the client's plans did not pass ({res.status}: {res.reason or 'checks failed'}); the offline "
                        "planner took over (transcript_sampling.jsonl has the client's attempts)")
            except UserError as e:  # ProviderError: no more samples on this protocol
                note = f"client sampling stopped ({e}); the offline planner took over"
            # Keep the client's attempts beside the offline ones (a refused turn's transcript is
            # in the run's history; a failed one is the run's transcript).
            kept = (run.history() or [{}])[-1].get("transcript") if note.startswith("client sampling stopped") else None
            source = run.path / kept if kept else run.file("transcript.jsonl")
            if source.is_file():
                with run.transaction("plan", wait=0, command="mcp animate"):
                    run.write_bytes("transcript_sampling.jsonl", source.read_bytes(), stage="sampling")
        use_provider = planner in ("auto", "provider") and configured != "offline" and sampled is None
        provider = configured if use_provider else "offline"
        res = await run_stage(ctx, state.limiter(), in_tx(run, "plan", plan_run), run, instruction, span=Span(0.4, 0.7),
                              provider=provider, model=state.config.model if use_provider else None,
                              max_attempts=max_attempts)
        return ("provider" if use_provider else "offline"), res, note


def _sample_text(result) -> str:
    content = result.content
    items = content if isinstance(content, list) else [content]
    return "\n".join(getattr(c, "text", "") for c in items if getattr(c, "type", "") == "text")


@functools.lru_cache(maxsize=32)
def _schema_cached(name: str, form: str) -> str:
    from ..schema.registry import json_schema, model_for

    model_for(name)
    if form == "canonical":
        return json.dumps([json_schema(name), []])
    from ..schema.wire import wire_schema

    w = wire_schema(name, form)
    return json.dumps([w.schema, [{"path": s.path or "/", "keyword": s.keyword, "value": s.value} for s in w.stripped]])


def _schema_payload(name: str, form: str):
    """(schema, stripped) -- built once per form; a fresh copy each call."""
    return json.loads(_schema_cached(name, form))


def _relayer(scene, count=None):
    """Scene with layers rebuilt from its objects' depths (physics reads them from here)."""
    from ..layering import assign_layers

    layers = assign_layers({o.id: o.depth for o in scene.objects}, count)
    where = {oid: l.index for l in layers for oid in l.object_ids}
    data = scene.model_dump()
    data["layers"] = [l.model_dump() for l in layers]
    for o in data["objects"]:
        o["layer"] = where.get(o["id"], 0)
    return type(scene).model_validate(data)


def _mask_overlay(run, scene, obj) -> list:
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
    return [_image(buf.tobytes(), "image/jpeg")] if ok else []
