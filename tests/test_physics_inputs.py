"""Bad plans and bad masks fail before simulating, with errors that name the field, the value
and what is allowed; the run-folder entry point and the CLI write what they promise."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from _physics_scenes import SceneBuilder, phys, plan_dict

from physlayer_agent.cli import main
from physlayer_agent.errors import UserError
from physlayer_agent.physics import simulate, simulate_run
from physlayer_agent.rundir import RunDir


@pytest.fixture
def built():
    return SceneBuilder().box("a", 100, 300, 160, 400).box("b", 300, 300, 360, 400, movable=False).ground(y=400.5)


@pytest.mark.parametrize("over, needle", [
    ({"targets": ["ghost"]}, "/targets/0"),
    ({"objects": [phys("ghost")]}, "ghost"),
    ({"objects": [{**phys("a"), "mass_kg": float("nan")}]}, "mass_kg"),
    ({"objects": [{**phys("a"), "mass_kg": -1.0}]}, "mass_kg"),
    ({"objects": [{**phys("a"), "friction": 7.0}]}, "friction"),
    ({"simulation": {"steps": 10**7}}, "steps"),
    ({"simulation": {"dt": 0.0}}, "dt"),
    ({"simulation": {"steps": 20000, "substeps": 64}}, "steps * substeps"),
    ({"simulation": {"steps": 10, "frames": 16}}, "/simulation/frames"),
    ({"simulation": {"px_per_m": 1e9}}, "px_per_m"),
    ({"control": {"actions": [{"object_id": "a", "kind": "force", "vector": {"x": 1e9, "y": 0, "z": 0}}]}}, "vector.x"),
    ({"control": {"actions": [{"object_id": "a", "kind": "impulse", "start_s": 100.0}]}}, "start_s"),
    ({"control": {"actions": [{"object_id": "b", "kind": "impulse"}]}}, "not movable"),
])
def test_bad_plans_fail_before_simulating(built, over, needle):
    with pytest.raises(UserError) as e:
        simulate(built.scene(), plan_dict(**over), built.masks)
    assert needle in str(e.value)


def test_nan_inside_a_plan_is_named():
    b = SceneBuilder().box("a", 100, 300, 160, 400)
    plan = plan_dict(objects=[{**phys("a"), "initial_velocity": {"x": math.inf, "y": 0, "z": 0}}])
    with pytest.raises(UserError, match="initial_velocity"):
        simulate(b.scene(), plan, b.masks)


def test_zero_area_missing_and_misshapen_masks(built):
    scene = built.scene()
    empty = dict(built.masks, a=np.zeros((480, 640), np.uint8))
    with pytest.raises(UserError, match=r"masks\['a'\].*empty"):
        simulate(scene, plan_dict(), empty)
    with pytest.raises(UserError, match=r"no mask for scene object 'b'"):
        simulate(scene, plan_dict(), {"a": built.masks["a"]})
    with pytest.raises(UserError, match=r"shape \(10, 10\)"):
        simulate(scene, plan_dict(), dict(built.masks, a=np.ones((10, 10), np.uint8) * 255))


def test_removed_object_cannot_be_controlled(built):
    plan = plan_dict(task="remove", remove={"object_ids": ["a"]}, objects=[phys("a")])
    with pytest.raises(UserError, match="removed"):
        simulate(built.scene(), plan, built.masks)


def _write_run(tmp_path, built) -> RunDir:
    run = RunDir(tmp_path / "run")
    scene = built.scene()
    run.write_json("scene.json", scene)
    for oid, m in built.masks.items():
        run.write_image(f"masks/{oid}.png", m)
    return run


def test_simulate_run_writes_the_insert_sprite_mask_trajectory_and_checks(tmp_path, built):
    run = _write_run(tmp_path, built)
    plan = {"task_type": "insert", "targets": ["ball"],
            "insert": {"object_id": "ball", "label": "blue ball", "size_px": 30, "position": {"x": 230, "y": 100}},
            "expectations": [{"kind": "falls", "object_id": "ball", "min_distance_px": 100}]}
    report = simulate_run(run, plan).report
    assert report.passed, report.violations
    for rel in ("trajectory.json", "checks.json", "sprites/ball.png", "masks/ball.png"):
        assert run.exists(rel), rel
    import cv2

    m = cv2.imread(str(run.file("masks/ball.png")), cv2.IMREAD_GRAYSCALE)
    ys, xs = np.nonzero(m)
    assert m.shape == (480, 640) and xs.mean() == pytest.approx(230, abs=1) and ys.mean() == pytest.approx(100, abs=1)
    assert json.loads(run.file("trajectory.json").read_text())["tracks"][-1]["id"] == "ball"
    assert run.manifest()["artifacts"]["trajectory.json"]["stage"] == "simulate"


def test_cli_exit_codes_and_files(tmp_path, built, capsys):
    run = _write_run(tmp_path, built)
    good = tmp_path / "good.json"
    good.write_text(json.dumps(plan_dict(objects=[phys("a")])))
    assert main(["simulate", str(run.path), str(good)]) == 0
    assert run.exists("trajectory.json") and run.exists("checks.json") and run.exists("plan.json")
    assert "checks passed" in capsys.readouterr().out

    failing = tmp_path / "failing.json"
    failing.write_text(json.dumps(plan_dict(objects=[phys("a")], expectations=[{"kind": "falls", "object_id": "a"}])))
    run.file("trajectory.json").unlink()
    assert main(["simulate", str(run.path), str(failing), "--json"]) == 3
    out = json.loads(capsys.readouterr().out)
    assert out["passed"] is False and out["report"]["violations"][0]["check"] == "falls"
    assert run.exists("trajectory.json")  # written even when the checks fail

    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(plan_dict(targets=["nope"])))
    run.file("trajectory.json").unlink()
    assert main(["simulate", str(run.path), str(bad)]) == 2
    assert "nope" in capsys.readouterr().err
    assert not run.exists("trajectory.json")  # nothing half-written
    assert main(["simulate", str(tmp_path / "missing"), str(good)]) == 2
