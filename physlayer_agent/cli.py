"""``physlayer``: the command-line shell over the stage functions.

Each subcommand lives in ``physlayer_agent/commands/<name>.py`` with ``register(subparsers)``
and ``run(args) -> int``. Command modules import nothing heavy at module level (no cv2,
onnxruntime or torch) so ``physlayer --help`` stays fast; the work is imported inside
``run``.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from . import __version__

__all__ = ["main", "build_parser", "COMMANDS"]

# Order is the order of the help text: the pipeline, then the whole loop, then tools.
COMMANDS = [
    "analyze",
    "plan",
    "simulate",
    "render",
    "animate",
    "refine",
    "batch",
    "demo",
    "eval",
    "import_physgen",
    "mcp",
    "schema",
    "validate",
    "runs",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="physlayer",
        description="Animate a still photo with real physics from one sentence.",
        epilog="Pipeline: analyze -> plan -> simulate -> render (or all at once: animate). "
        "Run 'physlayer demo' to see it work.",
    )
    parser.add_argument("--version", action="version", version=f"physlayer {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f".commands.{name}", __package__).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from .errors import PhysLayerError, UserError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    try:
        return int(args.run(args) or 0)
    except UserError as e:
        print(f"physlayer {args.command}: error: {_bounded(str(e))}", file=sys.stderr)
        return e.exit_code
    except PhysLayerError as e:
        print(f"physlayer {args.command}: {_bounded(str(e))}", file=sys.stderr)
        return e.exit_code
    except RecursionError:
        print(f"physlayer {args.command}: error: an input is nested too deeply; allowed: at most 64 levels",
              file=sys.stderr)
        return 2
    except BrokenPipeError:  # `physlayer schema plan | head`: the reader left, not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print(f"physlayer {args.command}: interrupted", file=sys.stderr)
        return 130


def _bounded(text: str, limit: int = 2000) -> str:
    """A message is read by a person: a huge echoed value is cut, with its length said."""
    if len(text) <= limit:
        return text
    return f"{text[: limit - 60]}... (message cut; {len(text)} characters)"


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
