"""Benchmark: `physlayer animate` on real photos, wall time as a user sees it (a fresh
process: imports, analysis with the t=0 settle, planning with the checks, render, encode).

Targets (issue 11): <= 2.0 s with --frames 16, <= 3.0 s with the smooth default (every step).

    python tools/bench_animate.py [--runs 3]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CASES = [  # photo, view, objects (--object), instruction
    ("skimage:coffee", "top", ["cup=170,15,415,305", "saucer=75,90,485,392", "spoon=320,62,428,328"],
     "push the cup to the left"),
    ("skimage:chelsea", "side", ["cat=10,0,400,300"], "drop a tennis ball on the cat"),
    ("skimage:rocket", "side", ["rocket=300,125,350,420"], "push the rocket to the left"),
    ("sklearn:flower.jpg", "side", ["flower=170,83,447,360"], "remove the flower"),
]


def _photo(name: str, folder: Path) -> Path:
    import cv2

    from physlayer_agent.evaluation.corpus import PhotoScene, load_photo

    rgb = load_photo(PhotoScene(photo=name), ".")
    p = folder / (name.split(":")[1].split(".")[0] + ".png")
    cv2.imwrite(str(p), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    return p


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    exe = shutil.which("physlayer")
    base = [exe] if exe else [sys.executable, "-m", "physlayer_agent"]
    print("| photo | size | instruction | frames | median s | min s | target |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for name, view, objects, text in CASES:
            img = _photo(name, folder)
            import cv2

            h, w = cv2.imread(str(img)).shape[:2]
            for frames, target in (("16", 2.0), (None, 3.0)):
                times = []
                for k in range(args.runs):
                    cmd = [*base, "animate", str(img), text, "-o", str(folder / f"run{k}"), "--view", view, "--quiet"]
                    cmd += sum((["--object", o] for o in objects), [])
                    if frames:
                        cmd += ["--frames", frames]
                    t0 = time.perf_counter()
                    subprocess.run(cmd, capture_output=True)  # exit 3 (checks failing) is timed too
                    times.append(time.perf_counter() - t0)
                med = statistics.median(times)
                ok = "met" if med <= target else "MISSED"
                print(f"| {name} | {w}x{h} | {text} | {frames or 'smooth'} | {med:.2f} | {min(times):.2f} | "
                      f"<= {target} s ({ok}) |", flush=True)


if __name__ == "__main__":
    main()
