"""physlayer batch: many animate jobs on a process pool or a Dask cluster, resumable, with
isolated failures, lost workers re-run and a complete summary.

The jobs are real: a 192x128 crop of scikit-image's coffee photo through the whole pipeline
(8 frames, 30 steps), so each takes about a second.
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
import signal
import threading
import time
from pathlib import Path

import cv2
import pytest
from conftest import save_rgb

from physlayer_agent.batch import executor, keys
from physlayer_agent.batch.executor import run_jobs
from physlayer_agent.batch.jobs import load_jobs
from physlayer_agent.batch.runner import PARTIAL, plan_batch, run_batch
from physlayer_agent.cli import main

OBJECTS = ["cup=56,11,142,96", "spoon=19,80,96,107", "saucer=30,5,171,125"]
SMALL = {"frames": 8, "steps": 30, "quality": False, "gif": False}


@pytest.fixture(scope="module")
def photos(tmp_path_factory, coffee):
    d = tmp_path_factory.mktemp("photos")
    small = cv2.resize(coffee, (192, 128), interpolation=cv2.INTER_AREA)
    save_rgb(d / "coffee.png", small)
    save_rgb(d / "coffee_copy.png", small)  # same bytes, another name: the same job
    save_rgb(d / "coffee_flipped.png", small[:, ::-1].copy())
    (d / "broken.png").write_bytes(b"\x89PNG\r\n\x1a\n not really a png")
    return d


def job(photo, instruction, view="top", objects=OBJECTS, **options):
    return {"photo": str(photo), "instruction": instruction, "objects": list(objects),
            "options": {"view": view, **SMALL, **options}}


def six_jobs(photos) -> list[dict]:
    """Three good jobs, a duplicate (same bytes under another name), a photo that is not one
    and a physics failure (a ball dropped with too few steps to land)."""
    return [
        {**job(photos / "coffee.png", "push the cup to the left"), "id": "cup-left"},
        job(photos / "coffee.png", "remove the spoon", quality=True),
        job(photos / "coffee_flipped.png", "push the cup to the right"),
        job(photos / "coffee_copy.png", "remove the spoon", quality=True),  # duplicate of job 2
        job(photos / "broken.png", "remove the spoon"),
        job(photos / "coffee.png", "drop a red rubber ball on the saucer", view="side", frames=2, steps=2,
            max_attempts=1),
    ]


def write_jobs(path: Path, jobs: list[dict]) -> Path:
    path.write_text("".join(json.dumps(j) + "\n" for j in jobs))
    return path


def rows(out: Path) -> list[dict]:
    with open(out / "summary.csv", newline="") as f:
        return list(csv.DictReader(f))


def assert_complete_run(run_dir: Path, frames: int) -> dict:
    record = json.loads((run_dir / "batch.json").read_text())
    cap = cv2.VideoCapture(str(run_dir / "video.mp4"))
    n = 0
    while cap.read()[0]:
        n += 1
    assert n == frames
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["run_dir"] == str(run_dir) and PARTIAL not in json.dumps(summary)
    return record


def assert_six_outcomes(out: Path) -> dict[str, dict]:
    table = rows(out)
    assert [r["line"] for r in table] == ["1", "2", "3", "4", "5", "6"]
    by_line = {r["line"]: r for r in table}
    assert [by_line[n]["status"] for n in "123456"] == ["ok", "ok", "ok", "ok", "error", "checks-failed"]
    assert [by_line[n]["exit_code"] for n in "123456"] == ["0", "0", "0", "0", "2", "3"]
    assert by_line["4"]["source"] == f"duplicate of {by_line['2']['id']}"
    assert by_line["4"]["run_dir"] == by_line["2"]["run_dir"]
    assert "broken.png" in by_line["5"]["message"] and "not an image" in by_line["5"]["message"]
    assert float(by_line["2"]["background_psnr_db"]) > 20  # the quality figures reach the table
    for n in "123":
        assert_complete_run(Path(by_line[n]["run_dir"]), 8)
    assert not (out / PARTIAL).exists()
    sheet = cv2.imread(str(out / "contact_sheet.png"))
    assert sheet.shape[0] == 6 * 100  # one row per job, the failed ones too
    md = (out / "summary.md").read_text()
    assert md.startswith("# Batch summary: 6 jobs (1 checks-failed, 1 error, 4 ok)")
    return by_line


# -- the jobs file ------------------------------------------------------------------------------------
def test_jobs_file_yaml_and_jsonl_read_the_same(tmp_path, photos):
    import yaml

    jobs = six_jobs(photos)
    a = load_jobs(write_jobs(tmp_path / "jobs.jsonl", jobs))
    (tmp_path / "jobs.yaml").write_text(yaml.safe_dump({"jobs": jobs}))
    b = load_jobs(tmp_path / "jobs.yaml")
    assert [j.model_dump(exclude={"line"}) for j in a] == [j.model_dump(exclude={"line"}) for j in b]
    assert a[0].id == "cup-left" and a[1].id == "coffee-remove-the-spoon"
    starts = [n for n, text in enumerate((tmp_path / "jobs.yaml").read_text().splitlines(), 1) if text.startswith("- ")]
    assert [j.line for j in b] == starts and len(starts) == 6  # where each list item starts in the YAML


@pytest.mark.parametrize("content,expected", [
    ('{"photo": "a.png", "instruction": "remove the cup"}\n{"photo": "a.png", "instruction": \n',
     "line 2: not valid JSON"),
    ('{"photo": "a.png", "instruction": "remove the cup", "options": {"colour": "red"}}\n',
     "line 1: field 'options.colour': Extra inputs are not permitted (got 'red'); allowed: view,"),
    ('\n\n{"photo": "a.png", "instruction": "remove the cup", "options": {"frames": 1}}\n',
     "line 3: field 'options.frames': Input should be greater than or equal to 2 (got 1)"),
    ('{"instruction": "remove the cup"}\n', "line 1: field 'photo': Field required"),
    ('{"photo": "a.png", "instruction": "remove the cup", "objects": ["cup=1,2"]}\n',
     "line 1 (job a-remove-the-cup): field 'objects[0]': --object 'cup=1,2': expected LABEL=x0,y0,x1,y1"),
    ('{"photo": "a.png", "instruction": "x", "surfaces": [{"id": "t", "kind": "table"}]}\n',
     "field 'surfaces': /0/segment"),
    ('{"id": "a", "photo": "a.png", "instruction": "x"}\n{"id": "a", "photo": "b.png", "instruction": "x"}\n',
     "line 2: field 'id': 'a' already names the different job on line 1"),
    ("[1, 2]\n", "line 1: expected an object"),
    ('{"id": "summary.csv", "photo": "a.png", "instruction": "x"}\n', "'summary.csv' is the name of a batch summary"),
    ("", "no jobs in the file"),
])
def test_bad_jobs_file_exits_2_naming_line_and_field(tmp_path, capsys, content, expected):
    path = tmp_path / "jobs.jsonl"
    path.write_text(content)
    assert main(["batch", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert expected in err and str(path) in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_missing_jobs_file_and_bad_yaml_exit_2(tmp_path, capsys):
    assert main(["batch", str(tmp_path / "nope.jsonl"), "-o", str(tmp_path / "out")]) == 2
    (tmp_path / "jobs.yaml").write_text("jobs:\n  - photo: a.png\n    instruction: [unclosed\n")
    assert main(["batch", str(tmp_path / "jobs.yaml"), "-o", str(tmp_path / "out")]) == 2
    assert main(["batch", str(tmp_path / "jobs.yaml"), "-o", "x", "--threads-per-worker", "0"]) == 2
    err = capsys.readouterr().err
    assert "nope.jsonl: no such jobs file" in err
    assert "jobs.yaml line 4: not valid YAML" in err
    assert "--threads-per-worker '0': allowed 1..256" in err


def test_job_options_are_the_flags_of_animate():
    """Every job option is a flag that `physlayer animate` parses (nothing silently dropped)."""
    from physlayer_agent.batch.jobs import Job, animate_options

    j = Job(photo="a.png", instruction="remove the cup", objects=["cup=1,2,30,40"],
            options={"view": "top", "fov": 50, "frames": 16, "steps": 40, "size": 96, "gif": False,
                     "relight": False, "frames_png": True, "inpaint": "ns", "max_attempts": 2})
    analyze, render, planner = animate_options(j)
    assert (analyze.view, analyze.fov_deg, analyze.inpaint, analyze.objects[0].box) == ("top", 50, "ns",
                                                                                          (1, 2, 30, 40))
    assert (render.size, render.gif, render.relight, render.frames_png) == (96, False, False, True)
    assert planner["max_attempts"] == 2 and planner["planner_kwargs"]["sim_overrides"] == {"frames": 16, "steps": 40}


# -- keys ---------------------------------------------------------------------------------------------
def test_key_follows_content_options_and_version(tmp_path, photos, monkeypatch):
    jobs = load_jobs(write_jobs(tmp_path / "j.jsonl", [
        job(photos / "coffee.png", "remove the spoon"),
        job(photos / "coffee_copy.png", "remove the spoon"),  # same bytes
        job(photos / "coffee_flipped.png", "remove the spoon"),  # other bytes
        job(photos / "coffee.png", "remove the spoon", frames=9),  # another setting
    ]))
    k = [keys.job_key(j) for j in jobs]
    assert k[0] == k[1] and len({k[0], k[2], k[3]}) == 3
    monkeypatch.setattr("physlayer_agent.__version__", "9.9.9")
    assert keys.job_key(jobs[0]) != k[0]


# -- the generic executor -------------------------------------------------------------------------------
def square_or_fail(x: int) -> int:
    if x == 3:
        raise ValueError("three is refused")
    return x * x


def thread_settings(_: object) -> dict:
    import sys

    import cv2

    return {"opencv": cv2.getNumThreads(), "omp": os.environ.get("OMP_NUM_THREADS"),
            "ffmpeg": os.environ.get(executor.FFMPEG_THREADS_ENV), "numpy_loaded": "numpy" in sys.modules,
            "pid": os.getpid()}


def test_run_jobs_keeps_order_isolates_exceptions_and_pins_threads():
    seen = []
    out = run_jobs(square_or_fail, [1, 2, 3, 4, 5], workers=2, progress=lambda d, t, o: seen.append((d, t)))
    assert [o.value for o in out] == [1, 4, None, 16, 25]
    assert out[2].error == "ValueError: three is refused" and not out[2].ok and not out[2].lost
    assert sorted(seen) == [(i, 5) for i in range(1, 6)]
    pinned = run_jobs(thread_settings, range(4), workers=2, threads_per_worker=1)
    assert {(o.value["opencv"], o.value["omp"], o.value["ffmpeg"]) for o in pinned} == {(1, "1", "1")}
    assert len({o.value["pid"] for o in pinned}) == 2 and os.getpid() not in {o.value["pid"] for o in pinned}


def power(base: int, exp: int) -> int:
    return base**exp


def test_run_jobs_unpacks_argument_tuples_on_dask_too(dask_cluster):
    """How a corpus runner with a many-argument case function (``run_case(base, scene, ...)``) uses it."""
    items = [(2, 3), (3, 2), (10, 0)]
    assert [o.value for o in run_jobs(power, items, unpack=True, workers=2)] == [8, 9, 1]
    out = run_jobs(power, [*items, (1,)], unpack=True, scheduler=dask_cluster.scheduler_address)
    assert [o.value for o in out[:3]] == [8, 9, 1] and out[3].error.startswith("TypeError")


def test_live_bar_in_a_terminal():
    import io

    from physlayer_agent.batch.executor import Outcome
    from physlayer_agent.batch.progress import BatchProgress

    buf = io.StringIO()
    bar = BatchProgress(buf, live=True)
    bar(1, 2, Outcome(0, True, {"id": "a", "status": "ok"}))
    bar(2, 2, Outcome(1, False, error="boom"))
    text = buf.getvalue()
    assert text.startswith("\r[batch] [###############...............] 1/2 (0 not ok)")
    assert "2/2 (1 not ok)" in text and text.endswith("\n") and text.count("\n") == 1


def test_ffmpeg_gets_the_pinned_threads(monkeypatch):
    from physlayer_agent.synthesis.encode import _threads

    args = ["-i", "-", "-c:v", "libx264", "out.mp4"]
    assert _threads(args) == args
    monkeypatch.setenv(executor.FFMPEG_THREADS_ENV, "1")
    assert _threads(args) == ["-i", "-", "-c:v", "libx264", "-threads", "1", "out.mp4"]


# -- the local pool: a batch, resumed, changed -------------------------------------------------------------
def test_local_pool_batch_isolates_failures_and_resumes(tmp_path, photos, capsys):
    jobs_file = write_jobs(tmp_path / "jobs.jsonl", six_jobs(photos))
    out = tmp_path / "out"
    assert main(["batch", str(jobs_file), "-o", str(out), "--workers", "2"]) == 1  # some jobs failed
    first = assert_six_outcomes(out)
    assert {r["source"] for n, r in first.items() if n != "4"} == {"run"}
    printed = capsys.readouterr()
    assert "6 jobs in" in printed.out and "(line 5): error, exit 2" in printed.out
    assert printed.err.count("[batch] ") == 5  # plain lines (not a terminal): one per job run

    video = Path(first["1"]["run_dir"]) / "video.mp4"
    inode = video.stat().st_ino
    assert main(["batch", str(jobs_file), "-o", str(out), "--workers", "2", "--quiet"]) == 1
    again = assert_six_outcomes(out)
    # made videos are kept; the error is tried again (its folder has no video)
    assert [again[n]["source"] for n in "123456"] == ["resumed", "resumed", "resumed",
                                                      f"duplicate of {again['2']['id']}", "run", "resumed"]
    assert video.stat().st_ino == inode

    changed = six_jobs(photos)
    changed[0]["options"]["frames"] = 10  # a new setting: that job alone is made again
    write_jobs(jobs_file, changed)
    assert main(["batch", str(jobs_file), "-o", str(out), "--workers", "2", "--quiet"]) == 1
    third = {r["line"]: r for r in rows(out)}
    assert [third[n]["source"] for n in "1235"] == ["run", "resumed", "resumed", "run"]
    assert_complete_run(out / "cup-left", 10)

    jobs = load_jobs(jobs_file)
    assert {s for _, _, s in plan_batch(jobs, out).rows} >= {"resumed"}
    import physlayer_agent

    physlayer_agent.__version__, old = "0.0.0-test", physlayer_agent.__version__
    try:  # a new version re-runs everything
        assert [s for _, _, s in plan_batch(jobs, out).rows][:3] == ["run", "run", "run"]
    finally:
        physlayer_agent.__version__ = old


def _kill_first_attempt(out: Path, job_id: str, stop: threading.Event, killed: list[int]) -> None:
    """Wait for the job's first artifact in its work folder, then SIGKILL the worker named in it."""
    partial = out / PARTIAL
    while not stop.is_set():
        for p in partial.glob(f"{job_id}~*") if partial.exists() else []:
            pid = int(p.name.split("~", 1)[1].rsplit("-", 2)[1])
            started = False
            with contextlib.suppress(FileNotFoundError):  # (renamed into place meanwhile: look again)
                started = any(p.iterdir())  # mid-job: it has begun writing its run
            if pid != os.getpid() and started:
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
                return
        time.sleep(0.01)


def run_with_a_kill(out: Path, job_id: str, **kwargs):
    stop, killed = threading.Event(), []
    watcher = threading.Thread(target=_kill_first_attempt, args=(out, job_id, stop, killed), daemon=True)
    watcher.start()
    try:
        result = run_batch(kwargs.pop("jobs"), out, **kwargs)
    finally:
        stop.set()
        watcher.join(5)
    assert len(killed) == 1
    return result, killed[0]


def slow_job(photos) -> dict:
    return {**job(photos / "coffee.png", "push the cup to the left", frames=40, steps=120), "id": "slow"}


def test_local_pool_worker_killed_mid_job_runs_again(tmp_path, photos):
    jobs = load_jobs(write_jobs(tmp_path / "jobs.jsonl", [slow_job(photos), *six_jobs(photos)]))
    out = tmp_path / "out"
    result, pid = run_with_a_kill(out, "slow", jobs=jobs, workers=2)
    slow = result.records[0]
    assert slow["status"] == "ok" and slow["attempt"] == 2 and slow["worker"].rsplit("-", 1)[1] != str(pid)
    assert_complete_run(out / "slow", 40)
    assert [r["status"] for r in result.records[1:]] == ["ok", "ok", "ok", "ok", "error", "checks-failed"]
    assert not (out / PARTIAL).exists() and len(rows(out)) == 7


# -- Dask ---------------------------------------------------------------------------------------------------
# The scheduler serves HTTP (health routes) even without a dashboard, by default on 8787: any
# free loopback port instead, so a cluster elsewhere on the machine does not collide with it.
LOOPBACK_ANY_PORT = "127.0.0.1:0"

@pytest.fixture(scope="module")
def dask_cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=LOOPBACK_ANY_PORT) as cluster:
        yield cluster


def test_dask_cluster_batch_through_the_cli(tmp_path, photos, dask_cluster, capsys):
    address = dask_cluster.scheduler_address
    assert address.startswith("tcp://127.0.0.1:")
    jobs_file = write_jobs(tmp_path / "jobs.jsonl", six_jobs(photos))
    out = tmp_path / "out"
    assert main(["batch", str(jobs_file), "-o", str(out), "--scheduler", address,
                 "--threads-per-worker", "1"]) == 1
    by_line = assert_six_outcomes(out)
    workers = {by_line[n]["worker"] for n in "1235"}
    assert len(workers) == 2 and all(str(os.getpid()) not in w for w in workers)  # both worker processes
    assert main(["batch", str(jobs_file), "-o", str(out), "--scheduler", address, "--quiet"]) == 1
    assert [r["source"] for r in rows(out)][:3] == ["resumed"] * 3


def test_dask_worker_killed_mid_job_runs_again(tmp_path, photos, dask_cluster):
    jobs = load_jobs(write_jobs(tmp_path / "jobs.jsonl", [slow_job(photos), *six_jobs(photos)]))
    out = tmp_path / "out"
    result, pid = run_with_a_kill(out, "slow", jobs=jobs, scheduler=dask_cluster.scheduler_address)
    slow = result.records[0]
    assert slow["status"] == "ok" and slow["attempt"] == 2 and not slow["worker"].endswith(f"-{pid}")
    assert_complete_run(out / "slow", 40)
    assert [r["status"] for r in result.records[1:]] == ["ok", "ok", "ok", "ok", "error", "checks-failed"]
    assert not (out / PARTIAL).exists() and len(rows(out)) == 7


# The inproc transport names itself by this host's IP, found with a UDP "connect" to 8.8.8.8
# that sends nothing; the loopback guard refuses it and Dask falls back to the host name.
@pytest.mark.filterwarnings("ignore:Couldn't detect a suitable IP address:RuntimeWarning")
def test_dask_in_process_cluster(tmp_path, photos):
    distributed = pytest.importorskip("distributed")
    jobs = load_jobs(write_jobs(tmp_path / "jobs.jsonl", six_jobs(photos)))
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  dashboard_address=LOOPBACK_ANY_PORT) as c:
        result = run_batch(jobs, tmp_path / "out", scheduler=c)
    assert_six_outcomes(tmp_path / "out")
    assert {r["worker"] for r in result.records} == {f"{os.uname().nodename}-{os.getpid()}"}


def test_unreachable_scheduler_exits_2(tmp_path, photos, capsys):
    jobs_file = write_jobs(tmp_path / "jobs.jsonl", six_jobs(photos)[:1])
    assert main(["batch", str(jobs_file), "-o", str(tmp_path / "o"), "--scheduler", "localhost:8786"]) == 2
    assert main(["batch", str(jobs_file), "-o", str(tmp_path / "o"), "--scheduler", "tcp://127.0.0.1:9"]) == 2
    err = capsys.readouterr().err
    assert "expected a Dask scheduler address such as tcp://HOST:8786" in err
    assert "tcp://127.0.0.1:9: cannot reach a Dask scheduler there" in err and "Traceback" not in err


def test_readme_jobs_example_is_a_valid_jobs_file(tmp_path):
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    block = readme.split("## Many videos at once", 1)[1].split("```json\n", 1)[1].split("```", 1)[0]
    jobs = load_jobs(write_jobs(tmp_path / "jobs.jsonl", [json.loads(line) for line in block.splitlines()]))
    assert [j.id for j in jobs] == ["cup-left", "shelf-remove-the-book"]
    assert jobs[1].surfaces and jobs[0].options.frames == 16


def test_scheduler_without_dask_installed_says_which_extra(tmp_path, photos, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # as on a plain `pip install physlayer-agent`
    jobs_file = write_jobs(tmp_path / "jobs.jsonl", six_jobs(photos)[:1])
    assert main(["batch", str(jobs_file), "-o", str(tmp_path / "o"), "--scheduler", "tcp://127.0.0.1:8786"]) == 2
    assert "--scheduler needs Dask distributed: pip install 'physlayer-agent[dask]'" in capsys.readouterr().err
