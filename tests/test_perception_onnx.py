"""The ONNX backends end to end, on tiny stand-in graphs built here with the real models'
input/output names and shapes (no weights can be downloaded): SAM and EfficientSAM,
Depth Anything V2 (both naming styles, [B,H,W] and [B,1,H,W] outputs), MiDaS, LaMa."""

from __future__ import annotations

import numpy as np
import pytest
from _perception_photos import iou

onnx = pytest.importorskip("onnx")
pytest.importorskip("onnxruntime")
cv2 = pytest.importorskip("cv2")
from onnx import TensorProto, helper  # noqa: E402

from physlayer_agent.errors import InputFileError  # noqa: E402
from physlayer_agent.perception import AnalyzeOptions, ObjectHint, analyze  # noqa: E402
from physlayer_agent.perception.depth import DepthModel  # noqa: E402
from physlayer_agent.perception.inpaint import LamaModel  # noqa: E402
from physlayer_agent.perception.sam import SamModel  # noqa: E402

F = TensorProto.FLOAT


def _save(path, nodes, inputs, outputs, inits=()):
    g = helper.make_graph(nodes, "standin", inputs, outputs, initializer=list(inits))
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 17)])
    m.ir_version = 8
    onnx.checker.check_model(m)
    onnx.save(m, str(path))
    return path


def _zero_sum(name, out):
    """0 * sum(name): ties an input into the graph so the session must be fed it."""
    return [helper.make_node("ReduceSum", [name], [out + "_s"], keepdims=0),
            helper.make_node("Mul", [out + "_s", "zero"], [out])]


def _zero():
    return helper.make_tensor("zero", F, [], [0.0])


def depth_model(path, in_name="image", out_name="depth", keep_channel=False, fixed=None):
    """Inverse depth = mean brightness (bright = near)."""
    shape = [1, 3, *(fixed or ("H", "W"))]
    node = helper.make_node("ReduceMean", [in_name], [out_name], axes=[1], keepdims=1 if keep_channel else 0)
    out_shape = [1, 1, *shape[2:]] if keep_channel else [1, *shape[2:]]
    return _save(path, [node], [helper.make_tensor_value_info(in_name, F, shape)],
                 [helper.make_tensor_value_info(out_name, F, out_shape)])


def sam_models(tmp_path, efficient=False):
    enc_w = helper.make_tensor("w", F, [256, 3, 1, 1], [1 / 3] * (256 * 3))
    enc = _save(tmp_path / "enc.onnx", [
        helper.make_node("AveragePool", ["input_image"], ["p"], kernel_shape=[16, 16], strides=[16, 16]),
        helper.make_node("Conv", ["p", "w"], ["image_embeddings"]),
    ], [helper.make_tensor_value_info("input_image", F, [1, 3, 1024, 1024])],
        [helper.make_tensor_value_info("image_embeddings", F, [1, 256, 64, 64])], [enc_w])
    pc, pl = ("batched_point_coords", "batched_point_labels") if efficient else ("point_coords", "point_labels")
    ins = [helper.make_tensor_value_info("image_embeddings", F, [1, 256, 64, 64]),
           helper.make_tensor_value_info(pc, F, [1, 1, "N", 2] if efficient else [1, "N", 2]),
           helper.make_tensor_value_info(pl, F, [1, 1, "N"] if efficient else [1, "N"]),
           helper.make_tensor_value_info("orig_im_size", F, [2])]
    nodes = [helper.make_node("ReduceMean", ["image_embeddings"], ["m"], axes=[1], keepdims=1)]
    nodes += _zero_sum(pc, "z1") + _zero_sum(pl, "z2")
    terms = ["z1", "z2"]
    if not efficient:
        ins += [helper.make_tensor_value_info("mask_input", F, [1, 1, 256, 256]),
                helper.make_tensor_value_info("has_mask_input", F, [1])]
        nodes += _zero_sum("mask_input", "z3") + _zero_sum("has_mask_input", "z4")
        terms += ["z3", "z4"]
    nodes += [helper.make_node("Sum", ["m", *terms], ["logit64"]),
              helper.make_node("Cast", ["orig_im_size"], ["hw"], to=TensorProto.INT64),
              helper.make_node("Concat", ["one_one", "hw"], ["sizes"], axis=0),
              helper.make_node("Resize", ["logit64", "", "", "sizes"], ["full"], mode="linear")]
    inits = [_zero(), helper.make_tensor("one_one", TensorProto.INT64, [2], [1, 1]),
             helper.make_tensor("iou", F, [1, 1], [0.9]),
             helper.make_tensor("lowsz", TensorProto.INT64, [4], [1, 1, 256, 256])]
    nodes.append(helper.make_node("Resize", ["logit64", "", "", "lowsz"], ["low"], mode="linear"))
    if efficient:
        nodes += [helper.make_node("Unsqueeze", ["full", "ax0"], ["output_masks"]),
                  helper.make_node("Unsqueeze", ["iou", "ax0"], ["iou_predictions"])]
        inits.append(helper.make_tensor("ax0", TensorProto.INT64, [1], [0]))
        outs = [helper.make_tensor_value_info("output_masks", F, [1, 1, 1, "H", "W"]),
                helper.make_tensor_value_info("iou_predictions", F, [1, 1, 1])]
    else:
        nodes += [helper.make_node("Identity", ["full"], ["masks"]),
                  helper.make_node("Identity", ["iou"], ["iou_predictions"]),
                  helper.make_node("Identity", ["low"], ["low_res_masks"])]
        outs = [helper.make_tensor_value_info("masks", F, [1, 1, "H", "W"]),
                helper.make_tensor_value_info("iou_predictions", F, [1, 1]),
                helper.make_tensor_value_info("low_res_masks", F, [1, 1, 256, 256])]
    dec = _save(tmp_path / ("effsam_dec.onnx" if efficient else "dec.onnx"), nodes, ins, outs, inits)
    return enc, dec


def lama_model(path):
    """output = image where mask is 0, mid grey in the hole (0-1 range, like many exports)."""
    nodes = [helper.make_node("Sub", ["one", "mask"], ["keep"]),
             helper.make_node("Mul", ["image", "keep"], ["a"]),
             helper.make_node("Mul", ["mask", "half"], ["b"]),
             helper.make_node("Add", ["a", "b"], ["output"])]
    return _save(path, nodes, [helper.make_tensor_value_info("image", F, [1, 3, "H", "W"]),
                               helper.make_tensor_value_info("mask", F, [1, 1, "H", "W"])],
                 [helper.make_tensor_value_info("output", F, [1, 3, "H", "W"])],
                 [helper.make_tensor("one", F, [], [1.0]), helper.make_tensor("half", F, [], [0.5])])


def _disk_photo(size=256):
    rgb = np.full((size, size, 3), 40, np.uint8)
    m = np.zeros((size, size), np.uint8)
    cv2.circle(m, (size // 2, size // 2), size // 5, 1, -1)
    rgb[m > 0] = 230
    return rgb, m.astype(bool)


@pytest.mark.parametrize("efficient", [False, True])
def test_sam_encoder_decoder_end_to_end(tmp_path, efficient):
    enc, dec = sam_models(tmp_path, efficient)
    rgb, truth = _disk_photo()
    sam = SamModel(enc, dec)
    assert sam.efficient is efficient
    sam.set_image(rgb)
    mask, score = sam.predict(box=(70, 70, 190, 190))
    assert mask.shape == truth.shape and iou(mask, truth) >= 0.85 and score == pytest.approx(0.9)
    mask, _ = sam.predict(point=(128, 128))
    assert iou(mask, truth) >= 0.85


def test_analyze_with_sam_depth_and_lama(tmp_path):
    enc, dec = sam_models(tmp_path)
    dm = depth_model(tmp_path / "depth_anything_v2.onnx")
    lama = lama_model(tmp_path / "lama.onnx")
    rgb, truth = _disk_photo()
    opts = AnalyzeOptions(objects=[ObjectHint("ball", box=(70, 70, 190, 190))], sam_encoder=enc, sam_decoder=dec,
                          depth_model=dm, depth_input_size=56, inpaint_model=lama)
    scene = analyze(rgb, tmp_path / "run", opts)
    o = scene.object("ball")
    assert o.material == "rubber" and o.score == pytest.approx(0.9)
    mask = cv2.imread(str(tmp_path / "run" / o.mask), cv2.IMREAD_GRAYSCALE) > 0
    assert iou(mask, truth) >= 0.85
    assert scene.depth_source == "onnx:depth_anything_v2.onnx" and scene.depth_units == "relative"
    depth = np.load(tmp_path / "run" / "depth.npy")
    assert depth[128, 128] < depth[10, 10]  # the bright disk is nearer
    bg = cv2.cvtColor(cv2.imread(str(tmp_path / "run" / "background.png")), cv2.COLOR_BGR2RGB)
    assert abs(int(bg[128, 128, 0]) - 128) <= 2  # LaMa stand-in filled the hole with grey
    assert (bg[5, 5] == rgb[5, 5]).all()  # outside the hole untouched


@pytest.mark.parametrize("in_name,out_name,keep,fname", [
    ("image", "depth", False, "depth_anything_v2_vits.onnx"),       # common export, [B,H,W]
    ("pixel_values", "predicted_depth", False, "model.onnx"),       # Hugging Face names
    ("image", "depth", True, "depth_anything_v1.onnx"),             # [B,1,H,W]
    ("input", "output", True, "midas_v21_small.onnx"),              # MiDaS: normalisation in-graph
])
def test_depth_models_of_every_naming_style(tmp_path, in_name, out_name, keep, fname):
    path = depth_model(tmp_path / fname, in_name, out_name, keep)
    m = DepthModel(path, input_size=70)
    assert m.normalize == ("unit" if "midas" in fname else "imagenet")
    rgb, truth = _disk_photo(96)
    d = m.predict(rgb)
    assert d.shape == (96, 96) and np.isfinite(d).all()
    assert np.median(d[truth]) < np.median(d[~truth])


def test_fixed_size_depth_export_is_resized_to(tmp_path):
    path = depth_model(tmp_path / "fixed.onnx", fixed=(28, 42))
    m = DepthModel(path)
    rgb, truth = _disk_photo(64)
    assert m.predict(rgb).shape == (64, 64)


def test_lama_keeps_pixels_outside_the_hole(tmp_path):
    rgb, truth = _disk_photo(64)
    out = LamaModel(lama_model(tmp_path / "lama.onnx"))(rgb, truth)
    assert (out[~truth] == rgb[~truth]).all()
    assert np.abs(out[truth].astype(int) - 128).max() <= 2


@pytest.mark.parametrize("kind", ["depth", "sam", "lama"])
def test_broken_onnx_file_is_a_clear_error_and_writes_nothing(tmp_path, kind):
    bad = tmp_path / "broken.onnx"
    bad.write_bytes(b"this is not a protobuf")
    enc, dec = sam_models(tmp_path)
    opts = {"depth": dict(depth_model=bad), "sam": dict(sam_encoder=enc, sam_decoder=bad),
            "lama": dict(inpaint_model=bad)}[kind]
    rgb, _ = _disk_photo(64)
    with pytest.raises(InputFileError, match="broken.onnx.*ONNX"):
        analyze(rgb, tmp_path / "run", AnalyzeOptions(objects=[ObjectHint("ball", box=(10, 10, 50, 50))], **opts))
    assert not (tmp_path / "run" / "scene.json").exists()


def test_decoder_without_prompt_inputs_is_refused(tmp_path):
    path = depth_model(tmp_path / "not_a_decoder.onnx")
    enc, _ = sam_models(tmp_path)
    with pytest.raises(InputFileError, match="not_a_decoder.onnx.*point_coords"):
        SamModel(enc, path)
