"""The built-in demo: a table-top scene rendered at run time, one instruction per task type.

``physlayer demo`` runs it; :mod:`.scene` draws the photo and knows its true geometry.
"""

from __future__ import annotations

from .scene import BASE_SIZE, DEMO_TASKS, DemoObject, DemoScene, DemoTask, render_demo_scene

__all__ = ["DemoObject", "DemoScene", "DemoTask", "DEMO_TASKS", "render_demo_scene", "BASE_SIZE"]
