"""Inserted everyday things look like themselves: the sprite of a table entry carries its
pattern (a tennis ball's seam, a basketball's lines, a bottle's neck), not a red ball."""

from __future__ import annotations

import numpy as np
import pytest

from physlayer_agent.materials import THINGS
from physlayer_agent.schema.plan import InsertSpec
from physlayer_agent.sprites import make_sprite


def sprite(name: str, size: int = 80, aspect: float | None = None):
    t = THINGS[name]
    spec = InsertSpec(
        object_id="n",
        label=name,
        primitive=t.primitive,
        color="#{:02x}{:02x}{:02x}".format(*t.color),
        size_px=size,
        aspect=aspect or (1.0 if t.primitive == "sphere" else t.aspect),
        position={"x": 0, "y": 0},
    )
    return make_sprite(spec).rgba


def test_a_tennis_ball_is_yellow_green_felt_with_a_white_seam():
    s = sprite("tennis ball").astype(int)
    inside = s[..., 3] > 250
    r, g, b = (s[..., k][inside] for k in range(3))
    felt = (g > b + 60) & (r > b + 40)
    assert felt.mean() > 0.6  # mostly yellow-green, not dark red
    assert ((b > 110) & (np.abs(r - b) < 50)).mean() > 0.03  # and a white (unsaturated) seam


def test_a_basketball_has_dark_lines_across_orange():
    s = sprite("basketball").astype(int)
    centre_col = s[10:70, 40, :3]
    assert (centre_col.sum(axis=1) < 150).mean() > 0.5  # the vertical line
    assert s[15, 52, 0] > s[15, 52, 2] + 80  # orange elsewhere


def test_a_bottle_has_a_neck():
    s = sprite("bottle", 40, 3.0)
    assert s[5, 2, 3] == 0 and s[5, 20, 3] == 255  # narrow at the top
    assert s[100, 2, 3] == 255  # full width below


@pytest.mark.parametrize("name", sorted(THINGS))
def test_every_thing_makes_a_sprite_with_an_outline(name):
    t = THINGS[name]
    s = sprite(name, 40, 1.0 if t.primitive == "sphere" else min(3.0, max(0.1, t.aspect)))
    assert s.dtype == np.uint8 and (s[..., 3] > 0).mean() > 0.3
