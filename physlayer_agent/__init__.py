"""PhysLayer: animate a still photo with real physics from one sentence.

The pipeline flows one way: perception -> layering -> planning -> physics -> render.
Every arrow is a model from :mod:`physlayer_agent.schema`, written to a run folder.
"""

from __future__ import annotations

__version__ = "0.1.0"
__all__ = ["__version__"]
