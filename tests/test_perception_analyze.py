"""analyze end to end: the run folder, layers, supports, intrinsics, bad inputs, the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _perception_photos import box_of, iou, shapes_photo, textured_background

cv2 = pytest.importorskip("cv2")
data = pytest.importorskip("skimage.data")

from physlayer_agent.cli import main  # noqa: E402
from physlayer_agent.errors import InputFileError, UserError  # noqa: E402
from physlayer_agent.perception import AnalyzeOptions, ObjectHint, analyze, parse_object_hint  # noqa: E402
from physlayer_agent.schema.scene import Scene  # noqa: E402

ARTIFACTS = ["image.png", "scene.json", "depth.npy", "background.png", "normals.npy", "albedo.png", "shading.npy",
             "scene_sheet.png"]


@pytest.fixture(scope="module")
def shapes_run(tmp_path_factory):
    rgb, masks = shapes_photo()
    out = tmp_path_factory.mktemp("shapes")
    hints = [ObjectHint("ball", box=box_of(masks["ball"])), ObjectHint("box", box=box_of(masks["box"])),
             ObjectHint("ball", box=box_of(masks["bottle"]))]
    scene = analyze(rgb, out, AnalyzeOptions(objects=hints, horizon_row=40.0))
    return rgb, masks, out, scene


def test_run_folder_has_every_artifact_and_a_valid_scene(shapes_run):
    rgb, masks, out, scene = shapes_run
    for name in ARTIFACTS:
        assert (out / name).is_file(), name
    again = Scene.model_validate_json((out / "scene.json").read_text())
    assert again == scene
    h, w = rgb.shape[:2]
    assert np.load(out / "depth.npy").shape == (h, w) and np.load(out / "depth.npy").dtype == np.float32
    assert np.load(out / "normals.npy").shape == (h, w, 3) and np.load(out / "shading.npy").shape == (h, w)
    assert scene.object_ids == ["ball", "box", "ball_2"]  # unique slugs
    for o, truth in zip(scene.objects, [masks["ball"], masks["box"], masks["bottle"]]):
        m = cv2.imread(str(out / o.mask), cv2.IMREAD_GRAYSCALE)
        assert m.shape == (h, w) and set(np.unique(m)) <= {0, 255}
        assert iou(m > 0, truth) >= 0.85 and o.area_px == int((m > 0).sum())
        ys, xs = np.nonzero(truth)
        assert o.contact_row == pytest.approx(ys.max(), abs=2)
        assert o.centroid.x == pytest.approx(xs.mean(), abs=3)
        assert o.movable and o.source == "segmented" and o.depth_source == "contact"
    assert scene.object("ball").material == "rubber" and scene.object("box").material == "cardboard"
    assert scene.object("ball").color == "red" and scene.object("ball").shape == "round"
    assert set(scene.timings_ms) >= {"segment", "depth", "inpaint", "intrinsics", "total"}


def test_depth_layers_and_supports_are_consistent(shapes_run):
    rgb, masks, out, scene = shapes_run
    h, w = rgb.shape[:2]
    cam = scene.camera
    assert cam.focal_px == pytest.approx(w / 2 / np.tan(np.radians(30)))
    for o in scene.objects:  # Z = f*h/(v_b - v0) at the contact row
        assert o.depth == pytest.approx(cam.focal_px * cam.height_m / (o.contact_row - cam.horizon_row), rel=1e-6)
    # Lower contact row = nearer; the bottle stands highest, so it is the farthest.
    by_depth = sorted(scene.objects, key=lambda o: o.depth)
    assert [o.id for o in by_depth] == sorted(scene.object_ids, key=lambda i: -scene.object(i).contact_row)
    assert len(scene.layers) == 2  # ceil(3/2)
    placed = sorted(i for l in scene.layers for i in l.object_ids)
    assert placed == sorted(scene.object_ids)
    for l in scene.layers:
        for oid in l.object_ids:
            assert scene.object(oid).layer == l.index and l.depth_min <= scene.object(oid).depth < l.depth_max
    kinds = {s.kind for s in scene.surfaces}
    assert {"frame", "floor"} <= kinds
    for o in scene.objects:  # each stands on the floor plane of its own layer, right under its base
        (sid,) = o.held_by
        f = scene.surface(sid)
        assert f.kind == "floor" and f.layers == [o.layer]
        assert o.contact_row < f.y_at(o.centroid.x) <= o.contact_row + 2
    assert scene.settle is not None and scene.settle.passed
    depth = np.load(out / "depth.npy")
    ball = scene.object("ball")
    assert depth[int(ball.centroid.y), int(ball.centroid.x)] == pytest.approx(ball.depth)


def test_background_removes_the_objects_and_intrinsics_are_sane(shapes_run):
    rgb, masks, out, scene = shapes_run
    bg = cv2.cvtColor(cv2.imread(str(out / "background.png")), cv2.COLOR_BGR2RGB).astype(int)
    clean = textured_background(*rgb.shape[:2]).astype(int)
    inside = masks["ball"]
    # The red disk is gone: the fill is close to the background it hid, far from red.
    assert np.abs(bg[inside] - clean[inside]).mean() < 25
    assert np.abs(bg[inside] - np.array([200, 40, 40])).mean() > 60
    n = np.load(out / "normals.npy")
    assert np.allclose(np.linalg.norm(n, axis=-1), 1, atol=1e-3) and (n[..., 2] <= 1e-3).all()  # facing the camera
    floor = n[-5, 5]  # the floor faces up (-y)
    assert floor[1] < -0.9
    s = np.load(out / "shading.npy")
    assert s.min() > 0 and s.max() <= 1.0
    assert scene.light.direction.norm() == pytest.approx(1.0, abs=1e-6) and scene.light.residual is not None


def test_light_is_recovered_by_least_squares():
    from physlayer_agent.perception.intrinsics import fit_light

    rng = np.random.default_rng(0)
    n = rng.normal(size=(64, 64, 3))
    n[..., 2] = -np.abs(n[..., 2])
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    l = np.array([0.3, -0.8, -0.52])
    l /= np.linalg.norm(l)
    shading = 0.6 * (n @ l) + 0.25
    light = fit_light(n, shading, prior_weight=1e-6)
    got = np.array([light.direction.x, light.direction.y, light.direction.z])
    assert np.dot(got, l) > 0.999 and light.intensity == pytest.approx(0.6, abs=0.01)
    assert light.ambient == pytest.approx(0.25, abs=0.01)


def test_an_object_on_a_table_gets_a_table_support(tmp_path):
    h, w = 240, 320
    rgb = textured_background(h, w, 2)
    rgb[150:160, 40:290] = (110, 70, 40)  # table top edge, a long horizontal edge
    rgb[160:, 50:60] = (90, 60, 35)
    rgb[160:, 270:280] = (90, 60, 35)
    cv2.rectangle(rgb, (140, 100), (180, 149), (230, 230, 235), -1)  # a cup resting on it
    scene = analyze(rgb, tmp_path / "run", AnalyzeOptions(objects=[ObjectHint("cup", box=(130, 90, 190, 152))],
                                                          horizon_row=30.0))
    tables = [s for s in scene.surfaces if s.kind in ("table", "shelf")]
    assert len(tables) == 1 and tables[0].layers == [scene.object("cup").layer]
    assert tables[0].source == "detected" and scene.object("cup").held_by == [tables[0].id]
    t = tables[0].segment
    # the edge's real extent (40..290), exactly level
    assert abs(t.a.y - 150) <= 3 and t.a.y == t.b.y and abs(t.a.x - 40) <= 6 and abs(t.b.x - 290) <= 6


def test_real_photo_proposals_and_a_point_hint(tmp_path):
    rgb = data.coffee()[::2, ::2].copy()  # work small: tests stay fast
    scene = analyze(rgb, tmp_path / "props", AnalyzeOptions(max_proposals=2))
    assert 1 <= len(scene.objects) <= 2
    for o in scene.objects:
        assert o.source == "proposed" and o.label.endswith("object") and o.color and o.shape
        assert o.id == o.label.replace(" ", "_") or o.id.startswith(o.label.replace(" ", "_"))
    assert scene.camera.horizon_source in {"vanishing_lines", "default"}
    scene = analyze(rgb, tmp_path / "pt", AnalyzeOptions(objects=[parse_object_hint("cup@140,60")], view="top"))
    cup = scene.object("cup")
    assert cup.box.x0 < 140 < cup.box.x1 and cup.box.y0 < 60 < cup.box.y1
    assert {s.id for s in scene.supports} == {"frame_left", "frame_right", "frame_top", "frame_bottom"}
    assert len(scene.layers) == 1


# -- bad input ---------------------------------------------------------------------------

def _png(path, rgb):
    cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    return path


def test_object_hint_parsing_and_errors():
    assert parse_object_hint("red cup=1,2,30,40") == ObjectHint("red cup", box=(1.0, 2.0, 30.0, 40.0))
    assert parse_object_hint("cup@ 3.5, 4").point == (3.5, 4.0)
    for bad in ["cup", "cup=1,2,3", "=1,2,3,4", "cup=5,5,1,1", "cup@x,y"]:
        with pytest.raises(UserError, match="cup|LABEL|label"):
            parse_object_hint(bad)


@pytest.mark.parametrize("case", ["missing", "empty", "truncated", "not_image", "too_big", "box_outside",
                                  "point_outside", "depth_shape", "fov"])
def test_bad_inputs_are_clear_errors_and_write_nothing(tmp_path, case):
    rgb = textured_background(60, 80)
    img = _png(tmp_path / "photo.png", rgb)
    opts = AnalyzeOptions(objects=[ObjectHint("cup", box=(10, 10, 40, 40))])
    expect = "photo.png"
    if case == "missing":
        img = tmp_path / "nope.png"
        expect = "nope.png.*no such"
    elif case == "empty":
        img.write_bytes(b"")
        expect = "photo.png.*empty"
    elif case == "truncated":
        data_ = img.read_bytes()
        img.write_bytes(data_[: len(data_) // 2])
        expect = "photo.png.*truncated"
    elif case == "not_image":
        img.write_text("hello")
        expect = "photo.png.*not an image"
    elif case == "too_big":
        opts.max_pixels = 1000
        expect = r"photo.png.*80x60.*limit"
    elif case == "box_outside":
        opts.objects = [ObjectHint("cup", box=(70, 10, 120, 40))]
        expect = r"cup.*outside the image.*80"
    elif case == "point_outside":
        opts.objects = [ObjectHint("cup", point=(5, 99))]
        expect = r"cup.*outside.*60"
    elif case == "depth_shape":
        np.save(tmp_path / "d.npy", np.ones((10, 10), np.float32))
        opts.depth_file = tmp_path / "d.npy"
        expect = r"d.npy.*shape \(10, 10\)"
    elif case == "fov":
        opts.fov_deg = 0.0
        expect = "--fov 0.*1..170"
    out = tmp_path / "run"
    with pytest.raises(UserError, match=expect):
        analyze(img, out, opts)
    assert not out.exists() or not any(out.iterdir())


def test_zero_pixel_image_is_refused(tmp_path):
    from physlayer_agent.perception.io import as_rgb

    with pytest.raises(InputFileError, match="0 pixels"):
        as_rgb(np.zeros((0, 5, 3), np.uint8), "empty.png")


def test_cli_summary_json_and_exit_code_2_keeps_the_good_scene(tmp_path, capsys):
    rgb, masks = shapes_photo(120, 160)
    img = _png(tmp_path / "photo.png", rgb)
    out = tmp_path / "run"
    rc = main(["analyze", str(img), "-o", str(out), "--object", "ball=10,60,70,118", "--horizon", "20"])
    text = capsys.readouterr().out
    assert rc == 0 and "ball" in text and "times ms" in text and "horizon row 20.0 (given)" in text
    good = (out / "scene.json").read_bytes()
    masks_before = sorted(p.name for p in (out / "masks").iterdir())
    np.save(tmp_path / "bad.npy", np.ones((3, 3), np.float32))
    for argv in (["--object", "ball=150,60,200,118"], ["--depth", str(tmp_path / "bad.npy")],
                 ["--object", "ball"], ["--depth-model", str(tmp_path / "missing.onnx")]):
        rc = main(["analyze", str(img), "-o", str(out), *argv])
        err = capsys.readouterr().err
        assert rc == 2 and "error:" in err, argv
    assert (out / "scene.json").read_bytes() == good  # the earlier good scene survives
    assert sorted(p.name for p in (out / "masks").iterdir()) == masks_before
    rc = main(["analyze", str(img), "-o", str(out), "--object", "ball@40,110", "--json", "--view", "top"])
    scene = json.loads(capsys.readouterr().out)
    assert rc == 0 and scene["view"] == "top" and scene["objects"][0]["id"] == "ball"


def test_a_depth_step_in_a_depth_file_becomes_a_wall(tmp_path):
    h, w = 120, 160
    rgb = textured_background(h, w, 4)
    depth = np.full((h, w), 3.0, np.float32)
    depth[:, :50] = 1.2  # a cupboard side nearer than the room behind it
    np.save(tmp_path / "d.npy", depth)
    scene = analyze(rgb, tmp_path / "run", AnalyzeOptions(objects=[ObjectHint("ball", box=(90, 60, 130, 100))],
                                                          depth_file=tmp_path / "d.npy"))
    walls = [s for s in scene.surfaces if s.kind == "wall"]
    assert len(walls) == 1
    seg = walls[0].segment
    assert abs(seg.a.x - 50) <= 2 and abs(seg.a.x - seg.b.x) < 1e-6 and seg.b.y - seg.a.y > 0.8 * h
    assert scene.depth_source == "file" and scene.object("ball").depth == pytest.approx(3.0)
    assert walls[0].layers == [scene.object("ball").layer]


def test_user_supports_replace_the_estimate_and_bad_ones_are_refused(tmp_path, capsys):
    rgb, _ = shapes_photo(120, 160)
    img = _png(tmp_path / "photo.png", rgb)
    good = [{"id": "shelf", "kind": "shelf", "segment": {"a": {"x": 0, "y": 100}, "b": {"x": 160, "y": 100}}}]
    (tmp_path / "s.json").write_text(json.dumps(good))
    out = tmp_path / "run"
    assert main(["analyze", str(img), "-o", str(out), "--object", "ball=10,60,70,118", "--supports",
                 str(tmp_path / "s.json"), "--json"]) == 0
    scene = json.loads(capsys.readouterr().out)
    assert [s["id"] for s in scene["surfaces"]] == ["shelf"]
    (tmp_path / "bad.json").write_text(json.dumps([{"id": "x", "kind": "lava", "segment": {}}]))
    assert main(["analyze", str(img), "-o", str(tmp_path / "run2"), "--supports", str(tmp_path / "bad.json")]) == 2
    assert "bad.json" in capsys.readouterr().err and not (tmp_path / "run2").exists()


def test_progress_is_reported_in_order_up_to_done(tmp_path):
    rgb, masks = shapes_photo(120, 160)
    calls = []
    analyze(rgb, tmp_path / "run", AnalyzeOptions(objects=[ObjectHint("ball", box=(10, 60, 70, 118))]),
            progress=lambda stage, frac, msg: calls.append((stage, frac, msg)))
    fracs = [c[1] for c in calls]
    assert all(c[0] == "analyze" for c in calls) and fracs == sorted(fracs) and fracs[-1] == 1.0
    assert any("segmented ball" in c[2] for c in calls)


@pytest.mark.parametrize("method", ["telea", "ns", "fsr"])
def test_every_inpainting_method_fills_only_the_hole(method):
    from physlayer_agent.perception.inpaint import dilate_hole, inpaint

    rgb, masks = shapes_photo(60, 80)
    hole = np.zeros((60, 80), bool)
    hole[20:40, 25:50] = True
    rgb[hole] = (255, 0, 255)  # a magenta blot to remove
    out = inpaint(rgb, dilate_hole(hole, 2), method)
    assert (out[~dilate_hole(hole, 2)] == rgb[~dilate_hole(hole, 2)]).all()
    assert np.abs(out[hole].astype(int) - [255, 0, 255]).mean() > 100  # the blot is gone
    with pytest.raises(UserError, match="telea, ns, fsr"):
        inpaint(rgb, hole, "magic")


def _real_photo(name):
    if name == "china":
        from sklearn.datasets import load_sample_image

        return load_sample_image("china.jpg")
    if name == "motorcycle":
        return data.stereo_motorcycle()[0]
    return getattr(data, name)()


@pytest.mark.parametrize("name,boxes", [
    ("astronaut", [(150, 0, 310, 200), (350, 0, 475, 290), (275, 340, 512, 512)]),
    ("rocket", [(290, 115, 355, 360), (160, 120, 210, 410), (430, 120, 480, 420)]),
    ("china", [(60, 25, 355, 400), (420, 220, 505, 245)]),
    ("motorcycle", [(118, 230, 285, 405), (505, 260, 690, 455), (525, 30, 600, 100), (40, 105, 285, 310)]),
])
def test_layers_and_supports_are_sensible_on_real_photos(tmp_path, name, boxes):
    rgb = _real_photo(name)[::2, ::2].copy()  # half size keeps the test fast
    hints = [ObjectHint(f"thing {i}", box=tuple(v / 2 for v in b)) for i, b in enumerate(boxes)]
    scene = analyze(rgb, tmp_path / name, AnalyzeOptions(objects=hints, sheet=False))
    n = len(scene.objects)
    assert n == len(boxes)
    assert len(scene.layers) == min(len({o.depth for o in scene.objects}), max(1, min(8, -(-n // 2))))
    assert sorted(i for l in scene.layers for i in l.object_ids) == sorted(scene.object_ids)
    # Ground-plane depth: on one support, a lower contact row is nearer (never farther).
    for support in {o.rests_on for o in scene.objects}:
        objs = sorted((o for o in scene.objects if o.rests_on == support), key=lambda o: -o.contact_row)
        assert [o.depth for o in objs] == sorted(o.depth for o in objs), support
    # The horizon is estimated, not the image centre, and lies above every contact row.
    cam = scene.camera
    assert cam.horizon_source in {"vanishing_lines", "default"} and cam.horizon_row != rgb.shape[0] / 2
    assert cam.horizon_row < min(o.contact_row for o in scene.objects)
    ids = {s.id for s in scene.surfaces}
    assert {"frame_left", "frame_right", "floor"} <= ids and scene.surface("floor").source == "guessed"
    for o in scene.objects:  # what holds an object is right under its base, or the settle holds it still
        for hid in o.held_by:
            if hid in scene.object_ids:
                assert scene.object(hid).contact_row > o.contact_row
            else:
                f = scene.surface(hid)
                lo, hi = sorted((f.segment.a.x, f.segment.b.x))
                y = f.y_at(min(max(o.centroid.x, lo), hi))
                assert y is not None and -4 <= y - o.contact_row <= 6
        assert o.held_by or o.held_static
    assert scene.settle is not None and scene.settle.passed
    assert scene.light.intensity >= 0 and 0 <= scene.light.ambient <= 1


@pytest.mark.parametrize("case", ["truncated", "too_big", "broken_onnx", "empty", "zero_size_npy"])
def test_cli_bad_inputs_exit_2_with_the_name(tmp_path, capsys, case):
    rgb = textured_background(60, 80)
    img = _png(tmp_path / "photo.png", rgb)
    extra = []
    name = "photo.png"
    if case == "truncated":
        img.write_bytes(img.read_bytes()[:200])
    elif case == "too_big":
        extra = ["--max-pixels", "100"]
    elif case == "broken_onnx":
        (tmp_path / "m.onnx").write_bytes(b"\x00\x01garbage")
        extra, name = ["--depth-model", str(tmp_path / "m.onnx")], "m.onnx"
    elif case == "empty":
        img.write_bytes(b"")
    elif case == "zero_size_npy":
        np.save(tmp_path / "z.npy", np.zeros((0, 0), np.float32))
        extra, name = ["--depth", str(tmp_path / "z.npy")], "z.npy"
    rc = main(["analyze", str(img), "-o", str(tmp_path / "run"), *extra])
    err = capsys.readouterr().err
    assert rc == 2 and name in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()  # checked before the run folder is even made
