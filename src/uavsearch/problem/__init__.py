"""Problem: elements, location matrix and the time-expanded walk structure (Sect. 3.4-3.5)."""

from .elements import Elements, build_elements
from .kinematics import (FIXED_WING_TURNS, NO_HEADING, PRINTED_14_TURNS, WalkStructure, fixed_wing_line_graph,
                         latest_start, next_headings, turn_allowed)
from .problem import DEFAULT_TAU, SearchProblem, build_problem
from .start import FreeStart, Relocation, Start, StartState, parse_start
from .walk import RuleBreak, Walk, Waypoint, check_walk, make_walk, model_path, rule_breaks, walk_objective

__all__ = [
    "DEFAULT_TAU", "Elements", "FIXED_WING_TURNS", "FreeStart", "NO_HEADING", "PRINTED_14_TURNS", "Relocation",
    "RuleBreak", "SearchProblem", "Start", "StartState", "Walk", "WalkStructure", "Waypoint", "build_elements", "build_problem",
    "check_walk", "fixed_wing_line_graph", "latest_start", "make_walk", "model_path", "next_headings", "parse_start", "rule_breaks",
    "turn_allowed", "walk_objective",
]
