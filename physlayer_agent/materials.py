"""The material table: words -> plausible physical properties within the paper's ranges.

Used by perception (a material guess per label), the offline planner (properties) and
physics (defaults for objects a plan does not list). Densities are in kg/m^3; a mass comes
from density times an estimated volume and is clamped to 0.1-10 kg.
"""

from __future__ import annotations

from dataclasses import dataclass

from .schema.plan import ELASTICITY_RANGE, FRICTION_RANGE, MASS_RANGE

__all__ = ["Material", "MATERIALS", "OBJECT_MATERIAL", "TYPICAL_HEIGHT_M", "guess_material", "material", "clamp_mass",
           "typical_height"]


@dataclass(frozen=True)
class Material:
    name: str
    density: float  # kg/m^3 of the object as a whole (hollow things are light)
    friction: float
    elasticity: float
    typical_mass: float  # kg for an everyday object of this material


MATERIALS: dict[str, Material] = {m.name: m for m in [
    Material("rubber", 1100, 0.9, 0.85, 0.3),
    Material("plastic", 950, 0.4, 0.5, 0.3),
    Material("wood", 700, 0.5, 0.3, 1.0),
    Material("metal", 7800, 0.3, 0.2, 2.0),
    Material("steel", 7800, 0.3, 0.2, 2.0),
    Material("glass", 2500, 0.2, 0.3, 0.4),
    Material("ceramic", 2300, 0.4, 0.2, 0.35),
    Material("paper", 600, 0.5, 0.1, 0.5),
    Material("cardboard", 300, 0.5, 0.15, 0.4),
    Material("fabric", 300, 0.8, 0.1, 0.3),
    Material("stone", 2600, 0.6, 0.15, 3.0),
    Material("foam", 50, 0.7, 0.4, 0.1),
    Material("fruit", 950, 0.5, 0.3, 0.2),
    Material("leather", 900, 0.7, 0.2, 1.0),
    Material("ice", 917, 0.1, 0.1, 0.3),
]}

# Object words -> material; the first word of a label that matches wins.
OBJECT_MATERIAL: dict[str, str] = {
    "ball": "rubber", "balloon": "rubber", "tire": "rubber", "tyre": "rubber",
    "cup": "ceramic", "mug": "ceramic", "plate": "ceramic", "bowl": "ceramic", "saucer": "ceramic", "vase": "ceramic", "pot": "ceramic",
    "glass": "glass", "bottle": "glass", "jar": "glass",
    "book": "paper", "notebook": "paper", "magazine": "paper", "newspaper": "paper",
    "box": "cardboard", "package": "cardboard", "parcel": "cardboard",
    "block": "wood", "chair": "wood", "table": "wood", "crate": "wood", "toy": "plastic",
    "can": "metal", "spoon": "metal", "fork": "metal", "knife": "metal", "key": "metal", "coin": "metal",
    "rocket": "metal", "motorcycle": "metal", "bike": "metal", "car": "metal", "helmet": "plastic",
    "rock": "stone", "stone": "stone", "pebble": "stone", "brick": "stone",
    "pillow": "fabric", "cushion": "fabric", "shirt": "fabric", "hat": "fabric", "sock": "fabric",
    "apple": "fruit", "orange": "fruit", "banana": "fruit", "lemon": "fruit", "pear": "fruit", "egg": "fruit",
    "cat": "fabric", "dog": "fabric", "sponge": "foam", "cube": "plastic", "phone": "plastic", "remote": "plastic",
}


# Typical upright height (m) of objects whose size varies little: the metric scale of a photo
# comes from these when nothing else gives it (see perception/scale.py). Objects whose size
# varies a lot (box, ball, toy, rock) are left out on purpose.
TYPICAL_HEIGHT_M: dict[str, float] = {
    "cup": 0.09, "mug": 0.10, "glass": 0.12, "bottle": 0.25, "can": 0.12, "jar": 0.14, "vase": 0.25,
    "apple": 0.08, "orange": 0.08, "lemon": 0.07, "pear": 0.10, "egg": 0.06,
    "chair": 0.9, "person": 1.7, "man": 1.75, "woman": 1.65, "astronaut": 1.75, "child": 1.2,
    "cat": 0.3, "dog": 0.55, "motorcycle": 1.1, "bike": 1.0, "bicycle": 1.0, "car": 1.5, "helmet": 0.25,
    "lamp": 0.45, "laptop": 0.25, "phone": 0.15, "remote": 0.18, "teapot": 0.15, "pot": 0.15,
}


def _object_words(text: str) -> list[str]:
    words = [w.strip(".,;:!?'\"").lower() for w in text.replace("-", " ").split()]
    return [w[:-1] if w.endswith("s") and (w[:-1] in OBJECT_MATERIAL or w[:-1] in TYPICAL_HEIGHT_M) else w for w in words]


def typical_height(text: str | None) -> float | None:
    """The typical height in metres of the object a label names, when it is a standard size."""
    if not text:
        return None
    for w in _object_words(text):
        if w in TYPICAL_HEIGHT_M:
            return TYPICAL_HEIGHT_M[w]
    return None


def clamp(value: float, lo_hi: tuple[float, float]) -> float:
    return min(max(value, lo_hi[0]), lo_hi[1])


def clamp_mass(kg: float) -> float:
    return clamp(kg, MASS_RANGE)


def guess_material(text: str | None) -> str | None:
    """The material a label suggests: an explicit material word first, then the object word."""
    if not text:
        return None
    words = [w.strip(".,;:!?'\"").lower() for w in text.replace("-", " ").split()]
    for w in words:
        if w in MATERIALS:
            return w
        if w.endswith("en") and w[:-2] in MATERIALS:  # wooden, woolen
            return w[:-2]
    for w in words:
        base = w[:-1] if w.endswith("s") and w[:-1] in OBJECT_MATERIAL else w
        if base in OBJECT_MATERIAL:
            return OBJECT_MATERIAL[base]
    return None


def material(name: str | None) -> Material:
    """Properties of a material name (unknown or None: plastic, a middle-of-the-road choice)."""
    m = MATERIALS.get((name or "").lower(), MATERIALS["plastic"])
    return Material(m.name, m.density, clamp(m.friction, FRICTION_RANGE), clamp(m.elasticity, ELASTICITY_RANGE),
                    clamp_mass(m.typical_mass))
