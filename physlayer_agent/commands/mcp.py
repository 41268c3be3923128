"""physlayer mcp -- placeholder until its stage lands."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("mcp", help="serve the stages as MCP tools (stdio or streamable HTTP)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..errors import PhysLayerError

    raise PhysLayerError("'mcp' is not available yet")
