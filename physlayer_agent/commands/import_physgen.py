"""physlayer import-physgen -- placeholder until its stage lands."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("import-physgen", help="convert a PhysGen scene folder to a run folder")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..errors import PhysLayerError

    raise PhysLayerError("'import-physgen' is not available yet")
