"""Benchmark sweeps and reports: the paper's Table 1 design, a results database, tables and plots."""

from .store import ResultStore
from .sweep import RunSpec, plan_table1, run_one, run_sweep

__all__ = ["ResultStore", "RunSpec", "plan_table1", "run_one", "run_sweep"]
