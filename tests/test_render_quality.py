"""Quality figures: the formulas give known answers on known inputs."""

from __future__ import annotations

import numpy as np

from physlayer_agent.synthesis.quality import flow_warping_error, vbench_flicker
from physlayer_agent.testing.synthetic_render import backdrop


def test_vbench_flicker_formula():
    assert vbench_flicker([]) is None
    assert vbench_flicker([0.0, 0.0]) == 1.0
    assert abs(vbench_flicker([2.55, 5.1]) - (255 - 3.825) / 255) < 1e-12


def test_flow_warping_error_is_small_for_pure_motion_and_large_for_a_flash():
    a = backdrop(160, 120, seed=3)
    shifted = np.ascontiguousarray(np.roll(a, 2, axis=1))  # the whole picture moves 2 px: flow explains it
    flash = np.clip(a.astype(int) + 60, 0, 255).astype(np.uint8)  # a brightness jump: flow cannot
    still = flow_warping_error(a, a)
    moved = flow_warping_error(a, shifted)
    flashed = flow_warping_error(a, flash)
    assert still is not None and still < 1e-6
    assert moved < 2e-3
    assert flashed > 10 * max(moved, 1e-5) and flashed > 0.03
