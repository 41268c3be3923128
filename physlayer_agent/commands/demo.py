"""physlayer demo -- placeholder until its stage lands."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("demo", help="run the built-in demo scene for insert, remove and control")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..errors import PhysLayerError

    raise PhysLayerError("'demo' is not available yet")
