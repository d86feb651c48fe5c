"""How a planning stage begins (Sect. 3.2, 3.6 and 5.1).

* :class:`FreeStart`: the paper's experiment setting, ``s_reloc = M``; every node
  can be occupied at the first planning step, the walk may begin anywhere.
* :class:`Relocation`: the platform is at a point and first relocates at the
  platform's ``relocation_speed``; reachability ``R`` (eq. 8) and the relocation
  constraint (15) apply.
* :class:`StartState`: the platform is at node ``v_0`` having come from
  ``v_{-1}``; the connecting constraints (16)-(17) apply.  The heading (degrees,
  a multiple of 60) gives ``v_{-1} = v_0 - l (cos h, sin h)``; a rotary-wing
  platform ignores it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError


@dataclass(frozen=True)
class FreeStart:
    def describe(self) -> str:
        return "free (s_reloc = M)"


@dataclass(frozen=True)
class Relocation:
    x: float
    y: float

    def describe(self) -> str:
        return f"relocate from ({self.x:g}, {self.y:g})"


@dataclass(frozen=True)
class StartState:
    x: float
    y: float
    heading_deg: float = 0.0

    def __post_init__(self) -> None:
        h = self.heading_deg
        if not (isinstance(h, (int, float)) and math.isfinite(h)) or abs(h / 60 - round(h / 60)) > 1e-9:
            raise InputError("start.heading", h, "must be a multiple of 60 degrees (the lattice headings)")

    @property
    def heading_index(self) -> int:
        return int(round(self.heading_deg / 60)) % 6

    def describe(self) -> str:
        return f"state ({self.x:g}, {self.y:g}) heading {self.heading_deg:g} deg"


Start = FreeStart | Relocation | StartState


def parse_start(text: str) -> Start:
    """CLI syntax: ``free``, ``X,Y`` (relocate) or ``X,Y,HEADING`` (start state)."""
    if text.strip().lower() == "free":
        return FreeStart()
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise InputError("start", text, "must be 'free', 'X,Y' or 'X,Y,HEADING'") from None
    if not all(math.isfinite(v) for v in values):
        raise InputError("start", text, "coordinates must be finite")
    if len(values) == 2:
        return Relocation(*values)
    if len(values) == 3:
        return StartState(*values)
    raise InputError("start", text, "must be 'free', 'X,Y' or 'X,Y,HEADING'")
