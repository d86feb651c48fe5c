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
from .belief import belief_of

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
    """``trials`` seeded targets against the waypoints of the expected-mode mission ``result``: each drawn from the
    map's cells (or the cloud's particles) by mass, moved and seen as the mission's belief says."""
    if isinstance(trials, bool) or not isinstance(trials, int) or not 1 <= trials <= MAX_TRIALS:
        raise InputError("trials", trials, f"must be an integer in 1..{MAX_TRIALS}")
    belief = belief_of(scenario, sensor_range)
    w = np.asarray(belief.target_weights(), dtype=float)
    total = float(w.sum())
    if total <= 0:
        raise InputError("particles" if scenario.particles is not None else "prior", "no mass",
                         "sampled trials need probability mass")
    rng = np.random.default_rng(seed)
    who = rng.choice(w.size, size=trials, p=w / total)
    # a target is in the area with probability `total` (a map after some search sums below 1)
    alive = rng.random(trials) < total
    detected = np.zeros(trials, dtype=np.int64)
    for t, pos in enumerate(result.positions, 1):
        belief.advance()
        if pos is None or not alive.any():
            continue
        idx = np.flatnonzero(alive)
        pg = belief.target_glimpse(who[idx], pos)
        here = ~np.isnan(pg)                        # a target that left the map is not looked for
        idx, pg = idx[here], pg[here]
        hit = rng.random(idx.size) < pg
        detected[idx[hit]] = t
        alive[idx[hit]] = False
    return TrialsResult(result.planner, trials, len(result.positions), detected, result.cumulative_pod.copy())


def trials_table(rows: list[dict], scenario, steps: int, seed: int) -> str:
    """The trials of each planner (``TrialsResult.summary()`` rows) as a header and a markdown table; times to
    detection in minutes on the Earth, in steps otherwise."""
    sc = scenario
    unit = "min" if sc.geo is not None else "steps"
    scale = sc.geo.step_seconds / 60 if sc.geo is not None else 1.0
    trials = rows[0]["trials"] if rows else 0
    lines = [f"instance {sc.name}, {sc.platform.kind}, {steps} steps, {trials} sampled targets (seed {seed})",
             f"| planner | found | POS (95 % CI) | expected POS | time to detection ({unit}): mean | quartiles |",
             "|---|---:|---|---:|---:|---|"]
    for r in rows:
        q = "-" if r["ttd_mean"] is None else " / ".join(f"{v * scale:.3g}" for v in r["ttd_quartiles"])
        mean = "-" if r["ttd_mean"] is None else f"{r['ttd_mean'] * scale:.3g}"
        lines.append(f"| {r['planner']} | {r['detected']}/{r['trials']} | {r['pos']:.3f} ({r['pos_95ci'][0]:.3f}-"
                     f"{r['pos_95ci'][1]:.3f}) | {r['expected_pos']:.3f} | {mean} | {q} |")
    return "\n".join(lines)

