"""The corpus file (version 1): scenes and cases, one schema for planner regression and for
real-photo outcome runs.

A scene is either a *photo* (analysed as ``physlayer animate`` does: ``objects`` and
``surfaces`` in the ``--object``/``--surface`` syntax) or a *described* scene (a hand-written
Scene for plan-only cases). A case names its scene, the sentence, the split, whether only the
planner runs (``plan``), the whole loop (``outcome``) or a chat (``conversation``: the
sentence, then follow-up ``turns`` each with what it must do compared with the turn before),
and what is expected. The old ``entries:`` form of ``tests/data/prompt_corpus.yaml`` still
loads (as plan cases, split dev).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, model_validator

from ..errors import InputFileError, UserError
from ..schema.common import Model

__all__ = ["PhotoScene", "DescribedScene", "TurnExpect", "FollowUpTurn", "Case", "Corpus", "load_corpus",
           "described_scene", "load_photo", "analyze_options", "FAILURE_WORDS", "scene_source"]

FAILURE_WORDS = ("GHOST", "SMEAR", "BAD-MASK", "THROUGH", "FROZEN", "NONSENSE", "LEFT-FRAME", "REFUSED", "WRONG-ORDER")


class PhotoScene(Model):
    photo: str = Field(description='"skimage:NAME" | "sklearn:NAME.jpg" | "built:BUILDER" | a path (from the YAML)')
    view: Literal["side", "top"] = "side"
    objects: dict[str, str] = Field(default_factory=dict, description='label -> "x0,y0,x1,y1" | "@x,y"')
    surfaces: dict[str, str] = Field(default_factory=dict, description='label -> "x0,y0,x1,y1" | "mask.png"')
    horizon: float | None = None
    focal_px: float | None = None
    note: str = ""


class DescribedScene(Model):
    size: tuple[int, int]
    view: Literal["side", "top"] = "side"
    focal_px: float
    horizon_row: float
    supports: list[dict[str, Any]] = Field(default_factory=list)
    objects: list[dict[str, Any]]


Verdict = Literal["right"] | list[str]


class TurnExpect(Model):
    """What a follow-up must do to the target's simulated motion, compared with the turn
    shown before it (``physlayer_agent.evaluation.conversation`` judges it)."""

    slower: bool = Field(default=False, description="its launch speed is <= 0.9x the turn before's")
    faster: bool = Field(default=False, description="its launch speed is >= 1.1x")
    shorter: bool = Field(default=False, description="it travels <= 0.9x as far")
    further: bool = Field(default=False, description="it travels >= 1.1x as far")
    reversed: bool = Field(default=False, description="its motion points the other way, visibly")
    moved: Literal["left", "right", "up", "down"] | None = Field(default=None, description="it travels that way, "
                                                                 "3% of the image size at least")
    targets: list[str] | None = Field(default=None, description="the plan acts on exactly these ids")
    undo_to: int | None = Field(default=None, ge=1, description="the motion is exactly turn N's")
    inserted: bool = Field(default=False, description="the plan inserts a new object")
    keeps: str | None = Field(default=None, description="this id still moves visibly (an 'also' kept it)")


class FollowUpTurn(Model):
    text: str = Field(min_length=1, max_length=2000)
    expect: TurnExpect = Field(default_factory=TurnExpect)


class Case(Model):
    id: str = Field(min_length=1, max_length=120)
    scene: str
    text: str | None = ""
    split: Literal["dev", "test"] = "dev"
    kind: Literal["plan", "outcome", "conversation"] = "plan"
    task: Literal["insert", "remove", "control", "unsupported"] | None = None
    targets: list[str] = Field(default_factory=list)
    direction: list[float] | str | None = None
    props: dict[str, dict[str, list[float]]] = Field(default_factory=dict)
    outcome: dict[str, Any] = Field(default_factory=dict, description="label/id/$new -> still | removed | {moved: "
                                    "DIR, min_px} | {falls: px} | {max_drop: px} | {tips: deg} | {lands_on: ID}")
    verdict: Verdict | None = Field(default=None, description="A person's verdict on the motion: right, or "
                                    "THROUGH / FROZEN / NONSENSE / LEFT-FRAME / REFUSED / WRONG-ORDER...")
    appearance: list[str] = Field(default_factory=list, description="Mask and background failures seen (GHOST, SMEAR, "
                                  "BAD-MASK): the next issue's; they do not count against the motion.")
    verdict_note: str = ""
    verdict_commit: str | None = Field(default=None, description="Commit the verdict was judged at.")
    turns: list[FollowUpTurn] = Field(default_factory=list, max_length=3, description="conversation: the "
                                      "follow-ups after ``text``, in order")

    @model_validator(mode="after")
    def _words(self) -> Case:
        if isinstance(self.verdict, list):
            bad = [w for w in self.verdict if w not in FAILURE_WORDS]
            if bad or not self.verdict:
                raise ValueError(f"verdict {self.verdict}: allowed 'right' or a list of {', '.join(FAILURE_WORDS)}")
        if any(w not in FAILURE_WORDS for w in self.appearance):
            raise ValueError(f"appearance {self.appearance}: allowed words {', '.join(FAILURE_WORDS)}")
        if isinstance(self.direction, str) and not self.direction.startswith(("toward:", "away_from:", "spin:")):
            raise ValueError(f"direction {self.direction!r}: allowed [x,y,z], toward:ID, away_from:ID, spin:cw|ccw")
        if (self.kind == "conversation") != bool(self.turns):
            raise ValueError("turns: a conversation case needs 1 to 3 follow-up turns, other kinds none")
        return self


class Corpus(Model):
    version: int = 1
    scenes: dict[str, PhotoScene | DescribedScene]
    cases: list[Case]

    @model_validator(mode="before")
    @classmethod
    def _old_entries(cls, data):
        # tests/data/prompt_corpus.yaml before version 1: ``entries`` without ids or kinds
        if isinstance(data, dict) and "entries" in data and "cases" not in data:
            data = dict(data)
            entries = data.pop("entries") or []
            data["cases"] = [{"id": e.get("id") or f"{e.get('scene')}-{i + 1}", "kind": "plan", **e}
                             for i, e in enumerate(entries)]
        return data

    @model_validator(mode="after")
    def _refs(self) -> Corpus:
        seen: set[str] = set()
        for c in self.cases:
            if c.id in seen:
                raise ValueError(f"cases: duplicate id {c.id!r}")
            seen.add(c.id)
            if c.scene not in self.scenes:
                known = ", ".join(sorted(self.scenes))
                raise ValueError(f"case {c.id!r}: scene {c.scene!r} is not in scenes ({known})")
            if c.kind in ("outcome", "conversation") and not isinstance(self.scenes[c.scene], PhotoScene):
                raise ValueError(f"case {c.id!r}: an {c.kind} case needs a photo scene, {c.scene!r} is described")
        if self.version != 1:
            raise ValueError(f"version {self.version}: this physlayer reads version 1")
        return self


def load_corpus(path: str | Path) -> Corpus:
    """Read and validate a corpus YAML; errors name the file and the field."""
    import yaml

    p = Path(path)
    if not p.is_file():
        raise InputFileError(p, "corpus file not found")
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except yaml.YAMLError as e:
        raise InputFileError(p, f"not valid YAML: {e}") from None
    try:
        return Corpus.model_validate(data)
    except ValidationError as e:
        first = e.errors()[0]
        loc = ".".join(str(x) for x in first["loc"])
        raise UserError(f"{p}: {loc}: {first['msg']} (got {str(first.get('input'))[:80]!r})") from None


def scene_source(spec: PhotoScene | DescribedScene) -> str:
    """real | built | described: how the scorecard reports a scene."""
    if isinstance(spec, DescribedScene):
        return "described"
    return "built" if spec.photo.startswith("built:") else "real"


def load_photo(spec: PhotoScene, base: str | Path):
    """The RGB array of a photo scene (uint8 HxWx3)."""
    try:
        return _load_photo(spec, base)
    except ImportError as e:
        raise UserError(f"photo {spec.photo!r} needs {e.name}: pip install 'physlayer-agent[eval]'") from None


def _load_photo(spec: PhotoScene, base: str | Path):
    import numpy as np

    kind, _, name = spec.photo.partition(":")
    if kind == "skimage" and name:
        import skimage.data as data

        if name in ("motorcycle_left", "stereo_motorcycle"):
            return data.stereo_motorcycle()[0]
        fn = getattr(data, name, None)
        if fn is None:
            raise UserError(f"photo {spec.photo!r}: scikit-image has no data.{name}")
        img = fn()
        return np.dstack([img] * 3) if img.ndim == 2 else img[..., :3]
    if kind == "sklearn" and name:
        from sklearn.datasets import load_sample_image

        return load_sample_image(name)
    if kind == "built" and name:
        from .built_scenes import build

        return build(name).rgb
    from ..perception.io import load_image

    return load_image(Path(base) / spec.photo)


def described_scene(spec: DescribedScene):
    """A Scene from a hand-written description (boxes, depths, layers): plan-only cases."""
    from ..planning.grading import scene_from_spec

    return scene_from_spec({"size": spec.size, "view": spec.view, "focal_px": spec.focal_px,
                            "horizon_row": spec.horizon_row, "supports": spec.supports, "objects": spec.objects})




def analyze_options(spec: PhotoScene):
    """The AnalyzeOptions of a photo scene (its objects and surfaces as the CLI's hints; a
    built scene's own when the corpus names none)."""
    from ..perception import AnalyzeOptions, parse_object_hint
    from ..perception.surfaces import parse_surface_hint

    objects, surfaces = dict(spec.objects), dict(spec.surfaces)
    if spec.photo.startswith("built:"):
        from .built_scenes import build

        built = build(spec.photo.split(":", 1)[1])
        objects = objects or built.object_hints()
        surfaces = surfaces or dict(built.surfaces)
    hints = [parse_object_hint(f"{label}{'' if v.startswith('@') else '='}{v}") for label, v in objects.items()]
    shints = [parse_surface_hint(f"{label}={v}") for label, v in surfaces.items()]
    return AnalyzeOptions(objects=hints, surfaces=shints, view=spec.view, horizon_row=spec.horizon,
                          focal_px=spec.focal_px)
