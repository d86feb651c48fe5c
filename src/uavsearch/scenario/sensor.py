"""Sensor model (Sect. 2.2, Sect. 3.3 and Sect. 5.1 of the paper).

Glimpse probability ``pg(d) = 1 - exp(-W / d)`` for a cell whose centre is at
distance ``d`` from the platform (eq. 2 with the search effectiveness of
Sect. 5.1).  For planning, the paper replaces it by the indicator of the field
of view ``FOV(v) = {c : pg(v, c) >= eta}`` (Definition 3.1), i.e. the disc of
radius ``r = W / -ln(1 - eta)``.

Paper trap: the paper states ``W = 0.735`` and ``eta = 0.5`` give a FOV radius
of 2.5.  They give ``0.735 / ln 2 = 1.06``.  We keep the radius 2.5 (it is the
geometry of Fig. 4: it exceeds the hexagon circumradius ``4/sqrt(3) = 2.31``,
so consecutive footprints leave no gaps) and derive ``W = 2.5 ln 2 = 1.733``;
:meth:`Sensor.paper_printed` gives the printed ``W`` and its radius 1.06.
See docs/decisions.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import validate
from ..defaults import MAX_SENSOR_W

#: Distances within this of the FOV radius count as inside (guards the
#: boundary against round-off; L and the enumeration oracle both use it).
FOV_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Sensor:
    """Imperfect sensor with quality ``W`` and FOV threshold ``eta``.

    >>> s = Sensor.from_fov_radius(2.5)
    >>> round(s.W, 4), s.fov_radius
    (1.7329, 2.5)
    >>> round(Sensor.paper_printed().fov_radius, 3)
    1.06
    """

    W: float
    eta: float = 0.5

    def __post_init__(self) -> None:
        object.__setattr__(self, "W", validate.number("sensor.W", self.W, 0, MAX_SENSOR_W, lo_open=True))
        object.__setattr__(self, "eta", validate.number("sensor.eta", self.eta, 0, 1, lo_open=True, hi_open=True))

    @classmethod
    def from_fov_radius(cls, radius: float, eta: float = 0.5) -> Sensor:
        """The sensor whose FOV at threshold ``eta`` has the given radius."""
        radius = validate.number("sensor.fov_radius", radius, 0, MAX_SENSOR_W, lo_open=True)
        eta = validate.number("sensor.eta", eta, 0, 1, lo_open=True, hi_open=True)
        return cls(W=float(radius) * -math.log1p(-eta), eta=float(eta))

    @classmethod
    def paper(cls) -> Sensor:
        """Our reading of Sect. 5.1: FOV radius 2.5 at ``eta = 0.5`` (``W = 1.733``)."""
        return cls.from_fov_radius(2.5, 0.5)

    @classmethod
    def paper_printed(cls) -> Sensor:
        """The printed numbers ``W = 0.735, eta = 0.5`` (FOV radius 1.06)."""
        return cls(W=0.735, eta=0.5)

    @property
    def fov_radius(self) -> float:
        """Radius of ``{d : pg(d) >= eta}`` (Definition 3.1)."""
        radius = self.W / -math.log1p(-self.eta)
        # from_fov_radius round-trips exactly for the user's figure.
        return float(round(radius, 12))

    def glimpse(self, distance: np.ndarray | float) -> np.ndarray:
        """Glimpse probability ``1 - exp(-W/d)`` (eq. 2, Sect. 5.1); 1 at ``d = 0``."""
        d = np.asarray(distance, dtype=float)
        with np.errstate(divide="ignore"):
            return -np.expm1(-self.W / d)

    def in_fov(self, distance: np.ndarray) -> np.ndarray:
        """The planning sensor of Sect. 3.3: True where ``pg >= eta``."""
        return np.asarray(distance) <= self.fov_radius + FOV_TOLERANCE
