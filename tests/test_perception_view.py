"""The view when the user gives none: side unless an object lying inside another's outline
would drop through it seen from the side (perception/view.py)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from physlayer_agent.evaluation.corpus import analyze_options, load_corpus, load_photo
from physlayer_agent.perception import analyze
from physlayer_agent.perception.view import lies_inside

CORPUS = "tests/data/real_scenes.yaml"


def _ellipse(shape, centre, axes):
    import cv2

    m = np.zeros(shape, np.uint8)
    cv2.ellipse(m, centre, axes, 0, 0, 360, 1, -1)
    return m.astype(bool)


def test_a_cup_lies_inside_its_saucer_but_a_block_stands_on_a_block():
    shape = (300, 400)
    saucer = _ellipse(shape, (200, 180), (150, 90))
    cup = _ellipse(shape, (200, 140), (70, 80))  # its rim above the saucer's far edge, as in a table shot
    saucer &= ~cup
    assert lies_inside(cup, saucer)
    lower = np.zeros(shape, bool)
    lower[200:280, 100:300] = True
    upper = np.zeros(shape, bool)
    upper[120:200, 150:250] = True  # on top of it: nothing of the lower block shows below its base
    assert not lies_inside(upper, lower)
    beside = np.zeros(shape, bool)
    beside[200:280, 310:380] = True
    assert not lies_inside(beside, lower)


def _auto(scene_name: str, tmp_path):
    corpus = load_corpus(CORPUS)
    spec = corpus.scenes[scene_name]
    opts = dataclasses.replace(analyze_options(spec), view="auto", sheet=False)
    return analyze(load_photo(spec, "tests/data"), tmp_path / scene_name, opts)


def test_the_coffee_table_shot_is_read_from_above_when_no_view_is_given(tmp_path):
    scene = _auto("coffee", tmp_path)
    assert str(scene.view) == "top"
    assert scene.view_source.startswith("estimated:") and "'cup' lies inside 'saucer'" in scene.view_source
    assert scene.settle is not None and scene.settle.passed and not scene.settle.repairs  # nothing drops


@pytest.mark.parametrize("name", ["motorcycle", "candle_books"])
def test_side_views_stay_side_though_objects_overlap_in_the_picture(tmp_path, name):
    # the basin behind the motorcycle lies inside its outline but stays put at t=0; the
    # candle stands on the books above them
    scene = _auto(name, tmp_path)
    assert str(scene.view) == "side"
    assert scene.view_source.startswith("estimated:")


def test_a_given_view_is_kept_and_said_to_be_given(tmp_path):
    corpus = load_corpus(CORPUS)
    spec = corpus.scenes["coffee"]
    opts = dataclasses.replace(analyze_options(spec), view="side", sheet=False, settle=False)
    scene = analyze(load_photo(spec, "tests/data"), tmp_path / "given", opts)
    assert str(scene.view) == "side" and scene.view_source == "given"
