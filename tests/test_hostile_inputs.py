"""A clean error for every input: a table of hostile inputs across the CLI and the MCP tools.

Given a complete run folder (a real analysis and animation of scikit-image's coffee photo),
when a careless or hostile input arrives -- through ``physlayer ...`` or through an MCP tool --
then the command exits 2 (the tool returns ``isError``) with a message of at most 2 KB that
names the field, the value and what is allowed, without a traceback, and every result
artifact of the run folder is byte for byte what it was.

The CLI cases run in-process through ``cli.main`` (one process for all of them); a
representative handful also run as real subprocesses at the end.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import anyio
import pytest
from hostile import CLI_FLAG, CUP_BOX, build_world, check_message, folder_hashes, insert_plan, push_plan

from physlayer_agent.cli import main

mcp = pytest.importorskip("mcp")

ANIMATE = ["animate", "{root}/photo.png", "push the cup to the left", "--object", CUP_BOX, "-o", "{run}", "--quiet"]
A = ANIMATE


def anim(*extra: str, instruction: str | None = None) -> list[str]:
    argv = list(A)
    if instruction is not None:
        argv[2] = instruction
    return argv + list(extra)


# (case id, argv, exit code, needles: field, value, limit)
CLI_CASES: list[tuple[str, list[str], int, tuple[str, ...]]] = [
    ("empty-instruction", anim(instruction=""), 2, ("INSTRUCTION", "empty")),
    ("blank-instruction", anim(instruction="   "), 2, ("INSTRUCTION", "empty")),
    ("long-instruction", anim(instruction="push " * 1000), 2, ("INSTRUCTION", "5000 characters", "2000")),
    ("bad-utf8-instruction", anim(instruction="push the \udcff cup"), 2, ("INSTRUCTION", "UTF-8")),
    ("control-char-instruction", anim(instruction="push\x01 the cup"), 2, ("INSTRUCTION", "control character")),
    ("frames-0", anim("--frames", "0"), 2, ("--frames", "0", "2 to 20000")),
    ("frames-1", anim("--frames", "1"), 2, ("--frames", "1", "2 to 20000")),
    ("frames-huge", anim("--frames", "99999999"), 2, ("--frames", "99999999", "20000")),
    ("steps-0", anim("--steps", "0"), 2, ("--steps", "0", "1 to 20000")),
    ("steps-negative", anim("--steps", "-5"), 2, ("--steps", "-5", "1 to 20000")),
    ("steps-huge", anim("--steps", "20001"), 2, ("--steps", "20001", "20000")),
    ("size-0", anim("--size", "0"), 2, ("--size", "0", "16 to 4096")),
    ("size-huge", anim("--size", "99999"), 2, ("--size", "99999", "4096")),
    ("fps-0", anim("--fps", "0"), 2, ("--fps", "0", "1 to 240")),
    ("fps-huge", anim("--fps", "1000"), 2, ("--fps", "1000", "240")),
    ("fps-nan", anim("--fps", "nan"), 2, ("--fps", "nan", "1 to 240")),
    ("fov-0", anim("--fov", "0"), 2, ("--fov", "0", "1 to 170")),
    ("fov-500", anim("--fov", "500"), 2, ("--fov", "500", "170")),
    ("focal-negative", anim("--focal", "-1"), 2, ("--focal", "-1", "1 to")),
    ("focal-0", anim("--focal", "0"), 2, ("--focal", "0", "1 to")),
    ("camera-height-0", anim("--camera-height", "0"), 2, ("--camera-height", "0", "0.01 to 1000")),
    ("camera-height-huge", anim("--camera-height", "1e9"), 2, ("--camera-height", "1000000000", "1000")),
    ("horizon-99999", anim("--horizon", "99999"), 2, ("--horizon", "99999", "-1000 to 400", "300x200")),
    ("horizon--99999", anim("--horizon", "-99999"), 2, ("--horizon", "-99999", "-1000 to 400")),
    ("horizon-nan", anim("--horizon", "nan"), 2, ("--horizon", "nan")),
    ("horizon-inf", anim("--horizon", "inf"), 2, ("--horizon", "inf")),
    ("horizon-1e300", anim("--horizon", "1e300"), 2, ("--horizon", "1e+300")),
    ("max-pixels-0", anim("--max-pixels", "0"), 2, ("--max-pixels", "0", "64 to")),
    ("max-pixels-small", anim("--max-pixels", "1000"), 2, ("300x200", "0.1 MP", "limit of 0.0 MP")),
    ("max-pixels-huge", anim("--max-pixels", "99999999999"), 2, ("--max-pixels", "99999999999", "1000000000")),
    ("max-attempts-0", anim("--max-attempts", "0"), 2, ("--max-attempts", "0", "1 to 20")),
    ("max-attempts-99", anim("--max-attempts", "99"), 2, ("--max-attempts", "99", "20")),
    ("wait-negative", anim("--wait", "-1"), 2, ("--wait", "-1", "0 to")),
    ("openai-no-key", anim("--provider", "openai"), 2, ("--provider openai", "OPENAI_API_KEY")),
    ("anthropic-no-key", anim("--provider", "anthropic"), 2, ("--provider anthropic", "ANTHROPIC_API_KEY")),
    ("gemini-no-key", anim("--provider", "gemini"), 2, ("--provider gemini", "GEMINI_API_KEY")),
    ("label-slash", anim("--object", "a/b=10,10,50,50"), 2, ("'a/b'", "'/'")),
    ("label-backslash", anim("--object", "a\\b=10,10,50,50"), 2, ("a\\\\b", "'/' or")),
    ("label-long", anim("--object", "x" * 150 + "=10,10,50,50"), 2, ("150 characters", "100 characters")),
    ("label-control", anim("--object", "cup\x07=10,10,50,50"), 2, ("--object", "control character")),
    ("object-malformed", anim("--object", "cup=1,2,3"), 2, ("--object", "'cup=1,2,3'", "LABEL=x0,y0,x1,y1")),
    ("object-inverted", anim("--object", "mug=50,50,10,10"), 2, ("mug", "(50,50,10,10)", "x1 > x0")),
    ("object-outside", anim("--object", "mug=0,0,9999,9999"), 2, ("mug", "outside the image", "<= 300")),
    ("point-outside", anim("--object", "mug@9999,5"), 2, ("mug", "(9999,5)", "< 300")),
    ("object-nan", anim("--object", "mug=nan,0,10,10"), 2, ("--object", "'mug=nan,0,10,10'", "LABEL=")),
    ("object-huge-text", anim("--object", "m=" + "1" * 5000), 2, ("--object", "characters", "400")),
    ("image-missing", ["animate", "{root}/nope.png", "push the cup", "-o", "{run}"], 2, ("nope.png", "no such image")),
    ("image-folder", ["animate", "{root}/folder.png", "push the cup", "-o", "{run}"], 2, ("folder.png", "not a file")),
    ("image-empty", ["animate", "{root}/empty.png", "push the cup", "-o", "{run}"], 2,
     ("empty.png", "empty (0 bytes)")),
    ("image-text", ["animate", "{root}/text.png", "push the cup", "-o", "{run}"], 2,
     ("text.png", "not an image format")),
    ("image-truncated", ["animate", "{root}/truncated.png", "push the cup", "-o", "{run}"], 2,
     ("truncated.png", "truncated or corrupt")),
    ("image-bomb", ["animate", "{root}/bomb.png", "push the cup", "-o", "{run}"], 2,
     ("bomb.png", "16000x16000", "256.0 MP", "limit of 40.0 MP")),
    ("image-bomb-raised-limit", ["animate", "{root}/bigbomb.png", "push the cup", "-o", "{run}", "--max-pixels",
                                 "999000000"], 2, ("bigbomb.png", "30000x30000", "MiB", "free")),
    ("image-long-component", ["animate", "{root}/" + "p" * 300 + ".png", "push", "-o", "{run}"], 2,
     ("IMAGE", "304 bytes", "255 bytes")),
    ("depth-missing", anim("--depth", "{root}/nope.npy"), 2, ("nope.npy", "no such depth file")),
    ("depth-wrong-shape", anim("--depth", "{root}/depth_wrong.npy"), 2, ("depth_wrong.npy", "(10, 10)", "200x300")),
    ("depth-not-numpy", anim("--depth", "{root}/depth_text.npy"), 2, ("depth_text.npy", "not a readable .npy")),
    ("depth-txt", anim("--depth", "{root}/depth.txt"), 2, ("depth.txt", "'.txt'", ".npy")),
    ("depth-and-model", anim("--depth", "{root}/depth_wrong.npy", "--depth-model", "{root}/m.onnx"), 2,
     ("--depth", "--depth-model", "not both")),
    ("sam-half", anim("--sam-encoder", "{root}/e.onnx"), 2, ("--sam-encoder", "--sam-decoder")),
    ("supports-missing", anim("--supports", "{root}/nope.json"), 2, ("nope.json", "no such file")),
    ("supports-bad-json", anim("--supports", "{root}/supports_bad.json"), 2, ("supports_bad.json", "not valid JSON")),
    ("supports-deep", anim("--supports", "{root}/deep.json"), 2, ("deep.json", "nested too deeply", "64")),
    ("supports-junk", anim("--supports", "{root}/supports_junk.json"), 2, ("supports_junk.json", "not a valid list")),
    ("out-is-a-file", ["animate", "{root}/photo.png", "push the cup", "-o", "{root}/a_file"], 2,
     ("a_file", "not a folder")),
    ("out-long-component", ["animate", "{root}/photo.png", "push the cup", "-o", "{root}/" + "r" * 300], 2,
     ("--out", "300 bytes", "255 bytes")),
    ("unknown-object", anim(instruction="push the sofa to the left"), 2,
     ("'push the sofa to the left'", "no 'sofa'", "cup")),
    ("unsupported-verb", anim(instruction="paint the cup blue"), 2, ("'paint the cup blue'", "not supported")),
    ("argparse-frames-text", anim("--frames", "abc"), 2, ("--frames", "'abc'")),
    ("argparse-view", anim("--view", "sideways"), 2, ("--view", "'sideways'", "side")),
    ("argparse-provider", anim("--provider", "skynet"), 2, ("--provider", "'skynet'", "offline")),
    # validate
    ("validate-deep", ["validate", "{root}/deep.json"], 2, ("deep.json", "nested too deeply", "64")),
    ("validate-huge-rationale", ["validate", "{root}/huge.json"], 2, ("/rationale", "5000000 characters", "4000")),
    ("validate-bad-utf8", ["validate", "{root}/badutf8.json"], 2, ("badutf8.json", "UTF-8")),
    ("validate-missing", ["validate", "{root}/nope.json"], 2, ("nope.json", "no such file")),
    ("validate-list", ["validate", "{root}/list.json"], 2, ("a plan is a JSON object", "list")),
    ("validate-nan", ["validate", "{root}/nan.json"], 2, ("/objects/0/mass_kg", "not finite")),
    ("validate-all-in-one-pass", ["validate", "{root}/both.json", "--scene", "{run}"], 2,
     ("/objects/0/mass_kg", "99", "10", "/targets/0", "'sofa'", "one of cup")),
    ("validate-frames-0", ["validate", "{root}/frames0.json"], 2, ("/simulation/frames", "0", "2")),
    ("validate-scene-missing", ["validate", "{root}/both.json", "--scene", "{root}/nope"], 2, ("nope", "no such file")),
    # simulate
    ("simulate-deep", ["simulate", "{run}", "{root}/deep.json"], 2, ("deep.json", "nested too deeply")),
    ("simulate-huge", ["simulate", "{run}", "{root}/huge.json"], 2, ("/rationale", "5000000 characters", "4000")),
    ("simulate-both", ["simulate", "{run}", "{root}/both.json"], 2, ("/objects/0/mass_kg", "/targets/0", "'sofa'")),
    ("simulate-frames-0", ["simulate", "{run}", "{root}/frames0.json"], 2, ("/simulation/frames", "0")),
    ("simulate-image-file-abs", ["simulate", "{run}", "{root}/ins_abs.json"], 2,
     ("insert.image_file", "'/etc/passwd'", "not a readable file under the allowed roots")),
    ("simulate-image-file-dotdot", ["simulate", "{run}", "{root}/ins_rel.json"], 2, ("insert.image_file", "'..'")),
    ("simulate-image-file-outside", ["simulate", "{run}", "{root}/ins_out.json"], 2,
     ("insert.image_file", "secret.png", "not a readable file under the allowed roots")),
    ("simulate-image-file-missing", ["simulate", "{run}", "{root}/ins_missing.json"], 2,
     ("insert.image_file", "'missing.png'", "not a readable file under the allowed roots")),
    ("simulate-image-file-link", ["simulate", "{run}", "{root}/ins_link.json"], 2,
     ("insert.image_file", "'link_out.png'", "not a readable file under the allowed roots")),
    ("simulate-image-file-proc", ["simulate", "{run}", "{root}/ins_proc.json"], 2,
     ("insert.image_file", "'/proc/self/environ'", "not a readable file")),
    ("simulate-image-file-bomb", ["simulate", "{run}", "{root}/ins_bomb.json"], 2,
     ("insert.image_file", "30000x30000", "limit of 40.0 MP")),
    ("simulate-no-run", ["simulate", "{root}/norun", "{root}/both.json"], 2, ("norun", "no such run folder")),
    ("simulate-no-plan", ["simulate", "{run}", "{root}/nope.json"], 2, ("nope.json", "no such file")),
    # plan
    ("plan-empty", ["plan", "{run}", ""], 2, ("INSTRUCTION", "empty")),
    ("plan-attempts-0", ["plan", "{run}", "push the cup", "--max-attempts", "0"], 2,
     ("--max-attempts", "0", "1 to 20")),
    ("plan-temperature", ["plan", "{run}", "push the cup", "--temperature", "5"], 2, ("--temperature", "5", "0 to 2")),
    ("plan-no-key", ["plan", "{run}", "push the cup", "--provider", "openai"], 2, ("OPENAI_API_KEY",)),
    ("plan-unknown-object", ["plan", "{run}", "push the sofa to the left"], 2, ("sofa",)),
    ("plan-bad-utf8", ["plan", "{run}", "push \udcfe"], 2, ("INSTRUCTION", "UTF-8")),
    ("plan-no-run", ["plan", "{root}/norun", "push the cup"], 2, ("norun", "no such run folder")),
    # render
    ("render-size-1", ["render", "{run}", "--size", "1"], 2, ("--size", "1", "16 to 4096")),
    ("render-fps-0", ["render", "{run}", "--fps", "0"], 2, ("--fps", "0", "1 to 240")),
    ("render-no-run", ["render", "{root}/norun"], 2, ("norun", "no such run folder")),
    ("render-backend", ["render", "{run}", "--backend", "vulkan"], 2, ("--backend", "'vulkan'")),
    # analyze
    ("analyze-horizon", ["analyze", "{root}/photo.png", "--horizon", "5000", "-o", "{run}"], 2,
     ("--horizon", "5000", "400")),
    ("analyze-slash", ["analyze", "{root}/photo.png", "--object", "x/y@5,5", "-o", "{run}"], 2, ("'x/y'", "'/'")),
    ("analyze-bomb", ["analyze", "{root}/bomb.png", "-o", "{run}"], 2, ("16000x16000", "limit")),
    # runs, mcp, import
    ("runs-prune-no-limit", ["runs", "prune", "{root}"], 2, ("--keep N", "--max-bytes", "--older-than")),
    ("runs-prune-bad-size", ["runs", "prune", "{root}", "--max-bytes", "lots"], 2, ("--max-bytes", "'lots'", "500M")),
    ("runs-prune-negative", ["runs", "prune", "{root}", "--keep", "-1"], 2, ("--keep", "-1", "0 to")),
    ("mcp-port", ["mcp", "--port", "0"], 2, ("--port", "0", "1 to 65535")),
    ("mcp-root-missing", ["mcp", "--root", "{root}/nope"], 2, ("nope", "not a folder")),
    ("mcp-keep-runs", ["mcp", "--keep-runs", "0"], 2, ("--keep-runs", "0", "1 to")),
    ("mcp-size", ["mcp", "--max-runs-bytes", "xyz"], 2, ("--max-runs-bytes", "'xyz'")),
    ("import-missing", ["import-physgen", "{root}/nope", "-o", "{root}/imp"], 2, ("nope",)),
]


@pytest.fixture(scope="module")
def world(tmp_path_factory, coffee):
    base = tmp_path_factory.mktemp("hostile")
    paths = build_world(base, coffee)
    run = base / "root" / "runs" / "good"
    old = os.getcwd()
    os.chdir(paths["root"])
    try:
        code = main(["animate", str(paths["root"] / "photo.png"), "push the cup to the left", "--object", CUP_BOX,
                     "-o", str(run), "--steps", "30", "--quiet"])
    finally:
        os.chdir(old)
    assert code in (0, 3)
    return {**paths, "run": run}


def _argv(argv: list[str], world) -> list[str]:
    return [a.replace("{root}", str(world["root"])).replace("{run}", str(world["run"])) for a in argv]


def _clean_env(monkeypatch) -> None:
    for k in ("OPENAI_API_KEY", "OPENAI_BASE_URL", "ANTHROPIC_API_KEY", "ANTHROPIC_BASE_URL", "GEMINI_API_KEY",
              "GOOGLE_API_KEY", "GEMINI_BASE_URL", "PHYSLAYER_MCP_TOKEN"):
        monkeypatch.delenv(k, raising=False)


@pytest.mark.parametrize("case, argv, code, needles", CLI_CASES, ids=[c[0] for c in CLI_CASES])
def test_cli_refuses_cleanly_and_the_folder_stays_intact(world, capsys, monkeypatch, case, argv, code, needles):
    _clean_env(monkeypatch)
    monkeypatch.chdir(world["root"])
    before = folder_hashes(world["run"])
    try:
        got = main(_argv(argv, world))
    except SystemExit as e:  # argparse
        got = e.code
    out = capsys.readouterr()
    text = out.err + out.out
    assert got == code, (case, got, text[-1500:])
    if code == 2:
        check_message(out.err if out.err.strip() else out.out, needles)
    assert folder_hashes(world["run"]) == before, case
    assert not (world["root"] / "imp").exists() and not (world["root"] / "a_file").is_dir()


RID = "good"


SMALL, HUGE, P5 = {"x0": 1, "y0": 1, "x1": 20, "y1": 20}, {"x0": 0, "y0": 0, "x1": 999, "y1": 999}, {"x": 5, "y": 5}
MCP_CASES: list[tuple[str, str, dict, tuple[str, ...]]] = [
    ("image-abs-outside", "analyze_scene", {"image": "/etc/passwd"}, ("image", "'/etc/passwd'", "allowed roots")),
    ("image-missing", "analyze_scene", {"image": "missing.png"}, ("image", "'missing.png'", "allowed roots")),
    ("image-dotdot", "analyze_scene", {"image": "../outside/secret.png"}, ("image", "'..'", "allowed roots")),
    ("image-proc", "analyze_scene", {"image": "/proc/self/environ"},
     ("image", "'/proc/self/environ'", "allowed roots")),
    ("image-link-out", "analyze_scene", {"image": "link_out.png"}, ("image", "'link_out.png'", "allowed roots")),
    ("image-nul", "analyze_scene", {"image": "pho\x00to.png"}, ("image", "NUL")),
    ("image-long-component", "analyze_scene", {"image": "p" * 4000 + ".png"}, ("image", "4004 bytes", "255 bytes")),
    ("image-too-long", "analyze_scene", {"image": "p/" * 2100}, ("image", "4096")),
    ("image-folder", "analyze_scene", {"image": "folder.png"}, ("image", "'folder.png'", "allowed roots")),
    ("image-empty", "analyze_scene", {"image": "empty.png"}, ("image", "empty (0 bytes)")),
    ("image-text", "analyze_scene", {"image": "text.png"}, ("image", "not a readable image")),
    ("image-bomb", "analyze_scene", {"image": "bomb.png"}, ("image", "16000x16000", "40000000 pixels")),
    ("image-truncated", "analyze_scene", {"image": "truncated.png"}, ("truncated.png", "truncated or corrupt")),
    ("base64-junk", "analyze_scene", {"image_base64": "!!!not base64!!!"}, ("image_base64", "not valid base64")),
    ("base64-text", "analyze_scene", {"image_base64": "aGVsbG8gd29ybGQ="}, ("image_base64", "not a readable image")),
    ("base64-blank", "analyze_scene", {"image_base64": "   "}, ("image_base64", "empty")),
    ("base64-too-big", "analyze_scene", {"image_base64": "A" * 4_100_000}, ("image_base64", "4100000", "3000000")),
    ("image-and-base64", "analyze_scene", {"image": "photo.png", "image_base64": "AAAA"},
     ("exactly one", "image_base64")),
    ("no-image", "analyze_scene", {}, ("exactly one", "image_base64")),
    ("label-slash", "analyze_scene", {"image": "photo.png", "objects": [{"label": "a/b", "box": SMALL}]},
     ("'a/b'", "'/'")),
    ("label-long", "analyze_scene", {"image": "photo.png", "objects": [{"label": "x" * 150, "point": P5}]},
     ("150 characters", "100 characters")),
    ("box-outside", "analyze_scene", {"image": "photo.png", "objects": [{"label": "mug", "box": HUGE}]},
     ("mug", "outside the image", "<= 300")),
    ("too-many-objects", "analyze_scene",
     {"image": "photo.png", "objects": [{"label": f"o{i}", "point": P5} for i in range(40)]},
     ("objects=40", "0 to 32")),
    ("horizon-huge", "analyze_scene", {"image": "photo.png", "horizon_row": 1e9}, ("horizon_row", "100000")),
    ("view-bogus", "analyze_scene", {"image": "photo.png", "view": "sideways"}, ("view", "'sideways'")),
    ("run-id-dotdot", "simulate", {"run_id": "../../etc"}, ("run_id", "'../../etc'", "not a run id")),
    ("run-id-missing", "simulate", {"run_id": "nosuchrun"}, ("run_id", "'nosuchrun'", "no such run")),
    ("run-id-symlink", "simulate", {"run_id": "linked"}, ("run_id", "'linked'", "symbolic link")),
    ("run-id-long", "render", {"run_id": "r" * 100}, ("run_id", "64")),
    ("simulate-both", "simulate", {"run_id": RID, "plan": json.loads(json.dumps(push_plan(targets=["sofa"], objects=[
        {"object_id": "cup", "mass_kg": 99, "friction": 0.4, "elasticity": 0.2}])))},
     ("/objects/0/mass_kg", "99", "/targets/0", "'sofa'")),
    ("simulate-frames-0", "simulate", {"run_id": RID, "plan": push_plan(simulation={"steps": 20, "frames": 0})},
     ("/simulation/frames", "0")),
    ("simulate-steps-over-limit", "simulate", {"run_id": RID, "plan": push_plan(simulation={"steps": 9000})},
     ("/simulation/steps", "9000", "3000")),
    ("simulate-deep", "simulate", {"run_id": RID, "plan": json.loads('{"a": ' * 100 + "1" + "}" * 100)},
     ("nested too deeply", "64")),
    ("simulate-huge-rationale", "simulate", {"run_id": RID, "plan": push_plan(rationale="y" * 200_000)},
     ("/rationale", "200000 characters", "4000")),
    ("simulate-image-file-abs", "simulate", {"run_id": RID, "plan": insert_plan("/etc/passwd")},
     ("/insert/image_file", "'/etc/passwd'", "allowed roots")),
    ("simulate-image-file-dotdot", "simulate", {"run_id": RID, "plan": insert_plan("../../outside/secret.png")},
     ("/insert/image_file", "'..'")),
    ("simulate-image-file-missing", "simulate", {"run_id": RID, "plan": insert_plan("missing.png")},
     ("/insert/image_file", "'missing.png'", "allowed roots")),
    ("simulate-image-file-link", "simulate", {"run_id": RID, "plan": insert_plan("link_out.png")},
     ("/insert/image_file", "'link_out.png'", "allowed roots")),
    ("simulate-image-file-proc", "simulate", {"run_id": RID, "plan": insert_plan("/proc/self/environ")},
     ("/insert/image_file", "allowed roots")),
    ("simulate-image-file-bomb", "simulate", {"run_id": RID, "plan": insert_plan("bigbomb.png")},
     ("insert.image_file", "30000x30000", "limit")),
    ("render-size-huge", "render", {"run_id": RID, "size": 99999}, ("size", "4096")),
    ("render-size-over-limit", "render", {"run_id": RID, "size": 3000}, ("size=3000", "2048")),
    ("animate-empty", "animate", {"instruction": "", "run_id": RID}, ("instruction", "1")),
    ("animate-blank", "animate", {"instruction": "   ", "run_id": RID}, ("instruction", "blank")),
    ("animate-long", "animate", {"instruction": "push " * 500, "run_id": RID}, ("instruction", "2000")),
    ("animate-attempts", "animate", {"instruction": "push the cup", "run_id": RID, "max_attempts": 9},
     ("max_attempts", "5")),
    ("animate-provider", "animate", {"instruction": "push the cup", "run_id": RID, "planner": "provider"},
     ("planner='provider'", "no provider configured")),
    ("animate-sampling", "animate", {"instruction": "push the cup", "run_id": RID, "planner": "sampling"},
     ("planner='sampling'", "does not offer sampling")),
    ("animate-run-and-image", "animate", {"instruction": "push the cup", "run_id": RID, "image": "photo.png"},
     ("run_id", "not both")),
    ("segment-slash", "segment_object", {"run_id": RID, "label": "a/b", "point": {"x": 5, "y": 5}}, ("'a/b'", "'/'")),
    ("segment-replace", "segment_object", {"run_id": RID, "label": "mug", "point": {"x": 5, "y": 5}, "replace": "sofa"},
     ("replace='sofa'", "objects: cup")),
    ("segment-outside", "segment_object", {"run_id": RID, "label": "mug", "point": {"x": 5000, "y": 5}},
     ("mug", "(5000,5)", "< 300")),
    ("depth-outside", "estimate_depth", {"run_id": RID, "depth_file": "/etc/passwd"}, ("depth_file", "allowed roots")),
    ("depth-wrong-shape", "estimate_depth", {"run_id": RID, "depth_file": "depth_wrong.npy"},
     ("depth_wrong.npy", "(10, 10)")),
    ("layers-count", "build_layers", {"run_id": RID, "count": 99}, ("count", "8")),
    ("schema-name", "get_plan_schema", {"name": "secrets"}, ("name", "'secrets'")),
]


@pytest.fixture(scope="module")
def server(world):
    from physlayer_agent.server.app import ServerConfig, build_server

    root = world["root"]
    runs = root / "runs"
    (runs / "linked").symlink_to(world["outside"], target_is_directory=True)
    return build_server(ServerConfig(roots=[root], runs_dir=runs))


def test_the_table_has_at_least_120_cases():
    assert len(CLI_CASES) + len(MCP_CASES) >= 120, len(CLI_CASES) + len(MCP_CASES)


def test_mcp_tools_refuse_cleanly_and_the_run_stays_intact(world, server):
    before = folder_hashes(world["run"])
    outside_before = sorted(p.name for p in world["outside"].iterdir())

    async def go():
        out = []
        async with mcp.Client(server) as c:
            for _, tool, args, _ in MCP_CASES:
                out.append(await c.call_tool(tool, args))
            ok = await c.call_tool("get_plan_schema", {})
        return out, ok

    results, ok = anyio.run(go)
    failures = []
    for (case, _, _, needles), r in zip(MCP_CASES, results, strict=True):
        text = "\n".join(getattr(c, "text", "") for c in r.content)
        try:
            assert r.is_error, "not an error"
            check_message(text, needles)
            assert not CLI_FLAG.search(text), f"names a CLI flag: {text[:300]}"
        except AssertionError as e:
            failures.append(f"{case}: {e}")
    assert not failures, "\n".join(failures)
    assert not ok.is_error
    assert folder_hashes(world["run"]) == before
    assert sorted(p.name for p in world["outside"].iterdir()) == outside_before  # nothing written through the link


def test_outside_and_missing_files_get_the_same_message(world, server):
    async def go():
        async with mcp.Client(server) as c:
            return [await c.call_tool("analyze_scene", {"image": p}) for p in
                    (str(world["outside"] / "secret.png"), str(world["outside"] / "nothing.png"))]

    a, b = anyio.run(go)
    ta, tb = a.content[0].text, b.content[0].text
    assert ta.replace("secret.png", "X") == tb.replace("nothing.png", "X")


def test_a_representative_subset_as_real_processes(world):
    """The same refusals through real ``physlayer`` processes: exit code, stderr, no traceback."""
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    picks = ["horizon-99999", "image-bomb", "bad-utf8-instruction", "simulate-image-file-outside", "validate-deep"]
    before = folder_hashes(world["run"])
    for case, argv, code, needles in [c for c in CLI_CASES if c[0] in picks]:
        args = [os.fsencode(a) for a in _argv(argv, world)]  # a surrogate becomes the invalid byte it stands for
        r = subprocess.run([sys.executable, "-m", "physlayer_agent", *args], capture_output=True, cwd=world["root"],
                           env=env, timeout=120)
        err = r.stderr.decode("utf-8", "replace")
        assert r.returncode == code, (case, err)
        check_message(err if err.strip() else r.stdout.decode(), needles)
    assert folder_hashes(world["run"]) == before
