"""analyze(): a photo -> a Scene plus its arrays in the run folder.

Order matters for "nothing half-written": every input (image, hints, depth file, ONNX
models) is read and checked first, everything is computed in memory, and only then are
the artifacts written -- scene.json last, so a scene.json on disk always describes arrays
that are there.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import UserError
from ..layering import assign_layers_grouped
from ..materials import guess_material
from ..rundir import RunDir
from ..schema.common import Box, Vec2
from ..schema.scene import Camera, ImageInfo, ObjectSource, Scene, SceneFiles, SceneObject, View
from .options import AnalyzeOptions

__all__ = ["analyze", "STAGE"]

STAGE = "analyze"
Progress = Callable[[str, float, str], None] | None


_SOURCES = {"proposal": "proposed", "given_mask": "given_mask"}
BG_ON_SUPPORTS = "background_on_supports.png"


class _Timer:
    def __init__(self, progress: Progress):
        self.times: dict[str, float] = {}
        self.progress = progress
        self._t = time.perf_counter()

    def done(self, stage: str, fraction: float, message: str = "") -> None:
        now = time.perf_counter()
        self.times[stage] = round(self.times.get(stage, 0.0) + (now - self._t) * 1000.0, 2)
        self._t = now
        if self.progress:
            self.progress(STAGE, fraction, message or stage)


def _png(img: np.ndarray) -> bytes:
    """PNG bytes (RGB order in), fast compression: these are working files, not archives."""
    import cv2

    a = cv2.cvtColor(img, cv2.COLOR_RGB2BGR) if img.ndim == 3 else img
    params = [cv2.IMWRITE_PNG_COMPRESSION, 1, cv2.IMWRITE_PNG_STRATEGY, cv2.IMWRITE_PNG_STRATEGY_RLE]
    ok, buf = cv2.imencode(".png", a, params)
    if not ok:  # pragma: no cover - imencode fails only on impossible shapes
        raise UserError(f"cannot encode an image of shape {img.shape} as PNG")
    return buf.tobytes()


def _focal(options: AnalyzeOptions, width: int) -> tuple[float, str, float | None]:
    if options.focal_px is not None:
        fov = 2 * math.degrees(math.atan(width / 2 / options.focal_px))
        return float(options.focal_px), "given", fov
    return width / 2 / math.tan(math.radians(options.fov_deg) / 2), "fov", float(options.fov_deg)


def _object_depth(depth: np.ndarray, mask: np.ndarray, contact_row: int, x0: int, x1: int) -> tuple[float, str]:
    """Median depth under the (eroded) mask, or the depth of the floor just under the object
    when the mask is thin or mixes near and far (its median would be background)."""
    import cv2

    h = depth.shape[0]
    core = cv2.erode(mask.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    vals = depth[core] if core.sum() >= 0.3 * mask.sum() and core.any() else depth[mask]
    med = float(np.median(vals))
    q1, q3 = np.percentile(vals, [25, 75])
    if (q3 - q1) / max(med, 1e-9) > 0.5 and contact_row + 2 < h:
        below = depth[min(h - 1, contact_row + 1):min(h, contact_row + 4), x0:x1]
        if below.size:
            return float(np.median(below)), "contact"
    return med, "median"


ARRAY_SIDE = 2048  # longest side of the stored normals and shading


def _working(a: np.ndarray) -> np.ndarray:
    """``a`` downscaled so its longest side is at most ARRAY_SIDE (normals renormalised)."""
    import cv2

    h, w = a.shape[:2]
    s = ARRAY_SIDE / max(h, w)
    if s >= 1:
        return a
    size = (max(1, round(w * s)), max(1, round(h * s)))
    small = np.asarray(cv2.resize(a.astype(np.float32), size, interpolation=cv2.INTER_AREA), np.float32)
    if small.ndim == 3 and small.shape[2] == 3:
        return small / np.maximum(np.linalg.norm(small, axis=2, keepdims=True), 1e-6)
    return small


def _import_physics() -> None:
    import importlib

    importlib.import_module("physlayer_agent.physics.engine")


def _surface_masks(options: AnalyzeOptions, shape: tuple[int, int]) -> dict[int, np.ndarray]:
    """Masks of the surfaces given by mask (files are read and checked with the inputs)."""
    from .surfaces import load_surface_mask

    out = {}
    for i, hint in enumerate(options.surfaces):
        if hint.mask_file is None:
            continue
        given = options.surface_masks.get(i)
        if given is not None:
            m = np.asarray(given).astype(bool)
            if m.shape != shape:
                raise UserError(f"surface {hint.label!r}: mask is {m.shape[1]}x{m.shape[0]}; "
                                f"the photo is {shape[1]}x{shape[0]}")
            out[i] = m
        else:
            out[i] = load_surface_mask(hint.mask_file, shape)
    return out


def _support_graph(rgb, objs, union, options: AnalyzeOptions, horizon: float, measured: bool, depth_map,
                   surface_masks: dict[int, np.ndarray]):
    """Candidate surfaces (user/planner hints, detected edges) and who holds whom."""
    from .support_graph import set_floor, support_graph
    from .supports import floor_boundary, surface_candidates
    from .surfaces import hint_surface, horizontal_lines

    h, w = rgb.shape[:2]
    masks = {o["id"]: o["mask"] for o in objs}
    if options.supports is not None:
        candidates = [s for s in options.supports if s.kind != "frame"]
    else:
        given = [hint_surface(hint, f"{hint.source}_{i + 1}", (h, w), surface_masks.get(i))
                 for i, hint in enumerate(options.surfaces)]
        lines = horizontal_lines(rgb) if options.view == "side" and objs else np.zeros((0, 4))
        candidates = surface_candidates(lines, union, given)
    depth_of = None
    if measured and depth_map is not None:
        depth_of = {o["id"]: _object_depth(depth_map, o["mask"], o["contact"], o["box"][0], o["box"][2])[0]
                    for o in objs}
    graph = support_graph(masks, candidates, options.view, horizon, depth_of)
    boundary = floor_boundary(candidates, {s.id for s in graph.surfaces}, horizon, w)
    if boundary is not None and options.view == "side":
        set_floor(graph, boundary, horizon)
    return graph, candidates


def _bottom_up(held_by: dict[str, list[str]], ids: list[str]) -> list[str]:
    """Objects ordered so that every object comes after the objects that hold it."""
    out: list[str] = []
    seen: set[str] = set()

    def visit(oid: str, path: set[str]) -> None:
        if oid in seen or oid in path:
            return
        path.add(oid)
        for b in held_by.get(oid, []):
            if b in held_by:
                visit(b, path)
        seen.add(oid)
        out.append(oid)

    for oid in ids:
        visit(oid, set())
    return out


def _ground_rows(objs, graph, order: list[str]) -> dict[str, float]:
    """Row where each object meets the ground plane: its own base, or (held by objects) where
    what holds it does; objects on one surface share the lowest base row among them; an
    airborne object the median row of the others."""
    by_id = {o["id"]: o for o in objs}
    row: dict[str, float] = {}
    by_surface: dict[str, list[str]] = {}
    for oid in order:
        holders = [b for b in graph.held_by[oid] if b in by_id]
        row[oid] = max(row[b] for b in holders) if holders else float(by_id[oid]["contact"])
        for s in graph.held_by[oid]:
            if s not in by_id:
                by_surface.setdefault(s, []).append(oid)
    for members in by_surface.values():
        r = max(row[m] for m in members)
        for m in members:
            row[m] = r
    # Airborne (nothing under it, not on the floor): its base row says nothing about its
    # depth; it is taken to be where the grounded objects are (else at the nearest floor row).
    airborne = [oid for oid in order if not graph.held_by[oid] and oid not in graph.on_floor]
    grounded = [row[oid] for oid in order if oid not in airborne]
    h = next(iter(by_id.values()))["mask"].shape[0] if by_id else 1
    for oid in airborne:
        row[oid] = float(np.median(grounded)) if grounded else float(h - 1)
    return row


def _shared_depths(objs, graph, order: list[str]) -> None:
    """Objects held by objects take the mean depth of what holds them; objects on one
    surface share one depth (the median), not each its own bottom-row noise."""
    by_id = {o["id"]: o for o in objs}
    by_surface: dict[str, list[str]] = {}
    for oid in order:
        for s in graph.held_by[oid]:
            if s not in by_id:
                by_surface.setdefault(s, []).append(oid)
    for members in by_surface.values():
        if len(members) > 1:
            d = float(np.median([by_id[m]["depth"] for m in members]))
            for m in members:
                by_id[m]["depth"] = d
                by_id[m]["depth_source"] = by_id[m]["depth_source"] + "+surface"
    for oid in order:
        holders = [b for b in graph.held_by[oid] if b in by_id]
        if holders:
            by_id[oid]["depth"] = float(np.mean([by_id[b]["depth"] for b in holders]))
            by_id[oid]["depth_source"] = "held_by:" + ",".join(holders)


@dataclass
class _Inputs:
    """Everything analyze reads, checked before anything is computed or written."""

    rgb: np.ndarray
    source: str | None
    given: dict[int, np.ndarray]  # object hint index -> the user's own mask
    user_depth: np.ndarray | None
    surface_masks: dict[int, np.ndarray]
    depth_model: Any
    sam: Any
    lama: Any


@dataclass
class _Common:
    """What analyze computed before the view matters: the photo, the objects, the camera,
    the depth inputs and the background."""

    rgb: np.ndarray
    inp: Any
    objs: list[dict]
    union: np.ndarray
    options: AnalyzeOptions
    camera: tuple[float, str, float | None]  # focal px, its source, fov
    depth: tuple[np.ndarray | None, str, str]  # measured depth or None, its source, units
    background: np.ndarray
    hole: np.ndarray
    shading: np.ndarray
    timer: _Timer


@dataclass
class _Model:
    scene: Scene
    masks: dict[str, np.ndarray]  # after the settle (which may separate outlines)
    unsettled: dict[str, float]  # what moved at t=0 before any repair, px
    depth_map: np.ndarray
    normals: np.ndarray
    on_supports: np.ndarray | None


def _physical_model(c: _Common, view: str) -> _Model:
    """Surfaces, the support graph, depths, layers and the t=0 settle, seen from ``view``."""
    import dataclasses

    from .intrinsics import fit_light, normals_from_depth

    rgb, objs, union, timer = c.rgb, c.objs, c.union, c.timer
    options = dataclasses.replace(c.options, view=view)
    h, w = rgb.shape[:2]
    (focal, focal_source, fov), (depth_map, depth_source, units) = c.camera, c.depth
    horizon, horizon_source = _horizon(rgb, options, [o["contact"] for o in objs], depth_map, focal, union)
    has_measured = depth_map is not None
    graph, candidates = _support_graph(rgb, objs, union, options, horizon, has_measured, depth_map,
                                       c.inp.surface_masks)
    n_held = sum(1 for v in graph.held_by.values() if v)
    timer.done("supports", 0.55, f"{n_held} held, {len(graph.surfaces)} surface(s)")
    depth_map, cam_h, cam_h_source = _object_depths(objs, graph, options, depth_map, depth_source, (h, w), focal,
                                                     horizon)
    timer.done("depth", 0.6, f"{depth_source}, horizon {horizon:.0f} ({horizon_source})")

    # layers (contact groups kept together) and the surfaces they use
    layers = assign_layers_grouped({o["id"]: o["depth"] for o in objs}, graph.groups)
    layer_by_id = {oid: l.index for l in layers for oid in l.object_ids}
    for o in objs:
        o["layer"] = layer_by_id[o["id"]]
    timer.done("layers", 0.62, f"{len(layers)} layer(s)")
    measured = depth_map if depth_source != "ground_plane" else None
    supports = _surfaces(objs, graph, candidates, options, measured, union, layers, layer_by_id, (h, w))
    timer.done("supports", 0.66, f"{len(supports)} surface(s)")
    on_supports = _background_on_supports(rgb, c.background, c.hole, objs, graph, view)
    timer.done("support fill", 0.7)
    normals = normals_from_depth(depth_map, focal)
    light = fit_light(normals, c.shading)
    timer.done("intrinsics", 0.72)

    scene = Scene(
        image=ImageInfo(path="image.png", width=w, height=h, source=c.inp.source),
        view=View(view),
        camera=Camera(focal_px=focal, focal_source=focal_source, fov_deg=fov, horizon_row=float(horizon),
                      horizon_source=horizon_source, height_m=cam_h, height_source=cam_h_source),
        depth_units=units, depth_source=depth_source, objects=[_scene_object(o, graph) for o in objs],
        surfaces=supports, layers=layers, contact_groups=graph.groups, touching=[list(p) for p in graph.touching],
        light=light, files=SceneFiles(sheet="scene_sheet.png" if options.sheet else None,
                                      background_on_supports=BG_ON_SUPPORTS if on_supports is not None else None),
    )
    masks = {o["id"]: o["mask"].copy() for o in objs}  # the settle may trim them; a second view starts afresh
    unsettled: dict[str, float] = {}
    if options.settle and scene.objects:
        from .settle import settle_scene

        scene.settle = settle_scene(scene, masks)
        unsettled = dict(scene.settle.moved_px)
        timer.done("settle", 0.83, "at rest" if scene.settle.passed else "still moving after repairs")
    return _Model(scene, masks, unsettled, depth_map, normals, on_supports)


def analyze(image, out: RunDir | str | Path, options: AnalyzeOptions | None = None, progress: Progress = None) -> Scene:
    """Segment, estimate depth, layers, supports, inpaint and intrinsics; write the run folder.

    ``image``: a path or an HxWx3 array. ``out``: a RunDir (or a path for one). Raises
    UserError/InputFileError for bad inputs before anything is written.
    """
    from .intrinsics import shading_albedo
    from .scene_sheet import scene_sheet
    from .support_graph import top_profile

    options = options or AnalyzeOptions()
    options.validate()
    timer = _Timer(progress)
    inp = _load_inputs(image, options)
    rgb = inp.rgb
    h, w = rgb.shape[:2]
    run = out if isinstance(out, RunDir) else RunDir(out)
    timer.done("load", 0.05, f"image {w}x{h}")
    if options.settle and options.objects:
        # The settle needs the physics engine: import it while GrabCut runs (it frees the GIL).
        import threading

        threading.Thread(target=_import_physics, daemon=True).start()

    segs = _segment(inp, options, progress)
    timer.done("segment", 0.35, f"{len(segs)} object(s)")
    objs = _describe(rgb, segs, proposed=not options.objects)
    timer.done("describe", 0.4)

    # -- camera, depth inputs, the background (none of them depends on the view) -------------
    focal, focal_source, fov = _focal(options, w)
    union = np.zeros((h, w), bool)
    for o in objs:
        union |= o["mask"]
    if inp.user_depth is not None:
        depth_in, depth_source, units = inp.user_depth, "file", "m"
    elif inp.depth_model is not None:
        depth_in, depth_source, units = inp.depth_model.predict(rgb), f"onnx:{inp.depth_model.name}", "relative"
    else:
        depth_in, depth_source, units = None, "ground_plane", "m"
    background, hole = _background(rgb, objs, inp.lama, options)
    timer.done("inpaint", 0.45)
    shading, albedo = shading_albedo(rgb)
    timer.done("intrinsics", 0.5)

    # -- the physical model: surfaces, supports, depth, layers, the t=0 settle ------------------
    common = _Common(rgb, inp, objs, union, options, (focal, focal_source, fov), (depth_in, depth_source, units),
                     background, hole, shading, timer)
    model = _physical_model(common, "side" if options.view == "auto" else options.view)
    if options.view == "auto":
        from .view import top_view_reason

        reason = top_view_reason(model.scene, model.unsettled, {o["id"]: o["mask"] for o in objs})
        if reason is not None:
            model = _physical_model(common, "top")  # the side view cannot stand: seen from above
            model.scene.view_source = f"estimated: {reason}"
        else:
            model.scene.view_source = "estimated: no object would drop through another's outline seen from the side"
    scene, masks, depth_map, on_supports = model.scene, model.masks, model.depth_map, model.on_supports
    normals = model.normals
    cut = _box_tops(rgb, options, objs)
    for so in scene.objects:  # after the settle, which may separate outlines; ~2 px a band, so a small
        # thing dropped on a big one finds where it can rest (a booster's nose is 10 px wide)
        bands = max(24, min(256, math.ceil(so.box.width / 2)))
        row, runs_on = cut.get(so.id, (None, None))
        so.top_profile = top_profile(masks[so.id], (so.box.x0, so.box.y0, so.box.x1, so.box.y1), bands,
                                     cut_row=row, cut_cols=runs_on)
    sheet = scene_sheet(rgb, scene, masks, depth_map, background) if options.sheet else None
    timer.done("sheet", 0.85)

    # -- write (scene.json last) -----------------------------------------------------------
    pngs = {"image.png": rgb, "background.png": background, "albedo.png": albedo}
    if on_supports is not None:
        pngs[BG_ON_SUPPORTS] = on_supports
    pngs.update({f"masks/{oid}.png": m.astype(np.uint8) * 255 for oid, m in masks.items()})
    for i, m in inp.surface_masks.items():
        pngs[f"masks/surface_{options.surfaces[i].source}_{i + 1}.png"] = m.astype(np.uint8) * 255
    if sheet is not None:
        pngs["scene_sheet.png"] = sheet
    _write(run, pngs, depth_map, normals, shading)
    timer.done("write", 0.98)
    scene.timings_ms = dict(timer.times)
    scene.timings_ms["total"] = round(sum(timer.times.values()), 2)
    run.write_json("scene.json", scene, stage=STAGE)
    if progress:
        progress(STAGE, 1.0, f"wrote {run.path / 'scene.json'}")
    return scene


def _box_tops(rgb: np.ndarray, options: AnalyzeOptions, objs: list[dict]) -> dict[str, tuple[float, np.ndarray]]:
    """Per object given by a box that does not start at the picture's top: that box's top
    row, and the columns where the picture runs on across it. A mask reaching the box's top
    was cut there (GrabCut keeps nothing outside the box) unless the box was drawn tight on
    the object's own top edge: where the colour across the box's edge changes no more than
    twice what it does inside the object just below (and under CUT_EDGE_DE), no edge is there
    and the object goes on above."""
    import cv2

    h = rgb.shape[0]
    lab = None
    out = {}
    for hint, o in zip(options.objects, objs, strict=False):
        if hint.box is None or hint.mask is not None or not 3 <= hint.box[1] < h - 12:
            continue
        if lab is None:
            lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).astype(np.float32)
        y0 = int(round(hint.box[1]))
        rows = [lab[a:a + 3].mean(axis=0) for a in (y0 - 3, y0 + 1, y0 + 4, y0 + 7)]
        across = np.linalg.norm(rows[0] - rows[1], axis=1)
        inside = np.linalg.norm(rows[2] - rows[3], axis=1)
        k = np.ones(7, np.float32) / 7  # a few columns together: one column is noisy
        across, inside = np.convolve(across, k, "same"), np.convolve(inside, k, "same")
        out[o["id"]] = (float(hint.box[1]), across < np.maximum(CUT_EDGE_DE, 2.0 * inside))
    return out


CUT_EDGE_DE = 10.0  # Lab difference across a box's top below which no top edge lies there


def _load_inputs(image, options: AnalyzeOptions) -> _Inputs:
    """The photo, the user's masks, depth file and surfaces, and the ONNX models: all read and
    checked here, so a bad one stops analyze before anything is written."""
    from . import depth as depth_mod
    from .inpaint import LamaModel
    from .io import as_rgb, load_depth_file, load_image, load_mask_file
    from .sam import SamModel

    if isinstance(image, (str, Path)):
        rgb = load_image(image, options.max_pixels)
        source: str | None = str(image)
    else:
        rgb = as_rgb(image, "<array>", options.max_pixels)
        source = None
    h, w = rgb.shape[:2]
    for hint in options.objects:
        hint.check_inside(w, h)
    given = {i: load_mask_file(hint.mask, (h, w), hint.label) for i, hint in enumerate(options.objects)
             if hint.mask is not None}
    if len(options.objects) > 256:
        raise UserError(f"{len(options.objects)} objects given; at most 256")
    user_depth = load_depth_file(options.depth_file, (h, w)) if options.depth_file else None
    surface_masks = _surface_masks(options, (h, w))
    depth_model = None
    if options.depth_model:
        depth_model = depth_mod.DepthModel(options.depth_model, normalize=options.depth_normalize,
                                           output=options.depth_output, input_size=options.depth_input_size)
    sam = SamModel(options.sam_encoder, options.sam_decoder) if options.sam_encoder else None
    lama = LamaModel(options.inpaint_model) if options.inpaint_model else None
    return _Inputs(rgb, source, given, user_depth, surface_masks, depth_model, sam, lama)


def _segment(inp: _Inputs, options: AnalyzeOptions, progress: Progress) -> list[tuple[str, np.ndarray, float, str]]:
    """(label, mask, score, source) per object: the user's objects by SAM or jointly by
    GrabCut (a user's mask as it is), else automatic proposals; each pixel in one mask."""
    from .joint import segment_objects
    from .occlusion import exclusive_masks
    from .segment import propose_objects

    rgb, given, sam = inp.rgb, inp.given, inp.sam
    segs: list[tuple[str, np.ndarray, float, str]] = []  # (label, mask, score, source)
    if sam is not None and options.objects:
        sam.set_image(rgb)
        for i, hint in enumerate(options.objects):
            if i in given:
                segs.append((hint.label, given[i], 1.0, "given_mask"))
                continue
            m, score = sam.predict(box=hint.box, point=hint.point)
            if not m.any():
                raise UserError(f"--object {hint.label}: the SAM model returned an empty mask")
            segs.append((hint.label, m, score, f"sam:{sam.name}"))
    elif options.objects:
        # All objects at once: contested pixels go to the object whose colours explain them;
        # a user's own mask is taken as it is and holds its pixels against the others.
        joint = segment_objects(rgb, list(options.objects), options.work_side, options.grabcut_iters, given=given)
        for i, (hint, s) in enumerate(zip(options.objects, joint, strict=True)):
            segs.append((hint.label, s.mask, s.score, "given_mask" if i in given else "grabcut"))
            if progress:
                progress(STAGE, 0.05 + 0.3 * (i + 1) / len(joint), f"segmented {hint.label}")
    if not options.objects and options.max_proposals > 0:
        for s in propose_objects(rgb, options.max_proposals, options.work_side):
            segs.append(("", s.mask, s.score, "proposal"))
    # A pixel belongs to one object: the cup's pixels are not also the saucer's.
    exclusive = exclusive_masks([m for _, m, _, _ in segs])
    return [(label, m, score, how) for (label, _, score, how), m in zip(segs, exclusive, strict=True)]


def _describe(rgb: np.ndarray, segs: list[tuple[str, np.ndarray, float, str]], proposed: bool) -> list[dict]:
    """Each segment's id, label (the user's, else the described one), box, centroid, contact
    row, colour and shape words; a proposal over a quarter of the picture is not movable."""
    from .describe import describe, unique_id

    h, w = rgb.shape[:2]
    taken: set[str] = set()
    objs: list[dict] = []
    for label, m, score, how in segs:
        colour, shape, auto_label = describe(rgb, m)
        label = label or auto_label
        ys, xs = np.nonzero(m)
        area = int(len(xs))
        objs.append(dict(
            id=unique_id(label, taken), label=label, mask=m, area=area, score=score, how=how,
            box=(int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1),
            centroid=(float(xs.mean()), float(ys.mean())), contact=int(ys.max()), colour=colour, shape=shape,
            movable=not proposed or area < 0.25 * h * w,
        ))
    return objs


def _horizon(rgb: np.ndarray, options: AnalyzeOptions, contacts: list[int], depth_map: np.ndarray | None,
             focal: float, union: np.ndarray) -> tuple[float, str]:
    """The horizon row and where it came from: given, far above for a top view, else the
    vanishing lines, the measured ground plane, or the prior from the objects' contacts --
    always above the objects resting on the floor."""
    from .horizon import ground_fit_horizon, prior_horizon, vanishing_horizon
    from .lines import line_segments

    h = rgb.shape[0]
    segments = line_segments(rgb) if options.view == "side" else None
    if options.view == "top":
        if options.horizon_row is not None:
            return float(options.horizon_row), "given"
        return -10.0 * h, "default"  # looking straight down: the horizon is far above the picture
    if options.horizon_row is not None:
        return float(options.horizon_row), "given"
    limit = (min(contacts) if contacts else h) - 0.02 * h
    est = vanishing_horizon(rgb, segments=segments, max_row=limit)
    if est is not None and est.row >= limit:
        est = None  # objects resting on the floor must touch it below the horizon
    if est is None and depth_map is not None:
        est = ground_fit_horizon(depth_map, focal, exclude=union)
        if est is not None and est.row >= limit:
            est = None
    if est is None:
        est = prior_horizon(h, [float(c) for c in contacts])
    return est.row, est.source


def _object_depths(objs: list[dict], graph, options: AnalyzeOptions, depth_map: np.ndarray | None, depth_source: str,
                   shape: tuple[int, int], focal: float, horizon: float) -> tuple[np.ndarray, float, str]:
    """Each object's depth (measured, or from where it meets the ground plane), held objects
    at their holders' depth; returns the depth map and the camera height with its source."""
    from . import depth as depth_mod

    h, w = shape
    cam_h = options.camera_height_m if options.camera_height_m is not None else 1.0
    cam_h_source = "given" if options.camera_height_m is not None else "default"
    order = _bottom_up(graph.held_by, [o["id"] for o in objs])
    if depth_map is None and options.view == "top":
        depth_map = np.full((h, w), cam_h, np.float32)
        for o in objs:
            o["depth"], o["depth_source"] = 0.97 * cam_h, "contact"
    elif depth_map is None:
        depth_map, cam_h, cam_h_source = _ground_plane_depths(objs, graph, order, options, shape, focal, horizon,
                                                              cam_h, cam_h_source)
    else:
        for o in objs:
            o["depth"], o["depth_source"] = _object_depth(depth_map, o["mask"], o["contact"], o["box"][0], o["box"][2])
    _shared_depths(objs, graph, order)
    if depth_source == "ground_plane":
        depth_map = depth_mod.paint_objects(depth_map, [o["mask"] for o in objs], [o["depth"] for o in objs])
    for o in objs:
        o["depth"] = max(float(o["depth"]), 1e-6)
    return depth_map, cam_h, cam_h_source


def _ground_plane_depths(objs: list[dict], graph, order: list[str], options: AnalyzeOptions, shape: tuple[int, int],
                         focal: float, horizon: float, cam_h: float,
                         cam_h_source: str) -> tuple[np.ndarray, float, str]:
    """A side view without measured depth: depth where each object meets the ground plane,
    the camera height from objects of a standard size when the user gave none."""
    from . import depth as depth_mod
    from .scale import camera_height_from_sizes

    ground_row = _ground_rows(objs, graph, order)

    def ground_depths() -> None:
        for o in objs:
            o["depth"] = depth_mod.ground_depth_at(ground_row[o["id"]], focal, horizon, cam_h, options.z_max)
            o["depth_source"] = "contact"

    ground_depths()
    if options.camera_height_m is None:  # the scale from objects of a standard size
        sized = camera_height_from_sizes([(o["label"], o["box"][3] - o["box"][1], o["depth"]) for o in objs],
                                         focal, cam_h)
        if sized is not None:
            cam_h, cam_h_source = sized[0], f"size_prior:{sized[1]}"
            ground_depths()
    return depth_mod.ground_plane_depth(*shape, focal, horizon, cam_h, options.z_max), cam_h, cam_h_source


def _surfaces(objs: list[dict], graph, candidates, options: AnalyzeOptions, measured: np.ndarray | None,
              union: np.ndarray, layers, layer_by_id: dict[str, int], shape: tuple[int, int]) -> list:
    """The surfaces the scene keeps: the user's when given, else the support graph's (with
    the user's and planner's named ones, and walls from measured depth in a side view)."""
    from .supports import finish_surfaces, wall_surfaces

    if options.supports is not None:
        return list(options.supports)
    walls = wall_surfaces(measured, union, layers) if measured is not None and options.view == "side" else []
    kept = {x.id for x in graph.surfaces}
    named = [c for c in candidates if c.source in ("user", "planner") and c.id not in kept]  # always kept
    return finish_surfaces(graph.surfaces + named, graph.held_by, graph.on_floor,
                           {o["id"]: float(o["contact"]) for o in objs}, {o["id"]: o["box"] for o in objs},
                           layer_by_id, {o["id"]: o["depth"] for o in objs}, {o["id"]: o["mask"] for o in objs},
                           shape, options.view, walls)


def _background(rgb: np.ndarray, objs: list[dict], lama, options: AnalyzeOptions) -> tuple[np.ndarray, np.ndarray]:
    """The photo without the objects: their holes (rims and contact shadows too) filled; and
    that hole."""
    from .inpaint import fill_region, inpaint

    hole = fill_region(rgb, [o["mask"] for o in objs])  # rims and contact shadows go too
    if lama is not None and hole.any():
        return lama(rgb, hole), hole
    return inpaint(rgb, hole, options.inpaint), hole


def _background_on_supports(rgb: np.ndarray, background: np.ndarray, hole: np.ndarray, objs: list[dict],
                            graph, view: str) -> np.ndarray | None:
    """What lies under an object resting on another: that support's surface. Perception makes
    the fill; synthesis picks it while the support stays put. Seen from above a resting object
    hides its support; from the side it stands above it, in front of the wall: top views only."""
    from .support_fill import support_fill

    if view != "top":
        return None
    order = _bottom_up(graph.held_by, [o["id"] for o in objs])
    return support_fill(rgb, background, {o["id"]: o["mask"] for o in objs}, graph.held_by, hole, order)


def _scene_object(o: dict, graph) -> SceneObject:
    x0, y0, x1, y1 = o["box"]
    return SceneObject(
        id=o["id"], label=o["label"][:200], box=Box(x0=x0, y0=y0, x1=x1, y1=y1), mask=f"masks/{o['id']}.png",
        area_px=o["area"], centroid=Vec2(x=o["centroid"][0], y=o["centroid"][1]), depth=o["depth"],
        depth_source=o["depth_source"], contact_row=float(o["contact"]), held_by=graph.held_by.get(o["id"], []),
        layer=o["layer"], movable=o["movable"],
        material=guess_material(o["label"]), color=o["colour"], shape=o["shape"],
        source=ObjectSource(_SOURCES.get(o["how"], "segmented")),
        score=float(np.clip(o["score"], 0.0, 1.0)),
    )


def _write(run: RunDir, pngs: dict[str, np.ndarray], depth_map: np.ndarray, normals: np.ndarray,
           shading: np.ndarray) -> None:
    """Every array of the run folder but scene.json (written last, by analyze)."""
    # PNG encoding releases the GIL: encode in parallel, then write (each write is atomic).
    with ThreadPoolExecutor(max_workers=max(1, min(4, os.cpu_count() or 1))) as pool:
        encoded = dict(zip(pngs, pool.map(_png, pngs.values()), strict=True))
    for rel, data in encoded.items():
        run.write_bytes(rel, data, stage=STAGE)
    run.write_npy("depth.npy", depth_map.astype(np.float32), stage=STAGE)
    # Normals and shading are smooth and need no more than float16 (1e-3) at a working
    # resolution: a 40 MP photo stores ~25 MB of them instead of ~1 GB; the renderer scales up.
    run.write_npy("normals.npy", _working(normals).astype(np.float16), stage=STAGE)
    run.write_npy("shading.npy", _working(shading).astype(np.float16), stage=STAGE)
