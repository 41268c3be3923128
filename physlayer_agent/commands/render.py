"""physlayer render -- placeholder until its stage lands."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("render", help="trajectory -> video: composite, relight, shadows, encode")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..errors import PhysLayerError

    raise PhysLayerError("'render' is not available yet")
