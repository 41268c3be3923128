"""The jobs file of ``physlayer batch``: one animate job per JSON line or YAML list item.

Not a run folder's manifest: a jobs file says what to make, a run folder holds what was made.
Each job names a photo, an instruction, its objects (the ``--object`` syntax of ``animate``),
optional surfaces (support geometry, as in ``--supports``) and options (the flags of
``animate``, by their long names with ``_``). Paths are relative to the jobs file.

>>> import json, tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> _ = (d / "jobs.jsonl").write_text(json.dumps({"photo": "a.png", "instruction": "remove the cup",
...     "objects": ["cup=1,2,30,40"], "options": {"view": "top", "frames": 16}}) + "\\n")
>>> [job] = load_jobs(d / "jobs.jsonl")
>>> job.id, job.line, job.options.view, job.animate_argv()[-2:]
('a-remove-the-cup', 1, 'top', ['--frames', '16'])
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from ..errors import InputFileError, UserError

__all__ = ["Job", "JobOptions", "load_jobs", "parse_jobs"]

RESERVED_IDS = ("summary.csv", "summary.md", "manifest.json")  # files of the batch's own output folder
_PATH_OPTIONS = ("depth", "depth_model", "sam_encoder", "sam_decoder", "inpaint_model")
# Options that are flags of `animate` when false (--no-gif) or when true (--frames-png).
_NEGATED = {"gif": "--no-gif", "relight": "--no-relight", "shadows": "--no-shadows", "quality": "--no-quality"}
_SWITCHES = {"frames_png": "--frames-png"}


class JobOptions(BaseModel):
    """The flags of ``physlayer animate`` a job may set; unknown names are an error."""

    model_config = ConfigDict(extra="forbid")

    view: Literal["side", "top", "auto"] = "auto"
    horizon: float | None = None
    fov: float = Field(default=60.0, ge=1, le=170)
    focal: float | None = Field(default=None, gt=0)
    camera_height: float | None = Field(default=None, gt=0)
    inpaint: Literal["telea", "ns", "fsr"] = "telea"
    depth: str | None = None
    depth_model: str | None = None
    depth_normalize: Literal["auto", "imagenet", "unit"] = "auto"
    sam_encoder: str | None = None
    sam_decoder: str | None = None
    inpaint_model: str | None = None
    max_pixels: int = Field(default=40_000_000, ge=1)
    provider: Literal["offline", "openai", "anthropic", "gemini", "replay"] = "offline"
    model: str | None = None
    base_url: str | None = None
    max_attempts: int = Field(default=3, ge=1, le=20)
    frames: int | None = Field(default=None, ge=2)
    steps: int | None = Field(default=None, ge=1)
    size: int | None = Field(default=None, ge=2, le=8192)
    fps: float | None = Field(default=None, gt=0, le=240)
    preset: str = "ultrafast"
    backend: Literal["opencv", "torch"] = "opencv"
    device: Literal["cpu", "cuda"] = "cpu"
    gif: bool = True
    relight: bool = True
    shadows: bool = True
    quality: bool = True
    frames_png: bool = False


class Job(BaseModel):
    """One job of a jobs file; ``line`` is where it starts (1-based), for error messages."""

    model_config = ConfigDict(extra="forbid")

    id: str | None = Field(default=None, pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$")
    photo: str = Field(min_length=1)
    instruction: str = Field(min_length=1)
    objects: list[str] = Field(default_factory=list)
    surfaces: list[dict[str, Any]] | None = None
    options: JobOptions = Field(default_factory=JobOptions)
    line: int = 0

    @field_validator("instruction")
    @classmethod
    def _not_blank(cls, v: str) -> str:
        if not v.strip():
            raise ValueError("empty; say what should happen, e.g. 'push the cup to the left'")
        return v

    def spec(self) -> dict[str, Any]:
        """What the job asks for, without where it was written (its id and line)."""
        return self.model_dump(mode="json", exclude={"id", "line"})

    def animate_argv(self) -> list[str]:
        """The job as arguments of ``physlayer animate`` after IMAGE INSTRUCTION (no -o):
        the command's own parser and option builders then apply, unchanged."""
        argv: list[str] = []
        for hint in self.objects:
            argv += ["--object", hint]
        defaults = JobOptions()
        for name, value in self.options.model_dump().items():
            if value == getattr(defaults, name):
                continue
            if name in _NEGATED:
                argv.append(_NEGATED[name])
            elif name in _SWITCHES:
                argv.append(_SWITCHES[name])
            else:
                argv += ["--" + name.replace("_", "-"), str(value)]
        return argv


def load_jobs(path: str | Path) -> list[Job]:
    """Read and check a jobs file (``.jsonl``/``.json`` lines, or ``.yaml``/``.yml``).

    Every problem is a :class:`UserError` naming the file, the line and the field."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputFileError(path, "no such jobs file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputFileError(path, f"cannot read the jobs file ({e})") from None
    return parse_jobs(text, path)


def parse_jobs(text: str, path: Path) -> list[Job]:
    items = _yaml_items(text, path) if path.suffix.lower() in (".yaml", ".yml") else _jsonl_items(text, path)
    if not items:
        raise InputFileError(path, "no jobs in the file (expected one JSON object per line, or a YAML list)")
    jobs = [_job(data, line, path) for line, data in items]
    _resolve_paths(jobs, path.parent)
    _assign_ids(jobs, path)
    for job in jobs:
        _check_semantics(job, path)
    return jobs


def _jsonl_items(text: str, path: Path) -> list[tuple[int, Any]]:
    items = []
    for n, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        try:
            items.append((n, json.loads(raw)))
        except json.JSONDecodeError as e:
            raise UserError(f"{path} line {n}: not valid JSON ({e.msg} at column {e.colno}); "
                            "each line must be one JSON object") from None
    return items


def _yaml_items(text: str, path: Path) -> list[tuple[int, Any]]:
    import yaml

    try:
        data = yaml.safe_load(text)
        root = yaml.compose(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        raise UserError(f"{path}{where}: not valid YAML ({getattr(e, 'problem', e)})") from None
    if isinstance(data, dict) and "jobs" in data and root is not None:
        data = data["jobs"]
        root = next(v for k, v in root.value if k.value == "jobs")
    if not isinstance(data, list) or root is None:
        raise UserError(f"{path}: expected a YAML list of jobs (or a mapping with a 'jobs' list)")
    return [(node.start_mark.line + 1, item) for node, item in zip(root.value, data, strict=True)]


def _job(data: Any, line: int, path: Path) -> Job:
    if not isinstance(data, dict):
        raise UserError(f"{path} line {line}: expected an object with photo, instruction, objects, options; "
                        f"got {type(data).__name__}")
    if "line" in data:
        raise UserError(f"{path} line {line}: field 'line' is reserved")
    try:
        return Job.model_validate({**data, "line": line})
    except ValidationError as e:
        err = e.errors()[0]
        field = ".".join(str(p) for p in err["loc"]) or "(job)"
        allowed = _allowed(err)
        value = "" if err["type"] == "missing" else f" (got {err.get('input')!r})"
        raise UserError(f"{path} line {line}: field {field!r}: {err['msg']}{value}{allowed}") from None


def _allowed(err: Any) -> str:
    if err["type"] == "extra_forbidden":
        names = JobOptions.model_fields if err["loc"][0] == "options" else Job.model_fields
        return "; allowed: " + ", ".join(n for n in names if n != "line")
    return ""


def _resolve_paths(jobs: list[Job], base: Path) -> None:
    """Paths relative to the jobs file, made absolute: workers may run in another folder."""
    for job in jobs:
        job.photo = str((base / job.photo).resolve())
        for name in _PATH_OPTIONS:
            value = getattr(job.options, name)
            if value:
                setattr(job.options, name, str((base / value).resolve()))


def _slug(text: str, limit: int) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")[:limit].strip("-") or "job"


def _assign_ids(jobs: list[Job], path: Path) -> None:
    """Jobs without an id get ``<photo>-<instruction>``; where that names two different jobs a
    short hash of the job's content is added, so an id never depends on the order of lines."""
    given: dict[str, Job] = {}
    for job in jobs:
        if job.id is None:
            continue
        if job.id in RESERVED_IDS or job.id.startswith("contact_sheet"):
            raise UserError(f"{path} line {job.line}: field 'id': {job.id!r} is the name of a batch summary file; "
                            "choose another id")
        first = given.setdefault(job.id, job)
        if first is not job and first.spec() != job.spec():
            raise UserError(f"{path} line {job.line}: field 'id': {job.id!r} already names the different job "
                            f"on line {first.line}; ids must be unique")
    base = {id(j): f"{_slug(Path(j.photo).stem, 40)}-{_slug(j.instruction, 50)}" for j in jobs if j.id is None}
    specs: dict[str, set[str]] = {}
    for job in jobs:
        if job.id is None:
            specs.setdefault(base[id(job)], set()).add(json.dumps(job.spec(), sort_keys=True))
    for job in jobs:
        if job.id is None:
            name = base[id(job)]
            if len(specs[name]) > 1 or name in given:
                digest = hashlib.sha256(json.dumps(job.spec(), sort_keys=True).encode()).hexdigest()[:8]
                name = f"{name}-{digest}"
            job.id = name


def _check_semantics(job: Job, path: Path) -> None:
    """What the job's own types cannot say: object hints, surfaces, option combinations --
    checked by the same code as ``animate`` so a batch refuses what the command refuses."""
    from ..perception.options import parse_object_hint

    where = f"{path} line {job.line} (job {job.id})"
    for i, hint in enumerate(job.objects):
        try:
            parse_object_hint(hint)
        except UserError as e:
            raise UserError(f"{where}: field 'objects[{i}]': {e}") from None
    try:
        surfaces_model(job)
    except UserError as e:
        raise UserError(f"{where}: field 'surfaces': {e}") from None
    try:
        animate_options(job)
    except UserError as e:
        raise UserError(f"{where}: field 'options': {e}") from None


def surfaces_model(job: Job) -> list | None:
    if job.surfaces is None:
        return None
    from pydantic import TypeAdapter

    from ..schema.scene import Support
    from ..schema.validate import pydantic_problems

    try:
        return TypeAdapter(list[Support]).validate_python(job.surfaces)
    except ValidationError as e:
        raise UserError("; ".join(str(p) for p in pydantic_problems(e)[:3])) from None


def animate_options(job: Job) -> tuple[Any, Any, dict[str, Any]]:
    """(AnalyzeOptions, RenderOptions, planner kwargs) exactly as ``physlayer animate`` builds
    them from the same flags."""
    import argparse

    from ..commands import animate as cmd
    from ..commands.analyze import analyze_options
    from ..commands.render import render_options

    parser = argparse.ArgumentParser(prog="physlayer batch job", add_help=False)
    sub = parser.add_subparsers()
    cmd.register(sub)
    args, unknown = parser.parse_known_args(["animate", *job.animate_argv(), "--", job.photo, job.instruction])
    if unknown:  # pragma: no cover - JobOptions and the flags of animate are kept in step by a test
        raise UserError(f"options not understood by animate: {unknown}")
    analyze = analyze_options(args)
    analyze.supports = surfaces_model(job)
    render = render_options(args)
    render.check()
    planner: dict[str, Any] = {"base_url": args.base_url}
    overrides = cmd.sim_overrides(args)
    if overrides:
        planner["sim_overrides"] = overrides
    return analyze, render, {"provider": args.provider, "model": args.model, "max_attempts": args.max_attempts,
                             "planner_kwargs": planner}
