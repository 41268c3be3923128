"""The run folder: atomic artifacts, a manifest, and earlier results survive failures."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from builders import scene_with

from physlayer_agent.errors import InputFileError
from physlayer_agent.rundir import MANIFEST, RunDir, atomic_path
from physlayer_agent.schema import Scene


def test_writes_are_recorded_in_the_manifest(run):
    run.write_json("scene.json", scene_with("cup"), stage="analyze")
    run.write_npy("depth.npy", np.ones((4, 5), np.float32), stage="analyze")
    run.write_image("masks/cup.png", np.zeros((4, 5), np.uint8), stage="analyze")
    art = run.manifest()["artifacts"]
    assert set(art) == {"scene.json", "depth.npy", "masks/cup.png"}
    assert art["depth.npy"]["stage"] == "analyze" and art["depth.npy"]["bytes"] == os.path.getsize(run.file("depth.npy"))
    assert run.read_model("scene.json", Scene).objects[0].id == "cup"
    assert np.load(run.file("depth.npy")).shape == (4, 5)


def test_a_failed_write_keeps_the_previous_artifact(run):
    run.write_text("plan.json", '{"good": true}')
    with pytest.raises(RuntimeError), run.writing("plan.json") as tmp:
        tmp.write_text('{"half": ')
        raise RuntimeError("crash mid-write")
    assert json.loads(run.file("plan.json").read_text()) == {"good": True}
    leftovers = [p.name for p in run.path.iterdir() if p.name.startswith(".")]
    assert leftovers == []


def test_atomic_path_replaces_only_on_success(tmp_path):
    target = tmp_path / "video.mp4"
    with atomic_path(target) as tmp:
        tmp.write_bytes(b"one")
    assert target.read_bytes() == b"one"
    with pytest.raises(ValueError), atomic_path(target) as tmp:
        tmp.write_bytes(b"tw")
        raise ValueError
    assert target.read_bytes() == b"one"


def test_invalid_model_file_names_the_file(run):
    run.write_text("scene.json", '{"objects": 3}')
    with pytest.raises(InputFileError, match=r"scene\.json: is not a valid Scene"):
        run.read_model("scene.json", Scene)


def test_output_path_that_is_a_file_is_refused(tmp_path):
    f = tmp_path / "occupied"
    f.write_text("x")
    with pytest.raises(InputFileError, match="exists and is not a folder"):
        RunDir(f)


def test_uncreatable_folder_is_refused(tmp_path):
    # /proc refuses new folders even for root: a portable "unwritable output folder"
    with pytest.raises(InputFileError, match=r"/proc/physlayer-run: cannot create the output folder"):
        RunDir("/proc/physlayer-run")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(InputFileError, match="cannot create the output folder"):
        RunDir(blocker / "run")


def test_manifest_is_not_listed_in_itself(run):
    run.write_text("a.txt", "a")
    assert MANIFEST not in run.manifest()["artifacts"]
