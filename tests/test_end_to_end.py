"""Photo + sentence -> video, through the real CLI, on the demo scene and on a real photo.

Each run must exit 0, write the video and the reports, pass the physics checks, and -- read
back from trajectory.json, not from the checks -- do what the sentence said.
"""

from __future__ import annotations

import json

import imageio.v3 as iio
import pytest
from conftest import save_rgb

from physlayer_agent.cli import main
from physlayer_agent.demo.scene import DEMO_TASKS, render_demo_scene
from physlayer_agent.schema import CheckReport, Trajectory

COFFEE_BOXES = ["cup=175,35,445,300", "spoon=60,250,300,335", "saucer=95,15,535,390"]


@pytest.fixture(scope="module")
def demo_photo(tmp_path_factory):
    demo = render_demo_scene(512)
    return save_rgb(tmp_path_factory.mktemp("demo") / "demo.png", demo.image), demo


@pytest.fixture(scope="module")
def coffee_photo(tmp_path_factory, coffee):
    return save_rgb(tmp_path_factory.mktemp("coffee") / "coffee.png", coffee)


def animate(photo, instruction, out, hints, *extra):
    args = ["animate", str(photo), instruction, "-o", str(out), "--quiet", "--frames", "16", "--no-quality"]
    for h in hints:
        args += ["--object", h]
    return main(args + list(extra))


def outputs(out):
    traj = Trajectory.model_validate_json((out / "trajectory.json").read_text())
    checks = CheckReport.model_validate_json((out / "checks.json").read_text())
    summary = json.loads((out / "summary.json").read_text())
    frames = list(iio.imiter(out / "video.mp4"))
    assert len(frames) == len(traj.frames) == 16
    assert (out / "preview.gif").stat().st_size > 0 and (out / "sheet.png").stat().st_size > 0
    assert checks.passed, checks.violations
    assert summary["checks_passed"] and summary["attempts"] >= 1
    return traj, summary


def start_end(traj, oid):
    path = traj.path(oid)
    return path[0], path[-1]


@pytest.mark.parametrize("task", ["insert", "remove", "control"])
def test_demo_scene_each_task(tmp_path, demo_photo, task):
    photo, demo = demo_photo
    out = tmp_path / task
    assert animate(photo, DEMO_TASKS[task].instruction, out, demo.hints) == 0
    traj, summary = outputs(out)
    assert summary["task_type"] == task
    book = demo.object("book")
    if task == "insert":  # the new ball falls and comes to rest on the book's top
        (ball,) = [t.id for t in traj.tracks if t.source == "inserted"]
        a, b = start_end(traj, ball)
        assert b.y - a.y > 50
        assert book.box[0] <= b.x <= book.box[2] and b.y < book.box[1]
    elif task == "remove":  # the book is gone and the mug that stood on it drops to the table
        assert traj.track("book").removed and not traj.path("book")
        a, b = start_end(traj, "cup")
        assert b.y - a.y > 20
    else:  # the cup slides right along the book
        a, b = start_end(traj, "cup")
        assert b.x - a.x > 20


@pytest.mark.parametrize("instruction,check,view", [
    ("push the cup to the left", "cup_left", "top"),
    ("remove the spoon", "spoon_gone", "top"),
])
def test_real_photo_each_task(tmp_path, coffee_photo, instruction, check, view):
    out = tmp_path / "run"
    assert animate(coffee_photo, instruction, out, COFFEE_BOXES, "--view", view) == 0
    traj, summary = outputs(out)
    if check == "cup_left":
        a, b = start_end(traj, "cup")
        assert a.x - b.x > 20
    elif check == "spoon_gone":
        assert summary["task_type"] == "remove" and traj.track("spoon").removed and not traj.path("spoon")
        a, b = start_end(traj, "cup")
        assert abs(a.x - b.x) < 1 and abs(a.y - b.y) < 1  # nothing else was touched


def test_real_textures_drop_lands_on_the_book(tmp_path):
    """A drop needs a side view: a book and a ball on a shelf built from the packages' photos
    (the coffee photo is seen from above: a ball dropped "on the saucer" hits the cup first
    and bounces out, which the outcome checks refuse)."""
    from physlayer_agent.evaluation.built_scenes import build

    shelf = build("book_ball")
    photo = save_rgb(tmp_path / "shelf.png", shelf.rgb)
    hints = [f"{label}={box}" for label, box in shelf.object_hints().items()]
    surfaces = [arg for label, box in shelf.surfaces.items() for arg in ("--surface", f"{label}={box}")]
    out = tmp_path / "run"
    assert animate(photo, "drop a red rubber ball on the book", out, hints, *surfaces) == 0
    traj, _ = outputs(out)
    (ball,) = [t for t in traj.tracks if t.source == "inserted"]
    a, b = start_end(traj, ball.id)
    book = next(o for o in shelf.objects if o.label == "book").box
    assert b.y - a.y > 50 and book[0] <= b.x <= book[2] and b.y < book[1]  # it rests on the book's top
    first = min((e for e in traj.events if ball.id in (e.a, e.b)), key=lambda e: e.step)
    assert {first.a, first.b} == {ball.id, "book"}


def test_unsupported_instruction_exits_2_and_says_why(tmp_path, demo_photo, capsys):
    photo, demo = demo_photo
    assert animate(photo, "write a poem about the book", tmp_path / "run", demo.hints) == 2
    assert "not supported" in capsys.readouterr().err


def test_bad_inputs_exit_2_and_keep_earlier_results(tmp_path, demo_photo, capsys):
    photo, demo = demo_photo
    out = tmp_path / "run"
    assert animate(photo, DEMO_TASKS["control"].instruction, out, demo.hints) == 0
    before = (out / "video.mp4").read_bytes()
    assert animate(tmp_path / "missing.png", "push the cup", out, demo.hints) == 2
    assert animate(photo, "push the cup", out, ["cup=0,0,9000,10"]) == 2
    assert animate(photo, "push the cup", out, demo.hints, "--frames", "1") == 2
    assert animate(photo, "push the cup", out, demo.hints, "--frames", "300", "--steps", "100") == 2
    err = capsys.readouterr().err
    assert "missing.png" in err and "outside the image" in err and "frames" in err
    assert "frames=300 is more than steps + 1 = 101" in err
    assert (out / "video.mp4").read_bytes() == before


def test_demo_command_runs_one_task(tmp_path, capsys):
    assert main(["demo", "-o", str(tmp_path / "demo"), "--task", "control", "--quiet", "--frames", "16", "--size", "256"]) == 0
    assert (tmp_path / "demo" / "control" / "video.mp4").exists()
    assert "physics checks passed" in capsys.readouterr().out
