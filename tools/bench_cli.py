"""Benchmark: wall time of `physlayer --help` (target <= 0.4 s) and what it imports.

    python tools/bench_cli.py [--runs 20]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=20)
    args = ap.parse_args()
    exe = shutil.which("physlayer")
    cmd = [exe, "--help"] if exe else [sys.executable, "-m", "physlayer_agent", "--help"]
    times = []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    heavy = subprocess.run([sys.executable, "-c", "import sys; from physlayer_agent.cli import build_parser; build_parser(); "
                            "print(','.join(m for m in ('cv2','onnxruntime','torch','pymunk','mcp','numpy') if m in sys.modules) or 'none')"],
                           capture_output=True, text=True).stdout.strip()
    med = statistics.median(times)
    print("| command | runs | median s | p90 s | target | heavy modules imported |")
    print("|---|---|---|---|---|---|")
    p90 = sorted(times)[int(0.9 * (len(times) - 1))]
    print(f"| physlayer --help | {args.runs} | {med:.3f} | {p90:.3f} | <= 0.4 s ({'met' if med <= 0.4 else 'MISSED'}) | {heavy} |")


if __name__ == "__main__":
    main()
