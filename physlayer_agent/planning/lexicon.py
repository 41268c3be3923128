"""Words the offline planner knows: verbs, adverbs, directions, qualifiers, insertable things.

Kept apart from the parsing logic so the vocabulary can grow without touching the rules.
Magnitudes are *fractions of the image's shorter side* an object should travel, so a push
looks the same in a 300 px and a 4000 px photo; adverbs multiply them.
"""

from __future__ import annotations

__all__ = [
    "VERBS",
    "VerbSense",
    "UNSUPPORTED_VERBS",
    "ADVERBS",
    "DIRECTIONS",
    "SYNONYMS",
    "INSERTABLE",
    "GENERIC",
    "PARTICLES",
    "INDEFINITE",
    "INTENSIFIERS",
    "SKY_WORDS",
    "MATERIAL_ADJ",
    "WEIGHT_ADJ",
    "SPIN_CCW",
    "SPIN_CW",
    "COLOURS",
    "SHAPES",
    "SIZES",
    "POSITIONS",
    "DETERMINERS",
    "PREPOSITIONS",
    "POLITE",
    "CAUSATIVE",
    "STOPWORDS",
    "SUPPORT_WORDS",
    "CAMERA_WORDS",
    "FRAME_WORDS",
    "SYNONYM_GROUPS",
    "MATERIAL_NOUNS",
    "CATEGORIES",
    "SUPERLATIVES",
    "OPPOSITE_WORDS",
    "MASS_NOUNS",
]

from dataclasses import dataclass


@dataclass(frozen=True)
class VerbSense:
    mode: str  # push | pull | throw | lift | drop | spin | roll | flip | remove | insert_only
    frac: float = 0.25  # travel as a fraction of min(W, H)
    leaves_frame: bool = False  # the verb itself may send things out of the picture
    insert: bool = True  # may introduce a new object ("drop a ball")


VERBS: dict[str, VerbSense] = {
    # planar pushes; direction from the sentence, else toward the image centre
    "push": VerbSense("push", 0.25),
    "shove": VerbSense("push", 0.4),
    "nudge": VerbSense("push", 0.08),
    "poke": VerbSense("push", 0.08),
    "bump": VerbSense("push", 0.12),
    "slide": VerbSense("push", 0.25),
    "move": VerbSense("push", 0.2),
    "send": VerbSense("push", 0.4),
    "kick": VerbSense("push", 0.6, True),
    "hit": VerbSense("push", 0.4),
    "strike": VerbSense("push", 0.45),
    "knock": VerbSense("push", 0.35),
    "blow": VerbSense("push", 0.4),  # a gust: a push without a hand
    "flick": VerbSense("push", 0.3),
    "tap": VerbSense("push", 0.08),
    "sweep": VerbSense("push", 0.3),
    "drive": VerbSense("push", 0.4),
    "ride": VerbSense("push", 0.4),
    "shift": VerbSense("push", 0.15),
    # toward the viewer by default
    "pull": VerbSense("pull", 0.25),
    "drag": VerbSense("pull", 0.2),
    "tug": VerbSense("pull", 0.12),
    "bring": VerbSense("pull", 0.2),
    # up and across, gravity brings them down
    "throw": VerbSense("throw", 0.5, True),
    "toss": VerbSense("throw", 0.35, True),
    "fling": VerbSense("throw", 0.7, True),
    "hurl": VerbSense("throw", 0.8, True),
    "lob": VerbSense("throw", 0.4, True),
    "shoot": VerbSense("throw", 0.8, True),
    "fire": VerbSense("throw", 0.8, True),
    # straight up
    "lift": VerbSense("lift", 0.3),
    "raise": VerbSense("lift", 0.3),
    "launch": VerbSense("lift", 0.8, True),
    "fly": VerbSense("lift", 0.6, True),
    "jump": VerbSense("lift", 0.25),
    "hop": VerbSense("lift", 0.15),
    "levitate": VerbSense("lift", 0.3),
    "rise": VerbSense("lift", 0.3),
    "blast": VerbSense("lift", 0.8, True),
    "pick": VerbSense("lift", 0.3),
    "elevate": VerbSense("lift", 0.3),
    # let gravity act
    "drop": VerbSense("drop", 0.0),
    "release": VerbSense("drop", 0.0),
    "fall": VerbSense("drop", 0.0, insert=False),
    "tumble": VerbSense("drop", 0.0, insert=False),
    "place": VerbSense("drop", 0.0),
    "put": VerbSense("drop", 0.0),
    "add": VerbSense("drop", 0.0),
    "insert": VerbSense("drop", 0.0),
    "spawn": VerbSense("drop", 0.0),
    "dump": VerbSense("drop", 0.0),
    # rotation
    "spin": VerbSense("spin", 0.0),
    "rotate": VerbSense("spin", 0.0),
    "twirl": VerbSense("spin", 0.0),
    "turn": VerbSense("spin", 0.0),
    "twist": VerbSense("spin", 0.0),
    "whirl": VerbSense("spin", 0.0),
    "roll": VerbSense("roll", 0.3),
    "flip": VerbSense("flip", 0.2),
    "tip": VerbSense("roll", 0.1),
    "topple": VerbSense("roll", 0.15),
    "bounce": VerbSense("bounce", 0.3),
    # removal
    "remove": VerbSense("remove", insert=False),
    "delete": VerbSense("remove", insert=False),
    "erase": VerbSense("remove", insert=False),
    "eliminate": VerbSense("remove", insert=False),
    "disappear": VerbSense("remove", insert=False),
    "vanish": VerbSense("remove", insert=False),
    "hide": VerbSense("remove", insert=False),
}

# Asked for, but not something rigid bodies do: say why instead of guessing.
UNSUPPORTED_VERBS: dict[str, str] = {
    **{
        v: "melting/burning/exploding changes the material; PhysLayer moves rigid bodies"
        for v in ("melt", "burn", "explode", "evaporate", "dissolve", "freeze", "ignite")
    },
    **{
        v: "changing colour or appearance is an image edit, not physics"
        for v in ("paint", "colour", "color", "recolor", "recolour", "dye", "paint", "brighten", "darken", "blur")
    },
    **{
        v: "breaking or deforming an object needs soft-body or fracture physics; PhysLayer keeps objects rigid"
        for v in (
            "break",
            "shatter",
            "crush",
            "bend",
            "fold",
            "crumple",
            "stretch",
            "squash",
            "squeeze",
            "cut",
            "slice",
            "tear",
            "inflate",
            "deflate",
            "grow",
            "shrink",
        )
    },
    **{
        v: "that is an animated behaviour, not a physical action on a rigid object"
        for v in (
            "dance",
            "talk",
            "sing",
            "speak",
            "smile",
            "wave",
            "walk",
            "run",
            "wink",
            "laugh",
            "cry",
            "eat",
            "drink",
            "sleep",
        )
    },
    **{
        v: "liquids are not simulated; PhysLayer moves rigid bodies"
        for v in ("pour", "spill", "splash", "fill", "empty", "flood")
    },
    **{
        v: "an oscillating motion needs a time-varying force the plan schema cannot express"
        for v in ("shake", "wobble", "vibrate", "jiggle", "swing")
    },
    **{
        v: "articulated parts (lids, doors, wheels) are not separate bodies in the scene"
        for v in ("open", "close", "unfold", "unscrew")
    },
}

ADVERBS: dict[str, float] = {
    **{
        w: 0.4
        for w in (
            "gently",
            "softly",
            "lightly",
            "slightly",
            "slowly",
            "carefully",
            "barely",
            "tenderly",
            "delicately",
            "little",
            "bit",
            "bitty",
        )
    },
    **{
        w: 2.0
        for w in (
            "hard",
            "harder",
            "strongly",
            "forcefully",
            "firmly",
            "quickly",
            "fast",
            "rapidly",
            "violently",
            "powerfully",
            "vigorously",
            "forcibly",
            "swiftly",
            "far",
        )
    },
    **{w: 2.5 for w in ("hardest", "furiously")},
}
INTENSIFIERS = {"very", "really", "extremely", "super", "so"}

# unit-ish directions in image axes (x right, y down, z away from the camera)
DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "left": (-1, 0, 0),
    "leftward": (-1, 0, 0),
    "leftwards": (-1, 0, 0),
    "westward": (-1, 0, 0),
    "right": (1, 0, 0),
    "rightward": (1, 0, 0),
    "rightwards": (1, 0, 0),
    "eastward": (1, 0, 0),
    "up": (0, -1, 0),
    "upward": (0, -1, 0),
    "upwards": (0, -1, 0),
    "skyward": (0, -1, 0),
    "skywards": (0, -1, 0),
    "down": (0, 1, 0),
    "downward": (0, 1, 0),
    "downwards": (0, 1, 0),
    "closer": (0, 0, -1),
    "nearer": (0, 0, -1),
    "backward": (0, 0, 1),
    "backwards": (0, 0, 1),
    "back": (0, 0, 1),
    "further": (0, 0, 1),
    "farther": (0, 0, 1),
    "away": (0, 0, 1),
}

# Instruction words -> the word a scene label would use.
SYNONYMS: dict[str, str] = {
    "mug": "cup",
    "teacup": "cup",
    "coffee": "cup",
    "teaspoon": "spoon",
    "dish": "saucer",
    "plate": "saucer",
    "bike": "motorcycle",
    "motorbike": "motorcycle",
    "scooter": "motorcycle",
    "motorcycles": "motorcycle",
    "spaceman": "astronaut",
    "cosmonaut": "astronaut",
    "person": "astronaut",
    "woman": "astronaut",
    "spaceship": "rocket",
    "shuttle": "rocket",
    "missile": "rocket",
    "banner": "flag",
    "building": "temple",
    "pagoda": "temple",
    "shrine": "temple",
    "palace": "temple",
    "kitty": "cat",
    "kitten": "cat",
    "tome": "book",
    "novel": "book",
    "pebble": "rock",
    "boulder": "rock",
    "sphere": "ball",
    "marble": "ball",
    "orb": "ball",
    "cube": "box",
    "crate": "box",
    "carton": "box",
    "tin": "can",
    "bloom": "flower",
    "blossom": "flower",
}

# Nouns a sentence can insert -> (primitive, default material, default size factor)
INSERTABLE: dict[str, tuple[str, str, float]] = {
    "ball": ("sphere", "rubber", 1.0),
    "marble": ("sphere", "glass", 0.4),
    "sphere": ("sphere", "plastic", 1.0),
    "orange": ("sphere", "fruit", 0.9),
    "apple": ("sphere", "fruit", 0.9),
    "egg": ("sphere", "fruit", 0.6),
    "rock": ("sphere", "stone", 0.9),
    "stone": ("sphere", "stone", 0.8),
    "pebble": ("sphere", "stone", 0.4),
    "balloon": ("sphere", "rubber", 1.4),
    "coin": ("cylinder", "metal", 0.4),
    "boulder": ("sphere", "stone", 1.8),
    "box": ("box", "cardboard", 1.2),
    "cube": ("box", "plastic", 1.0),
    "block": ("box", "wood", 1.0),
    "brick": ("box", "stone", 1.0),
    "crate": ("box", "wood", 1.5),
    "book": ("box", "paper", 1.3),
    "can": ("cylinder", "metal", 0.9),
    "cylinder": ("cylinder", "plastic", 1.0),
    "bottle": ("cylinder", "glass", 1.1),
    "barrel": ("cylinder", "wood", 1.6),
    "jar": ("cylinder", "glass", 1.0),
}

COLOURS = {
    "red",
    "green",
    "blue",
    "yellow",
    "orange",
    "purple",
    "pink",
    "white",
    "black",
    "grey",
    "gray",
    "brown",
    "cyan",
    "magenta",
    "gold",
    "golden",
    "silver",
    "beige",
    "navy",
    "teal",
    "lime",
}
SHAPES = {
    "round",
    "tall",
    "flat",
    "square",
    "long",
    "short",
    "thin",
    "wide",
    "rectangular",
    "circular",
    "irregular",
    "oval",
}
# Words for "some object": they match every scene object, then colour/shape/position pick one
# (automatic proposals are labelled like "orange round object").
GENERIC = {"object", "thing", "item", "one", "shape", "blob", "body", "piece"}
SIZES: dict[str, float] = {
    "small": 0.6,
    "tiny": 0.4,
    "little": 0.6,
    "mini": 0.5,
    "big": 1.6,
    "large": 1.6,
    "huge": 2.2,
    "giant": 2.4,
    "enormous": 2.4,
    "medium": 1.0,
}
# position / ordinal qualifiers inside a noun phrase ("the left cup", "the nearest book")
POSITIONS: dict[str, tuple[str, int]] = {
    "left": ("x", -1),
    "leftmost": ("x", -1),
    "right": ("x", 1),
    "rightmost": ("x", 1),
    "top": ("y", -1),
    "upper": ("y", -1),
    "higher": ("y", -1),
    "highest": ("y", -1),
    "topmost": ("y", -1),
    "bottom": ("y", 1),
    "lower": ("y", 1),
    "lowest": ("y", 1),
    "bottommost": ("y", 1),
    "front": ("z", -1),
    "nearest": ("z", -1),
    "closest": ("z", -1),
    "near": ("z", -1),
    "foreground": ("z", -1),
    "back": ("z", 1),
    "far": ("z", 1),
    "farthest": ("z", 1),
    "furthest": ("z", 1),
    "rear": ("z", 1),
    "distant": ("z", 1),
    "background": ("z", 1),
    "biggest": ("area", 1),
    "largest": ("area", 1),
    "bigger": ("area", 1),
    "larger": ("area", 1),
    "smallest": ("area", -1),
    "smaller": ("area", -1),
    "middle": ("mid", 0),
    "center": ("mid", 0),
    "centre": ("mid", 0),
    "central": ("mid", 0),
    "uppermost": ("y", -1),
    "farthest-left": ("x", -1),
}
DETERMINERS = {
    "the",
    "a",
    "an",
    "this",
    "that",
    "these",
    "those",
    "both",
    "all",
    "every",
    "each",
    "another",
    "some",
    "one",
    "two",
    "my",
    "its",
    "his",
    "her",
    "their",
    "our",
}
INDEFINITE = {"a", "an", "another", "some", "one", "new"}
# longest first: the matcher tries multi-word prepositions before their prefixes
PREPOSITIONS = sorted(
    [
        "on top of",
        "in front of",
        "next to",
        "away from",
        "off of",
        "out of",
        "left of",
        "right of",
        "to the left of",
        "to the right of",
        "onto",
        "on",
        "at",
        "into",
        "in",
        "to",
        "toward",
        "towards",
        "against",
        "off",
        "from",
        "over",
        "under",
        "behind",
        "beside",
        "near",
        "above",
        "below",
        "across",
        "along",
        "past",
        "around",
        "by",
        "with",
        "through",
    ],
    key=lambda p: -len(p.split()),
)
POLITE = {
    "please",
    "can",
    "could",
    "would",
    "will",
    "you",
    "kindly",
    "now",
    "just",
    "then",
    "go",
    "ahead",
    "and",
    "i",
    "want",
    "to",
    "like",
    "lets",
    "let's",
    "us",
    "try",
    "gently",
    "softly",
    "quickly",
    "slowly",
    "hard",
    "carefully",
    "lightly",
    "slightly",
    "very",
    "really",
    "firmly",
    "strongly",
    "forcefully",
    "violently",
    "suddenly",
}
CAUSATIVE = {"make", "let", "have", "get", "cause", "watch", "see"}
STOPWORDS = {"of", "it", "them", "is", "are", "be", "so", "that", "which", "while", "as", "its", "there", "here"}
SUPPORT_WORDS = {
    "table": "table",
    "desk": "table",
    "counter": "table",
    "floor": "ground",
    "ground": "ground",
    "shelf": "shelf",
    "wall": "wall",
    "pad": "ground",
    "road": "ground",
    "grass": "ground",
    "earth": "ground",
}
CAMERA_WORDS = {"camera", "viewer", "me", "us", "lens", "screen", "you", "observer", "foreground"}
FRAME_WORDS = {"picture", "frame", "image", "photo", "view", "scene", "shot"}
SKY_WORDS = {"air", "sky", "ceiling", "heavens", "space"}
MATERIAL_ADJ = {
    "wooden": "wood",
    "metal": "metal",
    "metallic": "metal",
    "steel": "steel",
    "iron": "metal",
    "rubber": "rubber",
    "plastic": "plastic",
    "glass": "glass",
    "ceramic": "ceramic",
    "paper": "paper",
    "cardboard": "cardboard",
    "stone": "stone",
    "foam": "foam",
    "leather": "leather",
    "ice": "ice",
    "wood": "wood",
    "bouncy": "rubber",
    "golden": "metal",
    "lead": "metal",
}
WEIGHT_ADJ = {
    "heavy": 3.0,
    "heavier": 3.0,
    "light": 0.35,
    "lighter": 0.35,
    "weightless": 0.2,
    "massive": 4.0,
    "feather": 0.2,
}
SPIN_CCW = {"counterclockwise", "anticlockwise", "counter-clockwise", "anti-clockwise", "ccw"}
SPIN_CW = {"clockwise", "cw"}
# "tip over the vase", "pick up the cup": a particle right after the verb, not a preposition
PARTICLES = {"over", "up", "down", "around", "away", "off", "back", "out", "aside"}


def on_the_table(vec: tuple[float, float, float], side: bool) -> tuple[float, float, float]:
    """A direction word's vector in the picture's terms. Seen from above, "away" (from the
    camera, +z) is across the table to its far side -- up the picture -- and "closer" down
    it; there is no depth to travel in, and moving into the table is meaningless."""
    x, y, z = vec
    return (x, y, z) if side else (x, y - z, 0.0)

# Nouns that name the same kind of thing. A synonym ranks below an exact label: "the cup" is
# the object labelled cup even when a mug stands beside it (resolver.py).
SYNONYM_GROUPS: list[set[str]] = [
    {"cup", "mug", "teacup"},
    {"spoon", "teaspoon", "tablespoon"},
    {"plate", "dish", "saucer"},
    {"motorcycle", "bike", "motorbike", "scooter"},
    {"astronaut", "spaceman", "cosmonaut", "person", "woman", "man"},
    {"rocket", "spaceship", "shuttle", "missile"},
    {"flag", "banner"},
    {"temple", "building", "pagoda", "shrine", "palace"},
    {"cat", "kitty", "kitten"},
    {"book", "tome", "novel"},
    {"rock", "stone", "pebble", "boulder"},
    {"ball", "sphere", "orb", "marble"},
    {"box", "cube", "crate", "carton", "block"},
    {"can", "tin"},
    {"flower", "bloom", "blossom"},
    {"car", "automobile", "vehicle"},
    {"glass", "tumbler"},
    {"napkin", "serviette"},
    {"toolbox", "box"},
    {"tree"},
    {"domino", "tile"},
    {"bottle", "flask"},
]
# Material words used as nouns: "the stone" is the object made of stone.
MATERIAL_NOUNS = {
    "stone": "stone",
    "wood": "wood",
    "glass": "glass",
    "metal": "metal",
    "steel": "steel",
    "iron": "metal",
    "plastic": "plastic",
    "paper": "paper",
    "rubber": "rubber",
    "ceramic": "ceramic",
    "porcelain": "ceramic",
    "cardboard": "cardboard",
    "fabric": "fabric",
    "cloth": "fabric",
    "block": "wood",
}
# Category words: "the utensils" are the spoons, forks and knives.
CATEGORIES: dict[str, set[str]] = {
    "utensil": {"spoon", "fork", "knife"},
    "cutlery": {"spoon", "fork", "knife"},
    "silverware": {"spoon", "fork", "knife"},
    "fruit": {"apple", "orange", "lemon", "banana", "pear"},
    "vehicle": {"car", "motorcycle", "bike", "truck"},
    "animal": {"cat", "dog"},
    "toy": {"car", "block", "ball", "domino"},
    "dish": {"plate", "saucer", "bowl"},
    "container": {"cup", "mug", "glass", "bottle", "jar", "box", "can"},
}
# collective nouns: "remove the cutlery" means all of it
MASS_NOUNS = {"cutlery", "silverware", "crockery", "tableware", "luggage", "furniture"}
# "the solid balls" are the ones whose label lacks the other word
OPPOSITE_WORDS = {"solid": "striped", "solids": "striped", "unstriped": "striped", "plain": "striped"}
# Superlatives on size: axis (h = height, w = width, area) and sign.
SUPERLATIVES: dict[str, tuple[str, int]] = {
    "tallest": ("h", 1),
    "taller": ("h", 1),
    "shortest": ("h", -1),
    "widest": ("w", 1),
    "narrowest": ("w", -1),
    "thinnest": ("w", -1),
    "fattest": ("area", 1),
}
