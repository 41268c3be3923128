"""A photo into a run: the inputs checked against the limits, perception in a worker thread.

One request is analyzed once: ``animate``'s resolvers (questions, sampling) and its body, and
the rounds a client retries, share the run through :class:`Analyses` (keyed by the request).
"""

from __future__ import annotations

import hashlib
import threading
from dataclasses import dataclass, field
from typing import Any

from ..errors import UserError
from .tools_common import in_tx, load_scene, stage_fn, state_of
from .work import Span, run_stage

__all__ = ["Analyses", "analyze_photo", "reanalyze", "request_key", "image_input"]


@dataclass
class Analyses:
    """Request digest -> run id, so a retried round reuses the analysis; one lock per key."""

    lock: threading.Lock = field(default_factory=threading.Lock)
    done: dict[str, str] = field(default_factory=dict)
    key_locks: dict[str, Any] = field(default_factory=dict)

    def known(self, key: str) -> str | None:
        with self.lock:
            return self.done.get(key)

    def remember(self, key: str, run_id: str) -> None:
        with self.lock:
            self.done[key] = run_id
            while len(self.done) > 64:
                self.done.pop(next(iter(self.done)))

    def forget(self, key: str) -> None:
        with self.lock:
            self.done.pop(key, None)


def request_key(*parts: Any) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(
            repr([o.model_dump() if hasattr(o, "model_dump") else o for o in p] if isinstance(p, list) else p).encode()
        )
    return h.hexdigest()


def image_input(state: Any, image: str | None, image_base64: str | None) -> tuple[Any, Any]:
    from .safety import decode_base64_image, read_image_file

    if (image is None) == (image_base64 is None):
        raise UserError(
            f"give exactly one of image (a path under the roots) or image_base64 (roots: {state.roots.describe()})"
        )
    if image is not None:
        path = state.roots.resolve(image, "image")
        return path, read_image_file(path, state.limits, "image")
    return None, decode_base64_image(str(image_base64), state.limits)


def analyze_options(limits: Any, hints: Any, view: Any = None, horizon_row: Any = None, depth_file: Any = None,
                    surfaces: Any = None, roots: Any = None) -> Any:
    """The perception stage's options from the tool's inputs (checked against the limits)."""
    from ..perception import AnalyzeOptions
    from ..perception import ObjectHint as StageHint

    hints = list(hints or [])
    limits.check_count("objects", len(hints), limits.max_objects)
    objs = []
    for h in hints:
        if isinstance(h, StageHint):  # grounded ones: already the stage's (perception.grounded)
            objs.append(h)
        elif h.mask is not None:
            objs.append(StageHint(label=h.label, mask=str(_roots(roots).resolve(h.mask, f"mask of {h.label!r}"))))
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
        kw["surfaces"] = stage_surfaces(limits, surfaces)
    return AnalyzeOptions(**kw)


def _roots(roots: Any) -> Any:
    from ..roots import current_roots

    return roots if roots is not None else current_roots()


def stage_surfaces(limits: Any, surfaces: list) -> list:
    """The tool's surface hints (or grounded ones, already the stage's) as perception's."""
    from ..perception.surfaces import SurfaceHint as StageSurface

    limits.check_count("surfaces", len(surfaces), limits.max_objects)
    return [s if isinstance(s, StageSurface) else
            StageSurface(label=s.label, box=(s.box.x0, s.box.y0, s.box.x1, s.box.y1)) for s in surfaces]


def apply_movable(run: Any, scene: Any, hints: Any) -> Any:
    """Hints may mark an object as fixed (a table): record it in scene.json."""
    fixed = {h.label: h.movable for h in hints or [] if getattr(h, "movable", None) is not None}
    if not fixed:
        return scene
    data = scene.model_dump()
    for o in data["objects"]:
        if o["label"] in fixed:
            o["movable"] = fixed[o["label"]]
    scene = type(scene).model_validate(data)
    run.write_json("scene.json", scene, stage="analyze")
    return scene


async def reanalyze(
    ctx: Any,
    run: Any,
    scene: Any,
    hints: Any,
    horizon_row: Any = None,
    depth_file: Any = None,
    span: Span | None = None,
    surfaces: Any = None,
) -> Any:
    """Run perception again on the run's own photo with new hints/depth (and surfaces): every
    artifact (masks, depth, layers, supports, background) stays consistent with the others."""
    state = state_of(ctx)
    if horizon_row is None and scene.camera.horizon_source == "given":
        horizon_row = scene.camera.horizon_row
    if depth_file is None and scene.depth_source == "file":
        depth_file = run.file(scene.files.depth)
    options = analyze_options(state.limits, hints, str(scene.view), horizon_row, depth_file, surfaces=surfaces,
                              roots=state.roots)
    analyze = stage_fn("perception", "analyze")

    def redo(*args: Any, progress: Any = None) -> Any:
        return apply_movable(run, analyze(*args, progress=progress), hints)

    return await run_stage(
        ctx, state.limiter(), in_tx(run, "analyze", redo), str(run.file(scene.image.path)), run, options, span=span
    )


async def ensure_hint(ctx: Any, run: Any, scene: Any, hint: Any) -> Any:
    """An existing run with the object the user pointed at (analyzed once)."""
    from .tools_common import hints_from

    if hint is None or any(o.label == hint.label for o in scene.objects):
        return scene
    return await reanalyze(ctx, run, scene, [*hints_from(scene), hint])


async def analyze_photo(
    ctx: Any,
    image: str | None,
    image_base64: str | None,
    objects: Any,
    view: Any,
    span: Span,
    horizon_row: Any = None,
    reuse_key: str | None = None,
    surfaces: Any = None,
) -> tuple[Any, Any]:
    """Analyze a photo into a new run. With ``reuse_key`` (animate: the whole request),
    a second round of the same request -- the sampling resolver runs again when the
    client retries -- reuses the run instead of analyzing twice. Two identical requests
    at once take turns here, so the second finds the first's run instead of racing it."""
    if reuse_key is None:
        return await _analyze_once(ctx, image, image_base64, objects, view, span, horizon_row, None, surfaces)
    import anyio

    analyses = state_of(ctx).analyses
    with analyses.lock:
        lock = analyses.key_locks.setdefault(reuse_key, anyio.Lock())
    try:
        async with lock:
            return await _analyze_once(ctx, image, image_base64, objects, view, span, horizon_row, reuse_key,
                                       surfaces)
    finally:
        with analyses.lock:
            if not lock.locked() and lock.statistics().tasks_waiting == 0:
                analyses.key_locks.pop(reuse_key, None)


def _known_run(state: Any, reuse_key: str | None) -> tuple[Any, Any] | None:
    known = state.analyses.known(reuse_key) if reuse_key is not None else None
    if not known:
        return None
    try:
        run = state.runs.get(known)
        if run.exists("scene.json"):
            return run, load_scene(run)
    except UserError:
        pass
    return None


async def _analyze_once(
    ctx: Any,
    image: str | None,
    image_base64: str | None,
    objects: Any,
    view: Any,
    span: Span,
    horizon_row: Any,
    reuse_key: str | None,
    surfaces: Any = None,
) -> tuple[Any, Any]:
    state = state_of(ctx)
    known = _known_run(state, reuse_key)
    if known is not None:
        return known
    path, img = image_input(state, image, image_base64)
    options = analyze_options(state.limits, objects, view, horizon_row, surfaces=surfaces, roots=state.roots)
    run = state.runs.new()
    try:
        src = path
        if src is None:  # base64: the checked bytes become a file in the run, analyze copies it
            src = run.write_bytes(f"upload{img.suffix}", img.data, stage="server")
        analyze = stage_fn("perception", "analyze")

        def first(*args: Any, progress: Any = None) -> Any:
            return apply_movable(run, analyze(*args, progress=progress), objects)

        scene = await run_stage(ctx, state.limiter(), in_tx(run, "analyze", first), str(src), run, options, span=span)
    except BaseException:
        import shutil

        shutil.rmtree(run.path, ignore_errors=True)  # a failed analysis leaves no run behind
        raise
    if reuse_key is not None:
        state.analyses.remember(reuse_key, run.id)
    return run, scene
