"""Benchmark: analyze (including the t=0 settle) of a 512x512 photo with 3, 6 and 21 objects.

Targets on a 2-core machine: <= 1.0 s with 3 objects, <= 1.5 s with 6, <= 2.5 s with 21.
The 3-object case is scikit-image's astronaut with three boxes; the 6- and 21-object cases
are block pyramids (3 and 6 levels) built from real photo textures (the cat's fur, the
temple roof and the flower as blocks, the coffee photo's wooden table as floor and wall),
given as boxes like a user's ``--object``. Prints a markdown table of per-stage medians over
``--repeat`` runs (after one warm-up run, which pays the imports) and the settle's outcome.

    python tools/bench_analyze.py [--repeat 5] [--case 3|6|21 ...]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time

import numpy as np

TARGETS_S = {3: 1.0, 6: 1.5, 21: 2.5}
BOXES = ["astronaut=20,10,370,512", "helmet=275,340,512,512", "shuttle=350,0,475,290"]


def _tex(img: np.ndarray, box: tuple[int, int, int, int], w: int, h: int) -> np.ndarray:
    import cv2

    x0, y0, x1, y1 = box
    return cv2.resize(np.ascontiguousarray(img[y0:y1, x0:x1]), (w, h), interpolation=cv2.INTER_AREA)


def pyramid_photo(levels: int, side: int = 512) -> tuple[np.ndarray, list[str]]:
    """A pyramid of ``levels`` rows of blocks (levels*(levels+1)/2 blocks) on a wooden floor."""
    from skimage import data
    from sklearn.datasets import load_sample_image

    coffee, cat = data.coffee(), data.chelsea()
    srcs = [(cat, (100, 100, 250, 250)), (load_sample_image("china.jpg"), (200, 60, 460, 200)),
            (load_sample_image("flower.jpg"), (150, 80, 450, 350))]
    rgb = _tex(coffee, (540, 0, 600, 400), side, side)  # the table's wood as the wall
    floor = side - 40
    rgb[floor:] = (_tex(coffee, (470, 20, 600, 380), side, side - floor) * 0.7).astype(np.uint8)
    bw, bh = side // (levels + 2), max(16, (floor - 60) // (levels + 1))
    boxes, n = [], 0
    x_left = (side - levels * bw) // 2
    for level in range(levels):
        for k in range(levels - level):
            img, crop = srcs[n % 3]
            x, y = x_left + level * bw // 2 + k * bw, floor - (level + 1) * bh
            block = _tex(img, crop, bw, bh)
            block[:2], block[-2:], block[:, :2], block[:, -2:] = 30, 30, 30, 30
            rgb[y:y + bh, x:x + bw] = block
            n += 1
            boxes.append(f"block {n}={max(0, x - 3)},{max(0, y - 3)},{min(side, x + bw + 3)},{min(side, y + bh + 3)}")
    return rgb, boxes


def _case(n: int) -> tuple[np.ndarray, list[str]]:
    if n == 3:
        from skimage import data

        return data.astronaut(), BOXES
    levels = {6: 3, 21: 6}[n]
    return pyramid_photo(levels)


def _bench(n: int, repeat: int) -> tuple[float, bool]:
    from physlayer_agent.perception import AnalyzeOptions, analyze, parse_object_hint
    from physlayer_agent.perception.settle import settle_summary

    rgb, boxes = _case(n)
    opts = AnalyzeOptions(objects=[parse_object_hint(b) for b in boxes])
    stages: dict[str, list[float]] = {}
    walls: list[float] = []
    cpus: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        analyze(rgb, f"{tmp}/warm", opts)
        for i in range(repeat):
            t, c = time.perf_counter(), time.process_time()
            scene = analyze(rgb, f"{tmp}/run{i}", opts)
            walls.append(time.perf_counter() - t)
            cpus.append(time.process_time() - c)
            for k, v in scene.timings_ms.items():
                stages.setdefault(k, []).append(v)
    print(f"\n### analyze 512x512, {n} objects, embedded defaults, {repeat} runs (median ms)\n")
    print("| stage | median ms | min ms |")
    print("|---|---:|---:|")
    for k, v in stages.items():
        print(f"| {k} | {statistics.median(v):.1f} | {min(v):.1f} |")
    wall = statistics.median(walls)
    print(f"| **wall** | **{wall * 1000:.1f}** | {min(walls) * 1000:.1f} |")
    print(f"| cpu (all threads) | {statistics.median(cpus) * 1000:.1f} | {min(cpus) * 1000:.1f} |")
    print(f"\nsettle: {settle_summary(scene.settle)}")
    ok = wall <= TARGETS_S[n]
    print(f"target <= {TARGETS_S[n]:.1f} s: {'PASS' if ok else 'FAIL'} ({wall:.3f} s)")
    return wall, ok


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--case", type=int, action="append", choices=sorted(TARGETS_S), help="object count (repeatable)")
    args = ap.parse_args(argv)
    results = {n: _bench(n, args.repeat) for n in (args.case or sorted(TARGETS_S))}
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"\nload average {load:.2f} on {os.cpu_count()} cores (other work inflates wall times)")
    print("| objects | wall s | target s | |\n|---:|---:|---:|---|")
    for n, (wall, ok) in results.items():
        print(f"| {n} | {wall:.3f} | {TARGETS_S[n]:.1f} | {'PASS' if ok else 'FAIL'} |")
    return 0 if all(ok for _, ok in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
