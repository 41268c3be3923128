"""physlayer mcp [--transport stdio|http] [--host H] [--port N] [--root DIR ...] [--runs-dir DIR] [--token T]"""

from __future__ import annotations

import argparse

PROVIDERS = ["offline", "openai", "anthropic", "gemini"]


def register(sub) -> None:
    p = sub.add_parser(
        "mcp", help="serve the stages as MCP tools (stdio or streamable HTTP)",
        description="Serve PhysLayer as an MCP server: tools analyze_scene, segment_object, estimate_depth, "
        "build_layers, get_plan_schema, validate_plan, simulate, render, animate; resources physlayer://runs/{id}/... "
        "and physlayer://schemas/...; prompt animate-photo. stdio by default.",
        epilog='Client config: {"mcpServers": {"physlayer": {"command": "physlayer", "args": ["mcp", "--root", "/path/to/photos"]}}}',
    )
    p.add_argument("--transport", choices=["stdio", "http"], default="stdio", help="stdio (default) or streamable HTTP at /mcp")
    p.add_argument("--host", default="127.0.0.1", help="HTTP bind address (default 127.0.0.1; DNS-rebinding protection is on)")
    p.add_argument("--port", type=int, default=8765, help="HTTP port (default 8765)")
    p.add_argument("--root", action="append", metavar="DIR", dest="roots",
                   help="folder whose images clients may name (repeatable; default: the working directory)")
    p.add_argument("--runs-dir", metavar="DIR", help="where run folders go (default: <first root>/runs)")
    p.add_argument("--token", help="HTTP only: require 'Authorization: Bearer TOKEN' (or set PHYSLAYER_MCP_TOKEN)")
    p.add_argument("--provider", choices=PROVIDERS, default="offline",
                   help="planner for the animate tool (default offline: the client's model through sampling when it "
                   "supports it, else the offline planner)")
    p.add_argument("--model", help="model name for --provider")
    g = p.add_argument_group("retention (run folders under --runs-dir; the oldest go first, never one in progress)")
    g.add_argument("--keep-runs", type=int, default=200, metavar="N", help="keep at most N runs (default 200)")
    g.add_argument("--max-runs-bytes", default="5G", metavar="SIZE", help="keep at most SIZE of runs (default 5G)")
    g.add_argument("--max-run-age", type=float, metavar="HOURS",
                   help="delete runs older than HOURS (default: no limit)")
    g.add_argument("--max-run-bytes", default="1G", metavar="SIZE",
                   help="refuse a run that would exceed SIZE (default 1G)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import os
    import sys
    from pathlib import Path

    from ..errors import UserError
    from ..server.app import TOKEN_ENV, ServerConfig, serve_http, serve_stdio

    if not (0 < args.port < 65536):
        raise UserError(f"--port {args.port}: allowed 1 to 65535")
    if args.token and args.transport == "stdio":
        raise UserError("--token applies to --transport http only (a stdio server is reached only by its parent)")
    token = args.token or os.environ.get(TOKEN_ENV)
    if args.transport == "http" and args.host not in ("127.0.0.1", "localhost", "::1") and not token:
        print(f"physlayer mcp: warning: serving on {args.host} without --token; anyone who can reach it can use it",
              file=sys.stderr)
    from ..retention import Retention
    from .checks import check_range
    from .runs import parse_size

    check_range("--keep-runs", args.keep_runs, 1, 10_000_000)
    check_range("--max-run-age", args.max_run_age, 0.001, 1e6, "hours")
    retention = Retention(max_runs=args.keep_runs, max_bytes=parse_size(args.max_runs_bytes, "--max-runs-bytes"),
                          max_age_s=args.max_run_age * 3600 if args.max_run_age is not None else None)
    config = ServerConfig(roots=[Path(r) for r in (args.roots or [os.getcwd()])],
                          runs_dir=Path(args.runs_dir) if args.runs_dir else None,
                          provider=args.provider, model=args.model, retention=retention,
                          max_run_bytes=parse_size(args.max_run_bytes, "--max-run-bytes"))
    if args.transport == "stdio":
        serve_stdio(config)
    else:
        print(f"physlayer mcp: streamable HTTP on http://{args.host}:{args.port}/mcp", file=sys.stderr)
        serve_http(config, host=args.host, port=args.port, token=token)
    return 0
