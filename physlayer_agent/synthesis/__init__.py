"""Physics-guided synthesis (the render stage): trajectory -> frames -> video.mp4,
preview.gif, sheet.png, render.json.

>>> from physlayer_agent.synthesis import RenderOptions
>>> RenderOptions(size=256).backend
'opencv'

``render_run(run)`` reads a run folder; ``render(inputs, run)`` takes in-memory inputs (tests
build Scene, Trajectory and arrays directly); ``frames(inputs)`` just yields the composed
frames. Modules, one idea each: ``inputs`` (load + check), ``cutout`` (layers at the output
size), ``placement`` (per-frame warps, order, holes, shadows), ``relight``, ``shadows``,
``compose`` (OpenCV), ``torch_backend`` (batched grid_sample), ``encode``, ``quality``,
``contact_sheet`` (the keyframe sheet; synthetic inputs for tests live in ``physlayer_agent.testing``).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputFileError, UserError
from ..rundir import RunDir
from ..schema.render import RenderOutputs, RenderReport
from .inputs import RenderInputs, load_inputs

__all__ = ["RenderOptions", "Prepared", "prepare", "compose_frames", "frames", "render", "render_run", "RenderInputs",
           "load_inputs"]

Progress = Callable[[str, float, str], None] | None
BACKENDS = ("opencv", "torch")
PRESETS = ("ultrafast", "superfast", "veryfast", "faster", "fast", "medium", "slow", "slower", "veryslow")
DEVICES = ("cpu", "cuda")


@dataclass
class RenderOptions:
    size: int | None = None  # longest side, px; None: the plan's simulation.size, else the photo's
    fps: float | None = None  # None: the trajectory's real-time rate
    frames_png: bool = False
    gif: bool = True
    backend: str = "opencv"
    device: str = "cpu"
    relight: bool = True
    shadows: bool = True
    quality: bool = True
    sheet: bool = True
    crf: int = 18
    preset: str = "ultrafast"  # x264: the fastest; CRF keeps the quality, the file is larger
    gif_size: int = 256  # a preview: GIF encoding costs ~3 ms per 256-px frame
    gif_fps: float = 10.0  # GIF stores delays in 1/100 s: 10 fps keeps real time exactly

    def check(self) -> None:
        if self.size is not None and not (2 <= self.size <= 8192):
            raise UserError(f"render size={self.size}: allowed 2..8192 px (longest side)")
        if self.fps is not None and not (0 < self.fps <= 240):
            raise UserError(f"render fps={self.fps}: allowed 0 < fps <= 240")
        if self.backend not in BACKENDS:
            raise UserError(f"render backend={self.backend!r}: allowed {', '.join(BACKENDS)}")
        if self.device not in DEVICES:
            raise UserError(f"render device={self.device!r}: allowed {', '.join(DEVICES)}")
        if self.device == "cuda" and self.backend != "torch":
            raise UserError("render device='cuda' needs backend='torch'")
        if self.preset not in PRESETS:
            raise UserError(f"render preset={self.preset!r}: allowed {', '.join(PRESETS)}")
        if not (0 <= self.crf <= 51):
            raise UserError(f"render crf={self.crf}: allowed 0..51")
        if not (8 <= self.gif_size <= 4096):
            raise UserError(f"render gif_size={self.gif_size}: allowed 8..4096")
        if not (0 < self.gif_fps <= 50):
            raise UserError(f"render gif_fps={self.gif_fps}: allowed 0 < gif_fps <= 50")


@dataclass
class Prepared:
    inputs: RenderInputs
    canvas: object  # cutout.Canvas
    layers: list
    placement: object  # placement.Placement
    fps: float
    options: RenderOptions


def _fps(inputs: RenderInputs, options: RenderOptions) -> float:
    if options.fps:
        return float(options.fps)
    return float(inputs.trajectory.fps)


def _out_size(inputs: RenderInputs, options: RenderOptions) -> tuple[int, int]:
    from .cutout import output_size

    size = options.size
    if size is None and inputs.plan is not None:
        size = inputs.plan.simulation.size
    return output_size(*inputs.size, size)


def prepare(inputs: RenderInputs, options: RenderOptions | None = None) -> Prepared:
    """Validate, then build the layers and the per-frame placement (no pixels composed yet)."""
    from .cutout import build_canvas, build_layers
    from .placement import place

    options = options or RenderOptions()
    options.check()
    inputs.validate()
    w, h = _out_size(inputs, options)
    canvas = build_canvas(inputs, w, h)
    layers = build_layers(inputs, canvas)
    placement = place(inputs, canvas, layers, relight=options.relight, shadows=options.shadows)
    return Prepared(inputs, canvas, layers, placement, _fps(inputs, options), options)


def compose_frames(prep: Prepared) -> Iterator:
    """Composed frames (``compose.Composed``: index, image, centroids) by the chosen backend."""
    if prep.options.backend == "torch":
        from .torch_backend import compose_torch

        return compose_torch(prep.canvas, prep.layers, prep.placement, device=prep.options.device)
    from .compose import compose_opencv

    return compose_opencv(prep.canvas, prep.layers, prep.placement)


def frames(inputs: RenderInputs, options: RenderOptions | None = None) -> Iterator:
    """The composed frames as HxWx3 uint8 RGB arrays."""
    for c in compose_frames(prepare(inputs, options)):
        yield c.image


def _check_writable(run: RunDir) -> None:
    if not run.path.is_dir():
        raise InputFileError(run.path, "no such run folder")
    if not os.access(run.path, os.W_OK | os.X_OK):
        raise InputFileError(run.path, "output folder is not writable; choose a writable run folder")
    for name in ("video.mp4", "preview.gif", "sheet.png", "render.json"):
        p = run.path / name
        if p.is_dir():
            raise InputFileError(p, "is a folder; the renderer writes a file there")


def _swap_dir(tmp: Path, target: Path) -> None:
    """Put a finished frames folder in place of the old one (the old one is kept until then)."""
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.old-{os.getpid()}")
        os.replace(target, old)
    os.replace(tmp, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def render(inputs: RenderInputs, run: RunDir, options: RenderOptions | None = None,
           progress: Progress = None) -> RenderReport:
    """Compose, encode and measure; write every output atomically into ``run``."""
    from .contact_sheet import contact_sheet

    t_all = time.perf_counter()
    timings: dict[str, float] = {}
    options = options or RenderOptions()
    options.check()
    _check_writable(run)
    inputs.validate()
    frames_tmp = Path(tempfile.mkdtemp(prefix=".frames.", dir=run.path)) if options.frames_png else None
    try:
        prep, report, meter, keyframes = _encode(inputs, run, options, frames_tmp, progress, timings)
        n, fps = report.frame_count, report.fps
        if frames_tmp is not None:
            _swap_dir(frames_tmp, run.path / "frames")
            frames_tmp = None
            run.write_json("frames/index.json", {"fps": fps, "count": n,
                                                 "files": [f"{k:04d}.png" for k in range(n)]}, stage="render")
    finally:
        if frames_tmp is not None:
            shutil.rmtree(frames_tmp, ignore_errors=True)
    if progress is not None:  # a cancel during the encode or before the sheet stops here
        progress("render", 1.0, "encoded")
    if options.sheet and keyframes:
        t = time.perf_counter()
        paths = _paths(prep)
        times = [f.time_s for f in inputs.trajectory.frames]
        run.write_image("sheet.png", contact_sheet(keyframes, times, paths,
                                                   title=f"{n} frames at {fps:.3g} fps"), stage="render")
        timings["sheet"] = (time.perf_counter() - t) * 1e3
    if meter is not None:
        t = time.perf_counter()
        report.quality = meter.finish(run.file("video.mp4"))
        timings["quality"] = (time.perf_counter() - t) * 1e3
    report.bytes.update(_sizes(run, options))
    timings["total"] = (time.perf_counter() - t_all) * 1e3
    report.timings_ms = {k: round(v, 2) for k, v in timings.items()}
    run.write_json("render.json", report, stage="render")
    return report


def _encode(inputs: RenderInputs, run: RunDir, options: RenderOptions, frames_tmp: Path | None,
            progress: Progress, timings: dict[str, float]) -> tuple[Prepared, RenderReport, Any, dict[int, Any]]:
    """video.mp4 (and preview.gif) written as the frames are composed; the frames measured and
    the keyframes kept for the sheet. Every writer is aborted when anything fails."""
    from .contact_sheet import keyframe_indices
    from .encode import Background, GifWriter, Mp4Writer
    from .quality import QualityMeter

    W, H = _out_size(inputs, options)
    fps = _fps(inputs, options)
    keys = set(keyframe_indices(len(inputs.trajectory.frames))) if options.sheet else set()
    with contextlib.ExitStack() as stack:
        mp4_path = stack.enter_context(run.writing("video.mp4", stage="render"))
        gif_path = stack.enter_context(run.writing("preview.gif", stage="render")) if options.gif else None
        # The encoders start first: ffmpeg loads and initialises while the layers are built.
        writers = [Background(Mp4Writer(mp4_path, W, H, fps, crf=options.crf, preset=options.preset))]
        try:
            if gif_path is not None:
                writers.append(Background(GifWriter(gif_path, W, H, fps, options.gif_size, options.gif_fps)))
            t = time.perf_counter()
            prep = prepare(inputs, options)
            timings["prepare"] = (time.perf_counter() - t) * 1e3
            meter = QualityMeter(inputs, prep.canvas, prep.layers, prep.placement) if options.quality else None
            report = _new_report(prep, options, W, H, fps)
            keyframes, spent = _stream(prep, writers, meter, keys, frames_tmp, progress)
            t = time.perf_counter()
            poll = (lambda: progress("render", 0.999, "encoding")) if progress is not None else None
            for wr in writers:
                wr.close(poll)
            timings["encode_wait"] = (time.perf_counter() - t) * 1e3
        except BaseException:
            for wr in writers:
                wr.abort()
            raise
        if gif_path is not None:
            g = writers[1]
            report.gif_fps, report.gif_frames, report.gif_width, report.gif_height = g.fps, g.frames, g.gw, g.gh
    timings.update(spent)
    return prep, report, meter, keyframes


def _new_report(prep: Prepared, options: RenderOptions, W: int, H: int, fps: float) -> RenderReport:
    n = len(prep.inputs.trajectory.frames)
    layers = prep.layers
    return RenderReport(
        width=W, height=H, video_width=W + W % 2, video_height=H + H % 2, fps=fps, frame_count=n,
        duration_s=n / fps, backend=options.backend, device=options.device, relight=options.relight,
        shadows=options.shadows, objects=[l.id for l in layers if l.kind != "static" and not l.removed],
        moving=[layers[i].id for i in prep.placement.moving],
        outputs=RenderOutputs(gif="preview.gif" if options.gif else None,
                              sheet="sheet.png" if options.sheet else None,
                              frames="frames" if options.frames_png else None))


def _stream(prep: Prepared, writers: list, meter: Any, keys: set[int], frames_tmp: Path | None,
            progress: Progress) -> tuple[dict[int, Any], dict[str, float]]:
    """Each composed frame to the encoders, the quality meter, the keyframes and frames/;
    returns the keyframes and the time spent in each (ms)."""
    import cv2

    n = len(prep.inputs.trajectory.frames)
    keyframes: dict[int, Any] = {}
    t_comp = t_pipe = t_meas = 0.0
    t = time.perf_counter()
    for k, c in enumerate(compose_frames(prep)):
        t1 = time.perf_counter()
        t_comp += t1 - t
        for wr in writers:
            wr.write(c.image)
        t2 = time.perf_counter()
        t_pipe += t2 - t1
        if meter is not None:
            meter.add(c, k)
            t_meas += time.perf_counter() - t2
        if k in keys:
            keyframes[k] = c.image
        if frames_tmp is not None:
            cv2.imwrite(str(frames_tmp / f"{k:04d}.png"), cv2.cvtColor(c.image, cv2.COLOR_RGB2BGR),
                        [cv2.IMWRITE_PNG_COMPRESSION, 1])
        if progress is not None:
            progress("render", (k + 1) / n, f"frame {k + 1}/{n}")
        t = time.perf_counter()
    # pipe_write: frames handed to the encoders (blocks while they catch up)
    return keyframes, {"compose": t_comp * 1e3, "pipe_write": t_pipe * 1e3, "measure": t_meas * 1e3}


def _sizes(run: RunDir, options: RenderOptions) -> dict[str, int]:
    """Bytes of each output this render wrote (not a preview or sheet left by an earlier one)."""
    names = ["video.mp4"] + (["preview.gif"] if options.gif else []) + (["sheet.png"] if options.sheet else [])
    return {name: run.file(name).stat().st_size for name in names if run.exists(name)}


def _paths(prep: Prepared) -> dict:
    import numpy as np

    traj, canvas = prep.inputs.trajectory, prep.canvas
    out = {}
    for li in prep.placement.moving:
        oid = prep.layers[li].id
        pts = np.full((len(traj.frames), 2), np.nan)
        for k, f in enumerate(traj.frames):
            for s in f.objects:
                if s.id == oid and s.visible:
                    pts[k] = canvas.to_out(s.x, s.y)
        out[oid] = pts
    return out


def render_run(run: RunDir | str | Path, options: RenderOptions | None = None, progress: Progress = None) -> RenderReport:
    """Render a run folder: reads scene.json, trajectory.json, plan.json, masks/ and sprites/,
    writes video.mp4, preview.gif, sheet.png and render.json; returns the RenderReport.

    ``options`` (a :class:`RenderOptions`) sets the size, frame rate, backend, relighting and
    shadows; ``progress(stage, fraction, message)`` is called as frames are composed. Raises
    UserError for bad options or inputs (the earlier outputs then stay as they were).
    This is ``physlayer_agent.render``."""
    if not isinstance(run, RunDir):
        run = RunDir(run, create=False)
    options = options or RenderOptions()
    options.check()
    _check_writable(run)
    if progress is not None:
        progress("render", 0.0, "loading inputs")
    return render(load_inputs(run), run, options, progress)
