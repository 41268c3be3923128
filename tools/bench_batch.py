"""Benchmark: `physlayer batch` from 1 to 2 workers, threads pinned and not, against the ideal.

    python tools/bench_batch.py [--jobs 8] [--size 384] [--repeat 2] [--no-dask]

Eight real jobs (scikit-image's coffee photo at 384x256 and its mirror image, four
instructions each, the default smooth video), run with ``--force`` into a fresh folder for
every configuration: the local pool with 1 and 2 workers, each unpinned (the libraries'
own thread pools) and pinned (``--threads-per-worker auto`` = cores / workers for OpenCV, BLAS
and ffmpeg), and a Dask LocalCluster of 2 worker processes on loopback. Wall time includes
starting the pool's processes (the cluster is started before the clock). Memory is each
worker process's peak RSS (``ru_maxrss``) as its jobs report it. Prints a markdown table.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

BOXES = {"cup": (175, 35, 445, 300), "spoon": (60, 250, 300, 335), "saucer": (95, 15, 535, 390)}  # in 600x400
INSTRUCTIONS = [("push the cup to the left", "top"), ("remove the spoon", "top"),
                ("drop a red rubber ball on the saucer", "side"), ("push the cup to the right", "top")]


def make_jobs(folder: Path, n: int, size: int) -> Path:
    import cv2
    from skimage import data

    coffee = data.coffee()
    h, w = coffee.shape[:2]
    s = size / w
    photo = cv2.resize(coffee, (size, round(h * s)), interpolation=cv2.INTER_AREA)
    lines = []
    for mirrored in (False, True):
        img = photo[:, ::-1] if mirrored else photo
        path = folder / ("coffee_mirror.png" if mirrored else "coffee.png")
        cv2.imwrite(str(path), cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
        for instruction, view in INSTRUCTIONS:
            objects = []
            for label, (x0, y0, x1, y1) in BOXES.items():
                if mirrored:
                    x0, x1 = w - x1, w - x0
                objects.append(f"{label}={x0 * s:.0f},{y0 * s:.0f},{x1 * s:.0f},{y1 * s:.0f}")
            lines.append({"photo": path.name, "instruction": instruction, "objects": objects,
                          "options": {"view": view}})
    jobs = folder / "jobs.jsonl"
    jobs.write_text("".join(json.dumps(j) + "\n" for j in lines[:n]))
    return jobs


def measure(jobs_file: Path, folder: Path, name: str, **kwargs) -> dict:
    from physlayer_agent.batch.jobs import load_jobs
    from physlayer_agent.batch.runner import run_batch

    jobs = load_jobs(jobs_file)
    t0 = time.perf_counter()
    result = run_batch(jobs, folder / name, force=True, **kwargs)
    wall = time.perf_counter() - t0
    per_worker: dict[str, float] = {}
    for r in result.records:
        per_worker[r["worker"]] = max(per_worker.get(r["worker"], 0.0), r.get("peak_rss_mb") or 0.0)
    return {"wall": wall, "ok": sum(r["status"] == "ok" for r in result.records), "n": len(result.records),
            "job_s": statistics.median(r["seconds"] for r in result.records),
            "cpu_per_job": statistics.median(r["cpu_s"] / r["seconds"] for r in result.records),
            "workers": len(per_worker),
            "rss": max(per_worker.values())}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jobs", type=int, default=8)
    ap.add_argument("--size", type=int, default=384)
    ap.add_argument("--repeat", type=int, default=2, help="runs per configuration; the table has the fastest")
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    from physlayer_agent.batch.executor import default_workers

    cores = default_workers()
    load0 = os.getloadavg()[0]
    t_start = time.perf_counter()
    configs = [("local, 1 worker", {"workers": 1}), ("local, 2 workers", {"workers": 2}),
               ("local, 1 worker, pinned", {"workers": 1, "threads_per_worker": max(1, cores // 1)}),
               ("local, 2 workers, pinned", {"workers": 2, "threads_per_worker": max(1, cores // 2)})]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        jobs_file = make_jobs(folder, args.jobs, args.size)
        runs: dict[str, list[dict]] = {name: [] for name, _ in configs}
        for k in range(args.repeat):  # interleaved, so a change in the machine's load hits every configuration
            for name, kw in configs:
                runs[name].append(measure(jobs_file, folder, f"r{k}", **kw))
        results = {name: min(r, key=lambda x: x["wall"]) for name, r in runs.items()}
        if not args.no_dask:
            from distributed import LocalCluster

            with LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                              dashboard_address="127.0.0.1:0") as cluster:
                for name, kw in [("dask LocalCluster, 2 workers", {}),
                                 ("dask LocalCluster, 2 workers, pinned", {"threads_per_worker": 1})]:
                    dask_runs = [measure(jobs_file, folder, f"d{k}", scheduler=cluster.scheduler_address, **kw)
                            for k in range(args.repeat)]
                    results[name] = min(dask_runs, key=lambda x: x["wall"])
    import cv2
    import numpy as np

    print(f"Generated by `python tools/bench_batch.py --jobs {args.jobs} --size {args.size} --repeat {args.repeat}` "
          f"on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} (took {time.perf_counter() - t_start:.0f} s); "
          f"{cores} cores, {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
          f"numpy {np.__version__}, OpenCV {cv2.__version__}; load average {load0:.2f} at the start, "
          f"{os.getloadavg()[0]:.2f} at the end.\n")
    print(f"| configuration | jobs ok | wall s (best of {args.repeat}) | median job s | cores busy per job | "
          "speed-up vs 1 worker | ideal | worker processes | peak RSS per worker MB |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, r in results.items():
        base = results["local, 1 worker, pinned" if "pinned" in name else "local, 1 worker"]
        speed = base["wall"] / r["wall"]
        ideal = "1.9x" if "2 workers" in name else "1x"
        print(f"| {name} | {r['ok']}/{r['n']} | {r['wall']:.2f} | {r['job_s']:.2f} | {r['cpu_per_job']:.2f} | "
              f"{speed:.2f}x | {ideal} | "
              f"{r['workers']} | {r['rss']:.0f} |")


if __name__ == "__main__":
    main()
