"""physlayer analyze -- placeholder until its stage lands."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("analyze", help="photo -> scene: segment objects, estimate depth, layers, supports, inpaint, intrinsics")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..errors import PhysLayerError

    raise PhysLayerError("'analyze' is not available yet")
