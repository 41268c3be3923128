"""PhysGen import: synthetic scenes written in PhysGen's format convert exactly."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from physlayer_agent.cli import main
from physlayer_agent.errors import InputFileError, UserError
from physlayer_agent.physgen import PX_PER_M, fit_masses, hull_area, import_physgen, read_scene
from physlayer_agent.rundir import RunDir
from physlayer_agent.schema import AnimationPlan, Scene

H = W = 256
LIGHT_PG = np.array([0.3, 0.5, 0.81])  # PhysGen frame: x right, y up, z towards the viewer
LIGHT_PG = LIGHT_PG / np.linalg.norm(LIGHT_PG)


def _sim(**over):
    sim = {
        "cat": "synthetic",
        "animation_frames": 16,
        "size": [W, H],
        "num_steps": 120,
        "display": False,
        "gravity": 980,
        "init_velocity": {3: [-100, 0]},
        "init_acc": {1: [50, -30]},
        "edge_list": [[[0, 230], [256, 230]]],
        "obj_info": {
            1: {"label": "ball", "mass": 200, "density": None, "friction": 0.7, "elasticity": 0.8, "primitive": "circle"},
            3: {"label": "toy box", "mass": None, "density": 0.002, "friction": 0.05, "elasticity": 0.01, "primitive": "polygon"},
            4: {"label": "toy box", "mass": None, "density": 0.004, "friction": 0.5, "elasticity": 0.3, "primitive": "polygon"},
        },
        "denoise_strength": 0.3,
    }
    sim.update(over)
    return sim


def write_scene(folder: Path, sim: dict | None = None, *, skip=(), raw_yaml: str | None = None) -> Path:
    """A PhysGen scene folder: a ball (1), two boxes (3, 4) and a static segment (5)."""
    import cv2

    folder.mkdir(parents=True, exist_ok=True)
    yy, xx = np.mgrid[0:H, 0:W]
    bg = np.stack([90 + 0.3 * xx, 120 + 0.2 * yy, 150 - 0.2 * xx], axis=-1).astype(np.uint8)
    mask = np.zeros((H, W), np.uint8)
    mask[(xx - 80) ** 2 + (yy - 60) ** 2 <= 20**2] = 1
    mask[150:230, 150:200] = 3
    mask[200:230, 30:60] = 4
    mask[10:30, 200:240] = 5
    original = bg.copy()
    for k, col in {1: (220, 30, 30), 3: (30, 30, 220), 4: (30, 200, 30), 5: (250, 250, 0)}.items():
        original[mask == k] = col
    depth = (0.2 + 0.6 * yy / H).astype(np.float32)
    depth[mask == 1] = 0.1
    depth[mask == 3] = 0.15
    depth[mask == 4] = 0.9
    rng = np.random.default_rng(0)
    n = rng.normal(size=(H, W, 3))
    n[..., 2] = np.abs(n[..., 2]) + 0.5  # facing the viewer (+z in PhysGen's frame)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    shading = (0.8 * (n @ LIGHT_PG) + 0.9).astype(np.float32)
    files = {
        "original.png": lambda p: cv2.imwrite(str(p), cv2.cvtColor(original, cv2.COLOR_RGB2BGR)),
        "inpaint.png": lambda p: cv2.imwrite(str(p), cv2.cvtColor(bg, cv2.COLOR_RGB2BGR)),
        "mask.png": lambda p: cv2.imwrite(str(p), mask),
        "depth.npy": lambda p: np.save(p, depth),
        "normal.npy": lambda p: np.save(p, n.astype(np.float32)),
        "shading.npy": lambda p: np.save(p, shading),
        "sim.yaml": lambda p: p.write_text(raw_yaml if raw_yaml is not None else yaml.safe_dump(sim or _sim())),
    }
    for name, write in files.items():
        if name not in skip:
            write(folder / name)
    return folder


@pytest.fixture
def scene_dir(tmp_path):
    return write_scene(tmp_path / "pg")


@pytest.fixture
def imported(scene_dir, tmp_path):
    res = import_physgen(scene_dir, tmp_path / "run")
    return res, RunDir(tmp_path / "run", create=False)


def test_writes_a_complete_valid_run_folder(imported):
    res, run = imported
    for f in ("scene.json", "plan.json", "image.png", "background.png", "albedo.png", "depth.npy", "normals.npy",
              "shading.npy", "physgen_import.json", "masks/ball.png", "masks/toy_box.png", "masks/toy_box_2.png"):
        assert run.exists(f), f
    scene = run.read_model("scene.json", Scene)
    plan = run.read_model("plan.json", AnimationPlan)
    assert scene == res.scene and plan == res.plan
    assert {a for a in run.manifest()["artifacts"]} >= {"scene.json", "plan.json", "masks/ball.png"}


def test_ids_are_slugged_unique_and_mapped(imported):
    res, run = imported
    assert res.id_map == {1: "ball", 3: "toy_box", 4: "toy_box_2"}
    assert [o.id for o in res.scene.objects] == ["ball", "toy_box", "toy_box_2"]
    assert [o.label for o in res.scene.objects] == ["ball", "toy box", "toy box"]
    assert "1->ball, 3->toy_box, 4->toy_box_2" in res.plan.rationale
    assert run.read_json("physgen_import.json")["ids"] == {"1": "ball", "3": "toy_box", "4": "toy_box_2"}


def test_masks_boxes_and_depth_are_exact(imported, scene_dir):
    import cv2

    res, run = imported
    mask = cv2.imread(str(scene_dir / "mask.png"), cv2.IMREAD_UNCHANGED)
    for pid, oid in res.id_map.items():
        ours = cv2.imread(str(run.file(f"masks/{oid}.png")), cv2.IMREAD_UNCHANGED)
        assert ours.dtype == np.uint8 and set(np.unique(ours)) == {0, 255}
        assert np.array_equal(ours == 255, mask == pid)
    box = res.scene.object("toy_box")
    assert (box.box.x0, box.box.y0, box.box.x1, box.box.y1) == (150, 150, 200, 230)
    assert box.area_px == 50 * 80 and box.contact_row == 229
    assert (box.centroid.x, box.centroid.y) == (174.5, 189.5)
    depth = np.load(run.file("depth.npy"))
    src = np.load(scene_dir / "depth.npy")
    assert np.allclose(depth, 1 + src) and res.scene.depth_units == "relative"
    assert res.scene.object("ball").depth == pytest.approx(1.1)
    assert res.scene.object("toy_box_2").depth == pytest.approx(1.9)
    assert all(o.source == "imported" and o.movable for o in res.scene.objects)
    assert res.scene.object("ball").shape == "round"


def test_static_segment_goes_back_into_the_background(imported, scene_dir):
    import cv2

    res, run = imported
    bg = cv2.cvtColor(cv2.imread(str(run.file("background.png"))), cv2.COLOR_BGR2RGB)
    inpaint = cv2.cvtColor(cv2.imread(str(scene_dir / "inpaint.png")), cv2.COLOR_BGR2RGB)
    assert (bg[10:30, 200:240] == (250, 250, 0)).all()  # segment 5 kept where it was
    outside = np.ones((H, W), bool)
    outside[10:30, 200:240] = False
    assert np.array_equal(bg[outside], inpaint[outside])
    assert any("5" in n and "not in obj_info" in n for n in res.notes)
    assert "static" not in {o.id for o in res.scene.objects} and len(res.scene.objects) == 3


def test_units_gravity_and_simulation_settings(imported):
    res, _ = imported
    sim = res.plan.simulation
    assert sim.px_per_m == pytest.approx(980 / 9.81)
    assert sim.gravity is True and sim.gravity_m_s2 * sim.px_per_m == pytest.approx(980.0)
    assert (sim.steps, sim.dt, sim.substeps, sim.frames, sim.size) == (120, 1 / 60, 1, 16, 256)
    assert sim.semantics == "physgen"
    assert res.scene.view == "side"
    assert res.plan.task_type == "control" and res.plan.control.actions == []


def test_velocities_and_init_acc_are_converted(imported):
    res, _ = imported
    given = {g.object_id: g for g in res.plan.source_physics}
    box = given["toy_box"].initial_velocity
    assert (box.x, box.y, box.z) == pytest.approx((-100 / PX_PER_M, 0.0, 0.0))
    assert given["toy_box"].angular_velocity == 0.0  # init_velocity alone: no spin
    # init_acc on a circle: PhysGen's impulse a*m at its centre, a velocity change of exactly a.
    ball = given["ball"].initial_velocity
    assert (ball.x, ball.y) == pytest.approx((50 / PX_PER_M, -30 / PX_PER_M))
    assert given["ball"].angular_velocity == 0.0
    assert res.plan.physics_for("ball").initial_velocity == ball
    still = given["toy_box_2"].initial_velocity
    assert (still.x, still.y) == (0.0, 0.0)
    assert res.plan.targets == ["ball", "toy_box"]


def test_masses_scaled_by_one_factor_and_clamping_noted(imported):
    res, run = imported
    ball_kg = 0.2
    box_kg = 0.002 * 49 * 79 / 1000  # hull of a 50x80 px block through pixel centres
    box2_kg = 0.004 * 29 * 29 / 1000
    factor = 0.1 / min(ball_kg, box_kg, box2_kg)
    m = {o.object_id: o.mass_kg for o in res.plan.objects}
    assert m["toy_box_2"] == pytest.approx(box2_kg * factor) == pytest.approx(0.1)
    assert m["toy_box"] == pytest.approx(box_kg * factor)
    assert m["ball"] == pytest.approx(ball_kg * factor)
    assert m["toy_box_2"] == pytest.approx(box2_kg * factor)
    report = run.read_json("physgen_import.json")
    assert report["mass_factor"] == pytest.approx(factor)
    assert report["objects"]["toy_box"]["mass_g"] == pytest.approx(0.002 * 49 * 79)
    assert any("common factor" in n for n in res.notes)
    # friction 0.05 and elasticity 0.01 are below the paper's ranges: the scene keeps its own
    # values (source_physics); objects[] shows what a planner could propose, and a note says so.
    given = {g.object_id: g for g in res.plan.source_physics}
    assert (given["toy_box"].friction, given["toy_box"].elasticity) == (0.05, 0.01)
    box = res.plan.physics_for("toy_box")
    assert (box.friction, box.elasticity) == (0.1, 0.1)
    assert any("toy_box friction 0.05 kept as PhysGen gives it" in n for n in res.notes)
    assert any("toy_box elasticity 0.01 kept as PhysGen gives it" in n for n in res.notes)
    ball = res.plan.physics_for("ball")
    assert (ball.friction, ball.elasticity) == (0.7, 0.8) == (given["ball"].friction, given["ball"].elasticity)


def test_fit_masses_clamps_only_when_the_span_is_too_wide():
    same, f, notes = fit_masses({"a": 0.5, "b": 2.0})
    assert same == {"a": 0.5, "b": 2.0} and f == 1.0 and notes == []
    out, f, notes = fit_masses({"a": 0.001, "b": 1.0})  # 1000x: cannot fit by scaling
    assert out["a"] == 0.1 and out["b"] == 10.0
    assert any("clamped" in n for n in notes)


def test_edges_become_supports(imported):
    res, _ = imported
    (s,) = res.scene.supports
    assert s.kind == "edge" and s.source == "imported" and s.layers == []
    assert (s.segment.a.x, s.segment.a.y, s.segment.b.x, s.segment.b.y) == (0, 230, 256, 230)
    assert (s.friction, s.elasticity) == (1.0, 0.0)  # PhysGen's ground defaults


def test_substeps_and_semantics_are_options(scene_dir, tmp_path):
    assert import_physgen(scene_dir, tmp_path / "a").plan.simulation.substeps == 1  # PhysGen's stepping
    res = import_physgen(scene_dir, tmp_path / "b", substeps=8)
    assert (res.plan.simulation.substeps, res.plan.simulation.semantics) == (8, "physgen")
    assert any("8 sub-steps per 1/60 s step (PhysGen takes 1)" in n for n in res.notes)
    ours = import_physgen(scene_dir, tmp_path / "c", semantics="physlayer")
    assert (ours.plan.simulation.substeps, ours.plan.simulation.semantics) == (8, "physlayer")
    assert all(g.primitive is None for g in ours.plan.source_physics)  # shapes traced from the masks
    assert any("semantics physlayer" in n for n in ours.notes)
    with pytest.raises(UserError, match="substeps"):
        import_physgen(scene_dir, tmp_path / "other", substeps=0)
    with pytest.raises(UserError, match="semantics"):
        import_physgen(scene_dir, tmp_path / "other", semantics="bullet")
    assert not (tmp_path / "other").exists()


def test_ground_properties_from_sim_yaml(tmp_path):
    d = write_scene(tmp_path / "pg", _sim(ground_friction=0.9, ground_elasticity=1.0))
    res = import_physgen(d, tmp_path / "run")
    assert (res.scene.supports[0].friction, res.scene.supports[0].elasticity) == (0.9, 1.0)


def test_normals_light_and_albedo(imported, scene_dir):
    import cv2

    res, run = imported
    n = np.load(run.file("normals.npy"))
    src = np.load(scene_dir / "normal.npy")
    assert np.allclose(n[..., 0], src[..., 0], atol=1e-5) and np.allclose(n[..., 1:], -src[..., 1:], atol=1e-5)
    light = res.scene.light
    d = light.direction
    assert (d.x, d.y, d.z) == pytest.approx((LIGHT_PG[0], -LIGHT_PG[1], -LIGHT_PG[2]), abs=1e-4)
    assert light.intensity == pytest.approx(0.8, abs=1e-4) and light.ambient == pytest.approx(0.9, abs=1e-4)
    shading = np.load(scene_dir / "shading.npy")
    original = cv2.cvtColor(cv2.imread(str(scene_dir / "original.png")), cv2.COLOR_BGR2RGB)
    albedo = cv2.cvtColor(cv2.imread(str(run.file("albedo.png"))), cv2.COLOR_BGR2RGB)
    expect = np.clip(original / 255.0 / np.maximum(shading, 1e-3)[..., None], 0, 1) * 255
    assert np.abs(albedo.astype(float) - expect).max() <= 0.51


def test_layers_physgen_vs_depth(scene_dir, tmp_path):
    one = import_physgen(scene_dir, tmp_path / "a")
    assert {o.layer for o in one.scene.objects} == {0} and len(one.scene.layers) == 1
    split = import_physgen(scene_dir, tmp_path / "b", layers="depth")
    layers = {o.id: o.layer for o in split.scene.objects}
    assert len(split.scene.layers) == 2  # clamp(ceil(3/2), 1, 8)
    assert layers["ball"] == layers["toy_box"] == 0 and layers["toy_box_2"] == 1


def test_top_view_when_gravity_is_zero(tmp_path):
    d = write_scene(tmp_path / "pg", _sim(gravity=0, init_acc=None))
    res = import_physgen(d, tmp_path / "run")
    assert res.scene.view == "top" and res.plan.simulation.gravity is False
    assert res.plan.simulation.gravity_m_s2 == 0.0
    assert res.plan.targets == ["toy_box"]


def test_real_physgen_yaml_shape_with_empty_fields(tmp_path):
    """As in PhysGen's data/: empty init_velocity {}, null init_acc, nulls for unused mass/density."""
    raw = """# general setting
cat: pig_ball
animation_frames: 16
size: [256, 256]
num_steps: 220
display: false
gravity: 980
init_velocity: {}
init_acc:
edge_list: [[[0, 230], [256, 230]]]
obj_info:
  1:
    label: ball
    mass: 100
    density:
    friction: 0.7
    elasticity: 0.8
    primitive: circle
  3:
    label: toy
    mass:
    density: 1.0
    friction: 0.5
    elasticity: 0.3
    primitive: polygon
  4:
    label: toy
    mass:
    density: 1.0
    friction: 0.5
    elasticity: 0.3
    primitive: polygon
"""
    d = write_scene(tmp_path / "pg", raw_yaml=raw)
    res = import_physgen(d, tmp_path / "run")
    assert res.plan.targets == ["ball", "toy", "toy_2"]  # nothing moves at t=0: all objects
    assert all(o.initial_velocity.norm() == 0 for o in res.plan.objects)


# -- bad input: a clear error and nothing written ------------------------------------------
def _fails(scene, tmp_path, *match):
    out = tmp_path / "out"
    with pytest.raises(InputFileError) as e:
        import_physgen(scene, out)
    for m in match:
        assert m in str(e.value), str(e.value)
    assert not out.exists(), "nothing is written for a bad scene"
    return str(e.value)


def test_missing_sim_yaml(tmp_path):
    d = write_scene(tmp_path / "pg", skip=("sim.yaml",))
    _fails(d, tmp_path, "sim.yaml", "no such file")


def test_missing_original(tmp_path):
    d = write_scene(tmp_path / "pg", skip=("original.png",))
    _fails(d, tmp_path, "original.png", "no such file")


def test_not_yaml(tmp_path):
    d = write_scene(tmp_path / "pg", raw_yaml="gravity: [980\nnum_steps: 10\n")
    _fails(d, tmp_path, "sim.yaml", "not valid YAML", "line")


def test_yaml_that_is_not_a_mapping(tmp_path):
    d = write_scene(tmp_path / "pg", raw_yaml="- 1\n- 2\n")
    _fails(d, tmp_path, "sim.yaml", "mapping")


def test_mask_shape_mismatch(tmp_path):
    import cv2

    d = write_scene(tmp_path / "pg")
    cv2.imwrite(str(d / "mask.png"), np.zeros((128, 128), np.uint8))
    _fails(d, tmp_path, "mask.png", "128x128", "does not match original.png 256x256")


def test_mask_saved_as_grey_rgb_is_fine_but_colours_are_not(tmp_path):
    import cv2

    d = write_scene(tmp_path / "pg")
    ids = cv2.imread(str(d / "mask.png"), cv2.IMREAD_UNCHANGED)
    cv2.imwrite(str(d / "mask.png"), np.dstack([ids] * 3))
    assert import_physgen(d, tmp_path / "ok").id_map == {1: "ball", 3: "toy_box", 4: "toy_box_2"}
    cv2.imwrite(str(d / "mask.png"), np.dstack([ids, ids, ids * 0]))
    _fails(d, tmp_path, "mask.png", "channels that differ")


def test_unknown_object_in_init_velocity(tmp_path):
    d = write_scene(tmp_path / "pg", _sim(init_velocity={9: [1, 2]}))
    _fails(d, tmp_path, "sim.yaml", "init_velocity.9", "no object 9 in obj_info", "1, 3, 4")


def test_object_missing_from_the_mask(tmp_path):
    sim = _sim()
    sim["obj_info"][7] = {"label": "ghost", "mass": 5, "friction": 0.5, "elasticity": 0.5, "primitive": "circle"}
    d = write_scene(tmp_path / "pg", sim)
    _fails(d, tmp_path, "mask.png", "no pixel with value 7")


@pytest.mark.parametrize("change, words", [
    ({"primitive": "sphere"}, ["obj_info.1.primitive", "circle, polygon"]),
    ({"mass": None}, ["obj_info.1.mass", "circle"]),
    ({"friction": "high"}, ["obj_info.1.friction", "finite number"]),
    ({"elasticity": -1}, ["obj_info.1.elasticity", "out of range"]),
])
def test_bad_obj_info(tmp_path, change, words):
    sim = _sim()
    sim["obj_info"][1].update(change)
    d = write_scene(tmp_path / "pg", sim)
    _fails(d, tmp_path, "sim.yaml", *words)


@pytest.mark.parametrize("over, words", [
    ({"gravity": "down"}, ["gravity", "finite number"]),
    ({"num_steps": 0}, ["num_steps", "2 to 20000"]),
    ({"animation_frames": 500}, ["animation_frames", "2 to 120"]),
    ({"edge_list": [[[0, 1]]]}, ["edge_list[0]"]),
    ({"init_velocity": {3: [2e5, 0]}}, ["init_velocity.3", "m/s", "1000"]),
    ({"init_acc": {1: "fast"}}, ["init_acc.1", "pair"]),
])
def test_bad_settings(tmp_path, over, words):
    d = write_scene(tmp_path / "pg", _sim(**over))
    _fails(d, tmp_path, "sim.yaml", *words)


def test_bad_depth_file(tmp_path):
    d = write_scene(tmp_path / "pg")
    np.save(d / "depth.npy", np.full((H, W), 3.0, np.float32))
    _fails(d, tmp_path, "depth.npy", "[0, 1]")
    (d / "depth.npy").write_bytes(b"not an array")
    _fails(d, tmp_path, "depth.npy", "cannot be read")


def test_optional_files_may_be_missing(tmp_path):
    d = write_scene(tmp_path / "pg", skip=("depth.npy", "normal.npy", "shading.npy"))
    res = import_physgen(d, tmp_path / "run")
    assert res.scene.files.normals is None and res.scene.files.albedo is None and res.scene.files.shading is None
    assert all(o.depth == 1.0 for o in res.scene.objects)
    assert any("depth.npy" in n for n in res.notes)


def test_depth_from_intermediate_folder(tmp_path):
    d = write_scene(tmp_path / "pg")
    (d / "intermediate").mkdir()
    (d / "depth.npy").rename(d / "intermediate" / "depth.npy")
    assert read_scene(d).files["depth"].endswith("intermediate/depth.npy")


def test_a_bad_reimport_leaves_the_earlier_run_untouched(scene_dir, tmp_path):
    out = tmp_path / "run"
    import_physgen(scene_dir, out)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    (scene_dir / "sim.yaml").write_text("obj_info: {1: {primitive: cube}}\ngravity: 980\nnum_steps: 10\n")
    with pytest.raises(InputFileError):
        import_physgen(scene_dir, out)
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before


def test_hull_area_of_a_block():
    m = np.zeros((20, 20), bool)
    m[2:12, 3:8] = True
    assert hull_area(m) == 9 * 4


# -- the command -----------------------------------------------------------------------------
def test_cli_imports_and_reports(scene_dir, tmp_path, capsys):
    assert main(["import-physgen", str(scene_dir), "-o", str(tmp_path / "run")]) == 0
    out = capsys.readouterr().out
    assert "3 object(s), 1 edge(s), side view" in out and "1->ball" in out and "note:" in out
    assert main(["import-physgen", str(scene_dir), "-o", str(tmp_path / "run2"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["ids"]["3"] == "toy_box"


def test_cli_bad_input_exits_2(tmp_path, capsys):
    d = write_scene(tmp_path / "pg", skip=("sim.yaml",))
    assert main(["import-physgen", str(d), "-o", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert "sim.yaml" in err and "Traceback" not in err
    assert main(["import-physgen", str(tmp_path / "nowhere"), "-o", str(tmp_path / "run")]) == 2


# -- end to end through our physics ---------------------------------------------------------
def test_free_fall_is_physgen_integrator_exactly(tmp_path):
    """A converted circle under 980 px/s^2, one pymunk step of h = 1/60 s per state from rest:
    semi-implicit Euler as Chipmunk orders it (position with the old velocity, then the
    velocity) gives y_n - y_0 = 980 h^2 n (n - 1) / 2 -- PhysGen's lag of g h t / 2 behind
    1/2 g t^2 included. Frames are the states PhysGen shows: 0, then after step k * (N // F) + 1."""
    from physlayer_agent.physics import simulate_run

    sim = _sim(init_velocity=None, init_acc=None, edge_list=None, num_steps=64, animation_frames=16)
    sim["obj_info"] = {1: sim["obj_info"][1]}
    d = write_scene(tmp_path / "pg", sim)
    res = import_physgen(d, tmp_path / "run")
    traj = simulate_run(res.run, res.plan).trajectory
    assert traj.px_per_m == pytest.approx(PX_PER_M) and traj.gravity_px_s2 == pytest.approx(980.0)
    assert [f.step for f in traj.frames] == [0] + [4 * k + 1 for k in range(1, 16)]
    y0 = traj.frames[0].objects[0].y
    h = 1 / 60
    for f in traj.frames:
        (ball,) = f.objects
        n = f.step
        assert ball.y - y0 == pytest.approx(980.0 * h * h * n * (n - 1) / 2, abs=1e-9)
        assert ball.x == traj.frames[0].objects[0].x
