"""Graphs: hexagonal lattice, FOV footprints, reduced graph, reachability (Sect. 3.1-3.2).

The walk rules (turns, latest start, heading of a step) and the fixed-wing line graph live one
room up, in :mod:`uavsearch.problem.kinematics`.
"""

from .footprint import fov_matrix, node_rewards
from .lattice import DIRECTIONS, HEADINGS_DEG, HexLattice, heading_between, hex_lattice
from .reachability import reachability_matrix, relocation_steps
from .reduced import adjacency_matrix, platform_graph, reduced_node_set

__all__ = [
    "DIRECTIONS", "HEADINGS_DEG", "HexLattice", "adjacency_matrix", "fov_matrix", "heading_between",
    "hex_lattice", "node_rewards", "platform_graph", "reachability_matrix", "reduced_node_set",
    "relocation_steps",
]
