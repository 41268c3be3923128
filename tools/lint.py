"""Lint and type gate with a baseline: no new finding gets in, old ones may only go away.

Also runs pylint's duplicate-code check on the package, which has no baseline: it is clean.

Runs ``ruff check`` (rules and complexity limit in pyproject.toml) and ``mypy`` (package),
counts findings per (file, rule) and compares them with ``tools/lint_baseline.json``. A count
above its baseline fails; a count below it is reported so that the baseline can be tightened
with ``--update``. Counting per file and rule, not per line, keeps the baseline stable while
code moves around inside a file.

    python tools/lint.py            # exit 1 when anything is new
    python tools/lint.py --update   # rewrite the baseline (only ever to shrink it)
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BASELINE = ROOT / "tools" / "lint_baseline.json"
MYPY_LINE = re.compile(r"^(?P<file>[^:]+):\d+: error: .*\[(?P<code>[a-z0-9-]+)\]$")


def ruff_findings() -> tuple[Counter[str], list[str]]:
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "--output-format", "json", "."],
                         cwd=ROOT, capture_output=True, text=True)
    if out.returncode not in (0, 1):
        raise SystemExit(f"ruff failed to run: {out.stderr.strip()}")
    counts: Counter[str] = Counter()
    lines = []
    for f in json.loads(out.stdout or "[]"):
        rel = Path(f["filename"]).resolve().relative_to(ROOT).as_posix()
        counts[f"ruff {rel} {f['code']}"] += 1
        lines.append(f"{rel}:{f['location']['row']}: {f['code']} {f['message']}")
    return counts, lines


def mypy_findings() -> tuple[Counter[str], list[str]]:
    out = subprocess.run([sys.executable, "-m", "mypy", "--no-error-summary", "--show-error-codes", "--no-pretty"],
                         cwd=ROOT, capture_output=True, text=True)
    counts: Counter[str] = Counter()
    lines = []
    for line in out.stdout.splitlines():
        m = MYPY_LINE.match(line.strip())
        if m:
            counts[f"mypy {m['file']} {m['code']}"] += 1
            lines.append(line.strip())
    if out.returncode not in (0, 1) or (out.returncode == 1 and not counts):
        raise SystemExit(f"mypy failed to run:\n{out.stdout[-2000:]}{out.stderr[-2000:]}")
    return counts, lines


def duplicate_blocks() -> list[str]:
    """pylint's duplicate-code check over the package: no block of six or more lines twice."""
    out = subprocess.run([sys.executable, "-m", "pylint", "--disable=all", "--enable=duplicate-code",
                          "--min-similarity-lines=6", "--ignore-imports=yes", "--ignore-signatures=yes",
                          "--ignore-docstrings=yes", "--ignore-comments=yes", "--score=no", "physlayer_agent"],
                         cwd=ROOT, capture_output=True, text=True)
    if out.returncode & 1 or out.returncode & 32:  # fatal / usage error, not findings
        raise SystemExit(f"pylint failed to run: {out.stderr.strip()[-2000:]}")
    return [line for line in out.stdout.splitlines() if line.strip()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--update", action="store_true", help="rewrite the baseline from today's findings")
    args = ap.parse_args(argv)
    ruff_c, ruff_l = ruff_findings()
    mypy_c, mypy_l = mypy_findings()
    now = ruff_c + mypy_c
    if args.update:
        BASELINE.write_text(json.dumps(dict(sorted(now.items())), indent=1) + "\n")
        print(f"baseline: {sum(now.values())} findings in {len(now)} (file, rule) pairs")
        return 0
    base = Counter(json.loads(BASELINE.read_text())) if BASELINE.exists() else Counter()
    new = {k: n - base[k] for k, n in now.items() if n > base[k]}
    gone = {k: base[k] - now[k] for k in base if now[k] < base[k]}
    for key, extra in sorted(new.items()):
        tool, file, code = key.split(" ")
        print(f"NEW  {tool} {file} {code}: {extra} more than the baseline")
        pool = ruff_l if tool == "ruff" else mypy_l
        for line in pool:
            if line.startswith(file + ":") and code in line:
                print(f"       {line}")
    if gone:
        print(f"{sum(gone.values())} baseline findings are fixed: run 'python tools/lint.py --update' to shrink it")
    dups = duplicate_blocks()
    if dups:
        print("NEW  repeated blocks of >= 6 lines in the package (pylint duplicate-code):")
        print("\n".join(f"       {line}" for line in dups[:200]))
    total = sum(now.values())
    print(f"lint: {total} findings (baseline {sum(base.values())}); {sum(new.values())} new")
    return 1 if new or dups else 0


if __name__ == "__main__":
    sys.exit(main())
