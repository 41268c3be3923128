"""The built wheel carries its data (schemas, prompts) and works outside the checkout."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(out), str(ROOT)],
                   check=True, capture_output=True)
    (whl,) = out.glob("physlayer_agent-*.whl")
    return whl


def test_wheel_ships_schemas_prompts_and_the_script(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    assert "physlayer_agent/schema/json/plan.json" in names
    assert any(n.startswith("physlayer_agent/prompts/") and not n.endswith(".py") for n in names), "prompt templates missing"
    entry = [n for n in names if n.endswith("entry_points.txt")]
    assert entry and "physlayer = physlayer_agent.cli:main" in zipfile.ZipFile(wheel).read(entry[0]).decode()


def test_wheel_holds_every_package_of_the_source_tree(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    packages = [p.parent.relative_to(ROOT).as_posix() for p in (ROOT / "physlayer_agent").rglob("__init__.py")
                if "__pycache__" not in p.parts]
    missing = [p for p in packages if f"{p}/__init__.py" not in names]
    assert not missing, f"add these to [tool.setuptools] packages in pyproject.toml: {missing}"


def test_installed_wheel_works_from_another_folder(wheel, tmp_path):
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(wheel)],
                   check=True, capture_output=True)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    code = ("import physlayer_agent, sys; assert physlayer_agent.__file__.startswith(sys.argv[1]), physlayer_agent.__file__; "
            "from physlayer_agent.cli import main; sys.exit(main(['schema', 'plan']))")
    env = {**os.environ, "PYTHONPATH": str(target)}
    proc = subprocess.run([sys.executable, "-c", code, str(target)], cwd=elsewhere, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["title"] == "AnimationPlan"
