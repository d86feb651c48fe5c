"""The size of a problem, estimated before it is built: what would take minutes or exhaust memory is refused.

:func:`build_problem` asks :func:`check_size` first, so the command line and a Python caller are refused alike,
with the estimate, before any lattice is made (limits: :mod:`uavsearch.defaults`).
"""

from __future__ import annotations

import math

from ..defaults import HEADING_SLOTS, MAX_CELLS, MAX_K, MAX_LATTICE_NODES, MAX_STATE_STEPS
from ..errors import InputError


def check_size(scenario, K: int) -> None:
    """Refuse (:class:`InputError`, naming the field) a horizon, grid, lattice or footprint beyond the limits."""
    if not 1 <= K <= MAX_K:
        raise InputError("K", K, f"the lookahead must lie in 1..{MAX_K}")
    ny, nx = scenario.shape
    if ny * nx > MAX_CELLS:
        raise InputError("instance", f"{nx}x{ny} grid", f"has {ny * nx:,} cells; at most {MAX_CELLS:,} are supported")
    spacing, r = scenario.platform.spacing, scenario.sensor.fov_radius
    w, h = scenario.extent
    nodes = (w / spacing + 2) * (h / (spacing * 0.866) + 2)          # hexagonal rows are sqrt(3)/2 apart
    if nodes > MAX_LATTICE_NODES or not math.isfinite(nodes):
        raise InputError("platform.speed", scenario.platform.speed, f"gives a lattice of about {nodes:,.0f} nodes; "
                                                                    "too fine")
    cells_per_fov = min(math.pi * (r / scenario.cell_size) ** 2, float(ny * nx))    # a footprint sees the grid at most
    if cells_per_fov * min(nodes, ny * nx) > 2e9:
        raise InputError("sensor.fov_radius", r, f"covers about {cells_per_fov:,.0f} cells per footprint; too large")
    states = nodes * (HEADING_SLOTS if scenario.platform.is_fixed_wing else 1) * K
    if states > MAX_STATE_STEPS:
        raise InputError("K", K, f"with {nodes:,.0f} lattice nodes gives about {states:,.0f} (state, step) pairs; "
                         f"at most {MAX_STATE_STEPS:,} are supported")


__all__ = ["check_size"]
