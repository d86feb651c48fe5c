"""What every machine-readable result carries: the schema version, the package and solver versions, the options,
the machine and the time (docs/results-format.md).

``json_safe`` turns what JSON cannot hold (NaN and infinities, NumPy scalars and arrays) into what it can, so every
``--json`` output is strict JSON (``json.loads`` of another language reads it).
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import platform
from typing import Any

from .defaults import RESULT_SCHEMA_VERSION


def machine() -> dict:
    """The machine a result was measured on."""
    return {"python": platform.python_version(), "implementation": platform.python_implementation(),
            "system": platform.system(), "release": platform.release(), "machine": platform.machine(),
            "processor": platform.processor() or None, "cpus": os.cpu_count()}


def provenance(options=None, results=(), command: str | None = None) -> dict:
    """The ``meta`` block of a result: schema version, package version, the command, the options (a
    :class:`~uavsearch.solvers.SolveOptions`; its warm start as a flag), each solver's version, the machine and
    the UTC time."""
    from . import __version__

    opts = None
    if options is not None:
        opts = {"time_limit": options.time_limit, "threads": options.threads, "rel_gap": options.rel_gap,
                "seed": options.seed, "warm_start": options.warm_start is not None,
                "solver_options": dict(options.solver_options)}
    versions = {}
    for r in results:
        if getattr(r, "solver_version", ""):
            versions[r.solver] = r.solver_version
    return {"schema_version": RESULT_SCHEMA_VERSION, "uavsearch": __version__, "command": command,
            "options": opts, "solver_versions": versions, "machine": machine(),
            "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")}


def json_safe(obj: Any) -> Any:
    """``obj`` with non-finite floats as ``None`` and NumPy values as Python ones, recursively."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if hasattr(obj, "tolist") and not isinstance(obj, (str, bytes)):
        return json_safe(obj.tolist())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, (str, int, bool)) or obj is None:
        return obj
    if hasattr(obj, "value") and isinstance(obj.value, str):      # enums
        return obj.value
    try:
        f = float(obj)
    except (TypeError, ValueError):
        return str(obj)
    return f if math.isfinite(f) else None


__all__ = ["json_safe", "machine", "provenance"]
