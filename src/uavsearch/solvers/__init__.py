"""Solvers: backends that compile the BILP spec (HiGHS, SCIP, CP-SAT, CVXPY) and native ones (bnb, enumeration,
the sequential team heuristic)."""

from .api import solve
from .base import Backend, NativeBackend, SpecBackend
from .registry import available_backends, backend_classes, backend_names, get_backend, get_backend_class
from .result import RawSolution, SolveOptions, SolveResult, Status, relative_gap

__all__ = ["Backend", "NativeBackend", "RawSolution", "SolveOptions", "SolveResult", "SpecBackend", "Status",
           "available_backends", "backend_classes", "backend_names", "get_backend", "get_backend_class", "relative_gap", "solve"]
