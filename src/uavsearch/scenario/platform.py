"""Platform model (eq. 6, Sect. 3.1, Figs. 1-2 and 5-6).

Constant speed ``s``: one step of the walk is ``l = s`` length units (one time
step is the unit of time), so the platform lattice has spacing ``l``.  Heading
changes are multiples of ``gamma = 60`` degrees: a fixed-wing platform turns by
-60, 0 or +60 degrees; a rotary-wing one goes to any of the 6 neighbours or
hovers.  ``relocation_speed`` (``s_reloc > s``) is used before the search starts
(Sect. 3.2); ``inf`` is the paper's ``M``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from .. import validate
from ..defaults import MAX_SPEED, MIN_SPEED
from ..errors import InputError

PlatformKind = Literal["fixed-wing", "rotary-wing"]
PLATFORM_KINDS: tuple[str, ...] = ("fixed-wing", "rotary-wing")


@dataclass(frozen=True)
class Platform:
    """An aerial platform; ``speed`` is the lattice spacing ``l`` per time step."""

    kind: PlatformKind = "fixed-wing"
    speed: float = 4.0
    relocation_speed: float = math.inf

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        validate.choice("platform.kind", self.kind, PLATFORM_KINDS)
        set_(self, "speed", validate.number("platform.speed", self.speed, MIN_SPEED, MAX_SPEED))
        reloc = validate.number("platform.relocation_speed", self.relocation_speed, finite=False)
        if not reloc > self.speed:
            raise InputError(
                "platform.relocation_speed", self.relocation_speed,
                f"must exceed the search speed {self.speed} (Sect. 3.2: s_reloc > s); use inf for the paper's M",
            )
        set_(self, "relocation_speed", reloc)

    @property
    def is_fixed_wing(self) -> bool:
        return self.kind == "fixed-wing"

    @property
    def spacing(self) -> float:
        """Lattice spacing ``l = s`` (distance flown in one time step)."""
        return float(self.speed)
