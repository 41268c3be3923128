"""physlayer plan -- placeholder until its stage lands."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("plan", help="instruction -> validated plan (offline planner or an LLM), with retries on physics failures")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..errors import PhysLayerError

    raise PhysLayerError("'plan' is not available yet")
