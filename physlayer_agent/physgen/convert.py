"""PhysGen scene -> our Scene and AnimationPlan (in memory), then a run folder.

The conversion, exactly (PhysGen's semantics in :mod:`.semantics`):

- **Scale.** ``px_per_m = 980 / 9.81``, so 980 px/s^2 is 9.81 m/s^2 and a trajectory in
  pixels is the same as PhysGen's. Gravity 0 is a top view (gravity off).
- **Semantics** (``semantics="physgen"``, the default): the plan's ``simulation.semantics``
  is ``physgen`` -- shapes as PhysGen builds its primitives (circle: the mask's minimum
  enclosing circle; polygon: the convex hull of its largest outline, no skin), one sub-step
  per step, a plain Euler start, shapes overlapping at t=0 left to pymunk, edges of radius 0
  added after the objects, frames sampled as PhysGen samples them. ``semantics="physlayer"``
  keeps our refinements (traced shapes with a flat base, settled or ghosted t=0 overlaps,
  the leapfrog start, 8 sub-steps). ``substeps`` overrides either.
- **The push.** ``init_velocity`` then PhysGen's ``init_acc`` impulse ``a * m`` at the body's
  local origin (the image's top-left corner for a polygon): velocity ``v0 + a`` and spin
  ``m (r x a) / I``.
- **Values kept.** Friction, elasticity, velocities and spins are PhysGen's own, in the
  plan's ``source_physics`` (safety limits only); ``objects[]`` holds the same values clamped
  to the paper's ranges (what a planner may propose), and a note says which differ.
- **Masses.** circle ``mass`` g; polygon ``density`` x the hull's area g; g -> kg; one common
  factor brings them into 0.1-10 kg when needed (motion unchanged); clamped only when they
  span more than 100x, each with a note.
- **Edges** -> ``Scene.surfaces`` (kind ``edge``, source ``imported``, radius 0), with
  ``ground_friction`` / ``ground_elasticity`` (PhysGen's defaults 1 and 0).
- **Background.** ``inpaint.png`` with the segments PhysGen does not simulate pasted back
  from the photo, used as a *full* background (``SceneFiles.background_full``): every frame
  with motion starts from it, as PhysGen composites, so no outline or shadow stays where a
  moved object started.
- **Depth** ``1 + d`` (relative); **normals** to our frame ``(nx, -ny, -nz)``; light by least
  squares from the shading; **layers**: all objects in one (``layers="physgen"``) or split by
  depth (``layers="depth"``).
- **Pixels.** centres at integer coordinates (as PhysGen and OpenCV); ids slugged and unique,
  the PhysGen id -> our id map in the rationale and ``physgen_import.json``.

Everything is read and checked before the first byte is written.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputFileError, UserError
from ..schema.plan import ELASTICITY_RANGE, FRICTION_RANGE, MASS_RANGE, MAX_SPEED, MAX_SPIN, SAFE_SPEED
from .folder import PX_PER_M, PhysGenScene, read_scene
from .semantics import StartBody, circle_body, polygon_body, push

__all__ = [
    "PHYSGEN_DT",
    "LAYER_MODES",
    "SEMANTICS",
    "Conversion",
    "convert",
    "write_run",
    "import_physgen",
    "fit_masses",
    "hull_area",
    "ImportResult",
]

PHYSGEN_DT = 1.0 / 60.0
LAYER_MODES = ("physgen", "depth")
SEMANTICS = ("physgen", "physlayer")
DEFAULT_SUBSTEPS = {"physgen": 1, "physlayer": 8}
STAGE = "import-physgen"

Progress = Callable[[str, float, str], None]


def _unique_ids(labels: list[str]) -> list[str]:
    from ..perception.describe import unique_id

    taken: set[str] = set()
    return [unique_id(label, taken) for label in labels]


def hull_area(mask: np.ndarray) -> float:
    """Area (px^2) of the convex hull of the largest outline: what PhysGen's pymunk Poly gets."""
    import cv2

    from ..physics.shapes import largest_outline

    if not np.asarray(mask).any():
        return 0.0
    pts = np.asarray(largest_outline(mask), np.float32)
    return float(cv2.contourArea(cv2.convexHull(pts))) if len(pts) >= 3 else 0.0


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
        notes.append(
            f"masses multiplied by {factor:.4g} to fit {lo}-{hi} kg; one common factor leaves the motion unchanged"
        )
        return {k: min(max(v * factor, lo), hi) for k, v in kg.items()}, factor, notes
    factor = math.sqrt(lo * hi / (mmin * mmax))
    out: dict[str, float] = {}
    for k, v in kg.items():
        s = v * factor
        out[k] = min(max(s, lo), hi)
        if out[k] != s:
            notes.append(
                f"mass of {k}: {v:.4g} kg x {factor:.4g} = {s:.4g} kg clamped to {out[k]:.4g} kg "
                f"(masses span more than {hi / lo:.0f}x)"
            )
    notes.insert(
        0, f"masses multiplied by {factor:.4g} (centred in {lo}-{hi} kg); the ends are clamped, so mass ratios change"
    )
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
    from ..schema.common import Vec3
    from ..schema.scene import Light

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
    return Light(
        direction=Vec3(x=float(d[0]), y=float(d[1]), z=float(d[2])),
        ambient=ambient,
        intensity=intensity,
        residual=resid,
    )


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


def _options(layers: str, semantics: str, substeps: int | None) -> int:
    if layers not in LAYER_MODES:
        raise UserError(f"layers = {layers!r}; allowed: {', '.join(LAYER_MODES)}")
    if semantics not in SEMANTICS:
        raise UserError(f"semantics = {semantics!r}; allowed: {', '.join(SEMANTICS)}")
    if substeps is None:
        return DEFAULT_SUBSTEPS[semantics]
    if isinstance(substeps, bool) or not isinstance(substeps, int) or not 1 <= substeps <= 64:
        raise UserError(f"substeps = {substeps!r}; allowed: an integer from 1 to 64")
    return substeps


def _background(pg: PhysGenScene, notes: list[str]) -> tuple[np.ndarray, list[int]]:
    """PhysGen's background: inpaint.png with the segments it does not simulate pasted back."""
    background = pg.inpaint.copy()
    static = sorted(set(int(v) for v in np.unique(pg.mask)) - {0} - set(pg.sim.obj_info))
    if static:
        keep = np.isin(pg.mask, static)
        background[keep] = pg.original[keep]
        notes.append(
            f"mask segments {', '.join(map(str, static))} are not in obj_info: "
            "kept in the background, not simulated (as in PhysGen)"
        )
    changed = np.any(background != pg.original, axis=-1) & (pg.mask == 0)
    if changed.any():
        notes.append(
            f"background: PhysGen's inpaint.png differs from the photo on {int(changed.sum())} px outside the masks "
            "(shadows, outlines); it is the full background of every frame with motion, as PhysGen composites"
        )
    return background, static


def _start_body(pg: PhysGenScene, pid: int, m: np.ndarray) -> StartBody:
    info = pg.sim.obj_info[pid]
    if info.primitive == "circle":
        return circle_body(m, info.mass or 0.0)  # read_sim_yaml requires a mass > 0 for a circle
    if hull_area(m) <= 0:
        raise InputFileError(
            pg.folder / "mask.png", f"segment {pid} ({info.label}) has no area for a polygon (a line or a single pixel)"
        )
    return polygon_body(m, info.density or 0.0)  # and a density > 0 for a polygon


def _objects(pg: PhysGenScene, id_map: dict[int, str], depth: np.ndarray):
    """Scene objects (as dicts), their masks and PhysGen's bodies at t=0."""
    from ..materials import guess_material
    from ..schema.common import Box, Vec2

    masks: dict[str, np.ndarray] = {}
    objects: list[dict[str, Any]] = []
    bodies: dict[str, StartBody] = {}
    for pid, oid in id_map.items():
        info = pg.sim.obj_info[pid]
        m = pg.mask == pid
        ys, xs = np.nonzero(m)
        box = Box(x0=float(xs.min()), y0=float(ys.min()), x1=float(xs.max() + 1), y1=float(ys.max() + 1))
        bodies[oid] = _start_body(pg, pid, m)
        masks[oid] = (m * 255).astype(np.uint8)
        objects.append(
            dict(
                id=oid,
                label=info.label,
                box=box,
                mask=f"masks/{oid}.png",
                area_px=int(m.sum()),
                centroid=Vec2(x=float(xs.mean()), y=float(ys.mean())),
                depth=float(np.median(depth[m])),
                depth_source="imported",
                contact_row=float(ys.max()),
                movable=True,
                material=guess_material(info.label),
                shape=_shape_word(info.primitive, box),
                source="imported",
            )
        )
    return objects, masks, bodies


def _kept(notes: list[str], what: str, value: float, rng: tuple[float, float]) -> float:
    """The planner-range view of a value the import keeps as given (noted when they differ)."""
    c = min(max(value, rng[0]), rng[1])
    if c != value:
        notes.append(
            f"{what} {value:g} kept as PhysGen gives it "
            f"(a planner's range is {rng[0]:g}-{rng[1]:g}; objects[] shows {c:g})"
        )
    return c


def _motion(
    pg: PhysGenScene, pid: int, oid: str, body: StartBody, notes: list[str]
) -> tuple[tuple[float, float], float]:
    """Velocity (px/s) and spin (rad/s) after PhysGen's init_velocity and init_acc, within the safety limits."""
    sim = pg.sim
    v, w = push(body, sim.init_velocity.get(pid, (0.0, 0.0)), sim.init_acc.get(pid, (0.0, 0.0)))
    for axis, comp in zip("xy", v, strict=True):
        if abs(comp / PX_PER_M) > SAFE_SPEED:
            field_name = "init_velocity" if pid in sim.init_velocity else "init_acc"
            raise InputFileError(
                pg.folder / "sim.yaml",
                f"{field_name}.{pid}: {axis} speed {comp:g} px/s is {comp / PX_PER_M:.4g} m/s; "
                f"allowed: within +-{SAFE_SPEED:g} m/s ({SAFE_SPEED * PX_PER_M:.0f} px/s, init_velocity + init_acc)",
            )
    if w != 0.0:
        notes.append(
            f"{oid}: init_acc {list(sim.init_acc[pid])} px/s^2 is PhysGen's impulse a*m at the body's local origin "
            f"(the image's top-left corner), {math.hypot(body.cog[0], body.cog[1]):.0f} px from its centre of mass: "
            f"velocity + a and a spin of {w:.4g} rad/s = m (r x a) / I"
        )
    return v, w


def _physics(pg: PhysGenScene, id_map: dict[int, str], bodies: dict[str, StartBody], semantics: str, notes: list[str]):
    from ..materials import guess_material
    from ..schema.common import Vec3
    from ..schema.plan import ObjectPhysics, SourcePhysics

    kg, factor, mass_notes = fit_masses({k: b.mass_g / 1000.0 for k, b in bodies.items()})
    notes.extend(mass_notes)
    physics, source, moving, motion = [], [], [], {}
    for pid, oid in id_map.items():
        info = pg.sim.obj_info[pid]
        v, w = _motion(pg, pid, oid, bodies[oid], notes)
        motion[oid] = (v, w)
        if v != (0.0, 0.0) or pid in pg.sim.init_velocity or pid in pg.sim.init_acc:
            moving.append(oid)
        vel = Vec3(x=v[0] / PX_PER_M, y=v[1] / PX_PER_M, z=0.0)
        source.append(
            SourcePhysics(
                object_id=oid,
                primitive=info.primitive if semantics == "physgen" else None,
                friction=info.friction,
                elasticity=info.elasticity,
                initial_velocity=vel,
                angular_velocity=w,
            )
        )
        shown = Vec3(
            x=_kept(notes, f"{oid} x speed (m/s)", vel.x, (-MAX_SPEED, MAX_SPEED)),
            y=_kept(notes, f"{oid} y speed (m/s)", vel.y, (-MAX_SPEED, MAX_SPEED)),
            z=0.0,
        )
        physics.append(
            ObjectPhysics(
                object_id=oid,
                mass_kg=kg[oid],
                material=guess_material(info.label),
                friction=_kept(notes, f"{oid} friction", info.friction, FRICTION_RANGE),
                elasticity=_kept(notes, f"{oid} elasticity", info.elasticity, ELASTICITY_RANGE),
                initial_velocity=shown,
                angular_velocity=_kept(notes, f"{oid} spin (rad/s)", w, (-MAX_SPIN, MAX_SPIN)),
            )
        )
    return physics, source, moving, motion, kg, factor


def _supports(pg: PhysGenScene, notes: list[str]) -> list:
    from ..schema.common import Segment, Vec2
    from ..schema.scene import SupportKind, Surface, SurfaceSource

    sf = _clamp_note(notes, "ground_friction", pg.sim.ground_friction, (0.0, 2.0))
    se = _clamp_note(notes, "ground_elasticity", pg.sim.ground_elasticity, (0.0, 1.0))
    return [
        Surface(
            id=f"edge_{i}",
            kind=SupportKind.edge,
            segment=Segment(a=Vec2(x=a[0], y=a[1]), b=Vec2(x=b[0], y=b[1]), radius=0.0),
            friction=sf,
            elasticity=se,
            source=SurfaceSource.imported,
        )
        for i, (a, b) in enumerate(pg.sim.edge_list)
    ]


def _intrinsics(pg: PhysGenScene, notes: list[str]):
    from ..schema.scene import Light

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
    return normals, shading, albedo, light


def _semantic_notes(semantics: str, substeps: int, bodies: dict[str, StartBody]) -> list[str]:
    """One note per semantic choice, so a run says how it differs from PhysGen (if at all)."""
    circles = [k for k, b in bodies.items() if b.primitive == "circle"]
    if semantics == "physgen":
        out = [
            "semantics physgen: shapes as PhysGen builds them -- polygons are the convex hull of the mask's largest "
            "outline (no skin, no flat base), circles the mask's minimum enclosing circle"
            + (
                f" ({', '.join(f'{k} r={bodies[k].radius:.2f} px' for k in circles[:8])}"
                f"{', ...' if len(circles) > 8 else ''})"
                if circles
                else ""
            ),
            "semantics physgen: shapes that overlap at t=0 are left to pymunk (not lifted or ghosted), as in PhysGen",
            "semantics physgen: velocities start at v0 (plain semi-implicit Euler, no half-step kick), edges have "
            "radius 0 and are added after the objects, frames are sampled as PhysGen samples its history",
        ]
    else:
        out = [
            "semantics physlayer: our refinements -- shapes traced from the masks with a flat base, t=0 overlaps "
            "settled or ghosted, the leapfrog start; the push's velocity and spin are still PhysGen's"
        ]
    sub = (
        "1 sub-step per 1/60 s step, as PhysGen"
        if substeps == 1
        else f"{substeps} sub-steps per 1/60 s step (PhysGen takes 1)"
    )
    return out + [f"simulation: {sub}"]


def convert(
    pg: PhysGenScene, layers: str = "physgen", substeps: int | None = None, semantics: str = "physgen"
) -> Conversion:
    """Convert a read PhysGen scene to a Scene, an AnimationPlan and their arrays (no I/O)."""
    from pydantic import ValidationError

    from ..layering import assign_layers
    from ..schema.plan import AnimationPlan, ControlSpec, Semantics, SimSettings, TaskType
    from ..schema.scene import Camera, ImageInfo, Scene, SceneFiles, SceneObject, View
    from ..schema.validate import pydantic_problems

    substeps = _options(layers, semantics, substeps)
    sim, sim_path = pg.sim, pg.folder / "sim.yaml"
    h, w = pg.mask.shape
    notes = list(pg.notes)
    pg_ids = list(sim.obj_info)
    ids = _unique_ids([sim.obj_info[k].label for k in pg_ids])
    id_map = dict(zip(pg_ids, ids, strict=True))
    background, static = _background(pg, notes)
    depth = (1.0 + pg.depth).astype(np.float32) if pg.depth is not None else np.ones((h, w), np.float32)
    objects, masks, bodies = _objects(pg, id_map, depth)
    notes.extend(_semantic_notes(semantics, substeps, bodies))

    # Layers: one shared layer reproduces PhysGen (everything collides with everything).
    layer_list = assign_layers({o["id"]: o["depth"] for o in objects}, n_layers=1 if layers == "physgen" else None)
    layer_of = {oid: lay.index for lay in layer_list for oid in lay.object_ids}
    for o in objects:
        o["layer"] = layer_of[o["id"]]

    physics, source, moving, motion, kg, factor = _physics(pg, id_map, bodies, semantics, notes)
    supports = _supports(pg, notes)
    normals, shading, albedo, light = _intrinsics(pg, notes)

    gravity_on = sim.gravity > 0
    sim_size = max(sim.size) if sim.size else None
    if sim.size and (sim.size[0], sim.size[1]) not in ((w, h), (h, w)):
        notes.append(
            f"sim.yaml size {list(sim.size)} differs from the photo {w}x{h}; the video uses the longest side {sim_size}"
        )
    mapping = ", ".join(f"{p}->{o}" for p, o in id_map.items())
    rationale = (
        f"Imported from PhysGen scene '{pg.name}' with {semantics} semantics. PhysGen ids -> ours: {mapping}. "
        f"Units: {PX_PER_M:.4g} px/m so {sim.gravity:g} px/s^2 = {sim.gravity / PX_PER_M:.4g} m/s^2; "
        "init_velocity + init_acc (PhysGen's impulse a*m at the body's local origin) -> "
        "velocity and spin in source_physics; "
        "PhysGen's own friction/elasticity kept there; masses g -> kg"
        + (f" x {factor:.4g}" if factor != 1.0 else "")
        + "."
    )
    if len(rationale) > 4000:
        rationale = rationale[:3997] + "..."

    try:
        scene = Scene(
            image=ImageInfo(path="image.png", width=w, height=h, source=pg.files.get("original")),
            view=View.side if gravity_on else View.top,
            camera=Camera(
                focal_px=max(w, h) / (2 * math.tan(math.radians(30))),
                focal_source="fov",
                fov_deg=60.0,
                horizon_row=h / 2.0,
                horizon_source="default",
            ),
            depth_units="relative",
            depth_source="imported",
            objects=[SceneObject(**o) for o in objects],
            surfaces=supports,
            layers=layer_list,
            light=light,
            files=SceneFiles(
                depth="depth.npy",
                background="background.png",
                background_full=True,
                normals="normals.npy" if normals is not None else None,
                albedo="albedo.png" if albedo is not None else None,
                shading="shading.npy" if shading is not None else None,
                sheet=None,
            ),
        )
        plan = AnimationPlan(
            instruction=f"PhysGen scene '{pg.name}' as configured in its sim.yaml",
            task_type=TaskType.control,
            targets=(moving or list(ids))[:64],
            objects=physics,
            source_physics=source,
            control=ControlSpec(actions=[]),
            simulation=SimSettings(
                steps=sim.num_steps,
                dt=PHYSGEN_DT,
                substeps=substeps,
                frames=sim.animation_frames,
                size=sim_size,
                gravity=gravity_on,
                gravity_m_s2=sim.gravity / PX_PER_M,
                px_per_m=PX_PER_M,
                bounds=False,
                allow_leave_frame=True,
                semantics=Semantics(semantics),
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
        "semantics": semantics,
        "substeps": substeps,
        "layers": layers,
        "ids": {str(p): o for p, o in id_map.items()},
        "objects": {
            o: {
                "physgen_id": p,
                "primitive": sim.obj_info[p].primitive,
                "mass_from": (
                    f"mass {sim.obj_info[p].mass:g} g"
                    if bodies[o].primitive == "circle"
                    else f"density {sim.obj_info[p].density:g} g/px^2 x hull area {bodies[o].hull_area:.0f} px^2"
                ),
                "mass_g": bodies[o].mass_g,
                "mass_kg": kg[o],
                "centre_of_mass_px": list(bodies[o].cog),
                "radius_px": bodies[o].radius,
                "velocity_px_s": list(motion[o][0]),
                "angular_velocity_rad_s": motion[o][1],
                "friction": sim.obj_info[p].friction,
                "elasticity": sim.obj_info[p].elasticity,
            }
            for p, o in id_map.items()
        },
        "mass_factor": factor,
        "static_segments": static,
        "notes": notes,
    }
    return Conversion(
        scene, plan, masks, pg.original, background, depth, normals, shading, albedo, id_map, notes, report
    )


def write_run(conv: Conversion, out: Any) -> Any:
    """Write a conversion into a run folder (``RunDir`` or path); every file atomically."""
    from ..rundir import RunDir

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


def import_physgen(
    scene_dir: str | Path,
    out: Any,
    layers: str = "physgen",
    substeps: int | None = None,
    progress: Progress | None = None,
    semantics: str = "physgen",
) -> ImportResult:
    """Read, check and convert a PhysGen scene folder, then write it as a run folder.

    Nothing is written (not even the folder) unless every input is valid.
    """
    if progress:
        progress(STAGE, 0.0, f"reading {scene_dir}")
    pg = read_scene(scene_dir)
    if progress:
        progress(STAGE, 0.4, "converting")
    conv = convert(pg, layers=layers, substeps=substeps, semantics=semantics)
    if progress:
        progress(STAGE, 0.7, "writing the run folder")
    run = write_run(conv, out)
    if progress:
        progress(STAGE, 1.0, f"wrote {run.path}")
    return ImportResult(run, conv.scene, conv.plan, conv.id_map, conv.notes)
