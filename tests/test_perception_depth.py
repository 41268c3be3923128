"""Depth: the ground plane against the motorcycle's ground truth, the horizon estimate,
user depth files, and the ordering of objects."""

from __future__ import annotations

import numpy as np
import pytest
from _perception_photos import checker_floor

cv2 = pytest.importorskip("cv2")
data = pytest.importorskip("skimage.data")

from physlayer_agent.errors import InputFileError  # noqa: E402
from physlayer_agent.perception.depth import ground_depth_at, ground_plane_depth, inverse_to_depth  # noqa: E402
from physlayer_agent.perception.horizon import ground_fit_horizon, prior_horizon, vanishing_horizon  # noqa: E402
from physlayer_agent.perception.io import load_depth_file  # noqa: E402

F_MOTO, B_MOTO, DOFFS = 994.978, 193.001, 31.086


@pytest.fixture(scope="module")
def moto():
    left, _, disp = data.stereo_motorcycle()
    z = F_MOTO * B_MOTO / (disp + DOFFS) / 1000.0  # metres; inf disparity = invalid
    z[~np.isfinite(disp)] = np.nan
    return left, z


def _floor_plane(z: np.ndarray):
    """The true floor from the ground truth: 1/Z = a*u + b*v + c below mid-height, fitted by
    scikit-learn's RANSACRegressor -- an oracle independent of the code under test."""
    from sklearn.linear_model import LinearRegression, RANSACRegressor

    h, w = z.shape
    ys, xs = np.mgrid[h // 2:h:2, 0:w:2]
    ys, xs = ys.ravel(), xs.ravel()
    zz = z[ys, xs]
    ok = np.isfinite(zz)
    ys, xs, inv = ys[ok], xs[ok], 1 / zz[ok]
    fit = RANSACRegressor(LinearRegression(), residual_threshold=0.02 * float(np.median(inv)),
                          max_trials=300, random_state=0).fit(np.c_[xs, ys], inv)
    (a, b), c = fit.estimator_.coef_, float(fit.estimator_.intercept_)
    v, u = np.mgrid[0:h, 0:w]
    plane = a * u + b * v + c
    floor = np.isfinite(z) & (np.abs(1 / z - plane) < 0.02 * plane) & (v > h // 2)
    horizon = -(a * w / 2 + c) / b
    cam_h = 1.0 / (F_MOTO * b)
    return horizon, cam_h, floor


def test_ground_plane_depth_on_the_motorcycle_floor_is_within_10_percent(moto):
    _, z = moto
    horizon, cam_h, floor = _floor_plane(z)
    assert -40 < horizon < 20  # far from the image centre (row 250)
    assert floor.sum() > 50_000
    pred = ground_plane_depth(*z.shape, focal_px=F_MOTO, horizon_row=horizon, camera_height=cam_h)
    rel = np.abs(pred[floor] - z[floor]) / z[floor]
    assert np.median(rel) < 0.10 and np.percentile(rel, 95) < 0.10


def test_ground_fit_recovers_the_motorcycle_horizon_and_camera_height(moto):
    _, z = moto
    horizon, cam_h, _ = _floor_plane(z)
    est = ground_fit_horizon(np.nan_to_num(z, nan=0.0), F_MOTO)
    assert est is not None and est.source == "ground_fit"
    assert abs(est.row - horizon) < 15
    assert est.camera_height == pytest.approx(cam_h, rel=0.1)


def test_depth_ordering_of_objects_on_the_motorcycle_floor(moto, tmp_path):
    from physlayer_agent.perception import AnalyzeOptions, ObjectHint, analyze

    left, z = moto
    horizon, cam_h, _ = _floor_plane(z)
    opts = AnalyzeOptions(objects=[ObjectHint("rear wheel", box=(118, 230, 285, 405)),
                                   ObjectHint("front wheel", box=(505, 260, 690, 455))],
                          horizon_row=horizon, focal_px=F_MOTO, camera_height_m=cam_h)
    scene = analyze(left, tmp_path / "run", opts)
    got = {o.id: o.depth for o in scene.objects}
    masks = {o.id: cv2.imread(str(tmp_path / "run" / o.mask), cv2.IMREAD_GRAYSCALE) > 0 for o in scene.objects}
    truth = {k: float(np.nanmedian(z[m])) for k, m in masks.items()}
    assert sorted(got, key=got.get) == sorted(truth, key=truth.get) == ["front_wheel", "rear_wheel"]
    for k in got:  # a wheel's contact depth is near its true median depth (a tyre is ~0.6 m across)
        assert got[k] == pytest.approx(truth[k], rel=0.15)
    assert scene.camera.horizon_source == "given" and scene.camera.focal_source == "given"


@pytest.mark.parametrize("horizon", [60.0, -30.0, 110.0])
def test_vanishing_lines_find_the_horizon_of_a_floor(horizon):
    est = vanishing_horizon(checker_floor(horizon=horizon))
    assert est is not None and est.source == "vanishing_lines"
    assert abs(est.row - horizon) < 6


def test_no_lines_no_vanishing_estimate_and_the_prior_stays_above_contacts():
    flat = np.full((120, 160, 3), 128, np.uint8)
    assert vanishing_horizon(flat) is None
    p = prior_horizon(300, [90.0, 200.0])
    assert p.source == "default" and p.row < 90 and p.row != 150  # not the image centre


def test_ground_plane_formula_and_cap():
    d = ground_plane_depth(100, 4, focal_px=200.0, horizon_row=20.0, camera_height=1.5, z_max=50.0)
    assert d[70, 0] == pytest.approx(200 * 1.5 / 50)
    assert (d[:21] == 50.0).all() and np.all(np.diff(d[30:, 0]) < 0)  # nearer towards the bottom
    assert ground_depth_at(10.0, 200.0, 20.0, 1.5) == 100.0


def test_user_depth_files(tmp_path):
    d = np.linspace(1, 5, 12 * 8, dtype=np.float32).reshape(12, 8)
    d[3, 3] = np.inf
    np.save(tmp_path / "d.npy", d)
    got = load_depth_file(tmp_path / "d.npy", (12, 8))
    assert got.shape == (12, 8) and np.isfinite(got).all() and got[3, 3] > 0
    mm = (d * 1000).clip(0, 65535).astype(np.uint16)
    cv2.imwrite(str(tmp_path / "d.png"), mm)
    assert load_depth_file(tmp_path / "d.png", (12, 8))[0, 0] == pytest.approx(1.0)
    with pytest.raises(InputFileError, match=r"d\.npy.*shape \(12, 8\).*10x8"):
        load_depth_file(tmp_path / "d.npy", (10, 8))
    cv2.imwrite(str(tmp_path / "rgb.png"), np.zeros((12, 8, 3), np.uint8))
    with pytest.raises(InputFileError, match="16-bit"):
        load_depth_file(tmp_path / "rgb.png", (12, 8))
    (tmp_path / "bad.npy").write_bytes(b"junk")
    with pytest.raises(InputFileError, match="bad.npy"):
        load_depth_file(tmp_path / "bad.npy", (12, 8))


def test_inverse_depth_keeps_the_order():
    inv = np.array([[0.1, 0.5], [2.0, 10.0]], np.float32)
    d = inverse_to_depth(inv)
    assert d[0, 0] > d[0, 1] > d[1, 0] > d[1, 1] > 0
