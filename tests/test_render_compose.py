"""Composition: given a synthetic scene with known objects and motion, the frames show them
exactly where the trajectory says, in depth order, and leave everything else as the photo."""

from __future__ import annotations

import numpy as np
import pytest

from physlayer_agent.schema.scene import Light
from physlayer_agent.synthesis import RenderOptions, frames, prepare
from physlayer_agent.testing.synthetic_render import Thing, linear_motion, synthetic_inputs

RED, GREEN, BLUE = (220, 40, 40), (40, 200, 60), (40, 60, 220)


def _redness(img: np.ndarray) -> np.ndarray:
    """Weight of 'red disc' per pixel: 0 on the backdrop, 1 inside, partial on soft edges."""
    r, g = img[..., 0].astype(np.float32), img[..., 1].astype(np.float32)
    return np.clip((r - g - 80) / (RED[0] - RED[1] - 80), 0, 1)


def _centroid(w: np.ndarray) -> np.ndarray:
    ys, xs = np.mgrid[0:w.shape[0], 0:w.shape[1]]
    return np.array([(w * xs).sum() / w.sum(), (w * ys).sum() / w.sum()])


def test_known_motion_lands_within_a_pixel_and_frame0_is_the_photo():
    inp = synthetic_inputs([Thing("ball", "disc", 70.0, 90.0, 34, RED)], width=256, height=192, frames=16,
                           motion=linear_motion(vx=5.3, vy=-2.1, spin=0.21), normals=False)
    out = list(frames(inp, RenderOptions(shadows=False)))
    assert len(out) == 16
    assert np.array_equal(out[0], inp.photo)  # bit-identical: no jump at frame 1
    for k, img in enumerate(out):
        st = inp.trajectory.frames[k].objects[0]
        err = np.hypot(*(_centroid(_redness(img)) - (st.x, st.y)))
        assert err <= 1.0, (k, err)
    # the ball left its place: the inpainted background shows there
    x0, y0 = int(inp.trajectory.tracks[0].origin.x), int(inp.trajectory.tracks[0].origin.y)
    assert np.abs(out[-1][y0, x0].astype(int) - inp.background[y0, x0]).max() <= 2


def test_pixels_nothing_touched_stay_the_photo_and_scaling_keeps_the_path():
    inp = synthetic_inputs([Thing("ball", "disc", 60.0, 80.0, 30, RED)], width=200, height=160, frames=8,
                           motion=linear_motion(vx=4.0))
    out = list(frames(inp, RenderOptions(size=400)))  # 2x: trajectory px refer to the photo size
    assert out[0].shape == (320, 400, 3)
    far = (slice(0, 40), slice(300, 400))  # top-right corner: nothing moves there
    big = np.asarray(__import__("cv2").resize(inp.photo, (400, 320), interpolation=1))
    for img in out:
        assert np.array_equal(img[far], big[far])
    st = inp.trajectory.frames[-1].objects[0]
    c = _centroid(_redness(out[-1]))
    assert np.hypot(c[0] - ((st.x + 0.5) * 2 - 0.5), c[1] - ((st.y + 0.5) * 2 - 0.5)) <= 1.0


def _overlap_colour(near_is_red: bool) -> np.ndarray:
    a = Thing("a", "box", 60.0, 96.0, 40, RED, depth=2.0 if near_is_red else 4.0)
    b = Thing("b", "box", 196.0, 96.0, 40, GREEN, depth=4.0 if near_is_red else 2.0)
    inp = synthetic_inputs([a, b], width=256, height=192, frames=11,
                           motion={"a": linear_motion(vx=13.6), "b": linear_motion(vx=-13.6)})
    out = list(frames(inp, RenderOptions(shadows=False)))
    return out[5][96, 128]  # both centres at x = 128 in frame 5


def test_z_order_follows_depth_when_two_objects_cross():
    assert np.abs(_overlap_colour(near_is_red=True).astype(int) - RED).max() <= 2
    assert np.abs(_overlap_colour(near_is_red=False).astype(int) - GREEN).max() <= 2


def test_z_order_switches_when_depths_swap_mid_motion():
    a = Thing("a", "box", 100.0, 96.0, 40, RED, depth=4.0)
    b = Thing("b", "box", 156.0, 96.0, 40, GREEN, depth=3.0)
    # a comes towards the camera (z 4 -> 2) while sliding over b: first behind it, then in front
    inp = synthetic_inputs([a, b], width=256, height=192, frames=11,
                           motion={"a": lambda t, k: (t.x + 5.6 * k, t.y, 0.0, 4.0 - 0.2 * k),
                                   "b": lambda t, k: (t.x, t.y, 0.0, t.depth)})
    out = list(frames(inp, RenderOptions(shadows=False, relight=False)))
    # frame 2: a at z 3.6 (behind b); frame 9: a at z 2.2 (in front); both overlap at x = 140
    assert np.abs(out[2][96, 140].astype(int) - GREEN).max() <= 2
    assert np.abs(out[9][96, 150].astype(int) - RED).max() <= 2


def test_static_near_object_hides_a_far_one_passing_behind_it():
    far = Thing("far", "box", 40.0, 96.0, 30, RED, depth=5.0)
    near = Thing("near", "box", 128.0, 96.0, 50, BLUE, depth=1.0)
    inp = synthetic_inputs([far, near], width=256, height=192, frames=12,
                           motion={"far": linear_motion(vx=8.0), "near": linear_motion(vx=0.0)})
    out = list(frames(inp, RenderOptions(shadows=False)))
    k = 11  # far's centre at x = 128, right behind near
    assert np.array_equal(out[k][80:112, 110:146], inp.photo[80:112, 110:146])


def test_relighting_leaves_an_unrotated_object_at_unchanged_depth_alone():
    inp = synthetic_inputs([Thing("ball", "disc", 70.0, 90.0, 40, RED)], width=256, height=192, frames=6,
                           motion=linear_motion(vx=10.0, vy=0.0, spin=0.0))  # whole pixels: no resampling blur
    out = list(frames(inp, RenderOptions(shadows=False, relight=True)))
    plain = list(frames(inp, RenderOptions(shadows=False, relight=False)))
    for a, b in zip(out, plain):
        assert np.abs(a.astype(int) - b).max() <= 1
    inner = out[5][80:100, 110:130].astype(int)  # ball centre moved 50 px right
    assert np.abs(inner - RED).max() <= 1


def _shaded_sphere_inputs(angle_per_frame: float, frames_n: int = 5, dz: float = 0.0):
    """A sphere whose photo already carries the scene's shading (albedo x shading)."""
    light = Light(direction={"x": -0.6, "y": -0.6, "z": -0.5}, ambient=0.4, intensity=0.6)
    inp = synthetic_inputs([Thing("ball", "disc", 90.0, 90.0, 60, (200, 200, 200))], width=256, height=192,
                           frames=frames_n, motion=linear_motion(vx=0.0, spin=angle_per_frame, dz=dz),
                           light=light.model_dump())
    m = inp.masks["ball"] > 0
    ys, xs = np.nonzero(m)
    x0, y0 = xs.min(), ys.min()
    n = inp.normals[y0:ys.max() + 1, x0:xs.max() + 1]
    from physlayer_agent.synthesis.relight import base_shading, light_vector

    s = base_shading(n, light_vector(light), light.intensity, light.ambient)
    crop = inp.photo[y0:ys.max() + 1, x0:xs.max() + 1]
    sel = m[y0:ys.max() + 1, x0:xs.max() + 1]
    crop[sel] = np.clip(180 * s[sel, None], 0, 255).astype(np.uint8)
    return inp, (slice(y0 + 8, ys.max() - 7), slice(x0 + 8, xs.max() - 7))


def test_relighting_keeps_a_spinning_spheres_lit_side_towards_the_light():
    inp, inner = _shaded_sphere_inputs(angle_per_frame=np.pi / 4)  # half a turn by frame 4
    lit = list(frames(inp, RenderOptions(shadows=False, relight=True)))[4]
    unlit = list(frames(inp, RenderOptions(shadows=False, relight=False)))[4]
    photo = inp.photo.astype(int)
    err_lit = np.abs(lit[inner].astype(int) - photo[inner]).mean()
    err_unlit = np.abs(unlit[inner].astype(int) - photo[inner]).mean()
    # a turned sphere looks the same as before when re-shaded; without it the highlight turns with it
    assert err_lit < 4.0
    assert err_unlit > 3 * err_lit


def test_receding_object_gets_a_little_darker():
    inp, inner = _shaded_sphere_inputs(angle_per_frame=0.0, frames_n=5, dz=0.5)  # z 2 -> 4
    out = list(frames(inp, RenderOptions(shadows=False, relight=True)))
    c = (slice(80, 100), slice(80, 100))
    m0, m4 = out[0][c].mean(), out[4][c].mean()
    assert 0.8 * m0 < m4 < 0.97 * m0


def test_contact_shadow_darkens_the_support_and_fades_with_height():
    # a ball falling onto the ground line (y = 188): the shadow under it darkens as it lands
    inp = synthetic_inputs([Thing("ball", "disc", 128.0, 40.0, 30, RED)], width=256, height=192, frames=12,
                           motion=lambda t, k: (t.x, t.y + 12.09 * k, 0.0, t.depth))  # rests on y = 188 at k = 11
    out = list(frames(inp, RenderOptions(shadows=True, relight=False)))
    none = list(frames(inp, RenderOptions(shadows=False, relight=False)))
    assert np.array_equal(out[0], inp.photo)  # the shadow fades in with motion: no pop at frame 0

    def dark(k):
        band = (slice(184, 192), slice(100, 156))
        return float(none[k][band].mean() - out[k][band].mean())

    assert dark(11) > 5.0  # resting on the ground: a clear contact shadow
    assert dark(11) > 4 * dark(5) > 0  # higher up: fainter
    far = (slice(184, 192), slice(0, 40))
    assert np.array_equal(out[11][far], none[11][far])  # nowhere else


def test_inserted_sprite_appears_at_its_origin_and_follows_the_path():
    ball = Thing("new", "disc", 100.0, 60.0, 24, RED, depth=2.0, source="inserted")
    inp = synthetic_inputs([ball], width=256, height=192, frames=8, motion=linear_motion(vx=3.0, vy=6.0),
                           normals=False)
    out = list(frames(inp, RenderOptions(shadows=False)))
    for k in (0, 7):
        st = inp.trajectory.frames[k].objects[0]
        assert np.hypot(*(_centroid(_redness(out[k])) - (st.x, st.y))) <= 1.0
    assert not np.array_equal(out[0], inp.photo)  # it is new: frame 0 shows it


def test_removed_object_is_absent_and_its_place_shows_the_background():
    inp = synthetic_inputs([Thing("cup", "box", 128.0, 96.0, 40, BLUE)], width=256, height=192, frames=4)
    inp.trajectory.tracks[0].removed = True
    for f in inp.trajectory.frames:
        f.objects = []
    out = list(frames(inp))
    for img in out:
        assert np.abs(img[86:106, 118:138].astype(int) - inp.background[86:106, 118:138]).max() <= 1


def test_torch_backend_matches_opencv_within_one_level():
    pytest.importorskip("torch")
    things = [Thing("a", "disc", 60.0, 100.0, 40, RED, 2.0), Thing("b", "box", 200.0, 90.0, 36, GREEN, 3.0),
              Thing("c", "disc", 120.0, 150.0, 30, BLUE, 1.5, "inserted")]
    inp = synthetic_inputs(things, width=256, height=192, frames=12,
                           motion={"a": linear_motion(5.1, -1.3, 0.15, 0.05), "b": linear_motion(-6.2, 1.1, -0.2, -0.05),
                                   "c": linear_motion(1.0, -2.0, 0.3)})
    cv = list(frames(inp, RenderOptions()))
    th = list(frames(inp, RenderOptions(backend="torch", device="cpu")))
    assert len(cv) == len(th)
    # mean absolute difference per frame, colours in 0..1
    mad = max(np.abs(a.astype(np.float32) - b).mean() / 255 for a, b in zip(cv, th))
    assert mad <= 1 / 255
    assert np.array_equal(th[0][:60, :40], inp.photo[:60, :40])


def test_placement_marks_only_objects_that_moved():
    things = [Thing("mover", "disc", 60.0, 90.0, 30, RED), Thing("still", "box", 190.0, 90.0, 30, GREEN)]
    inp = synthetic_inputs(things, frames=5, motion={"mover": linear_motion(vx=3.0), "still": linear_motion(vx=0.0)})
    prep = prepare(inp)
    assert [prep.layers[i].id for i in prep.placement.moving] == ["mover"]
    assert prep.placement.frames[0].draws == [] and prep.placement.frames[0].holes == []


def test_object_removed_by_the_plan_is_erased_even_without_a_track():
    from physlayer_agent.schema.plan import AnimationPlan

    inp = synthetic_inputs([Thing("cup", "box", 128.0, 96.0, 40, BLUE), Thing("ball", "disc", 50.0, 60.0, 20, RED)],
                           frames=3, motion=linear_motion(vx=1.0))
    inp.trajectory.tracks = [t for t in inp.trajectory.tracks if t.id != "cup"]
    for f in inp.trajectory.frames:
        f.objects = [s for s in f.objects if s.id != "cup"]
    inp.plan = AnimationPlan.model_validate({"task_type": "remove", "targets": ["cup"],
                                             "remove": {"object_ids": ["cup"]}})
    out = list(frames(inp, RenderOptions(size=256)))  # the photo's size (the plan's default is 512)
    assert np.abs(out[0][86:106, 118:138].astype(int) - inp.background[86:106, 118:138]).max() <= 1
