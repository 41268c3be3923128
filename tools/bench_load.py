"""Load benchmark of the MCP server over streamable HTTP: 1, 4 and 8 clients at once.

Starts ``physlayer mcp --transport http`` on 127.0.0.1 (loopback only) with a root holding
scikit-image's coffee photo, then for each client count runs the whole pipeline (the
``animate`` tool: analysis, offline plan, physics with checks, H.264 render) in a loop from
every client for a bounded time. Reports pipelines per minute, median and p95 latency,
errors, the server's peak RSS (VmHWM) and the disk each run used; the server's retention
policy (``--keep-runs``) bounds the disk meanwhile.

    python tools/bench_load.py [--clients 1 4 8] [--seconds 40] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
CUP = {"label": "cup", "box": {"x0": 175, "y0": 35, "x1": 445, "y1": 300}}


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _rss_kb(pid: int, key: str = "VmHWM") -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1])
    return 0


def _server(root: Path, port: int, keep: int) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("PHYSLAYER_MCP_TOKEN", None)
    cmd = [sys.executable, "-m", "physlayer_agent", "mcp", "--transport", "http", "--host", "127.0.0.1",
           "--port", str(port), "--root", str(root), "--keep-runs", str(keep)]
    proc = subprocess.Popen(cmd,
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(proc.stderr.read().decode()[-2000:])
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                return proc
        except OSError:
            time.sleep(0.1)
    proc.kill()
    raise RuntimeError("server did not start")


def load(url: str, clients: int, seconds: float) -> dict:
    import anyio
    import mcp
    from mcp.client.streamable_http import streamable_http_client

    latencies: list[float] = []
    errors: list[str] = []
    run_ids: list[str] = []
    stop = time.monotonic() + seconds

    async def client(i: int) -> None:
        async with mcp.Client(streamable_http_client(url), mode="auto") as c:
            while time.monotonic() < stop:
                t0 = time.perf_counter()
                r = await c.call_tool("animate", {"image": "coffee.png", "instruction": "push the cup to the left",
                                                  "objects": [CUP], "planner": "offline"})
                if r.is_error or r.structured_content.get("status") not in ("rendered", "checks_failed"):
                    errors.append(r.content[0].text[:200] if r.content else "error")
                    continue
                latencies.append(time.perf_counter() - t0)
                run_ids.append(r.structured_content["run_id"])

    async def main() -> None:
        async with anyio.create_task_group() as tg:
            for i in range(clients):
                tg.start_soon(client, i)

    t0 = time.perf_counter()
    anyio.run(main)
    wall = time.perf_counter() - t0
    lat = sorted(latencies)
    p95 = lat[min(len(lat) - 1, int(round(0.95 * (len(lat) - 1))))] if lat else None
    return {"clients": clients, "pipelines": len(lat), "wall_s": round(wall, 1),
            "per_min": round(60 * len(lat) / wall, 2), "p50_s": round(statistics.median(lat), 2) if lat else None,
            "p95_s": round(p95, 2) if p95 is not None else None, "errors": len(errors), "error_samples": errors[:3],
            "run_ids": run_ids}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clients", type=int, nargs="+", default=[1, 4, 8])
    ap.add_argument("--seconds", type=float, default=40.0, help="load time per client count (bounded)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    import numpy as np
    import skimage.data
    from PIL import Image

    work = Path(tempfile.mkdtemp(prefix="physlayer-load-"))
    try:
        Image.fromarray(np.ascontiguousarray(skimage.data.coffee())).save(work / "coffee.png")
        port = _port()
        proc = _server(work, port, keep=50)
        rows = []
        try:
            for n in args.clients:
                row = load(f"http://127.0.0.1:{port}/mcp", n, min(args.seconds, 300.0))
                sizes = [sum(f.stat().st_size for f in (work / "runs" / rid).rglob("*") if f.is_file())
                         for rid in row.pop("run_ids") if (work / "runs" / rid).is_dir()]
                row["disk_per_run_mb"] = round(statistics.median(sizes) / 1e6, 2) if sizes else None
                row["peak_rss_mb"] = round(_rss_kb(proc.pid) / 1024, 1)
                row["runs_kept"] = len([p for p in (work / "runs").iterdir() if p.is_dir()])
                rows.append(row)
                if not args.json:
                    print(f"{n} client(s): {row['per_min']} pipelines/min, p50 {row['p50_s']} s, p95 {row['p95_s']} s, "
                          f"errors {row['errors']}, peak RSS {row['peak_rss_mb']} MB, {row['disk_per_run_mb']} MB/run, "
                          f"{row['runs_kept']} runs kept", flush=True)
        finally:
            proc.terminate()
            proc.wait(10)
        if args.json:
            print(json.dumps(rows, indent=2))
        return 0 if all(r["errors"] == 0 for r in rows) else 1
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
