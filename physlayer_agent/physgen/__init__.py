"""PhysGen scene folders -> our Scene and AnimationPlan, in a run folder.

PhysGen (Liu et al., ECCV 2024) ships scenes as folders of a photo, its inpainted background,
a mask of segment ids, depth/normal/shading arrays and a ``sim.yaml``. By default the import
follows PhysGen's own simulation semantics, so a scene plays as PhysGen plays it.

- :mod:`.folder` reads and checks the folder (nothing written);
- :mod:`.semantics` is what PhysGen's simulation does to each object at t=0 (its primitives,
  the push at the body's local origin);
- :mod:`.convert` builds the Scene, the plan and the run folder.
"""

from __future__ import annotations

from .convert import (
    LAYER_MODES,
    PHYSGEN_DT,
    SEMANTICS,
    Conversion,
    ImportResult,
    convert,
    fit_masses,
    hull_area,
    import_physgen,
    write_run,
)
from .folder import PX_PER_M, PhysGenObject, PhysGenScene, SimConfig, read_scene, read_sim_yaml
from .semantics import StartBody, circle_body, polygon_body, push

__all__ = [
    "PX_PER_M",
    "PHYSGEN_DT",
    "LAYER_MODES",
    "SEMANTICS",
    "PhysGenObject",
    "SimConfig",
    "PhysGenScene",
    "Conversion",
    "ImportResult",
    "StartBody",
    "read_sim_yaml",
    "read_scene",
    "convert",
    "write_run",
    "import_physgen",
    "fit_masses",
    "hull_area",
    "circle_body",
    "polygon_body",
    "push",
]
