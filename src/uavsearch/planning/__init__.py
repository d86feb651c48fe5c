"""Planning: the receding-horizon framework with feedback (Sect. 4) and baseline planners."""

from .baselines import APFPlanner, GreedyPlanner, PatternPlanner
from .bilp import BILPPlanner
from .mission import MODES, MissionResult, simulate
from .state import MissionState, allowed_moves

PLANNERS = ("bilp", "apf", "greedy", "parallel", "square")


def make_planner(name: str, K: int = 10, solver: str = "bnb", seconds_per_step: float = 20.0, tau: float = 1e-4,
                 launch: tuple[float, float] | None = None, dilated: bool = True):
    from ..errors import InputError

    if name in ("bilp",):
        return BILPPlanner(K, solver=solver, seconds_per_step=seconds_per_step, tau=tau, launch=launch,
                           dilated=dilated)
    if name == "apf":
        return APFPlanner()
    if name == "greedy":
        return GreedyPlanner()
    if name in ("parallel", "sweep"):      # "sweep" is the old name (it is also a command)
        return PatternPlanner("parallel")
    if name == "square":
        return PatternPlanner("square")
    raise InputError("planner", name, f"unknown; choose one of {', '.join(PLANNERS)}")


__all__ = ["APFPlanner", "BILPPlanner", "GreedyPlanner", "MODES", "MissionResult", "MissionState", "PLANNERS",
           "PatternPlanner", "allowed_moves", "make_planner", "simulate"]
