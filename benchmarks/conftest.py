"""Benchmark configuration.

``UAVSEARCH_BENCH_SMOKE=1`` (what CI sets) shrinks every parameter grid to
one tiny case per benchmark and one round, so the suite is proved to run in
seconds.  Without it the grids follow the paper's Sect. 5 (K from 6 to 14 and
beyond for the native solver, 28x36 to 500x500 target grids).
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from scipy.special import ndtr

SMOKE = os.environ.get("UAVSEARCH_BENCH_SMOKE", "") not in ("", "0")


def grid(full, smoke):
    return smoke if SMOKE else full


def scaled_dense_scenario(ny: int, nx: int):
    """A centred Gaussian prior whose spread scales with the grid (sigma = size / 12 per axis): the dense map's
    shape on an ``ny x nx`` target grid, for the grid-size and large-area benchmarks."""
    from uavsearch.scenario import Scenario

    ex = ndtr((np.arange(nx + 1) - nx / 2) / (nx / 12))
    ey = ndtr((np.arange(ny + 1) - ny / 2) / (ny / 12))
    prior = np.outer(np.diff(ey), np.diff(ex))
    return Scenario(prior=prior / prior.sum())


@pytest.fixture(scope="session")
def problem_cache():
    return {}
