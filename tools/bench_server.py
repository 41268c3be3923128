"""Benchmarks of the MCP server's two speed targets.

1. stdio start: spawn ``python -m physlayer_agent mcp``, send initialize + tools/list over
   its stdin, time until the tools/list response arrives (target <= 1.5 s).
2. cheap tool round trip in-process: the SDK Client calling ``validate_plan`` (no run) and
   ``get_plan_schema`` through the in-memory transport (target <= 10 ms p50).

    python tools/bench_server.py [--starts 5] [--calls 200] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

START_TARGET_S = 1.5
CALL_TARGET_MS = 10.0


def _rpc(proc, msg: dict) -> None:
    proc.stdin.write((json.dumps(msg) + "\n").encode())
    proc.stdin.flush()


def _read_id(proc, want: int) -> dict:
    while True:
        line = proc.stdout.readline()
        if not line:
            raise RuntimeError(f"server closed stdout: {proc.stderr.read().decode()[-2000:]}")
        msg = json.loads(line)
        if msg.get("id") == want:
            return msg


def stdio_start(root: str) -> tuple[float, int]:
    """Seconds from spawn to the tools/list response, and the number of tools listed."""
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "physlayer_agent", "mcp", "--root", root],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=root)
    try:
        _rpc(proc, {"jsonrpc": "2.0", "id": 1, "method": "initialize",
                    "params": {"protocolVersion": "2025-11-25", "capabilities": {},
                               "clientInfo": {"name": "bench", "version": "0"}}})
        _read_id(proc, 1)
        _rpc(proc, {"jsonrpc": "2.0", "method": "notifications/initialized"})
        _rpc(proc, {"jsonrpc": "2.0", "id": 2, "method": "tools/list"})
        tools = _read_id(proc, 2)["result"]["tools"]
        elapsed = time.perf_counter() - t0
    finally:
        proc.stdin.close()
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            proc.kill()
    return elapsed, len(tools)


def sdk_import_floor() -> float:
    """Seconds for a bare ``import mcp.server.mcpserver``: the part of the start no server can avoid."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import mcp.server.mcpserver"], check=True)
    return time.perf_counter() - t0


def in_process(root: str, calls: int, mode: str) -> dict[str, dict[str, float]]:
    import anyio
    from mcp import Client

    from physlayer_agent.server import ServerConfig, build_server

    app = build_server(ServerConfig(roots=[root]))
    plan = {"task_type": "control", "targets": ["cup"],
            "objects": [{"object_id": "cup", "mass_kg": 0.3, "friction": 0.4, "elasticity": 0.2}],
            "control": {"actions": [{"object_id": "cup", "kind": "impulse", "vector": {"x": -1, "y": 0, "z": 0}}]}}
    out: dict[str, dict[str, float]] = {}

    async def go():
        async with Client(app, mode=mode) as c:
            for name, args in (("validate_plan", {"plan": plan}), ("get_plan_schema", {"form": "openai"})):
                for _ in range(10):  # warm: first calls import the schema modules
                    await c.call_tool(name, args)
                times = []
                for _ in range(calls):
                    t = time.perf_counter()
                    r = await c.call_tool(name, args)
                    times.append(1000 * (time.perf_counter() - t))
                    assert not r.is_error, r.content[0].text
                times.sort()
                out[name] = {"p50_ms": statistics.median(times), "p90_ms": times[int(0.9 * len(times))],
                             "min_ms": times[0]}

    anyio.run(go)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=5)
    ap.add_argument("--calls", type=int, default=200)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    root = tempfile.mkdtemp(prefix="physlayer-bench-")
    starts = [stdio_start(root) for _ in range(args.starts)]
    start_s = [s for s, _ in starts]
    floor = sorted(sdk_import_floor() for _ in range(args.starts))
    result = {
        "machine": {"cpus": os.cpu_count(), "python": sys.version.split()[0]},
        "stdio_start_to_tools_list_s": {"median": statistics.median(start_s), "min": min(start_s), "max": max(start_s),
                                        "runs": len(start_s), "tools": starts[0][1], "target": START_TARGET_S,
                                        "sdk_import_median": statistics.median(floor)},
        "in_process_round_trip": {mode: in_process(root, args.calls, mode) for mode in ("auto", "legacy")},
        "call_target_ms": CALL_TARGET_MS,
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        s = result["stdio_start_to_tools_list_s"]
        print(f"stdio start -> tools/list ({s['tools']} tools): median {s['median']:.3f} s, min {s['min']:.3f} s, "
              f"max {s['max']:.3f} s over {s['runs']} runs (target <= {START_TARGET_S} s); "
              f"bare 'import mcp.server.mcpserver' alone: median {s['sdk_import_median']:.3f} s")
        for mode, per in result["in_process_round_trip"].items():
            for name, t in per.items():
                print(f"in-process {mode:6s} {name:16s} p50 {t['p50_ms']:.2f} ms  p90 {t['p90_ms']:.2f} ms  "
                      f"min {t['min_ms']:.2f} ms over {args.calls} calls (target p50 <= {CALL_TARGET_MS} ms)")
    ok = result["stdio_start_to_tools_list_s"]["median"] <= START_TARGET_S and all(
        t["p50_ms"] <= CALL_TARGET_MS for per in result["in_process_round_trip"].values() for t in per.values())
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
