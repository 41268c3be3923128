"""Sprites for inserted objects: shaded from the scene's light, with analytic normals."""

from __future__ import annotations

import numpy as np

from physlayer_agent.schema.plan import InsertSpec
from physlayer_agent.schema.scene import Light
from physlayer_agent.sprites import make_sprite, primitive_normals


def _spec(**kw) -> InsertSpec:
    return InsertSpec.model_validate({"object_id": "new", "label": "red rubber ball", "position": {"x": 50, "y": 50},
                                      "size_px": 40, **kw})


def test_sphere_is_lit_on_the_side_facing_the_light():
    left = Light(direction={"x": -1.0, "y": 0.0, "z": -0.3}, ambient=0.2, intensity=0.8)
    s = make_sprite(_spec(), light=left).rgba
    assert s.shape == (40, 40, 4)
    row = s[20, :, 0].astype(int)
    assert row[8] > row[32] + 40  # light from the left: the left side is brighter
    assert s[20, 20, 0] > s[20, 20, 1] + 60  # and it is still red
    right = make_sprite(_spec(), light=Light(direction={"x": 1.0, "y": 0.0, "z": -0.3})).rgba
    assert right[20, 32, 0] > right[20, 8, 0]


def test_scene_light_is_read_from_the_run_folder(tmp_path):
    from physlayer_agent.testing.synthetic_render import Thing, synthetic_inputs

    inp = synthetic_inputs([Thing("a", "box", 30.0, 30.0, 10)],
                           light={"direction": {"x": 0.0, "y": 1.0, "z": -0.2}, "ambient": 0.1, "intensity": 0.9})
    (tmp_path / "scene.json").write_text(inp.scene.model_dump_json())
    s = make_sprite(_spec(), tmp_path).rgba
    assert s[34, 20, 0] > s[6, 20, 0] + 40  # light from below


def test_primitive_normals_are_unit_and_face_the_camera_at_the_centre():
    for kind in ("sphere", "box", "cylinder"):
        n = primitive_normals(kind, 31, 21)
        assert np.allclose(np.linalg.norm(n, axis=2), 1.0, atol=1e-5)
        assert n[10, 15, 2] < -0.99
    sph = primitive_normals("sphere", 31, 31)
    assert sph[15, 0, 0] < -0.9 and sph[0, 15, 1] < -0.9  # rim normals point outwards
