"""The material table: words -> plausible physical properties within the paper's ranges.

Used by perception (a material guess per label), the offline planner (properties) and
physics (defaults for objects a plan does not list). Densities are in kg/m^3; a mass comes
from density times an estimated volume and is clamped to 0.1-10 kg.
"""

from __future__ import annotations

from dataclasses import dataclass

from .schema.plan import ELASTICITY_RANGE, FRICTION_RANGE, MASS_RANGE

__all__ = [
    "Material",
    "MATERIALS",
    "Thing",
    "THINGS",
    "THING_WORDS",
    "thing",
    "fallback_thing",
    "OBJECT_MATERIAL",
    "TYPICAL_HEIGHT_M",
    "LANDMARK_HEIGHT_M",
    "ROLLING_RESISTANCE",
    "rolling_resistance",
    "size_height",
    "guess_material",
    "material",
    "clamp_mass",
    "rolls",
    "ROLL_RESISTANCE",
    "TABLE_TOP_MATERIAL",
    "typical_height",
    "TYPICAL_MASS_KG",
    "typical_mass",
]


@dataclass(frozen=True)
class Material:
    name: str
    density: float  # kg/m^3 of the object as a whole (hollow things are light)
    friction: float
    elasticity: float
    typical_mass: float  # kg for an everyday object of this material


MATERIALS: dict[str, Material] = {
    m.name: m
    for m in [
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
        Material("felt", 400, 0.6, 0.75, 0.06),  # a tennis ball: felt over pressurised rubber
        Material("sugar", 1600, 0.6, 0.1, 0.1),
        Material("clay", 1900, 0.6, 0.15, 2.3),  # fired brick
        Material("plant", 400, 0.7, 0.2, 0.05),  # petals and leaves: soft, they soak up a bounce
    ]
}


@dataclass(frozen=True)
class Thing:
    """An everyday object a sentence can insert, with its real size and look.

    ``width_m`` is the diameter (sphere) or width; ``aspect`` is height / width; ``look`` names
    the sprite pattern (sprites.py) and ``color`` its base colour (RGB)."""

    name: str
    primitive: str  # sphere | box | cylinder
    width_m: float
    mass_kg: float
    material: str
    color: tuple[int, int, int]
    look: str = "plain"
    aspect: float = 1.0
    elasticity: float | None = None  # when it differs from the material's


THINGS: dict[str, Thing] = {
    t.name: t
    for t in [
        Thing("tennis ball", "sphere", 0.067, 0.058, "felt", (206, 222, 62), "tennis", elasticity=0.75),
        Thing("basketball", "sphere", 0.24, 0.62, "rubber", (222, 110, 40), "basketball", elasticity=0.8),
        Thing("football", "sphere", 0.22, 0.43, "rubber", (240, 240, 236), "football", elasticity=0.8),
        Thing("soccer ball", "sphere", 0.22, 0.43, "rubber", (240, 240, 236), "football", elasticity=0.8),
        Thing("beach ball", "sphere", 0.4, 0.15, "plastic", (240, 240, 236), "beachball", elasticity=0.7),
        Thing("golf ball", "sphere", 0.043, 0.046, "plastic", (244, 244, 240), "dimples", elasticity=0.8),
        Thing("ping pong ball", "sphere", 0.04, 0.0027, "plastic", (250, 250, 246), "plain", elasticity=0.85),
        Thing("baseball", "sphere", 0.074, 0.145, "leather", (240, 236, 226), "baseball", elasticity=0.55),
        Thing("bowling ball", "sphere", 0.218, 6.5, "plastic", (30, 30, 60), "bowling", elasticity=0.2),
        Thing("rubber ball", "sphere", 0.06, 0.1, "rubber", (205, 40, 40), "plain", elasticity=0.85),
        Thing("ball", "sphere", 0.07, 0.1, "rubber", (205, 40, 40), "plain"),
        Thing("ball of yarn", "sphere", 0.08, 0.1, "fabric", (190, 60, 90), "yarn"),
        Thing("marble", "sphere", 0.016, 0.005, "glass", (70, 130, 200), "marble", elasticity=0.6),
        Thing("orange", "sphere", 0.08, 0.2, "fruit", (240, 140, 30), "dimples"),
        Thing("lemon", "sphere", 0.065, 0.1, "fruit", (240, 215, 60), "lemon"),
        Thing("apple", "sphere", 0.08, 0.18, "fruit", (196, 30, 40), "apple"),
        Thing("egg", "sphere", 0.045, 0.06, "fruit", (240, 225, 200), "plain", elasticity=0.1),
        Thing("balloon", "sphere", 0.25, 0.01, "rubber", (220, 40, 60), "glossy", elasticity=0.7),
        Thing("rock", "sphere", 0.1, 1.5, "stone", (128, 124, 118), "speckle"),
        Thing("stone", "sphere", 0.08, 0.8, "stone", (128, 124, 118), "speckle"),
        Thing("pebble", "sphere", 0.03, 0.05, "stone", (140, 136, 128), "speckle"),
        Thing("boulder", "sphere", 0.6, 10.0, "stone", (118, 114, 108), "speckle"),
        Thing("sugar cube", "box", 0.016, 0.004, "sugar", (250, 250, 246), "grain"),
        Thing("ice cube", "box", 0.03, 0.025, "ice", (210, 230, 245), "glossy"),
        Thing("wooden block", "box", 0.05, 0.09, "wood", (196, 150, 96), "wood"),
        Thing("block", "box", 0.05, 0.09, "wood", (196, 150, 96), "wood"),
        Thing("toy block", "box", 0.04, 0.05, "wood", (50, 160, 70), "plain"),
        Thing("cube", "box", 0.05, 0.1, "plastic", (45, 90, 200), "plain"),
        Thing("die", "box", 0.016, 0.004, "plastic", (244, 244, 240), "dice"),
        Thing("dice", "box", 0.016, 0.004, "plastic", (244, 244, 240), "dice"),
        Thing("brick", "box", 0.215, 2.3, "clay", (160, 70, 50), "brick", aspect=0.3),
        Thing("box", "box", 0.3, 0.5, "cardboard", (190, 150, 100), "cardboard", aspect=0.8),
        Thing("crate", "box", 0.45, 3.0, "wood", (180, 135, 80), "wood", aspect=0.8),
        Thing("book", "box", 0.2, 0.5, "paper", (60, 90, 160), "book", aspect=0.15),
        Thing("can", "cylinder", 0.066, 0.385, "metal", (200, 40, 40), "can", aspect=1.85),
        Thing("soda can", "cylinder", 0.066, 0.385, "metal", (200, 40, 40), "can", aspect=1.85),
        Thing("bottle", "cylinder", 0.075, 0.8, "glass", (40, 110, 60), "bottle", aspect=3.2),
        Thing("jar", "cylinder", 0.09, 0.5, "glass", (200, 215, 220), "glossy", aspect=1.3),
        Thing("barrel", "cylinder", 0.6, 10.0, "wood", (140, 95, 55), "wood", aspect=1.4),
        Thing("coin", "cylinder", 0.024, 0.007, "metal", (212, 175, 55), "coin", aspect=0.1),
        Thing("cylinder", "cylinder", 0.06, 0.2, "plastic", (45, 90, 200), "plain", aspect=1.4),
        Thing("sphere", "sphere", 0.07, 0.2, "plastic", (205, 40, 40), "plain"),
    ]
}
# single words of the table's names a sentence can use as a noun ("tennis" alone is not one)
THING_WORDS = {n for n in THINGS if " " not in n} | {n.split()[-1] for n in THINGS}
_SHAPE_WORDS = {
    "ball": "sphere",
    "sphere": "sphere",
    "orb": "sphere",
    "globe": "sphere",
    "bead": "sphere",
    "cube": "box",
    "block": "box",
    "box": "box",
    "brick": "box",
    "slab": "box",
    "tile": "box",
    "cylinder": "cylinder",
    "can": "cylinder",
    "tube": "cylinder",
    "pipe": "cylinder",
    "disc": "cylinder",
    "disk": "cylinder",
    "puck": "cylinder",
}


def thing(words: list[str], noun: str) -> Thing | None:
    """The table's entry for a phrase ('a small tennis ball' -> tennis ball): the longest name
    made of the noun and the words before it; None when the noun is not in the table."""
    for k in range(min(3, len(words)), -1, -1):
        name = " ".join([*words[len(words) - k :], noun]) if k else noun
        if name in THINGS:
            return THINGS[name]
    return None


def fallback_thing(noun: str, material_name: str | None, color: tuple[int, int, int]) -> Thing:
    """An unknown name ("a foam puck"): its shape from the shape word, its material from the
    material word (else plastic), a hand-sized object of that material's density."""
    prim = _SHAPE_WORDS.get(noun, "sphere")
    m = material(material_name)
    width = 0.08
    volume = width**3 * (0.52 if prim == "sphere" else 1.0 if prim == "box" else 0.79 * 1.4)
    return Thing(noun, prim, width, m.density * volume, m.name, color, "plain", 1.4 if prim == "cylinder" else 1.0)


# Object words -> material; the first word of a label that matches wins.
OBJECT_MATERIAL: dict[str, str] = {
    "ball": "rubber",
    "balloon": "rubber",
    "tire": "rubber",
    "tyre": "rubber",
    "cup": "ceramic",
    "mug": "ceramic",
    "plate": "ceramic",
    "bowl": "ceramic",
    "saucer": "ceramic",
    "vase": "ceramic",
    "pot": "ceramic",
    "glass": "glass",
    "bottle": "glass",
    "jar": "glass",
    "book": "paper",
    "notebook": "paper",
    "magazine": "paper",
    "newspaper": "paper",
    "box": "cardboard",
    "package": "cardboard",
    "parcel": "cardboard",
    "block": "wood",
    "chair": "wood",
    "table": "wood",
    "crate": "wood",
    "toy": "plastic",
    "can": "metal",
    "spoon": "metal",
    "fork": "metal",
    "knife": "metal",
    "key": "metal",
    "coin": "metal",
    "rocket": "metal",
    "motorcycle": "metal",
    "bike": "metal",
    "car": "metal",
    "helmet": "plastic",
    "rock": "stone",
    "stone": "stone",
    "pebble": "stone",
    "brick": "stone",
    "pillow": "fabric",
    "cushion": "fabric",
    "shirt": "fabric",
    "hat": "fabric",
    "sock": "fabric",
    "apple": "fruit",
    "orange": "fruit",
    "banana": "fruit",
    "lemon": "fruit",
    "pear": "fruit",
    "egg": "fruit",
    "cat": "fabric",
    "flower": "plant",
    "astronaut": "fabric",  # a person's suit and hair: soft
    "person": "fabric",
    "dahlia": "plant",
    "rose": "plant",
    "dog": "fabric",
    "sponge": "foam",
    "cube": "plastic",
    "phone": "plastic",
    "remote": "plastic",
}


# Typical upright height (m) of objects whose size varies little: the metric scale of a photo
# comes from these when nothing else gives it (see perception/scale.py). Objects whose size
# varies a lot (box, ball, toy, rock) are left out on purpose.
TYPICAL_HEIGHT_M: dict[str, float] = {
    "cup": 0.09,
    "mug": 0.10,
    "glass": 0.12,
    "bottle": 0.25,
    "can": 0.12,
    "jar": 0.14,
    "vase": 0.25,
    "apple": 0.08,
    "orange": 0.08,
    "lemon": 0.07,
    "pear": 0.10,
    "egg": 0.06,
    "chair": 0.9,
    "person": 1.7,
    "man": 1.75,
    "woman": 1.65,
    "astronaut": 1.75,
    "child": 1.2,
    "cat": 0.3,
    "dog": 0.55,
    "motorcycle": 1.1,
    "bike": 1.0,
    "bicycle": 1.0,
    "car": 1.5,
    "helmet": 0.25,
    "lamp": 0.45,
    "laptop": 0.25,
    "phone": 0.15,
    "remote": 0.18,
    "teapot": 0.15,
    "pot": 0.15,
}


# Rough heights of big things a photo shows whole. Too variable to set the camera's scale
# (perception/scale.py), close enough to size what is dropped on one: a ball on a temple is
# not a tenth of the temple.
LANDMARK_HEIGHT_M: dict[str, float] = {
    "temple": 20.0,
    "pagoda": 25.0,
    "church": 20.0,
    "building": 20.0,
    "house": 8.0,
    "tower": 30.0,
    "rocket": 40.0,
    "tree": 10.0,
    "bus": 3.0,
    "truck": 3.5,
}

# Rolling-resistance coefficients (rolling force / normal force) by material: what the body
# and what it rolls on lose to deformation. A hard ball on wood ~0.005, rubber ~0.01,
# soft fabric, foam or petals 0.1+; a rock is no sphere: it tumbles and stops.
ROLLING_RESISTANCE: dict[str, float] = {
    "rubber": 0.008,
    "plastic": 0.005,
    "wood": 0.005,
    "metal": 0.003,
    "steel": 0.003,
    "glass": 0.003,
    "ceramic": 0.005,
    "paper": 0.02,
    "cardboard": 0.02,
    "fabric": 0.12,
    "stone": 0.25,
    "foam": 0.15,
    "fruit": 0.03,
    "leather": 0.02,
    "ice": 0.003,
    "felt": 0.02,
    "sugar": 0.1,
    "clay": 0.05,
    "plant": 0.15,
}
ROLLING_DEFAULT = 0.008


def rolling_resistance(material_name: str | None) -> float:
    """The rolling-resistance coefficient of a material (unknown: that of rubber)."""
    return ROLLING_RESISTANCE.get(material_name or "", ROLLING_DEFAULT)


def size_height(text: str | None) -> float | None:
    """Height (m) to size things by next to the object ``text`` names: its typical height, or a
    landmark's rough one."""
    found = typical_height(text)
    if found is not None or not text:
        return found
    return next((LANDMARK_HEIGHT_M[w] for w in _object_words(text) if w in LANDMARK_HEIGHT_M), None)


def _object_words(text: str) -> list[str]:
    words = [w.strip(".,;:!?'\"").lower() for w in text.replace("-", " ").split()]
    return [
        w[:-1] if w.endswith("s") and (w[:-1] in OBJECT_MATERIAL or w[:-1] in TYPICAL_HEIGHT_M) else w for w in words
    ]


def _named(table: dict[str, float], text: str | None) -> float | None:
    """``table``'s value for the first of the label's object words it has."""
    return next((table[w] for w in _object_words(text) if w in table), None) if text else None


def typical_height(text: str | None) -> float | None:
    """The typical height in metres of the object a label names, when it is a standard size."""
    return _named(TYPICAL_HEIGHT_M, text)


# Typical mass (kg) of everyday objects whose weight varies little, for scene objects a
# planner gives physics: a spoon is not a 2 kg lump of metal (clamped to MASS_RANGE on use).
TYPICAL_MASS_KG: dict[str, float] = {
    "spoon": 0.03, "teaspoon": 0.02, "fork": 0.04, "knife": 0.06, "chopstick": 0.01, "saucer": 0.15,
    "plate": 0.4, "bowl": 0.35, "coin": 0.007, "key": 0.01, "pen": 0.02, "pencil": 0.01,
}


def typical_mass(text: str | None) -> float | None:
    """The typical mass in kg of the object a label names, when its weight varies little."""
    return _named(TYPICAL_MASS_KG, text)


def clamp(value: float, lo_hi: tuple[float, float]) -> float:
    return min(max(value, lo_hi[0]), lo_hi[1])


def clamp_mass(kg: float) -> float:
    return clamp(kg, MASS_RANGE)


ROLL_RESISTANCE = 0.05  # rolling on a table or felt, as a friction-like coefficient
TABLE_TOP_MATERIAL = "wood"  # what a top view's table is, unless the scene names its surface
ROLLING_WORDS = ("ball", "marble", "sphere", "orb")


def rolls(label: str | None) -> bool:
    """Whether a thing of this name rolls (a ball, a marble; "basketball" too) rather than
    slides on what it lies on."""
    words = (label or "").lower().replace("-", " ").split()
    return any(w in ROLLING_WORDS or w.endswith("ball") for w in words)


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
    return Material(
        m.name,
        m.density,
        clamp(m.friction, FRICTION_RANGE),
        clamp(m.elasticity, ELASTICITY_RANGE),
        clamp_mass(m.typical_mass),
    )
