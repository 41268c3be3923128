"""physlayer batch JOBS -o OUT [--workers N] [--scheduler ADDRESS]: many animate jobs at once.

Exit codes: 0 every job succeeded (or was already done); 1 some job did not (its row in
summary.csv says why; the others are complete); 2 a bad jobs file or option.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser(
        "batch", help="many photo + instruction jobs at once, on a process pool or a Dask cluster",
        description="Run every job of a jobs file (JSON Lines, or YAML: photo, instruction, objects, surfaces, "
        "options = the flags of animate) into OUT/<job id>, then write OUT/summary.csv, summary.md and "
        "contact_sheet.png. Finished jobs whose inputs, options and physlayer version are unchanged are "
        "skipped; identical jobs run once; a failing job does not stop the others; the jobs of a worker that "
        "dies run again. Exit 0 all succeeded, 1 some job did not, 2 bad jobs file or option.")
    p.add_argument("jobs", metavar="JOBS", help="jobs file: .jsonl (one JSON object per line) or .yaml/.yml")
    p.add_argument("-o", "--out", metavar="OUT", required=True, help="output folder (one run folder per job)")
    p.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on a Dask cluster, e.g. tcp://HOST:8786 (needs the [dask] extra on every machine)")
    p.add_argument("--threads-per-worker", metavar="N|auto",
                   help="pin each worker's OpenCV, BLAS and ffmpeg threads to N (auto: cores / workers, 1 on a "
                   "cluster); "
                   "default: the libraries' own")
    p.add_argument("--force", action="store_true", help="run every job again, even finished ones")
    p.add_argument("--max-attempts", type=int, default=3, metavar="N",
                   help="starts of a job whose worker keeps dying before it is given up (local pool; default 3)")
    p.add_argument("--quiet", action="store_true", help="no progress")
    p.set_defaults(run=run)


def _threads(value: str | None, workers: int) -> int | None:
    from ..batch.executor import default_workers
    from ..errors import UserError

    if value is None:
        return None
    if value == "auto":
        return max(1, default_workers() // workers)
    if not value.isdigit() or not 1 <= int(value) <= 256:
        raise UserError(f"--threads-per-worker {value!r}: allowed 1..256 or 'auto'")
    return int(value)


def run(args: argparse.Namespace) -> int:
    from ..batch.executor import default_workers
    from ..batch.jobs import load_jobs
    from ..batch.progress import BatchProgress
    from ..batch.runner import run_batch
    from ..errors import UserError

    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise UserError(f"--workers {args.workers}: allowed 1..1024")
    if args.max_attempts < 1:
        raise UserError(f"--max-attempts {args.max_attempts}: allowed >= 1")
    if args.scheduler is not None and args.workers is not None:
        raise UserError("--workers is for the local pool; a --scheduler cluster has its own workers")
    workers = args.workers or default_workers()
    # auto on a cluster: one thread, as for its one-thread worker processes (see the README)
    threads = _threads(args.threads_per_worker, default_workers() if args.scheduler else workers)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"{out}: exists and is not a folder; choose another output folder")
    jobs = load_jobs(args.jobs)
    result = run_batch(jobs, out, workers=workers, scheduler=args.scheduler, threads_per_worker=threads,
                       force=args.force, progress=BatchProgress(enabled=not args.quiet),
                       max_attempts=args.max_attempts)
    failed = result.failed
    counts: dict[str, int] = {}
    for r in result.records:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    print(f"{len(result.records)} jobs in {result.seconds:.1f} s: "
          + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
    for r in failed[:10]:
        line = f"  {r['id']} (line {r['line']}): {r['status']}, exit {r.get('exit_code')}: {r.get('message') or ''}"
        print(line[:300])
    for name, path in result.files.items():
        print(f"{name}: {path}")
    sys.stdout.flush()
    return 1 if failed else 0


__all__ = ["register", "run"]
