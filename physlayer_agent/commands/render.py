"""physlayer render RUN_DIR [--size N] [--fps F] [--frames-png] [--no-gif] [--backend B] [--device D] ..."""

from __future__ import annotations

import argparse
import json

from .checks import add_wait_argument, check_args


def register(sub) -> None:
    p = sub.add_parser("render", help="trajectory -> video: composite, relight, shadows, encode",
                       description="Compose every trajectory frame from the photo (inpainted background, warped "
                       "cut-outs in depth order, relighting, contact shadows), encode video.mp4 (H.264, yuv420p) "
                       "and preview.gif, draw sheet.png, and write render.json with quality figures.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="run folder with scene.json and trajectory.json")
    add_render_arguments(p)
    p.add_argument("--json", action="store_true", help="print render.json")
    add_wait_argument(p)
    p.set_defaults(run=run)


def add_render_arguments(p) -> None:
    """Rendering flags, shared with ``physlayer animate``."""
    p.add_argument("--size", type=int, metavar="N", help="longest side of the video in px "
                   "(default: the plan's simulation.size, else the photo's)")
    p.add_argument("--fps", type=float, metavar="F", help="playback rate (default: real time, 1/dt of the frames)")
    p.add_argument("--frames-png", action="store_true", help="also write frames/NNNN.png")
    p.add_argument("--no-gif", action="store_true", help="skip preview.gif")
    p.add_argument("--backend", choices=["opencv", "torch"], default="opencv",
                   help="compositing backend (torch: batched grid_sample, for large/long videos)")
    p.add_argument("--device", choices=["cpu", "cuda"], default="cpu", help="torch device (with --backend torch)")
    p.add_argument("--no-relight", action="store_true", help="do not re-shade turning or receding objects")
    p.add_argument("--no-shadows", action="store_true", help="do not draw contact shadows")
    p.add_argument("--preset", default="ultrafast", metavar="P",
                   help="x264 preset (ultrafast..veryslow): slower = smaller file at the same quality")
    p.add_argument("--no-quality", action="store_true", help="skip the quality figures in render.json")


def render_options(args: argparse.Namespace):
    from ..synthesis import RenderOptions

    return RenderOptions(size=args.size, fps=args.fps, frames_png=args.frames_png, gif=not args.no_gif,
                         backend=args.backend, device=args.device, relight=not args.no_relight,
                         shadows=not args.no_shadows, quality=not args.no_quality,
                         preset=args.preset)



def run(args: argparse.Namespace) -> int:
    import sys

    from ..rundir import RunDir
    from ..synthesis import render_run

    check_args(args)
    opts = render_options(args)
    opts.check()

    def progress(stage: str, fraction: float, message: str) -> None:
        if not args.json and sys.stderr.isatty():
            print(f"\r{stage}: {message}   ", end="", file=sys.stderr, flush=True)

    run = RunDir(args.run_dir, create=False)
    with run.transaction("render", wait=args.wait, command="render"):
        rep = render_run(run, opts, progress)
    if args.json:
        print(json.dumps(rep.model_dump(mode="json"), indent=2))
        return 0
    if sys.stderr.isatty():
        print(file=sys.stderr)
    q = rep.quality
    print(f"{args.run_dir}: video.mp4 {rep.video_width}x{rep.video_height}, {rep.frame_count} frames at "
          f"{rep.fps:.3g} fps ({rep.duration_s:.2f} s), {rep.timings_ms.get('total', 0):.0f} ms")
    if q is not None:
        psnr = f"{q.background_psnr_db:.1f} dB" if q.background_psnr_db is not None else "n/a"
        mot = f"{q.motion_mean_px:.2f} px" if q.motion_mean_px is not None else "n/a"
        flick = f"{q.temporal_flicker:.4f}" if q.temporal_flicker is not None else "n/a"
        print(f"  motion error {mot}, background PSNR {psnr}, flicker score {flick}")
    return 0
