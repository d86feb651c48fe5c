"""What the mission knows about the target: a drifting map (eq. 1) or a particle cloud, updated by Bayes.

The mission simulator (:mod:`uavsearch.planning.mission`) asks a belief four things each step: drift one
step, observe from a waypoint (return the probability of detecting now and keep only the mass not
detected, eq. 4 with ``B = 1``), the scenario a planner should see now, and the map to draw.  A sampled
true target is drawn from, and detected by, the belief too.

* :class:`MapBelief`: the map ``pc`` drifted by a whole-cell shift; the target is a cell.
* :class:`ParticleBelief`: particle weights ``w_p``, each particle moving as the cloud says; the sensor's
  glimpse ``pg`` is evaluated at each particle's position and ``w_p <- w_p (1 - pg)``; the target is a
  particle.  The planner sees the cloud from now on with the current weights, so the BILP counts each
  particle once with what is left of it.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .state import detection_map


class MapBelief:
    def __init__(self, scenario, sensor_range: float | None):
        self.sc, self.range = scenario, sensor_range
        self.pc = np.array(scenario.prior, dtype=float)
        self.t = 0

    def advance(self) -> None:
        self.t += 1
        self.pc = self.sc.drift.advance(self.pc, 1)

    def observe(self, xy) -> tuple[float, np.ndarray]:
        """``(probability of detecting now, pg)``; the belief keeps the mass not detected."""
        pg = detection_map(self.sc, xy, self.range)
        p = float((self.pc * pg).sum())
        self.pc = self.pc * (1.0 - pg)
        return p, pg

    def scenario_now(self):
        return self.sc.replace(prior=np.clip(self.pc, 0.0, None))

    def map(self) -> np.ndarray:
        return self.pc.copy()

    # -- a sampled true target --------------------------------------------------------------------------
    def draw_target(self, rng):
        total = self.pc.sum()
        if total <= 0:
            raise InputError("prior", "empty map", "sampled mode needs probability mass")
        c = rng.choice(self.pc.size, p=(self.pc / total).ravel())
        return divmod(int(c), self.sc.shape[1])           # (iy, ix)

    def move_target(self, target):
        return target[0] + self.sc.drift.dy, target[1] + self.sc.drift.dx

    def detects(self, target, pg, rng) -> bool:
        ny, nx = self.sc.shape
        return 0 <= target[0] < ny and 0 <= target[1] < nx and rng.random() < pg[target]

    # -- many sampled targets at once (planning/trials.py) ---------------------------------------------
    def target_weights(self) -> np.ndarray:
        """What a target is drawn from: the mass of each initial cell."""
        return self.pc.ravel()

    def target_glimpse(self, cells: np.ndarray, xy) -> np.ndarray:
        """``pg`` now, from ``xy``, of targets that started in ``cells`` and drifted with the map (eq. 1); NaN for
        a target that has drifted off the map (it can no longer be looked for)."""
        ny, nx = self.sc.shape
        iy, ix = np.divmod(cells, nx)
        iy, ix = iy + self.t * self.sc.drift.dy, ix + self.t * self.sc.drift.dx
        on = (iy >= 0) & (iy < ny) & (ix >= 0) & (ix < nx)
        out = np.full(cells.size, np.nan)
        out[on] = detection_map(self.sc, xy, self.range)[iy[on], ix[on]]
        return out


class ParticleBelief:
    def __init__(self, scenario, sensor_range: float | None):
        self.sc, self.range = scenario, sensor_range
        self.cloud = scenario.particles
        self.w = np.array(self.cloud.weight, dtype=float)
        self.t = 0

    def advance(self) -> None:
        self.t += 1
        self.cloud.at(self.t)                              # refuses a step beyond the particle data

    def glimpse(self, xy) -> np.ndarray:
        """``pg`` of every particle from a waypoint at ``xy`` (0 outside the area or beyond the sensor's range)."""
        x, y = self.cloud.at(self.t)
        inside = self.cloud.inside(self.t, self.sc.extent)
        d = np.hypot(np.where(inside, x, np.inf) - xy[0], np.where(inside, y, np.inf) - xy[1])
        r = self.sc.sensor.fov_radius if self.range is None else self.range
        pg = np.where(d <= r + 1e-9, self.sc.sensor.glimpse(np.where(np.isfinite(d), d, 1.0)), 0.0)
        return np.where(inside, pg, 0.0)

    def observe(self, xy) -> tuple[float, np.ndarray]:
        pg = self.glimpse(xy)
        p = float((self.w * pg).sum())
        self.w = self.w * (1.0 - pg)
        return p, pg

    def scenario_now(self):
        from ..scenario import Scenario
        from ..scenario.particles import ParticleCloud

        c = self.cloud.later(self.t)
        cloud = ParticleCloud(c.x, c.y, np.clip(self.w, 0.0, None), c.group)
        sc = self.sc
        return Scenario.from_particles(cloud, sc.shape, sc.cell_size, drift=sc.drift, sensor=sc.sensor,
                                       platform=sc.platform, name=sc.name, meta=sc.meta, geo=sc.geo)

    def map(self) -> np.ndarray:
        from ..scenario.particles import ParticleCloud

        c = self.cloud
        return ParticleCloud(c.x, c.y, np.clip(self.w, 0.0, None)).histogram(self.t, self.sc.shape, self.sc.cell_size)

    def draw_target(self, rng):
        total = self.w.sum()
        if total <= 0:
            raise InputError("particles", "no weight", "sampled mode needs probability mass")
        return int(rng.choice(self.w.size, p=self.w / total))

    def move_target(self, target):
        return target                                      # a particle index: the cloud moves it

    def detects(self, target, pg, rng) -> bool:
        return rng.random() < pg[target]

    def target_weights(self) -> np.ndarray:
        return self.w

    def target_glimpse(self, particles: np.ndarray, xy) -> np.ndarray:
        return self.glimpse(xy)[particles]


def belief_of(scenario, sensor_range: float | None):
    return ParticleBelief(scenario, sensor_range) if scenario.particles is not None else MapBelief(scenario, sensor_range)
