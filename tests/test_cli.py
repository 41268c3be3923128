"""The CLI shell: help is fast and light, schema/validate behave, user errors exit 2."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from builders import good_plan, scene_with

from physlayer_agent.cli import COMMANDS, build_parser, main

HEAVY = ("cv2", "onnxruntime", "torch", "pymunk", "mcp", "imageio", "numpy")


def test_help_imports_nothing_heavy():
    code = ("import sys; from physlayer_agent.cli import build_parser; build_parser().format_help(); "
            f"print([m for m in {HEAVY!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_every_stage_has_a_subcommand():
    parser = build_parser()
    helptext = parser.format_help()
    names = ["analyze", "plan", "simulate", "render", "animate", "refine", "mcp", "demo", "schema", "validate",
             "import-physgen", "batch", "runs", "eval"]
    for name in names:
        assert name in helptext
    assert {n.replace("_", "-") for n in COMMANDS} >= set(names)


def test_schema_prints_canonical_and_wire(capsys):
    assert main(["schema", "plan"]) == 0
    canonical = json.loads(capsys.readouterr().out)
    assert canonical["$schema"].endswith("2020-12/schema")
    assert main(["schema", "plan", "--wire", "openai"]) == 0
    wire = json.loads(capsys.readouterr().out)
    assert wire["additionalProperties"] is False and "$schema" not in wire


def test_schema_unknown_name_exits_2(capsys):
    assert main(["schema", "teapot"]) == 2
    assert "unknown schema 'teapot'; known: scene, plan" in capsys.readouterr().err


def test_validate_good_plan_against_scene(tmp_path, capsys):
    plan = tmp_path / "plan.json"
    plan.write_text(good_plan().model_dump_json())
    scene = tmp_path / "scene.json"
    scene.write_text(scene_with("cup", "book").model_dump_json())
    assert main(["validate", str(plan), "--scene", str(scene)]) == 0
    assert "valid control plan for cup" in capsys.readouterr().out


def test_validate_reports_every_problem_as_json(tmp_path, capsys):
    data = json.loads(good_plan().model_dump_json())
    data["objects"][0]["mass_kg"] = 12
    data["targets"] = ["teapot"]
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(data))
    assert main(["validate", str(plan), "--json"]) == 2
    out = json.loads(capsys.readouterr().out)
    assert out["valid"] is False
    (mass,) = [p for p in out["problems"] if p["loc"] == "/objects/0/mass_kg"]
    assert mass["observed"] == 12 and mass["allowed"] == "0.1 to 10.0"


def test_validate_semantic_problem_against_scene(tmp_path, capsys):
    data = json.loads(good_plan().model_dump_json())
    data["targets"] = ["teapot"]
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(data))
    scene = tmp_path / "scene.json"
    scene.write_text(scene_with("cup").model_dump_json())
    assert main(["validate", str(plan), "--scene", str(tmp_path)]) == 2  # a run folder works too
    out = capsys.readouterr().out
    assert "/targets/0: object id 'teapot' is not in the scene" in out and "allowed: one of cup" in out


@pytest.mark.parametrize("content,message", [(None, "no such file"), ("", "is empty"), ("{", "is not valid JSON"),
                                             ("[1, 2]", "a plan is a JSON object")])
def test_validate_unreadable_files_exit_2_without_traceback(tmp_path, content, message):
    plan = tmp_path / "plan.json"
    if content is not None:
        plan.write_text(content)
    proc = subprocess.run([sys.executable, "-m", "physlayer_agent", "validate", str(plan)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert message in proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr


def test_broken_pipe_is_quiet():
    proc = subprocess.run(f"{sys.executable} -m physlayer_agent schema plan --wire gemini | head -1",
                          shell=True, capture_output=True, text=True)
    assert proc.stdout.strip() == "{" and "Traceback" not in proc.stderr
