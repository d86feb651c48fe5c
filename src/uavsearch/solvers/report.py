"""What one stage's comparison says, as JSON and as text: :class:`StageReport`.

``uavsearch solve`` prints this; from Python, :func:`compare_stage` gives the same object as the command line
(``report.to_dict()`` is the ``--json`` output, ``report.text()`` the table and the plan).  One aircraft and a
team are the same report: a team's plan is one walk per aircraft.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .result import SolveOptions, SolveResult


@dataclass
class StageReport:
    scenario: object
    problem: object                 # a SearchProblem or a TeamProblem
    options: SolveOptions
    results: list[SolveResult]
    specs: dict = field(default_factory=dict)       # formulation -> the spec its MILP backends shared
    disagreements: list[str] = field(default_factory=list)
    walk_lps: list = field(default_factory=list)    # (formulations, turns, WalkLPResult): one aircraft only
    team_lp: object = None                          # a team's TeamLPResult (the set-packing master's bound)
    warm_start: object = None

    @property
    def team(self) -> bool:
        return hasattr(self.problem, "members")

    @property
    def best(self) -> SolveResult | None:
        """The result whose plan is flown: a team's best plan; for one aircraft the first result with a walk
        (every exact result is the optimum; under ``--without`` it is the changed model's walk asked for)."""
        if self.team:
            return max((r for r in self.results if r.walks), key=lambda r: r.objective, default=None)
        return next((r for r in self.results if r.walk is not None), None)

    @property
    def proved(self) -> bool:
        return any(r.objective is not None and r.status.value == "optimal" for r in self.results)

    def to_dict(self) -> dict:
        """The ``solve --json`` object (docs/results-format.md): provenance, the instance, the problem, every
        result; with one result its fields at the top level as well."""
        from ..provenance import json_safe, provenance

        sc = self.scenario
        # the instance's own meta first: its keys never override the name and the shape
        out = {"meta": provenance(self.options, self.results, "solve"),
               "instance": {**sc.meta, "name": sc.name, "shape": list(sc.shape)}, "problem": self.problem.describe(),
               **({"team": self.problem.describe()} if self.team else {}),
               "results": [r.to_dict() for r in self.results], "agree": not self.disagreements,
               "disagreements": list(self.disagreements)}
        if len(self.results) == 1:
            out = {**out, **self.results[0].to_dict()}
        if self.walk_lps:
            out["walk_lp"] = [{"formulations": fs, "turns": list(turns), "bound": r.bound, "lp_value": r.lp_value,
                               "converged": r.converged, "iterations": r.iterations, "columns": r.columns,
                               "seconds": r.seconds, "subgradient_bound": r.subgradient_bound}
                              for fs, turns, r in self.walk_lps]
        if self.team_lp is not None:
            out["team_lp"] = self.team_lp.record()
        best = self.best
        if sc.geo is not None and best is not None and not self.team:
            from dataclasses import asdict

            from ..field.missionfile import walk_waypoints

            out["waypoints_geo"] = [asdict(w) for w in walk_waypoints(best.walk, sc)]
        return json_safe(out)

    def text(self) -> str:
        """The header, the models' sizes, the results table and the plan, as ``solve`` prints them."""
        from .table import results_table

        sc, d, lines = self.scenario, self.problem.describe(), []
        if self.team:
            lines.append(f"instance {sc.name}, team of {d['aircraft']}, K={d['K']}, {d['elements']} shared elements, "
                         f"separation {'on' if d['separation'] else 'off'}")
        else:
            lines.append(f"instance {sc.name} {sc.shape[1]}x{sc.shape[0]}, {d['platform']}, K={d['K']}, "
                         f"start {d['start']}")
            lines.append(f"reduced graph: {d['reduced_nodes']} of {d['lattice_nodes']} lattice nodes "
                         f"(tau={d['tau']:g}), {d['elements']} elements, FOV radius {sc.sensor.fov_radius:g}")
        if self.warm_start is not None:
            lines.append(f"warm start: greedy walk of {len(self.warm_start)} waypoints")
        lines += [f"model {form}: {spec.size().format()}" for form, spec in self.specs.items()]
        lines += ["", results_table(self.results)]            # one table for one aircraft and for a team
        for r in self.results:
            loaded = (r.extra or {}).get("kernel_seconds")
            if loaded and loaded > 1.0:
                lines.append(f"\n{r.solver}: loading its compiled kernels took {loaded:.1f} s in this process (numba "
                             "compiles them on the first run after an install and caches them), not counted in solve s")
        for fs, _, r in self.walk_lps:
            state = "converged" if r.converged else f"stopped, the master at {r.lp_value:.6g}"
            which = f" of {', '.join(fs)}" if len(self.walk_lps) > 1 else ""
            lines.append(f"\nLP over walks{which} (the Lagrangian dual of bnb's bound, by column generation): "
                         f"{r.bound:.6g} ({state}; {r.iterations} iterations, {r.columns} walks, {r.seconds:.2f} s)")
        if self.team_lp is not None:
            r = self.team_lp
            state = "converged" if r.converged else f"stopped, the master at {r.lp_value:.6g}"
            lines.append(f"\nLP over the members' walks (each element once, priced exactly by bnb): {r.bound:.6g} "
                         f"({state}; {r.iterations} iterations, {r.columns} walks, {r.seconds:.2f} s); the best plan "
                         f"is within {100 * r.gap:.2f} % of it")
        best = self.best
        if best is not None and self.team:
            lines.append(f"\nteam plan ({best.solver}, probability of detection {best.objective:.6g}):")
            for j, w in enumerate(best.walks, 1):
                lines.append(f"aircraft {j} ({self.problem.members[j - 1].scenario.platform.kind}):")
                lines.append("  " + w.format(sc.geo).replace("\n", "\n  "))
        elif best is not None:
            lines.append(f"\nwalk ({best.solver}, probability of detection {best.objective:.6g}):")
            lines.append(best.walk.format(sc.geo))
            lines += [f"  breaks: {rule}" for rule in best.extra.get("broken_rules", [])]
        return "\n".join(lines)

    def reduction_warning(self, reduction: str) -> str | None:
        """The warning that the reduced graph may have cut a better walk (one aircraft), or None."""
        p = self.problem
        if self.team or p.tau <= 0:
            return None
        best_value = max((r.objective for r in self.results if r.objective is not None), default=None)
        if not p.reduction_may_cut(best_value):
            return None
        # the advice names only what would change the graph: --tau 0 always, --reduction exact when it is not in use
        advice = "--tau 0" if reduction == "exact" else "--tau 0 or --reduction exact"
        why = "" if self.proved else (" (no solver proved its walk optimal, so the value it is judged by is only a "
                                      "lower bound)")
        return (f"the reduced graph (tau={p.tau:g}, reduction {reduction}) may have cut a better walk{why}; re-run "
                f"with {advice} to be sure")


def compare_stage(scenario, problem, solvers: list[str], formulations: list[str], options: SolveOptions | None = None,
                  root_lp: bool = False, walk_lp: bool = False, progress: bool = False, without: tuple[str, ...] = (),
                  rel_gap: float = 0.0, team_lp: bool = False) -> StageReport:
    """Every (formulation, backend) pair on one stage (:func:`~uavsearch.solvers.compare.compare`), cross-checked
    (:func:`~uavsearch.solvers.compare.disagreements`), with the LP over walks of each turn rule when ``walk_lp``
    (one aircraft), and for a team the set-packing master's bound on the best plan when ``team_lp``
    (:mod:`uavsearch.native.team_lp`)."""
    from .compare import compare, disagreements

    options = options or SolveOptions()
    results, specs, _ = compare(problem, solvers, formulations, options, root_lp=root_lp, progress=progress,
                                without=without)
    report = StageReport(scenario, problem, options, results, specs, warm_start=options.warm_start)
    if walk_lp and not report.team:      # the LP over walks is one aircraft's
        from ..models.registry import for_formulation
        from ..native.walk_lp import walk_lp_bound

        by_turns: dict = {}
        for form in formulations:
            by_turns.setdefault(for_formulation(problem, form).turns, []).append(form)
        report.walk_lps = [(fs, turns, walk_lp_bound(problem.with_turns(turns), time_limit=options.time_limit))
                           for turns, fs in by_turns.items()]
    elif team_lp and report.team and report.best is not None:  # the set-packing master, certifying the best plan
        from ..models.registry import FORMULATIONS, for_formulation
        from ..native.team_lp import team_lp_bound

        best = report.best
        # the bound of the turn rule the best plan flies
        team = for_formulation(problem, best.formulation) if best.formulation in FORMULATIONS else problem
        report.team_lp = team_lp_bound(team, time_limit=options.time_limit, plan=team.paths(best.walks))
    report.disagreements = disagreements(results, rel_gap) if len(results) > 1 else [
        f"{r.solver}: {r.status.value}: {r.message}" for r in results if r.status.value == "error"]
    return report


__all__ = ["StageReport", "compare_stage"]
