"""Colours, line styles and markers with one meaning in every figure of the package.

* a **formulation** has one colour (bnb, which reads no formulation, is green everywhere);
* a **backend** has one line style and one marker;
* a **planner** has one colour in every mission figure (the BILP planner red, the baselines in greys and
  earth tones), and a team's aircraft have theirs (:data:`TEAM_COLOURS` in :mod:`.plots`).
"""

from __future__ import annotations

FORMULATION_COLOURS = {
    "native": "tab:green",                 # bnb (no formulation)
    "paper": "tab:pink",
    "paper-corrected": "tab:red",
    "paper-reduced": "tab:purple",
    "flow": "tab:blue",
    "flow-occupancy": "tab:cyan",
    "flow-fixed": "tab:orange",
    "flow-fixed-elementary": "tab:olive",
    "flow-fixed-bidirectional": "gold",
    "paper-fixed": "tab:brown",
}
BACKEND_STYLES = {"bnb": ("-", "^"), "highs": ("-", "o"), "scip": ("--", "s"), "cpsat": ("-.", "D"),
                  "cvxpy": (":", "v"), "gurobi": ((0, (5, 1)), "P"), "enumerate": ((0, (1, 1)), "x")}
PLANNER_COLOURS = {"bilp": "tab:red", "joint": "tab:red", "sequential": "tab:orange", "independent": "tab:blue",
                   "apf": "tab:grey", "greedy": "tab:purple", "parallel": "tab:brown", "sweep": "tab:brown",
                   "parallel-split": "tab:brown", "square": "tab:olive", "single": "tab:green"}
#: the time-limit line: drawn over the curves, in a colour no curve has
LIMIT_STYLE = {"color": "black", "linestyle": (0, (6, 3)), "linewidth": 1.6, "alpha": 0.85, "zorder": 6}
#: the paper's Table 1 line (Gurobi's mean time)
PAPER_STYLE = {"color": "0.35", "linestyle": "--", "marker": "s", "markersize": 3, "linewidth": 1.0, "zorder": 5}

_EXTRA = ("tab:gray", "gold", "teal", "navy", "maroon", "lime")


def formulation_colour(name: str) -> str:
    """A formulation's colour (a plug-in's from a fixed spare list, by its name, so it is stable too)."""
    if name in FORMULATION_COLOURS:
        return FORMULATION_COLOURS[name]
    return _EXTRA[sum(map(ord, name)) % len(_EXTRA)]


def backend_style(name: str) -> tuple:
    """A backend's ``(line style, marker)``."""
    return BACKEND_STYLES.get(name, ((0, (3, 1, 1, 1)), "*"))


def planner_colour(name: str) -> str:
    base = name.split(" aircraft ")[0]
    return PLANNER_COLOURS.get(base, _EXTRA[sum(map(ord, base)) % len(_EXTRA)])


def solver_style(label: str) -> dict:
    """A ``backend/formulation`` label's curve style: the formulation's colour, the backend's line and marker."""
    backend, _, form = label.partition("/")
    line, marker = backend_style(backend)
    return {"color": formulation_colour(form or "native"), "linestyle": line, "marker": marker, "markevery": 0.1,
            "markersize": 4, "linewidth": 1.4}


__all__ = ["BACKEND_STYLES", "FORMULATION_COLOURS", "LIMIT_STYLE", "PAPER_STYLE", "PLANNER_COLOURS",
           "backend_style", "formulation_colour", "planner_colour", "solver_style"]
