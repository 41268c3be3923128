"""Shared fixtures: real photos shipped inside packages, run folders, no network.

The photos come from scikit-image and scikit-learn (bundled with the packages, nothing is
downloaded); tests never commit photos.
"""

from __future__ import annotations

import socket
from pathlib import Path

import numpy as np
import pytest

from physlayer_agent.rundir import RunDir

_real_connect = socket.socket.connect


def _loopback_only(self, address):  # pragma: no cover - trips only on a bug
    host = address[0] if isinstance(address, tuple) else address
    if isinstance(host, str) and not (host.startswith("127.") or host in ("localhost", "::1") or self.family == socket.AF_UNIX):
        raise OSError(f"tests may only reach loopback, not {address!r}")
    return _real_connect(self, address)


@pytest.fixture(autouse=True)
def _no_network(monkeypatch):
    """Tests talk only to servers they start on 127.0.0.1."""
    monkeypatch.setattr(socket.socket, "connect", _loopback_only)


@pytest.fixture
def run(tmp_path) -> RunDir:
    return RunDir(tmp_path / "run")


def _skimage(name: str) -> np.ndarray:
    data = pytest.importorskip("skimage.data")
    return np.ascontiguousarray(getattr(data, name)())


@pytest.fixture(scope="session")
def coffee() -> np.ndarray:
    return _skimage("coffee")


@pytest.fixture(scope="session")
def rocket() -> np.ndarray:
    return _skimage("rocket")


@pytest.fixture(scope="session")
def astronaut() -> np.ndarray:
    return _skimage("astronaut")


@pytest.fixture(scope="session")
def chelsea() -> np.ndarray:
    return _skimage("chelsea")


@pytest.fixture(scope="session")
def motorcycle():
    """(left RGB, right RGB, disparity with inf = invalid) and the calibration."""
    data = pytest.importorskip("skimage.data")
    left, right, disp = data.stereo_motorcycle()
    calib = {"f": 994.978, "baseline_m": 0.193001, "doffs": 31.086}
    return np.ascontiguousarray(left), np.ascontiguousarray(right), disp, calib


@pytest.fixture(scope="session")
def china() -> np.ndarray:
    datasets = pytest.importorskip("sklearn.datasets")
    return np.ascontiguousarray(datasets.load_sample_image("china.jpg"))


@pytest.fixture(scope="session")
def flower() -> np.ndarray:
    datasets = pytest.importorskip("sklearn.datasets")
    return np.ascontiguousarray(datasets.load_sample_image("flower.jpg"))


@pytest.fixture(scope="module")
def root(tmp_path_factory, coffee) -> Path:
    """An MCP server root holding coffee.png, one per test module (a module may define its own)."""
    root = tmp_path_factory.mktemp("root")
    save_rgb(root / "coffee.png", coffee)
    return root


@pytest.fixture(scope="module")
def app(root):
    """The MCP server over the module's ``root``, built once per test module."""
    pytest.importorskip("mcp")
    from physlayer_agent.server import ServerConfig, build_server

    return build_server(ServerConfig(roots=[root]))


def save_rgb(path: Path, rgb: np.ndarray) -> Path:
    import cv2

    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    return path


@pytest.fixture
def photo_file(tmp_path):
    """Write an RGB array to a PNG under tmp_path and return the path."""

    def write(rgb: np.ndarray, name: str = "photo.png") -> Path:
        return save_rgb(tmp_path / name, rgb)

    return write
