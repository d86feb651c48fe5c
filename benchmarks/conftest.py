"""Benchmark configuration.

``UAVSEARCH_BENCH_SMOKE=1`` (what CI sets) shrinks every parameter grid to
one tiny case per benchmark and one round, so the suite is proved to run in
seconds.  Without it the grids follow the paper's Sect. 5 (K from 6 to 14 and
beyond for the native solver, 28x36 to 500x500 target grids).
"""

from __future__ import annotations

import os

import pytest

SMOKE = os.environ.get("UAVSEARCH_BENCH_SMOKE", "") not in ("", "0")


def grid(full, smoke):
    return smoke if SMOKE else full


@pytest.fixture(scope="session")
def problem_cache():
    return {}
