"""``physlayer batch``: many animate jobs, each into its own run folder under OUT.

A job runs into ``OUT/.partial/<id>~<host>-<pid>-<n>`` and is renamed to ``OUT/<id>`` only
when it has finished -- well or badly -- with ``batch.json`` (its record) written last. A
worker that dies leaves only debris under ``.partial``, never a half-written run folder; the
job runs again and the debris is counted (the attempt number) and cleared. A run folder whose
``batch.json`` carries the job's current key and a made video is not made again.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import socket
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import __version__
from .executor import Done, Outcome, run_jobs
from .jobs import Job
from .keys import job_key

__all__ = ["JobTask", "BatchResult", "run_job", "run_batch", "RECORD", "PARTIAL", "plan_batch"]

RECORD = "batch.json"
PARTIAL = ".partial"
DONE_STATUSES = ("ok", "checks-failed")  # a video was made; errors and lost jobs are re-run


@dataclass
class JobTask:
    """What a worker needs for one job (picklable)."""

    job: Job
    key: str
    out: str


@dataclass
class BatchResult:
    records: list[dict[str, Any]]
    out: Path
    files: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [r for r in self.records if r["status"] != "ok"]


# -- one job, on a worker ----------------------------------------------------------------------
def run_job(task: JobTask) -> dict[str, Any]:
    """Run one job; never raises for the job's own failures (they are its record)."""
    out = Path(task.out)
    job = task.job
    final = out / str(job.id)
    partial = out / PARTIAL
    partial.mkdir(parents=True, exist_ok=True)
    me = f"{socket.gethostname()}-{os.getpid()}"
    earlier = _clear_debris(partial, str(job.id))
    tmp = Path(_fresh_dir(partial, f"{job.id}~{me}"))
    started, cpu0 = time.time(), _cpu_s()
    record: dict[str, Any] = {"id": job.id, "line": job.line, "key": task.key, "version": __version__,
                              "photo": job.photo, "instruction": job.instruction, "attempt": 1 + earlier,
                              "worker": me}
    record.update(_animate(job, tmp))
    record["seconds"] = round(time.time() - started, 3)
    record["cpu_s"] = round(_cpu_s() - cpu0, 3)  # this process and the encoders it waited for
    record["peak_rss_mb"] = _peak_rss_mb()
    record["run_dir"] = str(final)
    record["message"] = record["message"].replace(str(tmp), str(final))
    _fix_paths(tmp, final)
    _write_json(tmp / RECORD, record)
    _publish(tmp, final, partial)
    return record


def _animate(job: Job, tmp: Path) -> dict[str, Any]:
    from ..errors import PhysicsCheckFailed, UserError
    from ..pipeline import animate
    from ..rundir import RunDir
    from .jobs import animate_options

    try:
        analyze, render, planner = animate_options(job)
        summary = animate(job.photo, job.instruction, RunDir(tmp), analyze_options=analyze,
                          render_options=render, **planner)
        return _from_summary(summary, "ok", 0, "")
    except PhysicsCheckFailed as e:
        return _from_summary(e.report, "checks-failed", 3, str(e))
    except UserError as e:
        return {"status": "error", "exit_code": e.exit_code, "message": str(e)}
    except Exception as e:  # a bug or a broken photo deep in a library: this job only
        (tmp / "error.txt").write_text(traceback.format_exc())
        return {"status": "error", "exit_code": 1, "message": f"{type(e).__name__}: {e}"}


def _from_summary(summary: Any, status: str, code: int, message: str) -> dict[str, Any]:
    rec: dict[str, Any] = {"status": status, "exit_code": code, "message": message}
    if summary is None:
        return rec
    outputs = {k: Path(v).name for k, v in (summary.outputs or {}).items()}
    rec.update(task_type=summary.task_type, targets=summary.targets, attempts=summary.attempts,
               checks_passed=summary.checks_passed, violations=len(summary.violations),
               first_violation=(summary.violations[0].get("msg") if summary.violations else None),
               timings_s=summary.timings_s, quality=summary.quality, outputs=outputs)
    return rec


def _fresh_dir(parent: Path, stem: str) -> str:
    for n in range(1000):
        p = parent / f"{stem}-{n}"
        try:
            p.mkdir()
            return str(p)
        except FileExistsError:
            continue
    raise OSError(f"{parent}: cannot make a work folder for {stem}")


def _clear_debris(partial: Path, job_id: str) -> int:
    """Count and remove what earlier, dead attempts of this job left. A folder of a live
    process on this host is left alone (it may be a duplicate run still going)."""
    host = socket.gethostname()
    count = 0
    for p in partial.glob(f"{job_id}~*"):  # "~" is in no id, so "a" never matches "a.b"
        o_host, o_pid, _ = (p.name.split("~", 1)[1].rsplit("-", 2) + ["", ""])[:3]
        if o_host == host and o_pid.isdigit() and _alive(int(o_pid)):
            continue
        count += 1
        shutil.rmtree(p, ignore_errors=True)
    return count


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _fix_paths(tmp: Path, final: Path) -> None:
    """summary.json names its files by absolute path: the path they will have after the rename."""
    p = tmp / "summary.json"
    if p.exists():
        p.write_text(p.read_text().replace(str(tmp), str(final)))


def _write_json(path: Path, obj: Any) -> None:
    import json

    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(obj, indent=2, default=str) + "\n")
    os.replace(tmp, path)


def _publish(tmp: Path, final: Path, partial: Path) -> None:
    """Put the finished folder in place: one rename (the old one, if any, moved aside first)."""
    old = None
    if final.exists():
        old = Path(_fresh_dir(partial, f"~replaced~{final.name}"))
        os.replace(final, old / "run")
    try:
        os.rename(tmp, final)
    except OSError:
        if not final.exists():
            raise
        shutil.rmtree(tmp, ignore_errors=True)  # another attempt of the same job finished first
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _cpu_s() -> float:
    try:
        import resource
    except ImportError:  # pragma: no cover - Windows
        return time.process_time()
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _peak_rss_mb() -> float | None:
    try:
        import resource
    except ImportError:  # pragma: no cover - Windows
        return None
    return round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)  # KiB on Linux


# -- the batch, in the parent ----------------------------------------------------------------------
def read_record(run_dir: Path) -> dict[str, Any] | None:
    import json

    try:
        return json.loads((run_dir / RECORD).read_text())
    except (OSError, ValueError):
        return None


def _complete(record: dict[str, Any] | None, key: str, run_dir: Path) -> bool:
    if not record or record.get("key") != key or record.get("status") not in DONE_STATUSES:
        return False
    video = (record.get("outputs") or {}).get("video")
    return isinstance(video, str) and (run_dir / video).is_file()


@dataclass
class _Plan:
    tasks: list[JobTask]  # jobs to run now, one per key
    rows: list[tuple[Job, str, str]]  # every job: (job, key, source: run | resumed | duplicate of ID)


def plan_batch(jobs: list[Job], out: Path, force: bool = False) -> _Plan:
    cache: dict[str, str] = {}
    first: dict[str, Job] = {}
    plan = _Plan([], [])
    for job in jobs:
        key = job_key(job, cache)
        if key in first:
            plan.rows.append((job, key, f"duplicate of {first[key].id}"))
            continue
        first[key] = job
        run_dir = out / str(job.id)
        if not force and _complete(read_record(run_dir), key, run_dir):
            plan.rows.append((job, key, "resumed"))
        else:
            plan.rows.append((job, key, "run"))
            plan.tasks.append(JobTask(job, key, str(out)))
    return plan


def run_batch(jobs: list[Job], out: str | Path, *, workers: int | None = None, scheduler: Any = None,
              threads_per_worker: int | None = None, force: bool = False, progress: Done | None = None,
              max_attempts: int = 3) -> BatchResult:
    """Run the jobs (skipping finished ones, running duplicates once), then write the summary."""
    from .summary import write_summary

    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    plan = plan_batch(jobs, out, force)
    outcomes = run_jobs(run_job, plan.tasks, workers=workers, scheduler=scheduler,
                        threads_per_worker=threads_per_worker, progress=progress, max_attempts=max_attempts)
    by_key = {t.key: _record_of(t, o) for t, o in zip(plan.tasks, outcomes, strict=True)}
    records = []
    for job, key, source in plan.rows:
        if key in by_key:
            rec = dict(by_key[key])
        else:  # resumed: its record, where the folder is now
            first = out / str(_first_id(plan, key))
            rec = {**(read_record(first) or {}), "run_dir": str(first)}
        rec.update(id=job.id, line=job.line, source=source)
        records.append(rec)
    with contextlib.suppress(OSError):
        (out / PARTIAL).rmdir()  # empty once every job is in place
    result = BatchResult(records, out, seconds=round(time.perf_counter() - t0, 3))
    result.files = write_summary(result)
    return result


def _first_id(plan: _Plan, key: str) -> str:
    return next(str(j.id) for j, k, s in plan.rows if k == key and not s.startswith("duplicate"))


def _record_of(task: JobTask, o: Outcome) -> dict[str, Any]:
    if o.ok:
        rec = dict(o.value)
        if o.attempts is not None:
            rec["attempt"] = max(rec.get("attempt", 1), o.attempts)
        return rec
    # The worker never returned a record: it died on every attempt, or run_job itself failed.
    job = task.job
    status = "lost" if o.lost else "error"
    return {"id": job.id, "line": job.line, "key": task.key, "version": __version__, "photo": job.photo,
            "instruction": job.instruction, "status": status, "exit_code": 1, "message": o.error,
            "attempt": o.attempts, "run_dir": None}
