"""Run folders that never disagree: transactions, invalidation, the lock, history, umask.

Given a run folder, when a run stages files and succeeds, then they appear together with the
manifest and what they made stale is gone; when it is refused, nothing of the results
changes and the refusal is in the history; when another process holds the folder, a run is
refused naming the holder or waits; when the holder was killed, its lock is taken over and
its debris removed.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from physlayer_agent.errors import UserError
from physlayer_agent.rundir import RunBusy, RunDir


def hashes(run: RunDir) -> dict[str, str]:
    """Every result artifact the manifest lists, by content."""
    out = {}
    for rel in run.manifest()["artifacts"]:
        out[rel] = hashlib.sha256((run.path / rel).read_bytes()).hexdigest()
    return out


def consistent(run: RunDir) -> None:
    """The manifest lists exactly the result files there are, with their sizes."""
    arts = run.manifest()["artifacts"]
    for rel, entry in arts.items():
        assert (run.path / rel).stat().st_size == entry["bytes"], rel
    on_disk = {p.relative_to(run.path).as_posix() for p in run.path.rglob("*") if p.is_file()}
    extra = {p for p in on_disk - set(arts) if not p.startswith("history") and p not in ("manifest.json", ".lock")}
    assert not extra, extra


def first_run(run: RunDir) -> None:
    with run.transaction("animate"):
        run.write_json("scene.json", {"v": 1}, stage="analyze")
        run.write_bytes("masks/cup.png", b"cup", stage="analyze")
        run.write_json("plan.json", {"insert": "ball"}, stage="plan")
        run.write_bytes("masks/new_ball.png", b"ball", stage="simulate")
        run.write_bytes("sprites/new_ball.png", b"ball", stage="simulate")
        run.write_json("trajectory.json", {"t": 1}, stage="simulate")
        run.write_bytes("video.mp4", b"video-1", stage="render")
        run.write_json("render.json", {"r": 1}, stage="render")
        run.write_json("summary.json", {"s": 1}, stage="animate")


def test_staged_files_appear_only_at_commit_and_reads_see_them_inside(run):
    with run.transaction("plan"):
        run.write_json("plan.json", {"a": 1}, stage="plan")
        assert not (run.path / "plan.json").exists()  # not visible to others yet
        assert run.exists("plan.json") and run.read_json("plan.json") == {"a": 1}  # visible inside
        assert run.status() == "running"
    assert (run.path / "plan.json").exists() and run.status() == "complete"
    assert not (run.path / ".staging").exists()
    consistent(run)


def test_a_refused_rerun_changes_no_result_and_is_in_the_history(run):
    first_run(run)
    before = hashes(run)
    with pytest.raises(UserError, match="no 'sofa'"), run.transaction("animate"):
        run.write_json("scene.json", {"v": 2}, stage="analyze")
        run.write_text("transcript.jsonl", '{"event": "attempt"}\n', stage="plan")
        raise UserError("instruction 'push the sofa': there is no 'sofa' in the scene")
    assert hashes(run) == before
    consistent(run)
    last = run.history()[-1]
    assert last["event"] == "refused" and "sofa" in last["message"]
    assert (run.path / last["transcript"]).read_text().startswith('{"event"')  # the declined turn is kept


def test_a_new_instruction_makes_the_old_inserts_artifacts_stale(run):
    first_run(run)
    with run.transaction("animate"):
        run.write_json("scene.json", {"v": 2}, stage="analyze")
        run.write_bytes("masks/cup.png", b"cup2", stage="analyze")
        run.write_json("plan.json", {"control": "cup"}, stage="plan")
        run.write_json("trajectory.json", {"t": 2}, stage="simulate")
        assert not run.exists("masks/new_ball.png")  # stale already inside the run
        run.write_bytes("video.mp4", b"video-2", stage="render")
        run.write_json("render.json", {"r": 2}, stage="render")
        run.write_json("summary.json", {"s": 2}, stage="animate")
    arts = run.manifest()["artifacts"]
    assert "masks/new_ball.png" not in arts and "sprites/new_ball.png" not in arts
    assert not (run.path / "masks/new_ball.png").exists()
    consistent(run)


def test_a_new_plan_invalidates_the_downstream_artifacts(run):
    first_run(run)
    with run.transaction("plan"):
        run.write_json("plan.json", {"control": "cup"}, stage="plan")
    arts = run.manifest()["artifacts"]
    assert set(arts) == {"scene.json", "masks/cup.png", "plan.json"}
    consistent(run)


def test_files_follow_the_umask(run):
    old = os.umask(0o027)
    try:
        with run.transaction("plan"):
            run.write_json("plan.json", {}, stage="plan")
            with run.writing("video.mp4", stage="render") as tmp:
                tmp.write_bytes(b"x")
    finally:
        os.umask(old)
    assert (run.path / "plan.json").stat().st_mode & 0o777 == 0o640
    assert (run.path / "video.mp4").stat().st_mode & 0o777 == 0o640


def test_a_refused_first_run_leaves_no_folder(tmp_path):
    run = RunDir(tmp_path / "new")
    with pytest.raises(UserError), run.transaction("analyze"):
        run.write_json("scene.json", {}, stage="analyze")
        raise UserError("bad photo")
    assert not (tmp_path / "new").exists()


def test_the_byte_cap_refuses_a_run_that_grows_too_big(tmp_path):
    run = RunDir(tmp_path / "r", max_bytes=1000)
    with pytest.raises(UserError, match=r"over the cap of 1000 bytes"), run.transaction("analyze"):
        run.write_bytes("depth.npy", b"x" * 600, stage="analyze")
        run.write_bytes("normals.npy", b"x" * 600, stage="analyze")
    assert not (tmp_path / "r").exists()


HOLD = textwrap.dedent("""
    import sys, time
    from physlayer_agent.rundir import RunDir
    run = RunDir(sys.argv[1])
    with run.transaction("render", command="animate (test holder)"):
        run.write_bytes("video.mp4", b"half a video", stage="render")
        print("held", flush=True)
        time.sleep(float(sys.argv[2]))
""")


def _holder(path, seconds: float) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(path), str(seconds)], stdout=subprocess.PIPE,
                            env={**os.environ, "PYTHONPATH": os.getcwd()})
    assert proc.stdout.readline().strip() == b"held"
    return proc


def test_a_busy_folder_is_refused_naming_the_holder_or_waited_for(run):
    first_run(run)
    proc = _holder(run.path, 1.0)
    try:
        with pytest.raises(RunBusy) as e, run.transaction("plan", wait=0):
            pass
        msg = str(e.value)
        assert f"pid {proc.pid}" in msg and "host " in msg and "since 20" in msg and "animate (test holder)" in msg
        assert e.value.exit_code == 2
        t0 = time.monotonic()
        with run.transaction("plan", wait=20):  # waits for the holder to finish
            run.write_json("plan.json", {"p": 2}, stage="plan")
        assert time.monotonic() - t0 > 0.2
    finally:
        proc.wait(10)
    assert run.read_json("plan.json") == {"p": 2}
    consistent(run)


def test_a_killed_holders_lock_is_taken_over_and_its_debris_removed(run):
    first_run(run)
    before = hashes(run)
    (run.path / ".video.ab12cd.mp4").write_bytes(b"orphan of an old version")  # debris an old run left
    proc = _holder(run.path, 60)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(10)
    assert run.status() == "interrupted"
    assert hashes(run) == before  # the previous complete state
    with run.transaction("plan", wait=0):  # not busy: the kernel released the dead holder's lock
        run.write_json("plan.json", {"p": 3}, stage="plan")
    assert not (run.path / ".video.ab12cd.mp4").exists() and not (run.path / ".staging").exists()
    events = [h["event"] for h in run.history()]
    assert "interrupted" in events and events[-1] == "committed"
    interrupted = next(h for h in run.history() if h["event"] == "interrupted")
    assert interrupted["holder"]["pid"] == proc.pid
    consistent(run)


def test_a_commit_cut_by_a_kill_is_finished_by_the_next_run(run):
    """The journal in the manifest is written before the first file moves: a kill in the
    middle of the swap leaves a state the next run completes."""
    first_run(run)
    script = textwrap.dedent("""
        import os, signal, sys
        from physlayer_agent import rundir
        run = rundir.RunDir(sys.argv[1])
        real, moved = os.replace, []
        def replace(src, dst):
            real(src, dst)
            if "/.staging/" in str(src) and "/.staging/" not in str(dst):  # the swap, not a staged write
                moved.append(dst)
                if len(moved) == 2:
                    os.kill(os.getpid(), signal.SIGKILL)
        rundir.os.replace = replace
        with run.transaction("plan"):
            run.write_json("plan.json", {"p": "new"}, stage="plan")
            run.write_json("trajectory.json", {"t": "new"}, stage="simulate")
            run.write_json("checks.json", {"c": "new"}, stage="simulate")
    """)
    r = subprocess.run([sys.executable, "-c", script, str(run.path)], env={**os.environ, "PYTHONPATH": os.getcwd()})
    assert r.returncode == -signal.SIGKILL
    assert "commit" in json.loads((run.path / "manifest.json").read_text())
    assert RunDir(run.path).status() == "interrupted"
    with RunDir(run.path).lock(wait=0):
        pass  # taking the lock finishes the journaled commit
    fresh = RunDir(run.path)
    assert fresh.read_json("plan.json") == {"p": "new"} and fresh.read_json("checks.json") == {"c": "new"}
    assert "video.mp4" not in fresh.manifest()["artifacts"]  # made stale by the new plan
    consistent(fresh)
