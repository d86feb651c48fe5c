"""Planning: the receding-horizon framework with feedback (Sect. 4) and baseline planners."""

from .baselines import APFPlanner, GreedyPlanner, PatternPlanner
from .bilp import BILPPlanner
from .mission import MODES, MissionResult, simulate
from .state import MissionState, allowed_moves
from .team_planners import TEAM_PLANNERS, IndependentPlanner, JointPlanner, SplitPatternPlanner

PLANNERS = ("bilp", "apf", "greedy", "parallel", "square")


def make_planner(name: str, K: int = 10, solver: str = "bnb", seconds_per_step: float = 20.0, tau: float = 1e-4,
                 launch: tuple[float, float] | None = None, dilated: bool = True, aircraft: int = 1,
                 separation: bool = True):
    """The planner ``name`` for one aircraft (:data:`PLANNERS`) or, with ``aircraft > 1``, for a team
    (:data:`TEAM_PLANNERS`; ``bilp`` is the joint plan, ``parallel`` the sweep split into strips)."""
    from .. import validate
    from ..defaults import MAX_K, MAX_TIME_LIMIT
    from ..errors import InputError
    from ..problem.team import MAX_TEAM
    from ..solvers.registry import get_backend_class

    name = validate.text("planner", name)
    K = validate.integer("K", K, 1, MAX_K)
    get_backend_class(solver)                       # a registered backend (installed or not: asked when flown)
    seconds_per_step = validate.number("seconds_per_step", seconds_per_step, 0, MAX_TIME_LIMIT, lo_open=True)
    tau = validate.number("tau", tau, 0, 1, hi_open=True)
    launch = validate.pair("launch", launch, names=("x", "y"), allow_none=True)
    dilated = validate.boolean("dilated", dilated)
    aircraft = validate.integer("aircraft", aircraft, 1, MAX_TEAM)
    separation = validate.boolean("separation", separation)
    if aircraft > 1:
        if name in ("bilp", "joint"):
            return JointPlanner(K, solver=solver, seconds_per_step=seconds_per_step, tau=tau, separation=separation,
                                dilated=dilated)
        if name == "sequential":
            return JointPlanner(K, solver="sequential", tau=tau, separation=separation, dilated=dilated)
        if name == "independent":
            return IndependentPlanner(K, aircraft, solver=solver, seconds_per_step=seconds_per_step, tau=tau,
                                      dilated=dilated)
        if name in ("parallel", "sweep", "parallel-split"):
            return SplitPatternPlanner(aircraft)
        raise InputError("planner", name, f"a team flies one of {', '.join(TEAM_PLANNERS)}")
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


__all__ = ["APFPlanner", "BILPPlanner", "GreedyPlanner", "IndependentPlanner", "JointPlanner", "MODES", "MissionResult",
           "MissionState", "PLANNERS", "PatternPlanner", "SplitPatternPlanner", "TEAM_PLANNERS", "allowed_moves",
           "make_planner", "simulate"]
