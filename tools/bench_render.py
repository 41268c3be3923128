"""Benchmark of the renderer: compose + relight + shadows + encode (mp4 and GIF).

    python tools/bench_render.py                 # the issue's cases, median of 3 runs
    python tools/bench_render.py --repeat 5 --json
    python tools/bench_render.py --backend torch --device cuda

Cases: 16 frames at 512x512 with 3 moving objects (target <= 300 ms on the 2-core machine),
the default smooth video of 160 frames (target <= 1.2 s), and both at 1024x1024. Each time is
``render()`` into a fresh run folder with quality figures and sheet off (what the targets
measure); the full render with quality figures and sheet is timed besides.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from physlayer_agent.rundir import RunDir  # noqa: E402
from physlayer_agent.synthesis import RenderOptions, render  # noqa: E402
from physlayer_agent.testing.synthetic_render import Thing, linear_motion, synthetic_inputs  # noqa: E402

TARGETS_MS = {(512, 16): 300.0, (512, 160): 1200.0}


def scene(size: int, frames: int):
    s = size / 512
    things = [Thing("ball", "disc", 120 * s, 140 * s, 100 * s, (220, 40, 40), 2.0),
              Thing("box", "box", 380 * s, 200 * s, 96 * s, (40, 200, 60), 3.0),
              Thing("can", "disc", 260 * s, 380 * s, 90 * s, (40, 60, 220), 1.5)]
    # ~2 s of motion whatever the frame count: turning, receding, crossing
    k = 160 / frames
    motion = {"ball": linear_motion(2.0 * s * k, 0.8 * s * k, 0.03 * k, 0.004 * k),
              "box": linear_motion(-1.8 * s * k, 0.5 * s * k, -0.02 * k, -0.003 * k),
              "can": linear_motion(0.9 * s * k, -1.2 * s * k, 0.05 * k, 0.0)}
    return synthetic_inputs(things, width=size, height=size, frames=frames, motion=motion)


def _cpu() -> float:
    """CPU seconds of this process and its finished children (the ffmpeg encoders)."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def time_render(inp, opts: RenderOptions, repeat: int) -> tuple[float, dict, float]:
    """(median wall ms, the last run's stage timings, median CPU ms incl. ffmpeg)."""
    times, cpus, last = [], [], {}
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as d:
            c, t = _cpu(), time.perf_counter()
            rep = render(inp, RunDir(Path(d) / "run"), opts)
            times.append((time.perf_counter() - t) * 1e3)
            cpus.append((_cpu() - c) * 1e3)
            last = rep.timings_ms
    return statistics.median(times), last, statistics.median(cpus)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--backend", default="opencv", choices=["opencv", "torch"])
    ap.add_argument("--device", default="cpu", choices=["cpu", "cuda"])
    ap.add_argument("--sizes", default="512,1024")
    ap.add_argument("--frames", default="16,160")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    rows = []
    for size in (int(v) for v in args.sizes.split(",")):
        for n in (int(v) for v in args.frames.split(",")):
            inp = scene(size, n)
            fast = RenderOptions(size=size, backend=args.backend, device=args.device, quality=False, sheet=False)
            full = RenderOptions(size=size, backend=args.backend, device=args.device)
            if args.backend == "torch":
                time_render(inp, fast, 1)  # warm-up: torch import and first-call costs
            ms, parts, cpu = time_render(inp, fast, args.repeat)
            ms_full, parts_full, _ = time_render(inp, full, max(1, args.repeat // 2))
            target = TARGETS_MS.get((size, n))
            rows.append({"size": size, "frames": n, "objects": 3, "backend": args.backend, "device": args.device,
                         "render_ms": round(ms, 1), "cpu_ms": round(cpu, 1), "target_ms": target,
                         "meets_target": None if target is None else ms <= target,
                         "parts_ms": parts, "full_render_ms": round(ms_full, 1),
                         "quality_ms": parts_full.get("quality"), "sheet_ms": parts_full.get("sheet")})
    load = os.getloadavg()[0]
    if args.json:
        print(json.dumps({"load_avg_1min": load, "cpus": os.cpu_count(), "rows": rows}, indent=2))
    else:
        print(f"load average {load:.2f} on {os.cpu_count()} cores (timings scale with it)")
        print(f"{'size':>5} {'frames':>6} {'render ms':>10} {'cpu ms':>7} {'target':>7} {'ok':>4}  "
              f"{'prepare':>8} {'compose':>8} {'enc wait':>8}  {'+quality':>8} {'+sheet':>7}")
        for r in rows:
            p = r["parts_ms"]
            ok = "" if r["meets_target"] is None else ("yes" if r["meets_target"] else "NO")
            tgt = "" if r["target_ms"] is None else f"{r['target_ms']:.0f}"
            print(f"{r['size']:>5} {r['frames']:>6} {r['render_ms']:>10.1f} {r['cpu_ms']:>7.0f} {tgt:>7} {ok:>4}  "
                  f"{p.get('prepare', 0):>8.1f} {p.get('compose', 0):>8.1f} {p.get('encode_wait', 0):>8.1f}  "
                  f"{r['quality_ms'] or 0:>8.1f} {r['sheet_ms'] or 0:>7.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
