"""physlayer schema NAME [--wire PROVIDER]"""

from __future__ import annotations

import argparse
import json

NAMES = ["scene", "plan", "trajectory", "checks", "render"]
PROVIDERS = ["openai", "anthropic", "gemini", "json"]


def register(sub) -> None:
    p = sub.add_parser("schema", help="print a JSON Schema (canonical, or the wire form for a provider)",
                       description="Print the canonical JSON Schema (Draft 2020-12) of a contract model, "
                       "or the wire schema sent to a provider.")
    p.add_argument("name", metavar="NAME", help=f"one of: {', '.join(NAMES)}")
    p.add_argument("--wire", metavar="PROVIDER", choices=PROVIDERS, help=f"wire form for: {', '.join(PROVIDERS)}")
    p.add_argument("--stripped", action="store_true", help="with --wire: list what the wire form leaves out")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..schema.registry import json_schema, model_for

    model_for(args.name)  # a clear error for an unknown name
    if args.wire:
        from ..schema.wire import wire_schema

        w = wire_schema(args.name, args.wire)
        if args.stripped:
            for s in w.stripped:
                print(f"{s.path or '/'}\t{s.keyword}\t{json.dumps(s.value)}")
            return 0
        print(json.dumps(w.schema, indent=2))
    else:
        print(json.dumps(json_schema(args.name), indent=2))
    return 0
