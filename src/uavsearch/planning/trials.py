"""Time to detection over many sampled targets (``simulate --mode sampled --trials N``).

A sampled mission (``mission.simulate(..., mode="sampled")``) draws one true target from the prior and
stops when it is detected.  Until then every planner sees only "not detected yet", so the waypoints it
flies do not depend on where the target really is: the sampled mission *is* the expected-mode mission,
cut at the detection.  :func:`run_trials` therefore flies the mission once and draws ``N`` seeded targets
against its waypoints: each target starts in a cell drawn from the prior, drifts with the map (eq. 1),
and at each waypoint is detected with the sensor's glimpse probability ``pg`` at its cell (eq. 2).  That
gives N exact samples of the time to detection for the price of one mission.

The empirical probability of success (the fraction of targets detected by step ``t``) converges to the
expected mission's cumulative POS (eq. 7); the test checks they agree within the sampling error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .state import detection_map

#: refuse more trials than this (each is cheap, but the result holds them all)
MAX_TRIALS = 1_000_000


@dataclass
class TrialsResult:
    planner: str
    trials: int
    steps: int
    detected_at: np.ndarray          # (N,) step of detection, 0 where the target was not detected
    expected_pos: np.ndarray         # (steps,) the expected mission's cumulative POS

    @property
    def empirical_pos(self) -> np.ndarray:
        """Fraction of the targets detected by each step ``t = 1..steps``."""
        hits = np.bincount(self.detected_at[self.detected_at > 0], minlength=self.steps + 1)[1:]
        return np.cumsum(hits) / self.trials

    @property
    def found(self) -> np.ndarray:
        return self.detected_at[self.detected_at > 0]

    def summary(self) -> dict:
        f = self.found
        pos = float(self.empirical_pos[-1])
        se = float(np.sqrt(max(pos * (1 - pos), 1e-12) / self.trials))
        q = np.percentile(f, [25, 50, 75]).tolist() if f.size else [None] * 3
        return {"planner": self.planner, "trials": self.trials, "detected": int(f.size), "pos": pos,
                "pos_95ci": [max(0.0, pos - 1.96 * se), min(1.0, pos + 1.96 * se)],
                "expected_pos": float(self.expected_pos[-1]),
                "ttd_mean": float(f.mean()) if f.size else None, "ttd_quartiles": q}


def run_trials(scenario, result, trials: int, seed: int = 0, sensor_range: float | None = None) -> TrialsResult:
    """``trials`` seeded targets against the waypoints of the expected-mode mission ``result``."""
    if isinstance(trials, bool) or not isinstance(trials, int) or not 1 <= trials <= MAX_TRIALS:
        raise InputError("trials", trials, f"must be an integer in 1..{MAX_TRIALS}")
    if scenario.particles is not None:
        return _particle_trials(scenario, result, trials, seed, sensor_range)
    pc = np.asarray(scenario.prior, dtype=float)
    total = float(pc.sum())
    if total <= 0:
        raise InputError("prior", "empty map", "sampled trials need probability mass")
    ny, nx = scenario.shape
    rng = np.random.default_rng(seed)
    cells = rng.choice(pc.size, size=trials, p=(pc / total).ravel())
    # a target is in the map with probability `total` (a map after some search sums below 1)
    inside = rng.random(trials) < total
    iy, ix = np.divmod(cells, nx)
    detected = np.zeros(trials, dtype=np.int64)
    alive = inside.copy()
    dx, dy = scenario.drift.dx, scenario.drift.dy
    for t, pos in enumerate(result.positions, 1):
        iy, ix = iy + dy, ix + dx                   # the drift of eq. (1), one step
        if pos is None or not alive.any():
            continue
        pg = detection_map(scenario, pos, sensor_range)
        on = alive & (iy >= 0) & (iy < ny) & (ix >= 0) & (ix < nx)
        idx = np.flatnonzero(on)
        hit = rng.random(idx.size) < pg[iy[idx], ix[idx]]
        detected[idx[hit]] = t
        alive[idx[hit]] = False
    return TrialsResult(result.planner, trials, len(result.positions), detected, result.cumulative_pod.copy())


def _particle_trials(scenario, result, trials: int, seed: int, sensor_range) -> TrialsResult:
    """The same with a particle cloud: each target is a particle drawn by weight, seen with ``pg`` at its position."""
    from .belief import ParticleBelief

    belief = ParticleBelief(scenario, sensor_range)
    w = belief.w
    total = float(w.sum())
    if total <= 0:
        raise InputError("particles", "no weight", "sampled trials need probability mass")
    rng = np.random.default_rng(seed)
    who = rng.choice(w.size, size=trials, p=w / total)
    alive = rng.random(trials) < total
    detected = np.zeros(trials, dtype=np.int64)
    for t, pos in enumerate(result.positions, 1):
        belief.advance()
        if pos is None or not alive.any():
            continue
        pg = belief.glimpse(pos)
        idx = np.flatnonzero(alive)
        hit = rng.random(idx.size) < pg[who[idx]]
        detected[idx[hit]] = t
        alive[idx[hit]] = False
    return TrialsResult(result.planner, trials, len(result.positions), detected, result.cumulative_pod.copy())
