"""Graphs: hexagonal lattice, FOV footprints, reduced graph, line graph, reachability (Sect. 3.1-3.2)."""

from .footprint import fov_matrix, node_rewards
from .lattice import DIRECTIONS, HEADINGS_DEG, HexLattice, heading_between, hex_lattice
from .reachability import reachability_matrix, relocation_steps
from .reduced import (FIXED_WING_TURNS, PRINTED_14_TURNS, adjacency_matrix, fixed_wing_line_graph,
                      platform_graph, reduced_node_set, turn_allowed)

__all__ = [
    "DIRECTIONS", "FIXED_WING_TURNS", "HEADINGS_DEG", "HexLattice", "PRINTED_14_TURNS", "adjacency_matrix",
    "fixed_wing_line_graph", "fov_matrix", "heading_between", "hex_lattice", "node_rewards", "platform_graph",
    "reachability_matrix", "reduced_node_set", "relocation_steps", "turn_allowed",
]
