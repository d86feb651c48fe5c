"""The search scenario: target grid and prior map, drift, sensor, platform (Sect. 2).

Map convention: ``prior[iy, ix]`` is the probability that the target is in the
cell of column ``ix`` (east, ``x``) and row ``iy`` (north, ``y``); the cell's
centre is at ``((ix + 0.5) * cell_size, (iy + 0.5) * cell_size)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import validate
from ..defaults import MAX_CELL_SIZE, MIN_CELL_SIZE
from ..errors import InputError
from .drift import Drift
from .geo import GeoReference
from .particles import ParticleCloud
from .platform import Platform
from .sensor import Sensor

#: Slack on "total mass at most 1", for maps normalised in floating point.
MASS_TOLERANCE = 1e-9


def validate_prior(prior: Any, field_name: str = "prior") -> np.ndarray:
    """Return ``prior`` as a float array after checking it is a sub-probability map.

    >>> validate_prior([[0.2, 0.3]]).sum()
    np.float64(0.5)
    >>> validate_prior([[0.7, 0.7]])
    Traceback (most recent call last):
    ...
    uavsearch.errors.InputError: prior='<2x1 map>': total mass 1.4 exceeds 1
    """
    try:
        arr = np.array(prior, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(field_name, type(prior).__name__, f"is not a numeric 2-D array ({exc})") from None
    if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise InputError(field_name, f"shape {arr.shape}", "must be a non-empty 2-D array (ny, nx)")
    tag = f"<{arr.shape[1]}x{arr.shape[0]} map>"
    bad = ~np.isfinite(arr)
    if bad.any():
        iy, ix = np.argwhere(bad)[0]
        raise InputError(field_name, tag, f"cell (x={ix}, y={iy}) is {arr[iy, ix]}; every cell must be finite")
    if (arr < 0).any():
        iy, ix = np.argwhere(arr < 0)[0]
        raise InputError(field_name, tag, f"cell (x={ix}, y={iy}) is {arr[iy, ix]:g}; mass must be non-negative")
    total = float(arr.sum())
    if total > 1 + MASS_TOLERANCE:
        raise InputError(field_name, tag, f"total mass {total:.6g} exceeds 1")
    return arr


def check_shape(shape, field: str = "shape") -> tuple[int, int]:
    """A grid's ``(ny, nx)``: two integers >= 1 whose product is at most ``MAX_CELLS`` (checked before any map of
    that shape is allocated)."""
    from ..defaults import MAX_CELLS

    ny, nx = validate.sequence(field, shape, lambda f, v: validate.integer(f, v, 1, MAX_CELLS), min_len=2, max_len=2)
    if ny * nx > MAX_CELLS:
        raise InputError(field, shape, f"has {ny * nx} cells; at most {MAX_CELLS}")
    return ny, nx


@dataclass(frozen=True, eq=False)
class Scenario:
    """Everything the planner is told about the world at the start of a stage."""

    prior: np.ndarray
    cell_size: float = 1.0
    drift: Drift = field(default_factory=Drift)
    sensor: Sensor = field(default_factory=Sensor.paper)
    platform: Platform = field(default_factory=Platform)
    name: str = "scenario"
    meta: dict = field(default_factory=dict)
    #: where the grid is on the Earth and the model's units (None: the abstract mode of the paper's instances)
    geo: GeoReference | None = None
    #: the target's motion as particles (None: the drift of eq. 1); the prior is their map at step 0
    particles: ParticleCloud | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "prior", validate_prior(self.prior))
        self.prior.setflags(write=False)
        object.__setattr__(self, "cell_size", validate.number("cell_size", self.cell_size, MIN_CELL_SIZE, MAX_CELL_SIZE))
        for name, kind in (("drift", Drift), ("sensor", Sensor), ("platform", Platform)):
            if not isinstance(getattr(self, name), kind):
                raise InputError(name, getattr(self, name), f"must be a {kind.__name__}")
        validate.text("name", self.name)
        if not isinstance(self.meta, dict):
            raise InputError("meta", type(self.meta).__name__, "must be a dict")
        validate.instance("geo", self.geo, GeoReference, "a GeoReference or None", allow_none=True)
        validate.instance("particles", self.particles, ParticleCloud, "a ParticleCloud or None", allow_none=True)
        if self.particles is not None:
            at0 = self.particles.histogram(0, self.prior.shape, self.cell_size)
            if not np.allclose(at0, self.prior, rtol=1e-9, atol=1e-15):
                raise InputError("prior", "particles", "must be the particles' map at step 0 (Scenario.from_particles)")

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``."""
        return self.prior.shape  # type: ignore[return-value]

    @property
    def extent(self) -> tuple[float, float]:
        """Width and height of the search area in length units."""
        ny, nx = self.shape
        return nx * self.cell_size, ny * self.cell_size

    def map_at(self, steps: int) -> np.ndarray:
        """The prior drifted ``steps`` steps with no observation (eq. 1), or the particles' map then."""
        if self.particles is not None:
            return self.particles.histogram(steps, self.shape, self.cell_size)
        return self.drift.advance(self.prior, steps)

    @classmethod
    def from_particles(cls, cloud: ParticleCloud, shape: tuple[int, int], cell_size: float = 1.0, **kw) -> Scenario:
        """A scenario whose target moves as ``cloud`` (its map at step 0 is the prior)."""
        shape = check_shape(shape)                  # before the map is allocated (1e5 x 1e5 would be 74.5 GiB)
        validate.instance("particles", cloud, ParticleCloud, "a ParticleCloud")
        prior = cloud.histogram(0, shape, cell_size)
        if not prior.sum() > 0:
            raise InputError("particles", f"{cloud.size} particles",
                             f"none is inside the {shape[1]} x {shape[0]} cell area with positive weight at step 0: "
                             "check the grid, the origin and the units")
        return cls(prior=prior, cell_size=cell_size, particles=cloud, **kw)

    def replace(self, **changes: Any) -> Scenario:
        values = {f: getattr(self, f) for f in ("prior", "cell_size", "drift", "sensor", "platform", "name", "meta", "geo",
                                                "particles")}
        values.update(changes)
        return Scenario(**values)
