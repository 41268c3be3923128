"""Reading a PhysGen scene folder: sim.yaml and the images and arrays, every field checked.

PhysGen (Liu et al., ECCV 2024) keeps one folder per scene::

    original.png   photo, RGB            inpaint.png  background without the objects
    mask.png       uint8 segment ids (0 = background, k = object k)
    depth.npy      HxW float32 in [0, 1], smaller = nearer (also found in intermediate/)
    normal.npy     HxWx3 float32 in [-1, 1]     shading.npy  HxW (or HxWx1/3) >= 0
    sim.yaml       gravity, num_steps, animation_frames, size, init_velocity, init_acc,
                   edge_list, obj_info {id: label, mass, density, friction, elasticity,
                   primitive}, optional ground_friction / ground_elasticity

A bad or missing file is an :class:`~physlayer_agent.errors.InputFileError` naming the file
and the field; nothing here writes anything.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputFileError

__all__ = ["PX_PER_M", "PhysGenObject", "SimConfig", "PhysGenScene", "read_sim_yaml", "read_scene", "REQUIRED_FILES"]

PX_PER_M = 980.0 / 9.81  # PhysGen's 980 px/s^2 is Earth gravity
GROUND_FRICTION_DEFAULT = 1.0  # PhysGen's defaults when sim.yaml does not say
GROUND_ELASTICITY_DEFAULT = 0.0
REQUIRED_FILES = ("original.png", "inpaint.png", "mask.png", "sim.yaml")
PRIMITIVES = ("circle", "polygon")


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


def _num(
    path: Path, where: str, v: Any, lo: float | None = None, hi: float | None = None, lo_open: bool = False
) -> float:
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
            raise InputFileError(
                path, f"{name}.{key}: no object {oid} in obj_info (ids: {', '.join(map(str, sorted(ids)))})"
            )
        out[oid] = _vec2(path, f"{name}.{key}", val)
    return out


def _load_yaml(path: Path) -> dict:
    import yaml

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
        raise InputFileError(
            path, f"must be a YAML mapping of settings (gravity, num_steps, obj_info, ...), got {type(data).__name__}"
        )
    for key in ("gravity", "num_steps", "obj_info"):
        if key not in data or data[key] is None:
            raise InputFileError(path, f"{key} is missing; PhysGen's sim.yaml needs gravity, num_steps and obj_info")
    return data


def _size(path: Path, size_raw: Any) -> tuple[int, int] | None:
    if size_raw is None:
        return None
    if isinstance(size_raw, (list, tuple)) and len(size_raw) == 2:
        return (_int(path, "size[0]", size_raw[0], 16, 4096), _int(path, "size[1]", size_raw[1], 16, 4096))
    s = _int(path, "size", size_raw, 16, 4096)
    return (s, s)


def _one_object(path: Path, key: Any, oid: int, spec: Any) -> PhysGenObject:
    where = f"obj_info.{key}"
    if not isinstance(spec, dict):
        raise InputFileError(
            path,
            f"{where} must be a mapping with label, primitive, mass or density, friction, elasticity; got {spec!r}",
        )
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
        density = _num(
            path, f"{where}.density (g/px^2, required for a polygon)", spec.get("density"), 0.0, lo_open=True
        )
    friction = _num(path, f"{where}.friction", spec.get("friction"), 0.0)
    elasticity = _num(path, f"{where}.elasticity", spec.get("elasticity"), 0.0)
    return PhysGenObject(oid, str(label).strip(), prim, mass, density, friction, elasticity)


def _obj_info(path: Path, info_raw: Any) -> dict[int, PhysGenObject]:
    if not isinstance(info_raw, dict) or not info_raw:
        raise InputFileError(
            path, "obj_info must be a non-empty mapping {id: {label, mass, density, friction, elasticity, primitive}}"
        )
    obj_info: dict[int, PhysGenObject] = {}
    for key, spec in info_raw.items():
        oid = _obj_id(path, "obj_info", key)
        if oid in obj_info:
            raise InputFileError(path, f"obj_info.{key}: object {oid} is listed twice")
        obj_info[oid] = _one_object(path, key, oid, spec)
    return obj_info


def _edges(path: Path, edges_raw: Any) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    edges: list[tuple[tuple[float, float], tuple[float, float]]] = []
    if edges_raw is None:
        return edges
    if not isinstance(edges_raw, list):
        raise InputFileError(
            path, f"edge_list must be a list of segments [[x1, y1], [x2, y2]], got {type(edges_raw).__name__}"
        )
    for i, e in enumerate(edges_raw):
        if not isinstance(e, (list, tuple)) or len(e) != 2:
            raise InputFileError(path, f"edge_list[{i}] must be a segment [[x1, y1], [x2, y2]], got {e!r}")
        a, b = _vec2(path, f"edge_list[{i}][0]", e[0]), _vec2(path, f"edge_list[{i}][1]", e[1])
        if a == b:
            raise InputFileError(path, f"edge_list[{i}] has zero length ({a} to {b})")
        edges.append((a, b))
    return edges


def read_sim_yaml(path: str | Path) -> SimConfig:
    """Read and check a PhysGen ``sim.yaml``; every problem names the field and what is allowed."""
    path = Path(path)
    data = _load_yaml(path)
    gravity = _num(path, "gravity", data["gravity"], 0.0, 100.0 * PX_PER_M)
    num_steps = _int(path, "num_steps", data["num_steps"], 2, 20000)
    raw_frames = data.get("animation_frames")
    # PhysGen samples animation_frames states (default 16) out of num_steps.
    frames = _int(path, "animation_frames (at most num_steps)", 16 if raw_frames is None else raw_frames, 2, num_steps)
    obj_info = _obj_info(path, data["obj_info"])
    ids = set(obj_info)
    gf, ge, cat = data.get("ground_friction"), data.get("ground_elasticity"), data.get("cat")
    return SimConfig(
        gravity=gravity,
        num_steps=num_steps,
        animation_frames=frames,
        size=_size(path, data.get("size")),
        init_velocity=_per_object(path, "init_velocity", data.get("init_velocity"), ids),
        init_acc=_per_object(path, "init_acc", data.get("init_acc"), ids),
        edge_list=_edges(path, data.get("edge_list")),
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
    from ..imageio import read_image

    if not path.is_file():
        raise InputFileError(path, "no such file; a PhysGen scene folder needs " + ", ".join(REQUIRED_FILES))
    img = read_image(path, "rgb", exif=False)
    if hw is not None and img.shape[:2] != hw:
        raise InputFileError(path, f"size {img.shape[1]}x{img.shape[0]} does not match {ref} {hw[1]}x{hw[0]}")
    return np.ascontiguousarray(img)


def _read_mask(path: Path, hw: tuple[int, int]) -> np.ndarray:
    from ..imageio import read_image

    if not path.is_file():
        raise InputFileError(path, "no such file; a PhysGen scene folder needs " + ", ".join(REQUIRED_FILES))
    m = read_image(path, "unchanged", exif=False)
    if m.ndim == 3:  # PhysGen reads one channel; a grey mask saved as RGB(A) has equal channels
        if any(not np.array_equal(m[:, :, 0], m[:, :, c]) for c in range(1, min(3, m.shape[2]))):
            raise InputFileError(
                path, "has colour channels that differ; expected one channel of segment ids (0 = background)"
            )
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
        raise InputFileError(
            path, f"cannot be read as a .npy array ({e.__class__.__name__}: {str(e)[:80]}); expected {what}"
        ) from None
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


def _read_depth(folder: Path, hw: tuple[int, int], files: dict[str, str], notes: list[str]) -> np.ndarray | None:
    for cand in (folder / "depth.npy", folder / "intermediate" / "depth.npy"):
        if cand.is_file():
            d = _squeeze_hw(_read_npy(cand, "relative depth HxW in [0, 1]"), cand, hw, "relative depth HxW in [0, 1]")
            if d.min() < -1e-3 or d.max() > 1 + 1e-3:
                raise InputFileError(
                    cand, f"values {d.min():.4g} to {d.max():.4g}; PhysGen depth must lie in [0, 1] (smaller = nearer)"
                )
            files["depth"] = str(cand)
            return np.clip(d, 0.0, 1.0)
    notes.append("no depth.npy: every object gets depth 1 (relative)")
    return None


def _read_normal(p: Path, hw: tuple[int, int], files: dict[str, str], notes: list[str]) -> np.ndarray | None:
    if not p.is_file():
        notes.append("no normal.npy: normals and the light fit are skipped")
        return None
    n = _read_npy(p, "normals HxWx3 in [-1, 1]")
    if n.shape != (*hw, 3):
        raise InputFileError(p, f"shape {n.shape} does not match original.png; expected normals of shape {(*hw, 3)}")
    if np.abs(n).max() > 1 + 1e-3:
        raise InputFileError(p, f"values up to {np.abs(n).max():.4g}; normals must lie in [-1, 1]")
    files["normal"] = str(p)
    return n


def _read_shading(p: Path, hw: tuple[int, int], files: dict[str, str], notes: list[str]) -> np.ndarray | None:
    if not p.is_file():
        notes.append("no shading.npy: albedo and shading are not written")
        return None
    s = _read_npy(p, "shading HxW >= 0")
    if s.ndim == 3 and s.shape[0] == 1:
        s = s[0]
    if s.ndim == 3 and s.shape[2] in (1, 3) and s.shape[:2] == hw:
        s = s[:, :, 0] if s.shape[2] == 1 else s
    elif s.shape != hw:
        raise InputFileError(
            p, f"shape {s.shape} does not match original.png; expected shading of shape {hw} (or {(*hw, 3)})"
        )
    if s.min() < 0:
        raise InputFileError(p, f"has negative values (min {s.min():.4g}); shading must be >= 0")
    files["shading"] = str(p)
    return s


def read_scene(folder: str | Path) -> PhysGenScene:
    """Read and check every file of a PhysGen scene folder (nothing is written)."""
    folder = Path(folder)
    if not folder.exists():
        raise InputFileError(
            folder, "no such folder; give a PhysGen scene folder (original.png, mask.png, sim.yaml, ...)"
        )
    if not folder.is_dir():
        raise InputFileError(
            folder, "is not a folder; give a PhysGen scene folder (original.png, mask.png, sim.yaml, ...)"
        )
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
            raise InputFileError(
                folder / "mask.png",
                f"has no pixel with value {oid}, but sim.yaml obj_info lists object {oid} "
                f"(values present: {', '.join(map(str, sorted(present))) or 'none'})",
            )

    depth = _read_depth(folder, hw, files, notes)
    normal = _read_normal(folder / "normal.npy", hw, files, notes)
    shading = _read_shading(folder / "shading.npy", hw, files, notes)
    return PhysGenScene(folder, original, inpaint, mask, depth, normal, shading, sim, files, notes)
