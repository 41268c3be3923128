"""Outputs: given a run folder, render writes an H.264/yuv420p mp4, a shared-palette GIF, a
sheet and a render.json whose figures describe the video."""

from __future__ import annotations

import json

import numpy as np
import pytest

from physlayer_agent.rundir import RunDir
from physlayer_agent.schema.plan import AnimationPlan
from physlayer_agent.schema.render import RenderReport
from physlayer_agent.synthesis import RenderOptions, render, render_run
from physlayer_agent.synthesis.encode import probe_gif, probe_video
from physlayer_agent.testing.synthetic_render import Thing, linear_motion, synthetic_inputs, write_run


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    run = RunDir(tmp_path_factory.mktemp("r") / "run")
    inp = synthetic_inputs([Thing("ball", "disc", 60.0, 90.0, 30), Thing("box", "box", 180.0, 100.0, 28, (40, 200, 60), 3.0)],
                           width=256, height=192, frames=30,
                           motion={"ball": linear_motion(vx=4.0, vy=1.0, spin=0.1), "box": linear_motion(vx=0.0)})
    write_run(inp, run)
    rep = render_run(run.path, RenderOptions(frames_png=True))
    return run, inp, rep


def test_mp4_reads_back_with_the_right_frame_count_size_and_codec(rendered):
    run, inp, rep = rendered
    info = probe_video(run.file("video.mp4"))
    assert info["frames"] == 30 == rep.frame_count
    assert info["size"] == (256, 192)
    assert info["codec"] == "h264" and info["pix_fmt"] == "yuv420p"
    assert info["fps"] == pytest.approx(30.0)


def test_gif_has_one_loop_of_subsampled_frames_at_real_time(rendered):
    run, _, rep = rendered
    g = probe_gif(run.file("preview.gif"))
    assert g["format"] == "GIF" and g["size"] == (256, 192)
    assert g["frames"] == rep.gif_frames == 10  # 30 fps -> every 3rd frame at 10 fps
    assert g["durations_ms"] == [100] * 10  # one second, as the video


def test_report_sheet_and_frames_describe_the_video(rendered):
    run, inp, rep = rendered
    again = RenderReport.model_validate_json(run.file("render.json").read_text())
    assert again == rep
    assert rep.moving == ["ball"] and sorted(rep.objects) == ["ball", "box"]
    q = rep.quality
    assert q.measured_on == "video"
    assert q.motion_mean_px is not None and q.motion_max_px <= 1.0
    assert q.background_psnr_db > 35  # only the codec's loss outside the swept region
    assert 0.99 < q.temporal_flicker <= 1.0
    assert 0 <= q.flow_warping_error < 0.01 and q.flow_pairs > 0
    assert 0.3 < q.static_fraction < 1.0
    assert set(rep.timings_ms) >= {"prepare", "compose", "encode_wait", "quality", "total"}
    import cv2

    sheet = cv2.imread(str(run.file("sheet.png")))
    assert sheet is not None and sheet.shape[1] > 4 * 200
    pngs = sorted(run.file("frames").glob("*.png"))
    assert len(pngs) == 30
    f0 = cv2.cvtColor(cv2.imread(str(pngs[0])), cv2.COLOR_BGR2RGB)
    assert np.array_equal(f0, inp.photo)
    manifest = run.manifest()["artifacts"]
    assert {"video.mp4", "preview.gif", "sheet.png", "render.json", "frames/index.json"} <= set(manifest)
    assert not [p for p in run.path.iterdir() if p.name.startswith(".")]  # no temp files left


def test_odd_size_is_padded_for_yuv420p_and_plan_size_is_the_default(tmp_path):
    run = RunDir(tmp_path / "odd")
    inp = synthetic_inputs([Thing("ball", "disc", 60.0, 90.0, 30)], width=200, height=150, frames=6)
    plan = AnimationPlan.model_validate({"task_type": "control", "targets": ["ball"],
                                         "control": {"actions": []}, "simulation": {"size": 301}})
    write_run(inp, run, plan)
    rep = render_run(run, RenderOptions(gif=False, quality=False, sheet=False))
    assert (rep.width, rep.height) == (301, 226) and (rep.video_width, rep.video_height) == (302, 226)
    assert probe_video(run.file("video.mp4"))["size"] == (302, 226)
    assert rep.outputs.gif is None and not run.exists("preview.gif")


def test_sixteen_frame_setting_plays_over_the_simulated_time(tmp_path):
    run = RunDir(tmp_path / "p16")
    inp = synthetic_inputs([Thing("ball", "disc", 60.0, 90.0, 30)], frames=16, fps=30.0)
    inp.trajectory.fps = 3.0  # 16 samples of a 5.33 s simulation: what physics records for that plan
    rep = render(inp, run, RenderOptions(quality=False))
    assert rep.fps == 3.0 and rep.duration_s == pytest.approx(16 / 3.0)
    assert probe_video(run.file("video.mp4"))["frames"] == 16


def test_inserted_sprite_is_read_from_the_run_folder(tmp_path):
    run = RunDir(tmp_path / "ins")
    ball = Thing("new", "disc", 100.0, 60.0, 24, (220, 40, 40), source="inserted")
    inp = synthetic_inputs([ball], frames=6, motion=linear_motion(vy=5.0))
    write_run(inp, run)
    rep = render_run(run, RenderOptions(gif=False))
    assert rep.moving == ["new"] and rep.quality.motion_max_px <= 1.0


def test_cli_renders_and_prints_the_report(tmp_path, capsys):
    from physlayer_agent.cli import main

    run = RunDir(tmp_path / "cli")
    write_run(synthetic_inputs([Thing("ball", "disc", 60.0, 90.0, 30)], frames=8), run)
    assert main(["render", str(run.path), "--size", "128", "--no-gif", "--no-shadows", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["width"] == 128 and out["shadows"] is False and out["outputs"]["gif"] is None
