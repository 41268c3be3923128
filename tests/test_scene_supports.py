"""Surfaces, the support graph, layers that keep contacts, the t=0 settle, held objects and
composition order -- given scenes whose masks and supports are known.

Support-graph cases use the scenes built from real photo textures (objects cut from the
packages' photos with hand-drawn masks, placed on wooden shelves and tables): their true
``held_by`` is known. Settle and physics cases use masks drawn with numpy, so the expected
motion is exact.
"""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest
from _physics_scenes import SceneBuilder, control_plan, phys
from _physics_scenes import scene_with as _scene
from _physics_scenes import surface_line as _line

from physlayer_agent.cli import main
from physlayer_agent.errors import UserError
from physlayer_agent.layering import assign_layers_grouped
from physlayer_agent.perception import AnalyzeOptions, ObjectHint, analyze
from physlayer_agent.perception.settle import settle_scene, simulate_still
from physlayer_agent.perception.support_graph import support_graph
from physlayer_agent.perception.surfaces import SurfaceHint, hint_surface, level_segment, parse_surface_hint
from physlayer_agent.physics import simulate
from physlayer_agent.schema.scene import Scene

built_scenes = pytest.importorskip("physlayer_agent.evaluation.built_scenes")


# -- the support graph on built scenes (real textures, known masks) --------------------------
def _graph(name: str):
    b = built_scenes.build(name)
    h, w = b.rgb.shape[:2]
    cands = [hint_surface(parse_surface_hint(f"{k}={v}"), k, (h, w)) for k, v in b.surfaces.items()]
    return b, support_graph({o.label: o.mask for o in b.objects}, cands, b.view, horizon=50.0)


@pytest.mark.parametrize("name", ["pyramid", "candle_books", "book_ball", "balls_shelf", "dominoes", "stack"])
def test_the_support_graph_is_what_is_under_each_base(name):
    b, g = _graph(name)
    for label, truth in b.held_by.items():
        assert sorted(g.held_by[label]) == sorted(truth), label
    # contact groups: everything that touches or shares a surface, never split by a layer
    ids = [o.label for o in b.objects]
    layers = assign_layers_grouped({i: 1.0 + 0.01 * k for k, i in enumerate(ids)}, g.groups)
    layer_of = {i: lay.index for lay in layers for i in lay.object_ids}
    for group in g.groups:
        assert len({layer_of[i] for i in group}) == 1


def test_a_block_on_two_blocks_has_both_and_no_chain_is_collapsed():
    _, g = _graph("pyramid")
    assert sorted(g.held_by["block 6"]) == ["block 4", "block 5"]
    assert sorted(g.held_by["block 4"]) == ["block 1", "block 2"] and g.held_by["block 1"] == ["floor"]
    _, g = _graph("candle_books")
    assert g.held_by["candle"] == ["blue book"] and g.held_by["blue book"] == ["red book"]


def test_an_object_with_nothing_under_it_is_airborne_and_an_occluder_is_not_a_support():
    h, w = 240, 320
    ball = np.zeros((h, w), bool)
    cv2.circle(ball.view(np.uint8), (160, 60), 20, 1, -1)
    ball = ball.astype(bool)
    g = support_graph({"ball": ball}, [], "side", horizon=200.0)  # above the horizon, nothing below
    assert g.held_by["ball"] == [] and "ball" not in g.on_floor
    # a bottle whose base is hidden behind a near box that rises beside it: the shelf behind holds it
    bottle = np.zeros((h, w), bool)
    bottle[60:120, 150:170] = True
    front = np.zeros((h, w), bool)
    front[120:230, 100:260] = True
    front[95:120, 100:148] = True  # the near object climbs past the bottle's base on one side
    shelf = hint_surface(SurfaceHint("shelf", box=(0, 125, 320, 128)), "shelf", (h, w))
    g = support_graph({"bottle": bottle, "box": front}, [shelf], "side", horizon=20.0)
    assert g.held_by["bottle"] == ["shelf"]
    seg = next(s for s in g.surfaces if s.id == "shelf").segment
    assert seg.a.x <= 150 and seg.b.x >= 170


def test_top_view_a_cup_lies_on_its_saucer():
    h, w = 200, 200
    yy, xx = np.mgrid[0:h, 0:w]
    cup = (xx - 100) ** 2 + (yy - 100) ** 2 <= 40**2
    saucer = ((xx - 100) ** 2 + (yy - 100) ** 2 <= 80**2) & ~cup
    g = support_graph({"cup": cup, "saucer": saucer}, [], "top")
    assert g.held_by == {"cup": ["saucer"], "saucer": []}


def test_flat_edges_are_exactly_level_and_steeper_ones_keep_their_tilt():
    assert level_segment(0, 100, 300, 101.4) == (0, 100.7, 300, 100.7)  # 0.27 deg: level
    assert level_segment(0, 100, 100, 110) == (0, 100, 100, 110)  # 5.7 deg: a slope


# -- surface sources through analyze -----------------------------------------------------------
def _photo(h=120, w=160):
    rng = np.random.default_rng(3)
    rgb = np.full((h, w, 3), 120, np.uint8) + rng.integers(0, 8, (h, w, 3), dtype=np.uint8)
    cv2.rectangle(rgb, (60, 40), (99, 79), (200, 40, 40), -1)  # a red box standing at row 79
    return rgb


def test_a_user_surface_by_box_holds_what_stands_on_it_with_its_real_extent(tmp_path, capsys):
    img = tmp_path / "p.png"
    cv2.imwrite(str(img), _photo()[..., ::-1])
    out = tmp_path / "run"
    assert main(["analyze", str(img), "-o", str(out), "--object", "box=56,36,104,82", "--horizon", "10",
                 "--surface", "shelf=20,80,140,86"]) == 0
    printed = capsys.readouterr().out
    assert "user_1(shelf, user)" in printed and "settle (t=0): at rest" in printed
    scene = Scene.model_validate_json((out / "scene.json").read_text())
    shelf = scene.surface("user_1")
    assert (shelf.kind, shelf.label, shelf.source) == ("shelf", "shelf", "user")
    assert (shelf.segment.a.x, shelf.segment.b.x, shelf.segment.a.y) == (20, 140, 80)
    box = scene.object("box")
    assert box.held_by == ["user_1"] and shelf.layers == [box.layer] and not box.held_static
    assert scene.settle.passed and scene.settle.repairs == []
    assert main(["analyze", str(img), "-o", str(tmp_path / "bad"), "--surface", "shelf=20,80"]) == 2
    assert "LABEL=x0,y0,x1,y1" in capsys.readouterr().err and not (tmp_path / "bad").exists()


def test_a_user_surface_by_mask_and_a_planner_surface(tmp_path):
    rgb = _photo()
    m = np.zeros(rgb.shape[:2], np.uint8)
    m[80:90, 30:130] = 255
    cv2.imwrite(str(tmp_path / "table.png"), m)
    table = parse_surface_hint(f"table={tmp_path / 'table.png'}")
    scene = analyze(rgb, tmp_path / "a", AnalyzeOptions(objects=[ObjectHint("box", box=(56, 36, 104, 82))],
                                                        horizon_row=10.0, surfaces=[table]))
    t = scene.surface("user_1")
    assert t.kind == "table" and t.mask == "masks/surface_user_1.png" and (tmp_path / "a" / t.mask).is_file()
    assert (t.segment.a.x, t.segment.b.x) == (30, 130) and t.segment.a.y == t.segment.b.y == pytest.approx(80)
    assert scene.object("box").held_by == ["user_1"]
    planner = AnalyzeOptions(objects=[ObjectHint("box", box=(56, 36, 104, 82))], horizon_row=10.0,
                             surfaces=[SurfaceHint("shelf", box=(0, 80, 110, 84), source="planner")])
    scene = analyze(rgb, tmp_path / "b", planner)
    assert scene.surface("planner_1").source == "planner" and scene.object("box").held_by == ["planner_1"]
    with pytest.raises(UserError, match="source 'magic'"):
        SurfaceHint("shelf", box=(0, 80, 110, 84), source="magic")


def test_the_image_bottom_is_the_guessed_floor_and_an_object_in_the_air_is_held_still(tmp_path):
    rgb = _photo()
    rgb[100:, :] = 120
    cv2.rectangle(rgb, (20, 90), (44, 119), (40, 40, 200), -1)  # standing on the image bottom
    hints = [ObjectHint("box", box=(56, 36, 104, 82)), ObjectHint("post", box=(16, 86, 48, 120))]
    scene = analyze(rgb, tmp_path / "run", AnalyzeOptions(objects=hints, horizon_row=100.0))  # red box: above it
    floor = scene.surface("floor")
    assert floor.source == "guessed" and floor.segment.a.y == 120
    assert scene.object("post").held_by == ["floor"]
    box = scene.object("box")
    assert box.held_by == [] and box.held_static  # airborne in the photo: held until something acts
    (rep,) = scene.settle.repairs
    assert rep.object_id == "box" and rep.action == "hold_static" and scene.settle.moved_px["box"] > 2
    assert scene.settle.residual_px["box"] <= 2 and scene.settle.passed


# -- the settle and each repair (numpy masks) --------------------------------------------------




def _masks(b):
    return {k: v > 0 for k, v in b.masks.items()}


def test_a_scene_at_rest_needs_no_repair():
    b = SceneBuilder(320, 240).box("box", 100, 150, 140, 200)
    s = _scene(b, [_line("floor", 0, 320, 200, kind="floor")], {"box": ["floor"]}, {"box": 2.0})
    rep = settle_scene(s, _masks(b))
    assert rep.passed and rep.repairs == [] and rep.moved_px["box"] <= 1.0


def test_a_surface_that_does_not_hold_the_layer_is_made_to():
    b = SceneBuilder(320, 240).box("box", 100, 150, 140, 200, layer=0)
    b.box("far", 200, 100, 230, 130, layer=1, depth=5.0)
    s = _scene(b, [_line("shelf", 0, 320, 200, layers=[1]), _line("high", 150, 320, 130, layers=[1])],
               {"box": ["shelf"], "far": ["high"]}, {"box": 2.0, "far": 5.0})
    moved, _ = simulate_still(s, _masks(b))
    assert moved["box"] > 20  # it falls through the shelf as perceived
    rep = settle_scene(s, _masks(b))
    assert [(r.object_id, r.action) for r in rep.repairs] == [("box", "add_support")]
    assert s.surface("shelf").layers == [0, 1] and rep.residual_px["box"] <= 2 and rep.passed


def test_a_shelf_that_ends_short_of_a_base_is_extended():
    b = SceneBuilder(320, 240).box("box", 100, 150, 140, 200)
    s = _scene(b, [_line("shelf", 0, 105, 200)], {"box": ["shelf"]}, {"box": 2.0})
    rep = settle_scene(s, _masks(b))
    assert [(r.object_id, r.action) for r in rep.repairs] == [("box", "extend_support")]
    seg = s.surface("shelf").segment
    assert seg.b.x >= 140 and seg.a.y == seg.b.y == 200 and rep.residual_px["box"] <= 2


def test_a_stack_split_across_layers_is_merged():
    b = SceneBuilder(320, 240).box("book", 80, 170, 200, 200, layer=0)
    b.box("cup", 110, 130, 150, 170, layer=1, depth=3.0)
    s = _scene(b, [_line("floor", 0, 320, 200, kind="floor")], {"book": ["floor"], "cup": ["book"]},
               {"book": 2.0, "cup": 3.0})
    assert s.object("cup").layer == 1 and s.object("book").layer == 0
    rep = settle_scene(s, _masks(b))
    assert rep.repairs[0].object_id == "cup" and rep.repairs[0].action == "merge_layers"
    assert s.object("cup").layer == s.object("book").layer and rep.passed
    assert sorted(i for lay in s.layers for i in lay.object_ids) == ["book", "cup"]


def test_what_nothing_explains_is_held_still_until_touched_or_acted_on():
    b = SceneBuilder(320, 240).box("block", 100, 60, 140, 100)
    s = _scene(b, [_line("floor", 0, 320, 200, kind="floor")], {}, {"block": 2.0})
    rep = settle_scene(s, _masks(b))
    assert [r.action for r in rep.repairs] == ["hold_static"] and s.object("block").held_static
    assert rep.moved_px["block"] > 20 and rep.residual_px["block"] == 0.0 and rep.passed
    # a plan that pushes it lets it go: it moves and falls
    traj = simulate(s, control_plan(["block"], [phys("block", v=(0.5, 0.0, 0.0))], steps=30), b.masks).trajectory
    a, z = traj.path("block")[0], traj.path("block")[-1]
    assert z.x - a.x > 20 and z.y - a.y > 20


def test_a_held_object_is_let_go_when_touched_or_when_its_support_goes():
    # a ball thrown at the held block knocks it loose
    b = SceneBuilder(320, 240).box("block", 150, 60, 190, 100).disk("ball", 60, 80, 12)
    s = _scene(b, [_line("floor", 0, 320, 200, kind="floor")], {}, {"block": 2.0, "ball": 2.0})
    s.object("block").held_static = True
    traj = simulate(s, control_plan(["ball"], [phys("ball", v=(3.0, -0.4, 0.0)), phys("block")], steps=40),
                   b.masks).trajectory
    a, z = traj.path("block")[0], traj.path("block")[-1]
    assert z.y - a.y > 20  # touched, then it fell
    # not touched: it stays exactly where the photo has it
    traj = simulate(s, control_plan(["ball"], [phys("ball", v=(-1.0, 0.0, 0.0)), phys("block")], steps=40),
                   b.masks).trajectory
    assert traj.path("block")[-1].y == pytest.approx(a.y, abs=1e-6)
    # a held cup on a book falls when the book is removed
    b = SceneBuilder(320, 240).box("book", 80, 170, 200, 200).box("cup", 110, 130, 150, 170)
    s = _scene(b, [_line("floor", 0, 320, 200, kind="floor")], {"book": ["floor"], "cup": ["book"]},
               {"book": 2.0, "cup": 2.0})
    s.object("cup").held_static = True
    plan = {"task_type": "remove", "targets": ["book"], "remove": {"object_ids": ["book"]},
            "simulation": {"steps": 30}}
    traj = simulate(s, plan, b.masks).trajectory
    assert traj.path("cup")[-1].y - traj.path("cup")[0].y > 20


# -- layers and composition order ------------------------------------------------------------
def test_contact_groups_are_never_split_and_the_layer_count_is_kept():
    depths = {"d1": 1.00, "d2": 1.01, "d3": 1.02, "d4": 1.03, "far": 3.0, "far2": 3.1}
    layers = assign_layers_grouped(depths, [["d1", "d2", "d3", "d4"]])
    assert [sorted(lay.object_ids) for lay in layers] == [["d1", "d2", "d3", "d4"], ["far"], ["far2"]]  # L = 3


def test_top_view_draws_what_rests_on_another_above_it():
    from physlayer_agent.synthesis.order import draw_key, stack_rank

    b = SceneBuilder(200, 200, view="top").disk("saucer", 100, 100, 80, depth=1.0).disk("cup", 100, 100, 40, depth=1.2)
    s = _scene(b, [], {"cup": ["saucer"]})
    rank = stack_rank(s)
    assert rank == {"saucer": 0, "cup": 1}
    # top view: the cup after (above) the saucer although its depth says it is farther
    keys = sorted(["saucer", "cup"], key=lambda i: draw_key(True, s.object(i).depth, rank[i], 0))
    assert keys == ["saucer", "cup"]
    # side view: far to near; at one depth, what rests on top comes after its support
    assert sorted(["cup", "saucer"], key=lambda i: draw_key(False, 1.0, rank[i], 0)) == ["saucer", "cup"]


def test_an_old_scene_json_still_reads():
    old = {"image": {"path": "i.png", "width": 10, "height": 10}, "camera": {"focal_px": 10, "horizon_row": 0},
           "objects": [{"id": "cup", "label": "cup", "box": {"x0": 0, "y0": 0, "x1": 5, "y1": 5}, "mask": "m",
                        "area_px": 1, "centroid": {"x": 1, "y": 1}, "depth": 1, "rests_on": "book"}],
           "supports": [{"id": "ground_0", "kind": "ground", "source": "estimated",
                         "segment": {"a": {"x": 0, "y": 9}, "b": {"x": 10, "y": 9}}}]}
    s = Scene.model_validate_json(json.dumps(old))
    assert s.object("cup").held_by == ["book"] and s.object("cup").rests_on == "book"
    assert s.surfaces[0].source == "detected" and s.supports is s.surfaces
    assert s.contacts_at_rest() == {frozenset(("cup", "book"))}


def test_below_the_floor_wall_boundary_objects_stand_on_the_floor_above_it_they_are_airborne(tmp_path):
    rng = np.random.default_rng(5)
    rgb = np.zeros((240, 320, 3), np.uint8)
    rgb[:150] = (170, 170, 160)  # the wall
    rgb[150:] = (90, 80, 70)  # the floor: one long edge at row 150 is their boundary
    rgb = np.clip(rgb.astype(int) + rng.integers(-4, 5, rgb.shape), 0, 255).astype(np.uint8)
    cv2.rectangle(rgb, (60, 160), (99, 199), (200, 40, 40), -1)  # a box on the floor
    cv2.rectangle(rgb, (200, 60), (239, 99), (40, 40, 200), -1)  # a picture on the wall
    hints = [ObjectHint("box", box=(56, 156, 104, 204)), ObjectHint("picture", box=(196, 56, 244, 104))]
    scene = analyze(rgb, tmp_path / "run", AnalyzeOptions(objects=hints, horizon_row=20.0))
    (sid,) = scene.object("box").held_by
    floor = scene.surface(sid)
    assert floor.kind == "floor" and floor.source == "detected" and floor.segment.a.y == pytest.approx(200, abs=1)
    assert scene.object("picture").held_by == [] and scene.object("picture").held_static


def test_drop_lets_a_held_airborne_object_fall_from_where_it_is():
    b = SceneBuilder(320, 240).disk("ball", 160, 60, 15)
    s = _scene(b, [_line("floor", 0, 320, 200, kind="floor")], {}, {"ball": 2.0})
    s.object("ball").held_static = True
    traj = simulate(s, control_plan(["ball"], [phys("ball")], steps=30), b.masks).trajectory  # "drop the ball"
    path = traj.path("ball")
    assert path[0].y == pytest.approx(60, abs=0.5) and path[-1].y > 150  # from where it was, down to the floor
    assert abs(path[-1].x - path[0].x) < 1


def test_mcp_analyze_scene_takes_surfaces(tmp_path):
    mcp = pytest.importorskip("mcp")
    import anyio

    from physlayer_agent.server import ServerConfig, build_server

    cv2.imwrite(str(tmp_path / "p.png"), _photo()[..., ::-1])
    app = build_server(ServerConfig(roots=[tmp_path]))

    async def go():
        async with mcp.Client(app, mode="auto") as c:
            return await c.call_tool("analyze_scene", {
                "image": "p.png", "objects": [{"label": "box", "box": {"x0": 56, "y0": 36, "x1": 104, "y1": 82}}],
                "horizon_row": 10, "surfaces": [{"label": "shelf", "box": {"x0": 20, "y0": 80, "x1": 140, "y1": 86}}]})

    r = anyio.run(go)
    assert not r.is_error, r.content[0].text
    out = r.structured_content
    assert "user_1 (shelf, user)" in out["supports"] and out["settle"] == "at rest"


def test_top_view_a_cup_reaching_past_its_saucers_rim_still_lies_on_it():
    """Seen at a slant, the cup's outline runs past the saucer's far rim, and a spoon lies on
    the saucer beside the cup: most of each lies within the saucer's outer outline."""
    h, w = 240, 240
    yy, xx = np.mgrid[0:h, 0:w]
    cup = (xx - 110) ** 2 + (yy - 70) ** 2 <= 50**2
    spoon = (xx >= 170) & (xx <= 185) & (yy >= 100) & (yy <= 180)
    saucer = ((xx - 120) ** 2 + (yy - 120) ** 2 <= 95**2) & ~cup & ~spoon
    table_coin = (xx - 225) ** 2 + (yy - 225) ** 2 <= 10**2
    g = support_graph({"cup": cup, "saucer": saucer, "spoon": spoon, "coin": table_coin & ~saucer}, [], "top")
    assert g.held_by["cup"] == ["saucer"] and g.held_by["spoon"] == ["saucer"]
    assert g.held_by["saucer"] == [] and g.held_by["coin"] == []
