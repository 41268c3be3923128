"""PhysGen scene folders -> our Scene and AnimationPlan, in a run folder.

PhysGen (Liu et al., ECCV 2024) keeps one folder per scene::

    original.png   photo, RGB            inpaint.png  background without the objects
    mask.png       uint8 segment ids (0 = background, k = object k)
    depth.npy      HxW float32 in [0, 1], smaller = nearer (also found in intermediate/)
    normal.npy     HxWx3 float32 in [-1, 1]     shading.npy  HxW (or HxWx1/3) >= 0
    sim.yaml       gravity, num_steps, animation_frames, size, init_velocity, init_acc,
                   edge_list, obj_info {id: label, mass, density, friction, elasticity,
                   primitive}, optional ground_friction / ground_elasticity

Their simulator is pymunk in pixels, y down, one step of 1/60 s per state, gravity 980 px/s^2
for a side view and 0 for a top view. Its units behave like CGS with 1 px = 1 cm: circle
masses are grams, polygon densities are grams per px^2 of the convex hull.

The conversion, exactly:

- **Scale.** ``px_per_m = 980 / 9.81``, so 980 px/s^2 is 9.81 m/s^2 and a trajectory in
  pixels is the same as PhysGen's. Gravity ``g`` px/s^2 becomes ``g / px_per_m`` m/s^2; 0 is
  a top view (``view = top``, gravity off).
- **Velocities.** ``init_velocity`` px/s / px_per_m -> ``ObjectPhysics.initial_velocity``.
  ``init_acc`` is applied by PhysGen once before the first step as the impulse ``a * m``,
  i.e. a velocity change of exactly ``a``: we add it to the initial velocity (exact and
  independent of the mass, which we may have to rescale; an impulse action would not be).
- **Masses.** circle: ``mass`` g; polygon: ``density * area`` of the convex hull of the
  largest contour (what pymunk's ``Poly`` integrates) in g; then kg = g / 1000. If some mass
  leaves the plan's 0.1-10 kg range, every mass is multiplied by one common factor (the one
  nearest 1 that fits): gravity, contact and friction dynamics are invariant under a common
  mass scale, so the motion is unchanged. Only when the masses span more than 100x are the
  ends clamped, each with a note.
- **Friction / elasticity** are clamped into the paper's ranges (0.1-1.0, 0.1-0.9) with a
  note; the edges' ``ground_friction`` / ``ground_elasticity`` (PhysGen defaults 1 and 0)
  go to each support, within the Support ranges (0-2, 0-1).
- **Edges** -> ``Scene.surfaces`` (kind ``edge``, source ``imported``, radius 0 as PhysGen).
- **Depth** stays relative (``depth_units = relative``): ``1 + d`` so it is > 0 and keeps
  the order; an object's depth is the median under its mask.
- **Normals** are converted from PhysGen's camera frame (x right, y up, z towards the
  viewer) to ours (x right, y down, z away): ``(nx, -ny, -nz)``; the light is fitted from
  them and the shading by least squares (shading = k * (n . l) + c).
- **Layers.** PhysGen simulates every object in one space, so by default all objects share
  layer 0 (``layers="physgen"``); ``layers="depth"`` uses :mod:`physlayer_agent.layering`.
- **Segments not in obj_info** are not simulated by PhysGen: it pastes them back into the
  background, and so do we.
- **Simulation.** steps = num_steps, dt = 1/60, frames = animation_frames, size = max(size).
  PhysGen takes one pymunk step per state; we keep 8 sub-steps per step by default
  (``substeps=1`` reproduces PhysGen's integrator): they only remove integration error --
  semi-implicit Euler's g*dt*t/2 lag (1.7% of the fall after 1 s at one step) and the
  several-pixel sinking into edges that our penetration check rejects. The plan is a
  ``control`` plan whose targets are the objects with an initial velocity or acceleration
  (all objects when none has one).
- **Pixels.** pixel centres at integer coordinates (as in PhysGen and OpenCV): a centroid
  is the mean of the mask's pixel indices, a box is tight with exclusive x1, y1.
- **Ids.** labels slugged and made unique (``white cuboid`` x2 -> ``white_cuboid``,
  ``white_cuboid_2``); the PhysGen id -> our id map is in the plan's rationale and, in full,
  in ``physgen_import.json``.

Everything is read and checked before the first byte is written; a bad or missing file is an
:class:`~physlayer_agent.errors.InputFileError` naming the file and the field.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputFileError, UserError
from .schema.plan import ELASTICITY_RANGE, FRICTION_RANGE, MASS_RANGE, MAX_SPEED

__all__ = [
    "PX_PER_M",
    "PHYSGEN_DT",
    "LAYER_MODES",
    "PhysGenObject",
    "SimConfig",
    "PhysGenScene",
    "Conversion",
    "read_sim_yaml",
    "read_scene",
    "convert",
    "write_run",
    "import_physgen",
    "fit_masses",
    "hull_area",
    "ImportResult",
]

PX_PER_M = 980.0 / 9.81  # PhysGen's 980 px/s^2 is Earth gravity
PHYSGEN_DT = 1.0 / 60.0
GROUND_FRICTION_DEFAULT = 1.0  # PhysGen's defaults when sim.yaml does not say
GROUND_ELASTICITY_DEFAULT = 0.0
LAYER_MODES = ("physgen", "depth")
DEFAULT_SUBSTEPS = 8
STAGE = "import-physgen"
REQUIRED_FILES = ("original.png", "inpaint.png", "mask.png", "sim.yaml")
PRIMITIVES = ("circle", "polygon")

Progress = Callable[[str, float, str], None]


# -- sim.yaml ------------------------------------------------------------------------------
@dataclass(frozen=True)
class PhysGenObject:
    pg_id: int
    label: str
    primitive: str  # circle | polygon
    mass: float | None  # g, circles
    density: float | None  # g / px^2, polygons
    friction: float
    elasticity: float


@dataclass(frozen=True)
class SimConfig:
    gravity: float  # px/s^2, down the image
    num_steps: int
    animation_frames: int
    size: tuple[int, int] | None
    init_velocity: dict[int, tuple[float, float]]
    init_acc: dict[int, tuple[float, float]]
    edge_list: list[tuple[tuple[float, float], tuple[float, float]]]
    obj_info: dict[int, PhysGenObject]
    ground_friction: float
    ground_elasticity: float
    cat: str | None = None


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _num(path: Path, where: str, v: Any, lo: float | None = None, hi: float | None = None, lo_open: bool = False) -> float:
    rng = f"{'>' if lo_open else '>='} {lo}" if hi is None else f"{lo} to {hi}"
    if not _is_num(v):
        raise InputFileError(path, f"{where} must be a finite number ({rng}), got {v!r}")
    if lo is not None and (v <= lo if lo_open else v < lo) or hi is not None and v > hi:
        raise InputFileError(path, f"{where} = {v!r} is out of range; allowed: {rng}")
    return float(v)


def _int(path: Path, where: str, v: Any, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not (isinstance(v, int) or isinstance(v, float) and v.is_integer()):
        raise InputFileError(path, f"{where} must be an integer from {lo} to {hi}, got {v!r}")
    if not lo <= int(v) <= hi:
        raise InputFileError(path, f"{where} = {v!r} is out of range; allowed: {lo} to {hi}")
    return int(v)


def _obj_id(path: Path, where: str, key: Any) -> int:
    if isinstance(key, str) and key.strip().isdigit():
        key = int(key)
    if isinstance(key, bool) or not isinstance(key, int) or not 1 <= key <= 255:
        raise InputFileError(path, f"{where}: key {key!r} is not a segment id of mask.png (an integer 1 to 255)")
    return key


def _vec2(path: Path, where: str, v: Any) -> tuple[float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 2 or not all(_is_num(c) for c in v):
        raise InputFileError(path, f"{where} must be a pair of finite numbers [x, y], got {v!r}")
    return float(v[0]), float(v[1])


def _per_object(path: Path, name: str, raw: Any, ids: set[int]) -> dict[int, tuple[float, float]]:
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise InputFileError(path, f"{name} must be a mapping {{id: [x, y]}} (or empty), got {type(raw).__name__}")
    out: dict[int, tuple[float, float]] = {}
    for key, val in raw.items():
        oid = _obj_id(path, name, key)
        if oid not in ids:
            raise InputFileError(path, f"{name}.{key}: no object {oid} in obj_info (ids: {', '.join(map(str, sorted(ids)))})")
        out[oid] = _vec2(path, f"{name}.{key}", val)
    return out


def read_sim_yaml(path: str | Path) -> SimConfig:
    """Read and check a PhysGen ``sim.yaml``; every problem names the field and what is allowed."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise InputFileError(path, "no such file; a PhysGen scene folder needs sim.yaml")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise InputFileError(path, "cannot be read as UTF-8 text") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1} column {mark.column + 1}" if mark is not None else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise InputFileError(path, f"is not valid YAML: {problem}{where}") from None
    if not isinstance(data, dict):
        raise InputFileError(path, f"must be a YAML mapping of settings (gravity, num_steps, obj_info, ...), got {type(data).__name__}")

    for key in ("gravity", "num_steps", "obj_info"):
        if key not in data or data[key] is None:
            raise InputFileError(path, f"{key} is missing; PhysGen's sim.yaml needs gravity, num_steps and obj_info")
    gravity = _num(path, "gravity", data["gravity"], 0.0, 100.0 * PX_PER_M)
    num_steps = _int(path, "num_steps", data["num_steps"], 2, 20000)
    raw_frames = data.get("animation_frames")
    # PhysGen samples animation_frames states (default 16) out of num_steps.
    frames = _int(path, "animation_frames (at most num_steps)", 16 if raw_frames is None else raw_frames, 2, num_steps)

    size_raw = data.get("size")
    size: tuple[int, int] | None
    if size_raw is None:
        size = None
    elif isinstance(size_raw, (list, tuple)) and len(size_raw) == 2:
        size = (_int(path, "size[0]", size_raw[0], 16, 4096), _int(path, "size[1]", size_raw[1], 16, 4096))
    else:
        s = _int(path, "size", size_raw, 16, 4096)
        size = (s, s)

    info_raw = data["obj_info"]
    if not isinstance(info_raw, dict) or not info_raw:
        raise InputFileError(path, "obj_info must be a non-empty mapping {id: {label, mass, density, friction, elasticity, primitive}}")
    obj_info: dict[int, PhysGenObject] = {}
    for key, spec in info_raw.items():
        oid = _obj_id(path, "obj_info", key)
        where = f"obj_info.{key}"
        if oid in obj_info:
            raise InputFileError(path, f"{where}: object {oid} is listed twice")
        if not isinstance(spec, dict):
            raise InputFileError(path, f"{where} must be a mapping with label, primitive, mass or density, friction, elasticity; got {spec!r}")
        prim = spec.get("primitive")
        if prim not in PRIMITIVES:
            raise InputFileError(path, f"{where}.primitive = {prim!r}; allowed: circle, polygon")
        label = spec.get("label")
        if label is None or (isinstance(label, str) and not label.strip()):
            label = f"object {oid}"
        if not isinstance(label, (str, int, float)):
            raise InputFileError(path, f"{where}.label must be text, got {label!r}")
        mass = density = None
        if prim == "circle":
            mass = _num(path, f"{where}.mass (g, required for a circle)", spec.get("mass"), 0.0, lo_open=True)
        else:
            density = _num(path, f"{where}.density (g/px^2, required for a polygon)", spec.get("density"), 0.0, lo_open=True)
        friction = _num(path, f"{where}.friction", spec.get("friction"), 0.0)
        elasticity = _num(path, f"{where}.elasticity", spec.get("elasticity"), 0.0)
        obj_info[oid] = PhysGenObject(oid, str(label).strip(), prim, mass, density, friction, elasticity)

    ids = set(obj_info)
    init_velocity = _per_object(path, "init_velocity", data.get("init_velocity"), ids)
    init_acc = _per_object(path, "init_acc", data.get("init_acc"), ids)

    edges_raw = data.get("edge_list")
    edges: list[tuple[tuple[float, float], tuple[float, float]]] = []
    if edges_raw is not None:
        if not isinstance(edges_raw, list):
            raise InputFileError(path, f"edge_list must be a list of segments [[x1, y1], [x2, y2]], got {type(edges_raw).__name__}")
        for i, e in enumerate(edges_raw):
            if not isinstance(e, (list, tuple)) or len(e) != 2:
                raise InputFileError(path, f"edge_list[{i}] must be a segment [[x1, y1], [x2, y2]], got {e!r}")
            a, b = _vec2(path, f"edge_list[{i}][0]", e[0]), _vec2(path, f"edge_list[{i}][1]", e[1])
            if a == b:
                raise InputFileError(path, f"edge_list[{i}] has zero length ({a} to {b})")
            edges.append((a, b))

    gf = data.get("ground_friction")
    ge = data.get("ground_elasticity")
    cat = data.get("cat")
    return SimConfig(
        gravity=gravity,
        num_steps=num_steps,
        animation_frames=frames,
        size=size,
        init_velocity=init_velocity,
        init_acc=init_acc,
        edge_list=edges,
        obj_info=obj_info,
        ground_friction=GROUND_FRICTION_DEFAULT if gf is None else _num(path, "ground_friction", gf, 0.0),
        ground_elasticity=GROUND_ELASTICITY_DEFAULT if ge is None else _num(path, "ground_elasticity", ge, 0.0),
        cat=str(cat) if cat is not None else None,
    )


# -- the folder -----------------------------------------------------------------------------
@dataclass
class PhysGenScene:
    folder: Path
    original: np.ndarray  # HxWx3 uint8 RGB
    inpaint: np.ndarray  # HxWx3 uint8 RGB
    mask: np.ndarray  # HxW uint8 ids
    depth: np.ndarray | None  # HxW float32 in [0, 1], smaller = nearer
    normal: np.ndarray | None  # HxWx3 float32, PhysGen's frame
    shading: np.ndarray | None  # HxW or HxWx3 float32 >= 0
    sim: SimConfig
    files: dict[str, str] = field(default_factory=dict)  # role -> path read
    notes: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        return self.sim.cat or self.folder.name


def _read_rgb(path: Path, hw: tuple[int, int] | None, ref: str) -> np.ndarray:
    import cv2

    if not path.is_file():
        raise InputFileError(path, "no such file; a PhysGen scene folder needs " + ", ".join(REQUIRED_FILES))
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise InputFileError(path, "cannot be decoded as an image (expected an RGB PNG)")
    if img.dtype == np.uint16:
        img = (img >> 8).astype(np.uint8)
    if img.dtype != np.uint8:
        raise InputFileError(path, f"pixel type {img.dtype} is not supported; expected 8-bit RGB")
    if img.ndim == 2:
        img = cv2.cvtColor(img, cv2.COLOR_GRAY2RGB)
    elif img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_BGRA2RGB)
    else:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2RGB)
    if hw is not None and img.shape[:2] != hw:
        raise InputFileError(path, f"size {img.shape[1]}x{img.shape[0]} does not match {ref} {hw[1]}x{hw[0]}")
    return np.ascontiguousarray(img)


def _read_mask(path: Path, hw: tuple[int, int]) -> np.ndarray:
    import cv2

    if not path.is_file():
        raise InputFileError(path, "no such file; a PhysGen scene folder needs " + ", ".join(REQUIRED_FILES))
    m = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if m is None:
        raise InputFileError(path, "cannot be decoded as an image (expected a uint8 PNG of segment ids)")
    if m.ndim == 3:  # PhysGen reads one channel; a grey mask saved as RGB(A) has equal channels
        if any(not np.array_equal(m[:, :, 0], m[:, :, c]) for c in range(1, min(3, m.shape[2]))):
            raise InputFileError(path, "has colour channels that differ; expected one channel of segment ids (0 = background)")
        m = m[:, :, 0]
    if m.dtype != np.uint8:
        raise InputFileError(path, f"pixel type {m.dtype}; expected uint8 segment ids (0 = background)")
    if m.shape != hw:
        raise InputFileError(path, f"shape {m.shape[1]}x{m.shape[0]} does not match original.png {hw[1]}x{hw[0]}")
    return m


def _read_npy(path: Path, what: str) -> np.ndarray:
    try:
        arr = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as e:
        raise InputFileError(path, f"cannot be read as a .npy array ({e.__class__.__name__}: {str(e)[:80]}); expected {what}") from None
    if not isinstance(arr, np.ndarray) or arr.dtype.kind not in "fiu":
        raise InputFileError(path, f"holds {getattr(arr, 'dtype', type(arr))} data; expected {what}")
    arr = arr.astype(np.float32)
    if not np.isfinite(arr).all():
        raise InputFileError(path, f"contains NaN or infinite values; expected {what}")
    return arr


def _squeeze_hw(arr: np.ndarray, path: Path, hw: tuple[int, int], what: str) -> np.ndarray:
    if arr.ndim == 3 and arr.shape[0] == 1:
        arr = arr[0]
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = arr[:, :, 0]
    if arr.shape[:2] != hw or arr.ndim != 2:
        raise InputFileError(path, f"shape {arr.shape} does not match original.png; expected {what} of shape {hw}")
    return arr


def read_scene(folder: str | Path) -> PhysGenScene:
    """Read and check every file of a PhysGen scene folder (nothing is written)."""
    folder = Path(folder)
    if not folder.exists():
        raise InputFileError(folder, "no such folder; give a PhysGen scene folder (original.png, mask.png, sim.yaml, ...)")
    if not folder.is_dir():
        raise InputFileError(folder, "is not a folder; give a PhysGen scene folder (original.png, mask.png, sim.yaml, ...)")
    notes: list[str] = []
    files: dict[str, str] = {}
    sim = read_sim_yaml(folder / "sim.yaml")
    files["sim"] = str(folder / "sim.yaml")
    original = _read_rgb(folder / "original.png", None, "")
    hw = original.shape[:2]
    files["original"] = str(folder / "original.png")
    inpaint = _read_rgb(folder / "inpaint.png", hw, "original.png")
    files["inpaint"] = str(folder / "inpaint.png")
    mask = _read_mask(folder / "mask.png", hw)
    files["mask"] = str(folder / "mask.png")

    present = set(int(v) for v in np.unique(mask)) - {0}
    for oid in sim.obj_info:
        if oid not in present:
            raise InputFileError(folder / "mask.png", f"has no pixel with value {oid}, but sim.yaml obj_info lists object {oid} "
                                 f"(values present: {', '.join(map(str, sorted(present))) or 'none'})")

    depth = None
    for cand in (folder / "depth.npy", folder / "intermediate" / "depth.npy"):
        if cand.is_file():
            d = _squeeze_hw(_read_npy(cand, "relative depth HxW in [0, 1]"), cand, hw, "relative depth HxW in [0, 1]")
            if d.min() < -1e-3 or d.max() > 1 + 1e-3:
                raise InputFileError(cand, f"values {d.min():.4g} to {d.max():.4g}; PhysGen depth must lie in [0, 1] (smaller = nearer)")
            depth = np.clip(d, 0.0, 1.0)
            files["depth"] = str(cand)
            break
    if depth is None:
        notes.append("no depth.npy: every object gets depth 1 (relative)")

    normal = None
    p = folder / "normal.npy"
    if p.is_file():
        n = _read_npy(p, "normals HxWx3 in [-1, 1]")
        if n.shape != (*hw, 3):
            raise InputFileError(p, f"shape {n.shape} does not match original.png; expected normals of shape {(*hw, 3)}")
        if np.abs(n).max() > 1 + 1e-3:
            raise InputFileError(p, f"values up to {np.abs(n).max():.4g}; normals must lie in [-1, 1]")
        normal = n
        files["normal"] = str(p)
    else:
        notes.append("no normal.npy: normals and the light fit are skipped")

    shading = None
    p = folder / "shading.npy"
    if p.is_file():
        s = _read_npy(p, "shading HxW >= 0")
        if s.ndim == 3 and s.shape[0] == 1:
            s = s[0]
        if s.ndim == 3 and s.shape[2] in (1, 3) and s.shape[:2] == hw:
            s = s[:, :, 0] if s.shape[2] == 1 else s
        elif s.shape != hw:
            raise InputFileError(p, f"shape {s.shape} does not match original.png; expected shading of shape {hw} (or {(*hw, 3)})")
        if s.min() < 0:
            raise InputFileError(p, f"has negative values (min {s.min():.4g}); shading must be >= 0")
        shading = s
        files["shading"] = str(p)
    else:
        notes.append("no shading.npy: albedo and shading are not written")
    return PhysGenScene(folder, original, inpaint, mask, depth, normal, shading, sim, files, notes)


# -- conversion -----------------------------------------------------------------------------
def _unique_ids(labels: list[str]) -> list[str]:
    from .perception.describe import unique_id

    taken: set[str] = set()
    return [unique_id(label, taken) for label in labels]


def hull_area(mask: np.ndarray) -> float:
    """Area (px^2) of the convex hull of the largest contour: what PhysGen's pymunk Poly gets."""
    import cv2

    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return 0.0
    largest = max(contours, key=cv2.contourArea)
    return float(cv2.contourArea(cv2.convexHull(largest)))


def fit_masses(kg: dict[str, float]) -> tuple[dict[str, float], float, list[str]]:
    """Bring masses into MASS_RANGE by one common factor (motion-preserving), clamping only if needed.

    Returns (fitted masses, the factor, notes).

    >>> fit_masses({"a": 0.02, "b": 0.5})[0]
    {'a': 0.1, 'b': 2.5}
    """
    lo, hi = MASS_RANGE
    notes: list[str] = []
    if not kg:
        return {}, 1.0, notes
    mmin, mmax = min(kg.values()), max(kg.values())
    if lo <= mmin and mmax <= hi:
        return dict(kg), 1.0, notes
    if mmax / mmin <= hi / lo:
        factor = min(max(1.0, lo / mmin), hi / mmax)
        notes.append(f"masses multiplied by {factor:.4g} to fit {lo}-{hi} kg; one common factor leaves the motion unchanged")
        return {k: min(max(v * factor, lo), hi) for k, v in kg.items()}, factor, notes
    factor = math.sqrt(lo * hi / (mmin * mmax))
    out: dict[str, float] = {}
    for k, v in kg.items():
        s = v * factor
        out[k] = min(max(s, lo), hi)
        if out[k] != s:
            notes.append(f"mass of {k}: {v:.4g} kg x {factor:.4g} = {s:.4g} kg clamped to {out[k]:.4g} kg (masses span more than {hi / lo:.0f}x)")
    notes.insert(0, f"masses multiplied by {factor:.4g} (centred in {lo}-{hi} kg); the ends are clamped, so mass ratios change")
    return out, factor, notes


def _clamp_note(notes: list[str], what: str, value: float, rng: tuple[float, float]) -> float:
    c = min(max(value, rng[0]), rng[1])
    if c != value:
        notes.append(f"{what} {value:g} clamped to {c:g} (allowed {rng[0]}-{rng[1]})")
    return c


def _physgen_normals_to_ours(n: np.ndarray) -> np.ndarray:
    out = np.stack([n[..., 0], -n[..., 1], -n[..., 2]], axis=-1).astype(np.float32)
    norm = np.linalg.norm(out, axis=-1, keepdims=True)
    facing = np.zeros_like(out)
    facing[..., 2] = -1.0  # a zero normal becomes one facing the camera
    return np.where(norm > 1e-6, out / np.maximum(norm, 1e-6), facing).astype(np.float32)


def _fit_light(normals: np.ndarray, shading: np.ndarray, image: np.ndarray, background: np.ndarray, notes: list[str]):
    """Least squares shading = k * (n . l) + c over background pixels (shading is linear in l, c)."""
    from .schema.common import Vec3
    from .schema.scene import Light

    grey = image.astype(np.float32).mean(axis=-1) / 255.0
    valid = background & (grey > 0.05) & (grey < 0.95)
    step = max(1, int(math.sqrt(valid.size / 40000)))
    sub = np.zeros_like(valid)
    sub[::step, ::step] = True
    valid &= sub
    if valid.sum() < 16:
        notes.append("light: too few background pixels to fit; default light kept")
        return Light()
    a = np.concatenate([normals[valid], np.ones((int(valid.sum()), 1), np.float32)], axis=1).astype(np.float64)
    b = shading[valid].astype(np.float64)
    coef, *_ = np.linalg.lstsq(a, b, rcond=None)
    k = float(np.linalg.norm(coef[:3]))
    if k < 1e-6:
        notes.append("light: shading does not vary with the normals; default light kept")
        return Light()
    resid = float(np.sqrt(np.mean((a @ coef - b) ** 2)))
    d = coef[:3] / k
    ambient = _clamp_note(notes, "light ambient", float(coef[3]), (0.0, 1.0))
    intensity = _clamp_note(notes, "light intensity", k, (0.0, 10.0))
    return Light(direction=Vec3(x=float(d[0]), y=float(d[1]), z=float(d[2])), ambient=ambient, intensity=intensity, residual=resid)


def _shape_word(prim: str, box) -> str:
    if prim == "circle":
        return "round"
    aspect = box.height / max(box.width, 1e-6)
    return "tall" if aspect > 1.5 else "flat" if aspect < 0.5 else "box"


@dataclass
class Conversion:
    """Everything the run folder will hold, computed and validated in memory."""

    scene: Any  # Scene
    plan: Any  # AnimationPlan
    masks: dict[str, np.ndarray]  # our id -> HxW uint8 0/255
    image: np.ndarray
    background: np.ndarray
    depth: np.ndarray  # HxW float32, relative, > 0
    normals: np.ndarray | None
    shading: np.ndarray | None
    albedo: np.ndarray | None
    id_map: dict[int, str]  # PhysGen id -> our id
    notes: list[str]
    report: dict[str, Any]


def convert(pg: PhysGenScene, layers: str = "physgen", substeps: int = DEFAULT_SUBSTEPS) -> Conversion:
    """Convert a read PhysGen scene to a Scene, an AnimationPlan and their arrays (no I/O)."""
    from pydantic import ValidationError

    from .layering import assign_layers
    from .materials import guess_material
    from .schema.common import Box, Segment, Vec2, Vec3
    from .schema.plan import AnimationPlan, ControlSpec, ObjectPhysics, SimSettings, TaskType
    from .schema.scene import (
        Camera,
        ImageInfo,
        Light,
        Scene,
        SceneFiles,
        SceneObject,
        SupportKind,
        Surface,
        SurfaceSource,
        View,
    )
    from .schema.validate import pydantic_problems

    if layers not in LAYER_MODES:
        raise UserError(f"layers = {layers!r}; allowed: {', '.join(LAYER_MODES)}")
    if isinstance(substeps, bool) or not isinstance(substeps, int) or not 1 <= substeps <= 64:
        raise UserError(f"substeps = {substeps!r}; allowed: an integer from 1 to 64")
    sim, sim_path = pg.sim, pg.folder / "sim.yaml"
    h, w = pg.mask.shape
    notes = list(pg.notes)
    pg_ids = list(sim.obj_info)
    ids = _unique_ids([sim.obj_info[k].label for k in pg_ids])
    id_map = dict(zip(pg_ids, ids))

    # Segments PhysGen does not simulate go back into the background, as PhysGen does it.
    background = pg.inpaint.copy()
    static = sorted(set(int(v) for v in np.unique(pg.mask)) - {0} - set(pg_ids))
    if static:
        keep = np.isin(pg.mask, static)
        background[keep] = pg.original[keep]
        notes.append(f"mask segments {', '.join(map(str, static))} are not in obj_info: kept in the background, not simulated (as in PhysGen)")

    depth = (1.0 + pg.depth).astype(np.float32) if pg.depth is not None else np.ones((h, w), np.float32)

    masks: dict[str, np.ndarray] = {}
    objects: list[dict[str, Any]] = []
    grams: dict[str, float] = {}
    mass_source: dict[str, str] = {}
    for pid, oid in id_map.items():
        info = sim.obj_info[pid]
        m = pg.mask == pid
        ys, xs = np.nonzero(m)
        box = Box(x0=float(xs.min()), y0=float(ys.min()), x1=float(xs.max() + 1), y1=float(ys.max() + 1))
        if info.primitive == "circle":
            grams[oid] = float(info.mass)
            mass_source[oid] = f"mass {info.mass:g} g"
        else:
            area = hull_area(m)
            if area <= 0:
                raise InputFileError(pg.folder / "mask.png", f"segment {pid} ({info.label}) has no area for a polygon (a line or a single pixel)")
            grams[oid] = float(info.density) * area
            mass_source[oid] = f"density {info.density:g} g/px^2 x hull area {area:.0f} px^2"
        masks[oid] = (m * 255).astype(np.uint8)
        objects.append(dict(
            id=oid, label=info.label, box=box, mask=f"masks/{oid}.png", area_px=int(m.sum()),
            centroid=Vec2(x=float(xs.mean()), y=float(ys.mean())),
            depth=float(np.median(depth[m])), depth_source="imported", contact_row=float(ys.max()),
            movable=True, material=guess_material(info.label), shape=_shape_word(info.primitive, box),
            source="imported",
        ))

    # Layers: one shared layer reproduces PhysGen (everything collides with everything).
    depths = {o["id"]: o["depth"] for o in objects}
    layer_list = assign_layers(depths, n_layers=1 if layers == "physgen" else None)
    layer_of = {oid: lay.index for lay in layer_list for oid in lay.object_ids}
    for o in objects:
        o["layer"] = layer_of[o["id"]]

    # Physics per object.
    kg, factor, mass_notes = fit_masses({k: v / 1000.0 for k, v in grams.items()})
    notes.extend(mass_notes)
    physics: list[ObjectPhysics] = []
    moving: list[str] = []
    velocities: dict[str, list[float]] = {}
    for pid, oid in id_map.items():
        info = sim.obj_info[pid]
        vx, vy = sim.init_velocity.get(pid, (0.0, 0.0))
        ax, ay = sim.init_acc.get(pid, (0.0, 0.0))
        v = (vx + ax, vy + ay)  # init_acc is a one-off impulse a*m: a velocity change of a
        if v != (0.0, 0.0) or pid in sim.init_velocity or pid in sim.init_acc:
            moving.append(oid)
        for axis, comp in zip("xy", v):
            if abs(comp / PX_PER_M) > MAX_SPEED:
                field_name = "init_velocity" if pid in sim.init_velocity else "init_acc"
                raise InputFileError(sim_path, f"{field_name}.{pid}: {axis} speed {comp:g} px/s is {comp / PX_PER_M:.4g} m/s; "
                                     f"allowed: within +-{MAX_SPEED:g} m/s ({MAX_SPEED * PX_PER_M:.0f} px/s, init_velocity + init_acc)")
        velocities[oid] = [v[0], v[1]]
        physics.append(ObjectPhysics(
            object_id=oid,
            mass_kg=kg[oid],
            friction=_clamp_note(notes, f"{oid} friction", info.friction, FRICTION_RANGE),
            elasticity=_clamp_note(notes, f"{oid} elasticity", info.elasticity, ELASTICITY_RANGE),
            material=guess_material(info.label),
            initial_velocity=Vec3(x=v[0] / PX_PER_M, y=v[1] / PX_PER_M, z=0.0),
        ))

    supports = []
    sf = _clamp_note(notes, "ground_friction", sim.ground_friction, (0.0, 2.0))
    se = _clamp_note(notes, "ground_elasticity", sim.ground_elasticity, (0.0, 1.0))
    for i, (a, b) in enumerate(sim.edge_list):
        supports.append(Surface(
            id=f"edge_{i}", kind=SupportKind.edge,
            segment=Segment(a=Vec2(x=a[0], y=a[1]), b=Vec2(x=b[0], y=b[1]), radius=0.0),
            friction=sf, elasticity=se, source=SurfaceSource.imported,
        ))

    # Intrinsics.
    normals = _physgen_normals_to_ours(pg.normal) if pg.normal is not None else None
    shading = albedo = None
    light = Light()
    if pg.shading is not None:
        sh = pg.shading if pg.shading.ndim == 3 else pg.shading[..., None]
        albedo = np.clip(pg.original.astype(np.float32) / 255.0 / np.maximum(sh, 1e-3), 0.0, 1.0)
        albedo = np.round(albedo * 255).astype(np.uint8)
        shading = (pg.shading.mean(axis=-1) if pg.shading.ndim == 3 else pg.shading).astype(np.float32)
        if normals is not None:
            light = _fit_light(normals, shading, pg.original, pg.mask == 0, notes)

    gravity_on = sim.gravity > 0
    sim_size = max(sim.size) if sim.size else None
    if sim.size and (sim.size[0], sim.size[1]) not in ((w, h), (h, w)):
        notes.append(f"sim.yaml size {list(sim.size)} differs from the photo {w}x{h}; the video uses the longest side {sim_size}")
    mapping = ", ".join(f"{p}->{o}" for p, o in id_map.items())
    targets = moving or list(ids)
    rationale = (
        f"Imported from PhysGen scene '{pg.name}'. PhysGen ids -> ours: {mapping}. "
        f"Units: {PX_PER_M:.4g} px/m so {sim.gravity:g} px/s^2 = {sim.gravity / PX_PER_M:.4g} m/s^2; "
        "init_velocity + init_acc (a one-off velocity change) / px_per_m -> initial_velocity; "
        "masses g -> kg" + (f" x {factor:.4g}" if factor != 1.0 else "") + ". "
        + (" ".join(notes[-6:]) if notes else "")
    )
    if len(rationale) > 4000:
        rationale = rationale[:3997] + "..."

    try:
        scene = Scene(
            image=ImageInfo(path="image.png", width=w, height=h, source=pg.files.get("original")),
            view=View.side if gravity_on else View.top,
            camera=Camera(focal_px=max(w, h) / (2 * math.tan(math.radians(30))), focal_source="fov", fov_deg=60.0,
                          horizon_row=h / 2.0, horizon_source="default"),
            depth_units="relative",
            depth_source="imported",
            objects=[SceneObject(**o) for o in objects],
            surfaces=supports,
            layers=layer_list,
            light=light,
            files=SceneFiles(depth="depth.npy", background="background.png",
                             normals="normals.npy" if normals is not None else None,
                             albedo="albedo.png" if albedo is not None else None,
                             shading="shading.npy" if shading is not None else None, sheet=None),
        )
        plan = AnimationPlan(
            instruction=f"PhysGen scene '{pg.name}' as configured in its sim.yaml",
            task_type=TaskType.control,
            targets=targets[:64],
            objects=physics,
            control=ControlSpec(actions=[]),
            simulation=SimSettings(
                steps=sim.num_steps, dt=PHYSGEN_DT, substeps=substeps, frames=sim.animation_frames, size=sim_size,
                gravity=gravity_on, gravity_m_s2=sim.gravity / PX_PER_M, px_per_m=PX_PER_M,
                bounds=False, allow_leave_frame=True,
            ),
            rationale=rationale,
        )
    except ValidationError as e:
        probs = "; ".join(str(p) for p in pydantic_problems(e)[:5])
        raise InputFileError(sim_path, f"converts to an invalid scene or plan: {probs}") from None

    report = {
        "source": str(pg.folder),
        "scene": pg.name,
        "files": pg.files,
        "px_per_m": PX_PER_M,
        "gravity_px_s2": sim.gravity,
        "dt": PHYSGEN_DT,
        "substeps": substeps,
        "layers": layers,
        "ids": {str(p): o for p, o in id_map.items()},
        "objects": {
            o: {
                "physgen_id": p,
                "primitive": sim.obj_info[p].primitive,
                "mass_from": mass_source[o],
                "mass_g": grams[o],
                "mass_kg": kg[o],
                "velocity_px_s": velocities[o],
            }
            for p, o in id_map.items()
        },
        "mass_factor": factor,
        "static_segments": static,
        "notes": notes,
    }
    return Conversion(scene, plan, masks, pg.original, background, depth, normals, shading, albedo, id_map, notes, report)


def write_run(conv: Conversion, out: Any) -> Any:
    """Write a conversion into a run folder (``RunDir`` or path); every file atomically."""
    from .rundir import RunDir

    run = out if isinstance(out, RunDir) else RunDir(out)
    for oid, m in conv.masks.items():
        run.write_image(f"masks/{oid}.png", m, stage=STAGE)
    run.write_npy("depth.npy", conv.depth, stage=STAGE)
    if conv.normals is not None:
        run.write_npy("normals.npy", conv.normals, stage=STAGE)
    if conv.shading is not None:
        run.write_npy("shading.npy", conv.shading, stage=STAGE)
        run.write_image("albedo.png", conv.albedo, stage=STAGE)
    run.write_image("image.png", conv.image, stage=STAGE)
    run.write_image("background.png", conv.background, stage=STAGE)
    run.write_json("physgen_import.json", conv.report, stage=STAGE)
    # The models last: a folder with scene.json and plan.json is complete.
    run.write_json("scene.json", conv.scene, stage=STAGE)
    run.write_json("plan.json", conv.plan, stage=STAGE)
    return run


@dataclass
class ImportResult:
    run: Any  # RunDir
    scene: Any  # Scene
    plan: Any  # AnimationPlan
    id_map: dict[int, str]
    notes: list[str]


def import_physgen(scene_dir: str | Path, out: Any, layers: str = "physgen", substeps: int = DEFAULT_SUBSTEPS,
                   progress: Progress | None = None) -> ImportResult:
    """Read, check and convert a PhysGen scene folder, then write it as a run folder.

    Nothing is written (not even the folder) unless every input is valid.
    """
    if progress:
        progress(STAGE, 0.0, f"reading {scene_dir}")
    pg = read_scene(scene_dir)
    if progress:
        progress(STAGE, 0.4, "converting")
    conv = convert(pg, layers=layers, substeps=substeps)
    if progress:
        progress(STAGE, 0.7, "writing the run folder")
    run = write_run(conv, out)
    if progress:
        progress(STAGE, 1.0, f"wrote {run.path}")
    return ImportResult(run, conv.scene, conv.plan, conv.id_map, conv.notes)
