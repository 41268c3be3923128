"""Masks and backgrounds on real photos, against hand-drawn truth: joint segmentation IoU,
hole fills against the known background, user masks, ghost and smear figures."""

from __future__ import annotations

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")
pytest.importorskip("skimage")
import _ground_truth as G  # noqa: E402
from _holes import HOLES, hole_for, psnr, ssim  # noqa: E402

from physlayer_agent.perception.inpaint import fill_region, inpaint  # noqa: E402
from physlayer_agent.perception.joint import segment_objects  # noqa: E402
from physlayer_agent.perception.options import ObjectHint  # noqa: E402
from physlayer_agent.synthesis.quality import ghost_fraction, smear_ratio  # noqa: E402


@pytest.fixture(scope="module")
def joint_masks():
    """photo -> (truth masks, joint masks from the truth's boxes), for every photo."""
    out = {}
    for name, objs in G.load().items():
        rgb = G.photo(name)
        truth = G.masks_of(name, objs, rgb.shape[:2])
        boxes = {k: G.truth_box(m) for k, m in truth.items()}
        segs = segment_objects(rgb, [ObjectHint(k, box=b) for k, b in boxes.items()])
        out[name] = truth, {k: s.mask for k, s in zip(truth, segs, strict=True)}
    return out


@pytest.fixture(scope="module")
def iou_table(joint_masks):
    rows = []
    for name, (truth, masks) in joint_masks.items():
        for k, m in truth.items():
            box = G.box_mask(G.truth_box(m), m.shape)
            rows.append((name, k, G.banded_iou(masks[k], m), G.banded_iou(box, m)))
    return rows


def test_ground_truth_covers_enough_objects_and_photos():
    gt = G.load()
    assert len(gt) >= 8 and sum(len(v) for v in gt.values()) >= 25
    for name, objs in gt.items():
        shape = G.photo(name).shape[:2]
        for k, m in G.masks_of(name, objs, shape).items():
            assert m.sum() > 100, (name, k)


def test_joint_masks_against_hand_drawn_truth(iou_table):
    print("\nphoto       object        IoU    box")
    for name, k, iou, box in iou_table:
        print(f"{name:<11} {k:<13} {iou:.3f}  {box:.3f}")
    ious = np.array([r[2] for r in iou_table])
    boxes = np.array([r[3] for r in iou_table])
    print(f"mean {ious.mean():.3f} (box {boxes.mean():.3f}), min {ious.min():.3f}, "
          f"at or above the box: {(ious >= boxes).sum()}/{len(ious)}")
    # The target: mean >= 0.92, none below 0.80. Measured 0.940, min 0.803 (the
    # tripod); 0.917 and 0.68 (the saucer) before contested pixels followed the edges between
    # objects and round outlines were kept (docs/masks_and_fills.md).
    assert ious.mean() >= 0.92 and ious.min() >= 0.80
    assert (ious >= boxes).all()
    assert np.median(ious) >= 0.93


def test_thin_structures_are_cut_as_their_tubes(iou_table, joint_masks):
    from physlayer_agent.perception.tubes import tube_mask

    by = {(n, k): iou for n, k, iou, _ in iou_table}
    # The tripod's box is nine parts grass, grey like its legs: colour alone took the grass
    # between them (IoU 0.15); its legs' paired straight edges, and the colour cut at their
    # ends (the hub, the feet), give 0.80.
    assert by[("camera", "tripod")] > 0.75
    truth, masks = joint_masks["camera"]
    assert (masks["tripod"] & truth["tripod"]).sum() >= 0.75 * masks["tripod"].sum()  # legs, not grass
    # No tubes in compact objects: a coin's round rim, the name tag's letters.
    for name, k in [("coins", "coin_a"), ("astronaut", "name_tag"), ("coffee", "cup")]:
        rgb = G.photo(name)
        m = G.masks_of(name, G.load()[name], rgb.shape[:2])[k]
        x0, y0, x1, y1 = G.truth_box(m)
        gray = cv2.cvtColor(np.ascontiguousarray(rgb[y0:y1, x0:x1]), cv2.COLOR_RGB2GRAY)
        _, total = tube_mask(gray)
        assert total < 2.5 * max(x1 - x0, y1 - y0), (name, k, total)


def test_nested_objects_keep_their_own_pixels(iou_table, joint_masks):
    by = {(n, k): iou for n, k, iou, _ in iou_table}
    truth, masks = joint_masks["coffee"]
    # The saucer's box holds the whole cup and the spoon: its mask must not be the disc, and
    # the spoon, whose box takes in half the cup, must not take the cup's coffee. Measured:
    # the saucer takes 0.9% of the cup (21% -- its red lower body and handle, red on red --
    # before the split followed the cup's base edge), 3% of the spoon; the spoon 0.5% of the
    # cup; the cup 10% of the spoon (the strip along its side).
    for behind, front, most in [("saucer", "cup", 0.03), ("saucer", "spoon", 0.05), ("spoon", "cup", 0.02),
                                ("cup", "spoon", 0.12)]:
        assert (masks[behind] & truth[front]).sum() <= most * truth[front].sum(), (behind, front)
    # The handle moves with the cup (no GHOST of it on the saucer): the cup's pixels below
    # y=230 and left of x=260 (the handle and the body beside it), 87% in the cup's mask.
    handle = truth["cup"].copy()
    handle[:230] = False
    handle[:, 260:] = False
    assert (masks["cup"] & handle).sum() >= 0.8 * handle.sum()
    assert by[("coffee", "spoon")] > 0.85 and by[("coffee", "cup")] > 0.9
    assert by[("astronaut", "name_tag")] > 0.9 and by[("astronaut", "helmet")] > 0.9  # touching


def test_a_cup_rising_above_its_saucers_box_is_in_front():
    # The corpus's own, looser boxes: the cup's rim rises 75 px above the saucer's box. The
    # cup is still the one in front: its red body and handle are not the saucer's (0.4% of
    # the cup), and the spoon leaning on it keeps 2% of it (a strip of its white inner wall
    # beside the handle: 5% before regions decided). Measured cup / saucer / spoon 0.891 /
    # 0.932 / 0.849 (0.852 / 0.878 / 0.856 before, 0.706 / 0.810 / 0.651 with the edge flood
    # alone).
    rgb = G.photo("coffee")
    truth = G.masks_of("coffee", G.load()["coffee"], rgb.shape[:2])
    boxes = {"cup": (170, 15, 415, 305), "saucer": (75, 90, 485, 392), "spoon": (320, 62, 428, 328)}
    segs = segment_objects(rgb, [ObjectHint(k, box=b) for k, b in boxes.items()])
    masks = {k: s.mask for k, s in zip(boxes, segs, strict=True)}
    assert G.banded_iou(masks["cup"], truth["cup"]) > 0.86
    assert G.banded_iou(masks["saucer"], truth["saucer"]) > 0.9
    assert G.banded_iou(masks["spoon"], truth["spoon"]) > 0.8
    assert (masks["saucer"] & truth["cup"]).sum() <= 0.02 * truth["cup"].sum()
    assert (masks["spoon"] & truth["cup"]).sum() <= 0.04 * truth["cup"].sum()


@pytest.fixture(scope="module")
def fills():
    rows = []
    for photo, src, cx, cy, size, edge in HOLES:
        rgb = G.photo(photo)
        hole = hole_for(rgb.shape[:2], src, cx, cy, size)
        a, b = inpaint(rgb, hole), inpaint(rgb, hole, "telea")
        rows.append(dict(photo=photo, edge=edge, psnr=psnr(a, rgb, hole), psnr_telea=psnr(b, rgb, hole),
                         ssim=ssim(a, rgb, hole), ssim_telea=ssim(b, rgb, hole),
                         smear=smear_ratio(a, hole), smear_telea=smear_ratio(b, hole)))
    return rows


def test_default_fill_keeps_texture_without_losing_accuracy(fills):
    print("\nphoto       edge  PSNR  Telea  SSIM  Telea  smear Telea")
    for r in fills:
        print(f"{r['photo']:<11} {'y' if r['edge'] else 'n'}    {r['psnr']:5.1f} {r['psnr_telea']:5.1f}  "
              f"{r['ssim']:.3f} {r['ssim_telea']:.3f}  {r['smear']:.2f}  {r['smear_telea']:.2f}")
    p = np.array([r["psnr"] for r in fills])
    t = np.array([r["psnr_telea"] for r in fills])
    e = np.array([r["edge"] for r in fills])
    sm = np.array([r["smear"] for r in fills])
    st = np.array([r["smear_telea"] for r in fills])
    print(f"PSNR mean {p.mean():.1f} vs Telea {t.mean():.1f}; on edges {p[e].mean():.1f} vs {t[e].mean():.1f}; "
          f"smear mean {sm.mean():.2f} (min {sm.min():.2f}) vs Telea {st.mean():.2f} (min {st.min():.2f})")
    assert len(fills) >= 20 and e.sum() >= 8
    assert np.mean(sm >= 0.30) >= 0.95 and sm.mean() >= st.mean() + 0.3  # texture, not a blur
    # The bars: +2 dB overall, +6 dB on holes across a straight edge. Measured +3.6 and
    # +6.0 dB; the edge bar allows 0.1 dB for platform differences in the patch search.
    assert p.mean() >= t.mean() + 2.0 and p[e].mean() >= t[e].mean() + 5.9


def test_fill_region_takes_rims_and_contact_shadows_and_ghost_is_low():
    rgb = G.photo("coffee")
    truth = G.masks_of("coffee", G.load()["coffee"], rgb.shape[:2])
    region = fill_region(rgb, list(truth.values()))
    union = np.any(list(truth.values()), axis=0)
    assert (region & union).sum() == union.sum() and region.sum() > 1.05 * union.sum()
    bg = inpaint(rgb, region)
    for k, m in truth.items():
        g = ghost_fraction(rgb, bg, m, np.zeros_like(m))
        assert g is not None and g <= 0.10, (k, g)
    assert ghost_fraction(rgb, rgb, truth["cup"], np.zeros_like(union)) == 1.0  # nothing removed: all ghost


def test_smear_ratio_tells_a_blur_from_texture():
    rgb = G.photo("coffee")
    hole = np.zeros(rgb.shape[:2], bool)
    cv2.circle(hole.view(np.uint8), (530, 80), 20, 1, -1)
    blurred = rgb.copy()
    blurred[hole] = cv2.GaussianBlur(rgb, (0, 0), 6)[hole]
    assert smear_ratio(rgb, hole) > 0.7 and smear_ratio(blurred, hole) < 0.4 * smear_ratio(rgb, hole)


def test_user_masks_on_the_cli_are_used_as_given_and_checked(tmp_path, capsys):
    import json

    from PIL import Image

    from physlayer_agent.cli import main

    rgb = G.photo("coffee")
    truth = G.masks_of("coffee", G.load()["coffee"], rgb.shape[:2])
    img = tmp_path / "coffee.png"
    Image.fromarray(rgb).save(img)
    Image.fromarray(truth["spoon"].astype(np.uint8) * 255).save(tmp_path / "spoon.png")
    Image.fromarray(np.zeros((10, 12), np.uint8)).save(tmp_path / "small.png")
    Image.fromarray(np.zeros(rgb.shape[:2], np.uint8)).save(tmp_path / "empty.png")
    out = tmp_path / "run"
    assert main(["analyze", str(img), "-o", str(out), "--object", f"spoon={tmp_path / 'spoon.png'}",
                 "--object", "cup=170,15,412,312", "--json"]) == 0
    scene = json.loads(capsys.readouterr().out)
    spoon = next(o for o in scene["objects"] if o["id"] == "spoon")
    assert spoon["source"] == "given_mask" and spoon["area_px"] == int(truth["spoon"].sum())
    saved = np.asarray(Image.open(out / spoon["mask"])) > 0
    assert (saved == truth["spoon"]).all()
    cup = np.asarray(Image.open(out / "masks/cup.png")) > 0
    assert not (cup & truth["spoon"]).any()  # the user's mask holds its pixels
    for bad, words in [("small.png", "12x10"), ("empty.png", "empty"), ("nope.png", "no such mask")]:
        assert main(["analyze", str(img), "-o", str(tmp_path / f"run_{bad}"), "--object", f"x={tmp_path / bad}"]) == 2
        err = capsys.readouterr().err
        assert bad in err and words in err and "Traceback" not in err
        assert not (tmp_path / f"run_{bad}").exists()


def _ball(body, disc=None, seed=0):
    """A shaded ball photo: a body colour lit from the upper left (a shadowed lower right),
    a specular highlight, optionally a number disc; (rgb, mask)."""
    h = w = 120
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    mask = (xx - 60) ** 2 + (yy - 60) ** 2 <= 50**2
    shade = np.clip(1.15 - 0.55 * np.hypot(xx - 40, yy - 40) / 70, 0.35, 1.0)[..., None]
    rgb = np.full((h, w, 3), (40, 110, 50), np.float32)  # cloth
    rgb[mask] = (np.array(body, np.float32) * shade)[mask]
    if disc is not None:
        d = (xx - 60) ** 2 + (yy - 55) ** 2 <= 16**2
        rgb[d] = disc
    rgb[(xx - 42) ** 2 + (yy - 40) ** 2 <= 6**2] = 255  # the shine
    noise = np.random.default_rng(seed).normal(0, 3, rgb.shape)
    return np.clip(rgb + noise, 0, 255).astype(np.uint8), mask


def test_colour_words_survive_highlights_shadows_and_number_discs():
    from physlayer_agent.perception.describe import color_name

    assert color_name(*_ball((20, 20, 20), disc=(245, 245, 245))) == "black"  # the 8 ball
    assert color_name(*_ball((245, 245, 240))) == "white"  # the cue ball, half in shadow
    assert color_name(*_ball((200, 30, 30), disc=(245, 245, 245))) == "red"  # the 3 ball
    words = {}
    for name, objs in G.load().items():
        rgb = G.photo(name)
        for k, m in G.masks_of(name, objs, rgb.shape[:2]).items():
            words[k] = color_name(rgb, m)
    assert (words["helmet"], words["tub"], words["box"], words["flower"], words["saucer"], words["headlight"]) == (
        "black", "white", "brown", "orange", "red", "grey")


def test_soft_alpha_is_full_resolution_opaque_inside_and_soft_only_at_the_rim():
    from physlayer_agent.synthesis.cutout import _matte

    rgb = G.photo("flower")
    truth = G.masks_of("flower", G.load()["flower"], rgb.shape[:2])["flower"]
    a = _matte(rgb, truth.astype(np.float32), 0.7)
    assert a.shape == truth.shape
    inner = cv2.erode(truth.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    outer = cv2.dilate(truth.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    assert (a[inner] == 1.0).all() and (a[~outer] == 0.0).all()
    soft = (a > 0) & (a < 1)
    assert soft.sum() > 0.5 * G.band(truth, 1).sum()  # the rim is soft...
    assert not (soft & inner).any()  # ...and only the rim


def test_mcp_analyze_takes_a_mask_file_and_refuses_bad_ones(tmp_path):
    mcp = pytest.importorskip("mcp")
    import anyio
    from PIL import Image

    from physlayer_agent.server import ServerConfig, build_server

    rgb = G.photo("coffee")
    spoon = G.masks_of("coffee", G.load()["coffee"], rgb.shape[:2])["spoon"]
    Image.fromarray(rgb).save(tmp_path / "coffee.png")
    Image.fromarray(spoon.astype(np.uint8) * 255).save(tmp_path / "spoon.png")
    Image.fromarray(np.zeros((40, 60), np.uint8)).save(tmp_path / "small.png")
    app = build_server(ServerConfig(roots=[tmp_path]))

    async def go(objects):
        async with mcp.Client(app, mode="auto") as c:
            return await c.call_tool("analyze_scene", {"image": "coffee.png", "objects": objects})

    r = anyio.run(go, [{"label": "spoon", "mask": "spoon.png"}])
    assert not r.is_error, r.content[0].text
    obj = r.structured_content["objects"][0]
    assert obj["source"] == "given_mask" and obj["area_px"] == int(spoon.sum())
    for objects, words in [([{"label": "x", "mask": "small.png"}], "60x40"),
                           ([{"label": "x", "mask": "../x.png"}], "'..'"),
                           ([{"label": "x", "mask": "spoon.png", "box": {"x0": 0, "y0": 0, "x1": 5, "y1": 5}}],
                            "one of")]:
        r = anyio.run(go, objects)
        assert r.is_error and words in r.content[0].text, r.content[0].text


def _last_frame(video) -> np.ndarray:
    import imageio_ffmpeg

    gen = imageio_ffmpeg.read_frames(str(video))
    meta = next(gen)
    last = None
    for buf in gen:
        last = np.frombuffer(buf, np.uint8).reshape(meta["size"][1], meta["size"][0], 3)
    assert last is not None
    return last


def test_real_photo_runs_leave_no_ghost_of_the_true_extent_and_no_smear(tmp_path):
    """Given the coffee photo with the hand-drawn masks as the user's masks, when the spoon is
    removed and, in another run, the cup is pushed, then the last frame keeps no more than
    10% of the object's true extent unchanged where it left, and render.json's smear figure
    is at least 0.30 (and its ghost figure agrees)."""
    import json

    from PIL import Image

    from physlayer_agent.cli import main

    rgb = G.photo("coffee")
    truth = G.masks_of("coffee", G.load()["coffee"], rgb.shape[:2])
    Image.fromarray(rgb).save(tmp_path / "coffee.png")
    objects = []
    for k, m in truth.items():
        Image.fromarray(m.astype(np.uint8) * 255).save(tmp_path / f"{k}.png")
        objects += ["--object", f"{k}={tmp_path / k}.png"]
    for instruction, obj in [("remove the spoon", "spoon"), ("push the cup to the left", "cup")]:
        out = tmp_path / obj
        assert main(["animate", str(tmp_path / "coffee.png"), instruction, "-o", str(out), "--view", "top",
                     "--size", "300", "--no-gif", "--quiet", *objects]) == 0
        q = json.loads((out / "render.json").read_text())["quality"]
        last = _last_frame(out / "video.mp4")
        H, W = q_size = last.shape[:2]
        photo = cv2.resize(rgb, (W, H), interpolation=cv2.INTER_AREA)
        m = cv2.resize(truth[obj].astype(np.uint8), (W, H), interpolation=cv2.INTER_NEAREST).astype(bool)
        tr = json.loads((out / "trajectory.json").read_text())
        first = {o["id"]: o for o in tr["frames"][0]["objects"]}
        end = {o["id"]: o for o in tr["frames"][-1]["objects"]}
        final = np.zeros(q_size, bool)
        if obj in end and end[obj].get("visible", True) and obj == "cup":
            s = W / rgb.shape[1]
            dx, dy = (end[obj]["x"] - first[obj]["x"]) * s, (end[obj]["y"] - first[obj]["y"]) * s
            shift = np.float32([[1, 0, dx], [0, 1, dy]])
            final = cv2.warpAffine(m.astype(np.uint8), shift, (W, H)).astype(bool)
            assert (m & ~final).sum() > 0.15 * m.sum()  # it really moved away
        ghost = ghost_fraction(photo, last, m, final)
        print(f"\n{instruction}: ghost of the true extent {ghost:.3f}, render.json ghost {q['ghost_max']}, "
              f"smear {q['smear_min']}")
        assert ghost is not None and ghost <= 0.10
        assert q["ghost_max"] is not None and q["ghost_max"] <= 0.10
        assert q["smear_min"] is not None and q["smear_min"] >= 0.30


def _glossy(bg_name: str, y0: int, x0: int):
    """The flower (cut from its photo by its hand-drawn mask) standing on another photo's
    surface, with its mirror image fading into that surface below it, as on a glossy top."""
    fl = G.photo("flower")
    fm = G.masks_of("flower", G.load()["flower"], fl.shape[:2])["flower"]
    ys, xs = np.nonzero(fm)
    crop = cv2.resize(fl[ys.min():ys.max() + 1, xs.min():xs.max() + 1], None, fx=0.5, fy=0.5)
    cm = cv2.resize(fm[ys.min():ys.max() + 1, xs.min():xs.max() + 1].astype(np.uint8), crop.shape[1::-1],
                    interpolation=cv2.INTER_NEAREST).astype(bool)
    hh, ww = cm.shape
    img = G.photo(bg_name).copy()
    img[y0:y0 + hh, x0:x0 + ww][cm] = crop[cm]
    plain = img.copy()
    below = img[y0 + hh:y0 + hh + hh // 2, x0:x0 + ww].astype(np.float32)
    sel = cm[::-1][:hh // 2]
    fade = np.linspace(0.6, 0.1, hh // 2)[:, None, None]
    below[sel] = (below * (1 - fade) + crop[::-1][:hh // 2] * fade)[sel]
    img[y0 + hh:y0 + hh + hh // 2, x0:x0 + ww] = below.astype(np.uint8)
    mask = np.zeros(img.shape[:2], bool)
    mask[y0:y0 + hh, x0:x0 + ww] = cm
    truth = np.zeros_like(mask)
    truth[y0 + hh:y0 + hh + hh // 2, x0:x0 + ww] = sel
    return img, plain, mask, truth


def test_reflections_on_glossy_tops_join_the_fill_and_matte_surfaces_give_none():
    from physlayer_agent.perception.inpaint import reflection

    found = 0
    for bg, y0, x0 in [("coffee", 60, 300), ("astronaut", 20, 150), ("china", 200, 400), ("chelsea", 20, 100)]:
        img, plain, mask, truth = _glossy(bg, y0, x0)
        r = reflection(img, mask)
        found += (r & truth).sum() >= 0.9 * truth.sum() and (r & ~truth).sum() <= 0.1 * truth.sum()
        assert not reflection(plain, mask).any(), bg
    assert found >= 4
    for name, objs in G.load().items():  # no real object here stands on a mirror
        rgb = G.photo(name)
        truth_masks = G.masks_of(name, objs, rgb.shape[:2])
        union = np.any(list(truth_masks.values()), axis=0)
        for k, m in truth_masks.items():
            assert not reflection(rgb, m, union & ~m).any(), (name, k)
