"""Perception: a photo -> a Scene (segmentation, depth, layers, supports, inpainting,
intrinsics).

One module per idea: ``io`` (reading inputs with limits), ``segment`` (GrabCut + watershed,
proposals), ``describe`` (colour/shape words, ids), ``sam`` (SAM ONNX), ``horizon``,
``depth`` (ground plane, Depth Anything / MiDaS ONNX), ``inpaint`` (Telea/NS/FSR, LaMa),
``intrinsics`` (normals, shading/albedo, light), ``supports``, ``scene_sheet`` (the diagnostic
picture), ``options`` and ``scene_builder`` (analyze itself).

Importing this package is cheap; OpenCV and onnxruntime load when analyze runs.
"""

from __future__ import annotations

from .options import AnalyzeOptions, ObjectHint, parse_object_hint
from .scene_builder import analyze

__all__ = ["analyze", "AnalyzeOptions", "ObjectHint", "parse_object_hint"]
