"""The conformance cases: standard small problems every backend must solve exactly (the CVXPY/MOI idea).

Each case is small enough for exhaustive enumeration and covers one corner of
the problem: fixed/rotary wing x free start / relocation / start state, dense
and scattered maps, drift along x, y and the diagonal, two lattice spacings.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..problem import FreeStart, Relocation, StartState, build_problem
from ..scenario import Drift, Platform, Scenario, Sensor, scattered_instance


@dataclass(frozen=True)
class Case:
    id: str
    kind: str          # fixed-wing | rotary-wing
    start: str         # free | relocation | state
    K: int
    make: object       # () -> SearchProblem

    def problem(self):
        p = self.make()
        assert p.K == self.K, f"case {self.id} built K={p.K}, declared K={self.K}"
        return p


def _scenario(seed: int, kind: str, map_kind: str, shape=(13, 15), spacing=4.0, drift=(1, 0),
              reloc=np.inf) -> Scenario:
    plat = Platform(kind=kind, speed=spacing, relocation_speed=reloc)
    if map_kind == "dense":
        # a Gaussian blob scaled to the small grid, total mass below 1 (a map after some search)
        ny, nx = shape
        rng = np.random.default_rng(seed)
        x = (np.arange(nx) + 0.5 - nx / 2) / rng.uniform(2, 4)
        y = (np.arange(ny) + 0.5 - ny / 2) / rng.uniform(2, 4)
        prior = np.exp(-0.5 * (x[None, :] ** 2 + y[:, None] ** 2))
        prior = prior / prior.sum() * rng.uniform(0.6, 1.0)
    else:
        sc = scattered_instance(seed, platform=plat, shape=shape)
        prior = sc.prior
    return Scenario(prior=prior, drift=Drift(*drift), sensor=Sensor.paper(), platform=plat,
                    name=f"{map_kind}-{seed}")


def _cases() -> list[Case]:
    out: list[Case] = []
    drifts = [(1, 0), (0, 1), (1, 1), (0, 0)]
    seed = 0
    for kind in ("fixed-wing", "rotary-wing"):
        K_free = 6 if kind == "fixed-wing" else 4
        for map_kind in ("dense", "scattered"):
            for spacing in (4.0, 3.0):
                seed += 1
                s, d = seed, drifts[seed % 4]
                shape = (16, 20) if spacing == 4.0 else (12, 15)
                # free start (the paper's experiments)
                out.append(Case(f"{kind}-{map_kind}-l{spacing:g}-free-s{s}", kind, "free", K_free,
                                lambda s=s, kind=kind, mk=map_kind, sp=spacing, d=d, sh=shape, K=K_free: build_problem(
                                    _scenario(s, kind, mk, sh, sp, d), K, FreeStart(), tau=0.0)))
                # relocation from a corner at s_reloc = 1.5 s
                out.append(Case(f"{kind}-{map_kind}-l{spacing:g}-reloc-s{s}", kind, "relocation", K_free,
                                lambda s=s, kind=kind, mk=map_kind, sp=spacing, d=d, sh=shape, K=K_free: build_problem(
                                    _scenario(s, kind, mk, sh, sp, d, reloc=1.5 * sp), K,
                                    Relocation(0.0, 0.0), tau=0.0)))
                # start state in the middle of the map
                K_state = 7 if kind == "fixed-wing" else 5
                out.append(Case(f"{kind}-{map_kind}-l{spacing:g}-state-s{s}", kind, "state", K_state,
                                lambda s=s, kind=kind, mk=map_kind, sp=spacing, d=d, sh=shape, K=K_state:
                                _state_problem(_scenario(s, kind, mk, sh, sp, d), K, 60 * (s % 6))))
    # maps of small total mass (late stages of a mission): every backend must stay exact at any scale
    for scale, s in ((1e-3, 21), (1e-6, 22)):
        out.append(Case(f"fixed-wing-dense-l4-free-scaled{scale:g}-s{s}", "fixed-wing", "free", 6,
                        lambda s=s, scale=scale: build_problem(_scaled(_scenario(s, "fixed-wing", "dense", (16, 20)),
                                                                       scale), 6, FreeStart(), tau=0.0)))
        out.append(Case(f"rotary-wing-scattered-l4-state-scaled{scale:g}-s{s}", "rotary-wing", "state", 5,
                        lambda s=s, scale=scale: _state_problem(
                            _scaled(_scenario(s, "rotary-wing", "scattered", (16, 20)), scale), 5, 0.0)))
    return out


def _scaled(sc: Scenario, scale: float) -> Scenario:
    return sc.replace(prior=sc.prior * scale, name=f"{sc.name}-x{scale:g}")


def _state_problem(sc: Scenario, K: int, heading: float):
    from ..graphs import hex_lattice

    w, h = sc.extent
    lat = hex_lattice(w, h, sc.platform.spacing)
    v, _ = lat.nearest(w / 2, h / 2)
    return build_problem(sc, K, StartState(float(lat.x[v]), float(lat.y[v]), heading), tau=0.0)


CASES = _cases()


def paper_scale_scattered(seed: int, K: int, kind: str = "fixed-wing"):
    """A real Sect. 5.1 scattered instance (for backend agreement beyond enumeration)."""
    return build_problem(scattered_instance(seed, platform=Platform(kind=kind)), K)
