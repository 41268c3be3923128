"""physlayer runs list|prune [FOLDER]: see the run folders and delete old ones.

``prune`` deletes the oldest runs first until every limit given holds (``--keep N`` runs,
``--max-bytes SIZE``, ``--older-than DAYS``), never one still being written; ``--dry-run``
only says what it would delete.
"""

from __future__ import annotations

import argparse
import json


def register(sub) -> None:
    p = sub.add_parser("runs", help="list run folders, prune old ones",
                       description="List the run folders under FOLDER (default: runs) with their size and state "
                       "(complete, interrupted, running), or prune the oldest until the limits hold.")
    sp = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    ls = sp.add_parser("list", help="the runs, oldest first")
    ls.add_argument("folder", nargs="?", default="runs", metavar="FOLDER")
    ls.add_argument("--json", action="store_true")
    pr = sp.add_parser("prune", help="delete the oldest runs until the limits hold")
    pr.add_argument("folder", nargs="?", default="runs", metavar="FOLDER")
    pr.add_argument("--keep", type=int, metavar="N", help="keep at most N runs")
    pr.add_argument("--max-bytes", metavar="SIZE", help="keep at most SIZE in all (e.g. 500M, 2G)")
    pr.add_argument("--older-than", type=float, metavar="DAYS", help="delete runs not written for DAYS days")
    pr.add_argument("--dry-run", action="store_true", help="only say what would be deleted")
    p.set_defaults(run=run)


def parse_size(text: str, flag: str = "--max-bytes") -> int:
    from ..errors import UserError

    units = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}
    t = text.strip().upper().removesuffix("B").removesuffix("I")
    unit = t[-1:] if t[-1:] in units else ""
    try:
        value = float(t[: len(t) - len(unit)] if unit else t)
    except ValueError:
        raise UserError(f"{flag} {text!r}: expected a size such as 500M or 2G") from None
    if not (value >= 0):
        raise UserError(f"{flag} {text!r}: allowed a size >= 0")
    return int(value * units[unit])


def run(args: argparse.Namespace) -> int:
    from ..errors import UserError
    from ..retention import Retention, list_runs, prune
    from .checks import check_range

    if args.action == "list":
        runs = list_runs(args.folder)
        if args.json:
            print(json.dumps([r.to_dict() for r in runs], indent=2))
            return 0
        for r in runs:
            d = r.to_dict()
            print(f"{r.id:<40} {r.bytes / 1e6:9.1f} MB  {r.status:<11} {d['modified']}  {r.artifacts} artifacts")
        print(f"{len(runs)} run(s), {sum(r.bytes for r in runs) / 1e6:.1f} MB in {args.folder}")
        return 0
    check_range("--keep", args.keep, 0, 10_000_000)
    check_range("--older-than", args.older_than, 0, 100_000, "days")
    if args.keep is None and args.max_bytes is None and args.older_than is None:
        raise UserError("runs prune: give at least one limit: --keep N, --max-bytes SIZE or --older-than DAYS")
    policy = Retention(max_runs=args.keep, max_bytes=parse_size(args.max_bytes) if args.max_bytes else None,
                       max_age_s=args.older_than * 86400 if args.older_than is not None else None)
    gone = prune(args.folder, policy, dry_run=args.dry_run)
    verb = "would delete" if args.dry_run else "deleted"
    for r in gone:
        print(f"{verb} {r.path} ({r.bytes / 1e6:.1f} MB)")
    print(f"{verb} {len(gone)} run(s), {sum(r.bytes for r in gone) / 1e6:.1f} MB ({policy.describe()})")
    return 0
