"""The paper's random instance generators (Sect. 5.1).

Both use the paper's platform (``s = l = 4``, ``s_reloc = M``), sensor and
drift (one cell east per step).

* dense: 100 x 100 grid, bivariate normal prior with mean ``(50, 30)`` and
  ``diag(s1^2, s2^2)``, ``s^2 ~ U(40, 75)``.  A cell's mass is the normal
  probability of the cell's square, renormalised to 1 over the grid.
* scattered: 28 x 36 grid, read as numpy's (rows, columns): 28 rows north-south,
  36 columns east-west (the drift axis), each cell positive
  with probability ``xi ~ U(0.1, 0.5)``, uniform mass over positive cells.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ndtr

from ..errors import InputError
from .drift import Drift
from .platform import Platform
from .scenario import Scenario
from .sensor import Sensor

GENERATORS = ("dense", "scattered")


def dense_instance(seed: int, platform: Platform | None = None, sensor: Sensor | None = None,
                   shape: tuple[int, int] = (100, 100), mean: tuple[float, float] = (50.0, 30.0)) -> Scenario:
    """A dense-pdf instance of Sect. 5.1(i).

    >>> sc = dense_instance(0)
    >>> sc.shape, round(float(sc.prior.sum()), 12)
    ((100, 100), 1.0)
    """
    (ny, nx), platform, sensor, mean = _checked(shape, platform, sensor, mean)
    rng = np.random.default_rng(_seed(seed))
    var_x, var_y = rng.uniform(40.0, 75.0, size=2)
    ex = ndtr((np.arange(nx + 1) - mean[0]) / np.sqrt(var_x))
    ey = ndtr((np.arange(ny + 1) - mean[1]) / np.sqrt(var_y))
    prior = np.outer(np.diff(ey), np.diff(ex))
    prior /= prior.sum()
    return Scenario(
        prior=prior, drift=Drift(1, 0), sensor=sensor, platform=platform,
        name=f"dense-{seed}", meta={"generator": "dense", "seed": seed, "sigma2": [float(var_x), float(var_y)]},
    )


def scattered_instance(seed: int, platform: Platform | None = None, sensor: Sensor | None = None,
                       shape: tuple[int, int] = (28, 36)) -> Scenario:
    """A scattered-pdf instance of Sect. 5.1(ii).

    >>> sc = scattered_instance(0)
    >>> sc.shape, bool(np.isclose(sc.prior.sum(), 1.0))
    ((28, 36), True)
    """
    (ny, nx), platform, sensor, _ = _checked(shape, platform, sensor)
    rng = np.random.default_rng(_seed(seed))
    xi = rng.uniform(0.1, 0.5)
    positive = rng.random((ny, nx)) < xi
    while not positive.any():  # vanishingly rare; keeps the map a probability
        positive = rng.random((ny, nx)) < xi
    prior = positive / positive.sum()
    return Scenario(
        prior=prior, drift=Drift(1, 0), sensor=sensor, platform=platform,
        name=f"scattered-{seed}", meta={"generator": "scattered", "seed": seed, "xi": float(xi)},
    )


def generate(kind: str, seed: int, **kwargs) -> Scenario:
    """``generate("dense", 3)`` or ``generate("scattered", 3)``."""
    if kind == "dense":
        return dense_instance(seed, **kwargs)
    if kind == "scattered":
        return scattered_instance(seed, **kwargs)
    raise InputError("instance", kind, f"unknown generator; choose one of {', '.join(GENERATORS)} or a file path")


def check_design(instances, Ks, seeds) -> tuple[list[str], list[int], list[int]]:
    """A design of generated instances (the sweep's, the library's, the experiments'): the generator types, the
    lookaheads (1..``MAX_K``) and the seeds (each a list; ``seeds=range(20)``), checked once for every entry point
    and the command line alike."""
    from .. import validate
    from ..defaults import MAX_K

    instances = validate.sequence("instances", instances, lambda f, v: validate.choice(f, v, GENERATORS))
    Ks = validate.sequence("K", Ks, lambda f, v: validate.integer(f, v, 1, MAX_K))
    seeds = validate.sequence("seeds", seeds, lambda f, v: validate.integer(f, v, 0, 2**31 - 1))
    return instances, Ks, seeds


def _seed(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError("seed", seed, "must be a non-negative integer")
    return int(seed)


def _checked(shape, platform, sensor, mean=None):
    """A generator's arguments at the boundary: the grid's ``(ny, nx)`` (bounded by ``MAX_CELLS``), the platform
    and the sensor (None: the paper's), the dense map's mean."""
    from .. import validate
    from .scenario import check_shape

    ny, nx = check_shape(shape)
    validate.instance("platform", platform, Platform, "a Platform or None", allow_none=True)
    validate.instance("sensor", sensor, Sensor, "a Sensor or None", allow_none=True)
    if mean is not None:
        mean = validate.pair("mean", mean, names=("x", "y"))
    return (ny, nx), (Platform() if platform is None else platform), (Sensor.paper() if sensor is None else sensor), mean
