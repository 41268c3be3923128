"""Benchmark: analyze of a 512x512 photo with three and with six given boxes, embedded defaults.

Targets: <= 1.0 s with 3 objects and <= 1.5 s with 6 on a 2-core machine. Prints a markdown
table of per-stage medians over ``--repeat`` runs (after one warm-up run, which pays the
imports).

    python tools/bench_analyze.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time

CASES = {
    3: (["astronaut=20,10,370,512", "helmet=275,340,512,512", "shuttle=350,0,475,290"], 1.0),
    6: (["astronaut=20,10,370,512", "helmet=275,340,512,512", "shuttle=350,0,475,290",
         "patch=130,342,215,428", "name tag=275,336,336,380", "flag=0,0,100,512"], 1.5),
}


def run_case(rgb, boxes: list[str], repeat: int) -> tuple[dict[str, list[float]], list[float], list[float]]:
    from physlayer_agent.perception import AnalyzeOptions, analyze, parse_object_hint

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
    return stages, walls, cpus


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    from skimage import data

    rgb = data.astronaut()  # 512x512, shipped with scikit-image
    ok = True
    for n, (boxes, target) in CASES.items():
        stages, walls, cpus = run_case(rgb, boxes, args.repeat)
        print(f"\nanalyze 512x512, {n} boxes, embedded defaults, {args.repeat} runs (median ms)\n")
        print("| stage | median ms | min ms |")
        print("|---|---:|---:|")
        for k, v in stages.items():
            print(f"| {k} | {statistics.median(v):.1f} | {min(v):.1f} |")
        wall = statistics.median(walls)
        print(f"| **wall** | **{wall * 1000:.1f}** | {min(walls) * 1000:.1f} |")
        print(f"| cpu (all threads) | {statistics.median(cpus) * 1000:.1f} | {min(cpus) * 1000:.1f} |")
        print(f"\n{n} objects, target <= {target:.1f} s: {'PASS' if wall <= target else 'FAIL'} ({wall:.3f} s)")
        ok &= wall <= target
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"\nload average {load:.2f} on {os.cpu_count()} cores (other work inflates wall times)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
