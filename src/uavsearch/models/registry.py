"""Formulations by name: each turns a problem into a :class:`BILPSpec`."""

from __future__ import annotations

from typing import Callable

from ..errors import InputError
from ..graphs.reduced import FIXED_WING_TURNS, PRINTED_14_TURNS
from ..problem.problem import SearchProblem
from .flow import build_flow
from .paper import build_paper
from .spec import BILPSpec

#: name -> (builder, one-line description)
FORMULATIONS: dict[str, tuple[Callable[[SearchProblem], BILPSpec], str]] = {
    "paper-corrected": (lambda p: build_paper(p, corrected=True),
                        "eqs. (9)-(18) with the closed neighbourhood in (14): no back-flight (default)"),
    "paper": (lambda p: build_paper(p, corrected=False),
              "eqs. (9)-(18) exactly as printed: (14) with a_vv = 0 admits v -> w -> v"),
    "paper-reduced": (lambda p: build_paper(p, corrected=True, reduced=True),
                      "paper-corrected with sparse (13), pruned (node, time) pairs and merged elements"),
    "flow": (lambda p: build_flow(p, entry_coverage=True),
             "line-graph flow, pruned states, merged elements, coverage by entries (tightest LP)"),
    "flow-occupancy": (lambda p: build_flow(p, entry_coverage=False),
                       "line-graph flow with the paper's per-visit coverage row (10)"),
}
DEFAULT_FORMULATION = "paper-corrected"


def formulation_turns(name: str) -> tuple[int, ...]:
    """The fixed-wing turns a formulation admits (the printed paper also admits 180 degrees)."""
    return PRINTED_14_TURNS if name == "paper" else FIXED_WING_TURNS


def build_spec(problem: SearchProblem, formulation: str = DEFAULT_FORMULATION) -> BILPSpec:
    if formulation not in FORMULATIONS:
        raise InputError("formulation", formulation, f"unknown; choose one of {', '.join(FORMULATIONS)}")
    return FORMULATIONS[formulation][0](problem)
