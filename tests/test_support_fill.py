"""What shows where a resting object was: its support's surface (a saucer under a cup), not
the table under everything; and the table again where the support itself moves."""

from __future__ import annotations

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")
pytest.importorskip("skimage")
import _ground_truth as G  # noqa: E402

from physlayer_agent.perception.inpaint import fill_region, inpaint  # noqa: E402
from physlayer_agent.perception.support_fill import completed_outline, support_fill  # noqa: E402


def _tile(patch: np.ndarray, h: int, w: int) -> np.ndarray:
    reps = (h // patch.shape[0] + 1, w // patch.shape[1] + 1, 1)
    return np.tile(patch, reps)[:h, :w].copy()


def _built_scene():
    """A wooden table (coffee's table, right of the saucer) with a red ceramic plate on it
    (coffee's saucer, its front rim) and, on the plate, a grey cut-out of the astronaut's
    suit; a second cut-out lies on the bare table. Truth: the plate under the first."""
    import skimage.data

    coffee = skimage.data.coffee()
    wood = coffee[150:260, 500:600]
    plate_tex = coffee[330:372, 170:330]
    suit = skimage.data.astronaut()[300:380, 20:100]
    h, w = 240, 320
    rgb = _tile(wood, h, w)
    plate = np.zeros((h, w), np.uint8)
    cv2.ellipse(plate, (150, 120), (110, 80), 0, 0, 360, 1, -1)
    plate = plate.astype(bool)
    truth = rgb.copy()
    truth[plate] = _tile(plate_tex, h, w)[plate]
    rgb = truth.copy()
    obj = np.zeros((h, w), np.uint8)
    cv2.circle(obj, (140, 115), 34, 1, -1)
    other = np.zeros((h, w), np.uint8)
    cv2.circle(other, (292, 40), 18, 1, -1)
    obj, other = obj.astype(bool), other.astype(bool)
    for m in (obj, other):
        rgb[m] = _tile(suit, h, w)[m]
    plate_mask = plate & ~obj  # the plate's own visible pixels, as segmentation would give them
    masks = {"plate": plate_mask, "toy": obj, "ball": other}
    return rgb, truth, masks, wood, plate_tex


def test_hole_over_a_support_is_filled_from_the_support_and_other_holes_are_unchanged():
    rgb, truth, masks, wood, plate_tex = _built_scene()
    hole = fill_region(rgb, list(masks.values()))
    background = inpaint(rgb, hole)
    out = support_fill(rgb, background, masks, {"toy": ["plate"], "ball": [], "plate": []}, hole,
                       ["plate", "toy", "ball"])
    assert out is not None
    under = masks["toy"]
    plate_mean = plate_tex.reshape(-1, 3).mean(0)
    wood_mean = wood.reshape(-1, 3).mean(0)
    got = out[under].astype(float).mean(0)
    # the fill's mean colour is the plate's as it shows around the hole (within 20 levels; the
    # fill continues the surface's shading from there), far from the table's
    ring = masks["plate"] & ~cv2.dilate(under.astype(np.uint8), np.ones((13, 13), np.uint8)).astype(bool)
    ring &= cv2.dilate(under.astype(np.uint8), np.ones((41, 41), np.uint8)).astype(bool)
    assert np.abs(got - rgb[ring].mean(0)).max() < 20, (got, rgb[ring].mean(0))
    assert np.abs(got - truth[under].mean(0)).max() < 25, (got, truth[under].mean(0))
    assert np.linalg.norm(got - plate_mean) < 0.4 * np.linalg.norm(got - wood_mean)
    # the everything-removed background showed the table there: that is what changed
    assert np.linalg.norm(background[under].mean(0) - plate_mean) > np.linalg.norm(got - plate_mean) + 30
    # and its texture is the plate's, not a flat colour
    assert out[under].astype(float).std(0).mean() > 0.5 * plate_tex.reshape(-1, 3).std(0).mean()
    # holes not over a support, and everything outside the holes, are exactly the background
    not_over = ~completed_outline(masks["plate"])
    assert (out[not_over] == background[not_over]).all()
    assert (out[masks["ball"]] == background[masks["ball"]]).all()


def test_no_object_on_another_gives_no_second_background():
    rgb, _, masks, _, _ = _built_scene()
    hole = fill_region(rgb, list(masks.values()))
    assert support_fill(rgb, rgb, masks, {"toy": [], "plate": [], "ball": []}, hole, list(masks)) is None


def test_completed_outline_of_a_ring_takes_in_what_lay_on_it():
    ring = np.zeros((200, 300), np.uint8)
    cv2.ellipse(ring, (150, 100), (120, 80), 0, 0, 360, 1, -1)
    cup = np.zeros_like(ring)
    cv2.circle(cup, (150, 40), 50, 1, -1)  # hides the far rim too: a hull would cut it off
    seen = ring.astype(bool) & ~cup.astype(bool)
    done = completed_outline(seen)
    iou = (done & ring.astype(bool)).sum() / (done | ring.astype(bool)).sum()
    assert iou > 0.97


def test_coffee_spoon_removed_shows_saucer_red_not_wood(tmp_path):
    """The coffee photo analysed from boxes; the spoon removed: where it lay over the saucer,
    the render's last frame is saucer-red; the table's wood colour was there before."""
    import json

    from physlayer_agent.cli import main

    rgb = G.photo("coffee")
    img = tmp_path / "coffee.png"
    cv2.imwrite(str(img), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    out = tmp_path / "run"
    assert main(["animate", str(img), "remove the spoon", "-o", str(out), "--view", "top",
                 "--object", "cup=170,15,415,305", "--object", "saucer=75,90,485,392",
                 "--object", "spoon=320,62,428,328", "--frames-png", "--no-gif", "--quiet", "--frames", "8",
                 "--size", "600"]) == 0
    scene = json.loads((out / "scene.json").read_text())
    assert scene["files"]["background_on_supports"] == "background_on_supports.png"
    truth = G.masks_of("coffee", G.load()["coffee"], rgb.shape[:2])
    saucer = completed_outline(truth["saucer"])
    where = cv2.erode((truth["spoon"] & saucer).astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    frames = sorted((out / "frames").glob("*.png"))
    last = cv2.cvtColor(cv2.imread(str(frames[-1])), cv2.COLOR_BGR2RGB)
    # the saucer as it shows around the spoon (it lies in the cup's shadow there)
    ring = cv2.dilate(truth["spoon"].astype(np.uint8), np.ones((41, 41), np.uint8)).astype(bool)
    red = rgb[ring & truth["saucer"] & ~truth["cup"] & ~truth["spoon"]].astype(float).mean(0)
    wood = cv2.cvtColor(cv2.imread(str(out / "background.png")), cv2.COLOR_BGR2RGB)[where].astype(float).mean(0)
    got = last[where].astype(float).mean(0)
    assert np.linalg.norm(got - red) < 0.5 * np.linalg.norm(got - wood), (got, red, wood)
    assert got[1] < 0.45 * got[0]  # red: little green


def test_a_hole_shows_the_support_fill_only_while_its_support_stays():
    """Layer 1 rests on layer 0: its hole shows the support fill unless layer 0 is erased in
    the same frame (moved or removed), when the background below both shows."""
    from physlayer_agent.synthesis.compose import _Cache
    from physlayer_agent.synthesis.cutout import Canvas, Layer

    h, w = 20, 30
    photo = np.full((h, w, 3), 50, np.uint8)
    table = np.full((h, w, 3), 100, np.uint8)
    saucer = np.full((h, w, 3), 200, np.uint8)
    canvas = Canvas(w, h, 1.0, 1.0, photo, table, None, None, saucer)

    def layer(i: int, supports: tuple[int, ...]) -> Layer:
        z = np.zeros(2)
        return Layer(f"o{i}", i, "scene", False, 1.0, z, z, np.zeros((h, w, 4), np.float32), None, np.zeros((1, 2)),
                     z, np.ones((h, w), np.float32), (0, 0, w, h), supports)

    layers = [layer(0, ()), layer(1, (0,))]
    cache = _Cache(canvas, layers, None)
    assert cache.hole(1, [1])[1].mean() == 200  # the saucer stays: its surface shows
    assert cache.hole(1, [0, 1])[1].mean() == 100  # the saucer moves too: the table shows
    assert cache.hole(0, [0])[1].mean() == 100  # the saucer's own hole: the table
    plain = Canvas(w, h, 1.0, 1.0, photo, table, None, None, None)
    assert _Cache(plain, layers, None).hole(1, [1])[1].mean() == 100  # no support fill: as before


def test_support_fill_on_the_real_saucer_continues_its_shading_without_blocks():
    """Object-shaped holes cut into the coffee saucer's visible surface (hand-drawn truth
    masks), where the photo is the truth: the fill is the saucer's shading plus its grain.
    Copying whole patches gave blocks of different shading and holes filled from the cup's
    shadow on the bright side (9.1 dB there, 15.3 dB mean)."""
    rgb = G.photo("coffee")
    h, w = rgb.shape[:2]
    truth = G.masks_of("coffee", G.load()["coffee"], (h, w))
    saucer, cup, spoon = truth["saucer"], truth["cup"], truth["spoon"]
    background = cv2.inpaint(rgb, (saucer | cup | spoon).astype(np.uint8), 3, cv2.INPAINT_TELEA)
    hole_all = saucer | cup | spoon
    scores = []
    for cx, cy, ax, ay in [(130, 200, 14, 30), (130, 290, 20, 16), (200, 330, 30, 12), (280, 350, 35, 10),
                           (440, 260, 12, 28), (445, 180, 10, 20), (160, 250, 16, 16)]:
        thing = np.zeros((h, w), np.uint8)
        cv2.ellipse(thing, (cx, cy), (ax, ay), 0, 0, 360, 1, -1)
        thing = thing.astype(bool)
        masks = {"saucer": saucer & ~thing, "cup": cup & ~thing, "thing": thing}
        out = support_fill(rgb, background, masks, {"thing": ["saucer"], "cup": ["saucer"], "saucer": []},
                           hole_all | thing, ["saucer", "cup", "thing"])
        assert out is not None
        under = thing & saucer
        mse = ((out[under].astype(float) - rgb[under].astype(float)) ** 2).mean()
        scores.append(10 * np.log10(255 ** 2 / mse))
    print("\nsupport fill PSNR per hole on the real saucer:", np.round(scores, 1))
    assert np.mean(scores) >= 22.0 and min(scores) >= 20.0  # 28.2 and 22.5 now
