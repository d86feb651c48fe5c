"""Problem: elements, location matrix and the time-expanded walk structure (Sect. 3.4-3.5)."""

from .elements import Elements, build_elements
from .kinematics import NO_HEADING, WalkStructure
from .problem import DEFAULT_TAU, SearchProblem, build_problem
from .start import FreeStart, Relocation, Start, StartState, parse_start
from .walk import Walk, Waypoint, check_walk, make_walk, model_path, walk_objective

__all__ = [
    "DEFAULT_TAU", "Elements", "FreeStart", "NO_HEADING", "Relocation", "SearchProblem", "Start", "StartState",
    "Walk", "WalkStructure", "Waypoint", "build_elements", "build_problem", "check_walk", "make_walk",
    "model_path", "parse_start", "walk_objective",
]
