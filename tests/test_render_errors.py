"""Bad input fails with a message naming the file, field and value, and leaves earlier
outputs as they were."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from physlayer_agent.errors import InputFileError, UserError
from physlayer_agent.rundir import RunDir
from physlayer_agent.synthesis import RenderOptions, render, render_run
from physlayer_agent.testing.synthetic_render import Thing, synthetic_inputs, write_run

OUTPUTS = ("video.mp4", "preview.gif", "sheet.png", "render.json")


@pytest.fixture
def good_run(tmp_path):
    run = RunDir(tmp_path / "run")
    write_run(synthetic_inputs([Thing("ball", "disc", 60.0, 90.0, 30)], frames=8), run)
    render_run(run, RenderOptions(quality=False))
    before = {n: run.file(n).read_bytes() for n in OUTPUTS}
    return run, before


def _intact(run: RunDir, before: dict) -> None:
    for name, data in before.items():
        assert run.file(name).read_bytes() == data, name
    assert not [p.name for p in run.path.iterdir() if p.name.startswith(".")], "temporary files left behind"


def _edit_trajectory(run: RunDir, fn) -> None:
    data = json.loads(run.file("trajectory.json").read_text())
    fn(data)
    run.file("trajectory.json").write_text(json.dumps(data))


def test_trajectory_referencing_a_missing_object(good_run):
    run, before = good_run
    _edit_trajectory(run, lambda d: d["frames"][3]["objects"].append({**d["frames"][3]["objects"][0], "id": "ghost"}))
    with pytest.raises(UserError, match=r"frames\[3\]\.objects\[1\]\.id = 'ghost' is not a track; tracks: ball"):
        render_run(run)
    _intact(run, before)


def test_track_that_is_not_in_the_scene(good_run):
    run, before = good_run
    _edit_trajectory(run, lambda d: d["tracks"].append({**d["tracks"][0], "id": "cup"}))
    with pytest.raises(UserError, match=r"tracks\['cup'\] is not an object of scene.json; objects: ball"):
        render_run(run)
    _intact(run, before)


def test_trajectory_for_another_image_size(good_run):
    run, before = good_run
    _edit_trajectory(run, lambda d: d.update(width=512))
    with pytest.raises(UserError, match=r"width x height = 512x192 does not match the photo \(256x192\)"):
        render_run(run)
    _intact(run, before)


def test_photo_or_mask_of_the_wrong_size(good_run):
    run, before = good_run
    run.write_image("masks/ball.png", np.zeros((10, 10), np.uint8))
    with pytest.raises(UserError, match=r"mask of 'ball' is 10x10, expected 256x192"):
        render_run(run)
    run.write_image("image.png", np.zeros((100, 120, 3), np.uint8))
    with pytest.raises(UserError, match=r"the photo is 120x100 but scene.json image is 256x192"):
        render_run(run)
    _intact(run, before)


def test_missing_files_and_bad_options_are_named(tmp_path, good_run):
    run, before = good_run
    with pytest.raises(InputFileError, match="no such run folder"):
        render_run(tmp_path / "nope")
    with pytest.raises(UserError, match=r"backend='vulkan': allowed opencv, torch"):
        render_run(run, RenderOptions(backend="vulkan"))
    with pytest.raises(UserError, match=r"device='cuda' needs backend='torch'"):
        render_run(run, RenderOptions(device="cuda"))
    os.remove(run.file("masks/ball.png"))
    with pytest.raises(InputFileError, match=r"masks/ball.png: no such mask"):
        render_run(run)
    _intact(run, before)


def test_unwritable_output_folder(tmp_path):
    run = RunDir(tmp_path / "ro")
    inp = synthetic_inputs([Thing("ball", "disc", 60.0, 90.0, 30)], frames=4)
    write_run(inp, run)
    if os.geteuid() != 0:  # root may write anywhere: the permission bit only binds other users
        os.chmod(run.path, 0o555)
        try:
            with pytest.raises(InputFileError, match="output folder is not writable"):
                render_run(run)
        finally:
            os.chmod(run.path, 0o755)
    run.file("video.mp4").mkdir()  # something in the way of an output
    with pytest.raises(InputFileError, match=r"video.mp4: is a folder"):
        render(inp, run)
    assert not run.exists("render.json")


def test_cancelled_render_leaves_earlier_outputs_intact(good_run):
    run, before = good_run

    def cancel(stage, fraction, message):
        if fraction > 0.5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        render_run(run, RenderOptions(size=128, frames_png=True), progress=cancel)
    _intact(run, before)
    assert not run.exists("frames")


def test_cli_reports_bad_input_with_exit_code_2(good_run, capsys):
    from physlayer_agent.cli import main

    run, before = good_run
    _edit_trajectory(run, lambda d: d.update(height=7))
    assert main(["render", str(run.path)]) == 2
    err = capsys.readouterr().err
    assert "physlayer render: error:" in err and "256x7" in err
    _intact(run, before)
