"""Many jobs at once: ``physlayer batch`` on a local process pool or a Dask cluster.

- :mod:`.jobs` reads the jobs file, :mod:`.keys` gives each job its content hash,
- :mod:`.executor` runs any function over many items (:func:`run_jobs`), on :mod:`.local`
  processes or a :mod:`.dask` cluster, re-running the items of lost workers,
- :mod:`.runner` runs animate jobs into atomic run folders and resumes finished ones,
- :mod:`.summary` writes the CSV, the markdown table and the contact sheet.

The names below are loaded on first use, so importing the package is cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["run_jobs", "Outcome", "load_jobs", "Job", "job_key", "run_batch", "run_job", "BatchResult"]

_WHERE = {"run_jobs": "executor", "Outcome": "executor", "load_jobs": "jobs", "Job": "jobs", "job_key": "keys",
          "run_batch": "runner", "run_job": "runner", "BatchResult": "runner"}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
