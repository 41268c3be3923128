"""physlayer animate -- placeholder until its stage lands."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("animate", help="photo + instruction -> video, the whole loop")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..errors import PhysLayerError

    raise PhysLayerError("'animate' is not available yet")
