"""What a planned stage or a flown mission writes for the operator: figures, mission files and the HTML map.

One function per product (:func:`write_plan_outputs` for a stage, :func:`write_mission_outputs` for a mission),
for one aircraft and a team alike; the command line passes its options through, and Python gets the same files.
Each returns what it wrote, one line per file (``path`` or ``path (detail)``).
"""

from __future__ import annotations

from ..errors import InputError


def write_plan_outputs(report, plot=None, export=(), export_format=None, html=None, start_time=None,
                       without=(), raster=None) -> list[str]:
    """The figure (``plot``), the mission files (``export``: one per aircraft for a team, ``NAME-a1.ext`` ...),
    the HTML map of a stage's best plan (:class:`~uavsearch.solvers.report.StageReport`) and the GeoTIFF of the
    maps the stage plans on (``raster``, one band per step)."""
    import sys

    sc, problem, best, team = report.scenario, report.problem, report.best, report.team
    written: list[str] = []
    n = len(problem.members) if team else 1
    name = "" if best is None else f"{sc.name}: {f'team of {n}, ' if team else ''}K = {problem.K}, {best.solver}"
    if plot:
        from .plots import team_figure, walk_figure

        if best is None:
            print("uavsearch: no walk to plot", file=sys.stderr)
        elif team:
            written.append(str(team_figure(problem, best.walks, plot, title=f"{name}, POD {best.objective:.4g}")))
        else:
            from ..models.registry import for_formulation
            from ..problem.walk import rule_breaks

            dropped = f", without {', '.join(without)}" if without else ""
            # the rules the walk breaks, where it breaks them: under the turn rule of the model it was solved on
            broken = rule_breaks(for_formulation(problem, best.formulation), best.walk) \
                if best.extra.get("broken_rules") else None
            written.append(str(walk_figure(problem, best.walk, plot, broken=broken,
                                           title=f"{name}/{best.formulation}{dropped}, POD {best.objective:.4g}")))
    if export:
        from .missionfile import walk_waypoints, write_mission, write_team_missions

        if best is None:
            raise InputError("export", ",".join(map(str, export)), "no solver returned a walk to write")
        for target in export:
            if team:
                written += [str(p) for p in write_team_missions(
                    target, [(walk_waypoints(w, m.scenario, start_time), m.scenario)
                             for m, w in zip(problem.members, best.walks)], export_format)]
            else:
                path = write_mission(target, walk_waypoints(best.walk, sc, start_time), sc, export_format)
                written.append(f"{path} ({len(best.walk)} waypoints, {best.solver}/{best.formulation})")
    if html:
        from .htmlmap import write_html_map, write_team_html_map

        if best is None:
            raise InputError("html", html, "no solver returned a walk to draw")
        title = f"{name}, POD {best.objective:.4g}"
        written.append(str(write_team_html_map(html, sc, walks=best.walks, title=title) if team
                           else write_html_map(html, sc, walk=best.walk, title=title)))
    if raster:
        from .raster import stage_maps, write_probability_raster

        maps, steps = stage_maps(problem.members[0] if team else problem)
        written.append(f"{write_probability_raster(raster, sc, maps, steps, start_time, 'planned map')} "
                       f"({len(steps)} bands: the map at steps {steps[0]}-{steps[-1]})")
    return written


def write_mission_outputs(scenario, results, platforms, K: int, plot=None, gif=None, pod_plot=None, html=None,
                          export=(), export_format=None, start_time=None, raster=None) -> list[str]:
    """A mission's figures (``plot``: snapshots, or for a team the map before and after; ``gif``; ``pod_plot``
    over every planner flown), its mission files (one per aircraft for a team), its HTML map and the GeoTIFF of its
    belief after each step (``raster``); of ``results[0]``, the planner flown first."""
    from . import plots

    sc, main, team = scenario, results[0], len(platforms) > 1
    who = f"team of {len(platforms)}, " if team else ""
    written: list[str] = []
    if plot:
        written.append(str(plots.team_mission_figure(sc, main, plot, platforms) if team
                           else plots.snapshots(sc, main, plot)))
    if gif:
        written.append(str(plots.animation(sc, main, gif)))
    if pod_plot:
        written.append(str(plots.pod_curves(results, pod_plot, title=f"{sc.name}, {who}K={K}", scenario=sc)))
    if html:
        from .htmlmap import write_html_map, write_team_html_map

        title = f"{sc.name}: {main.planner}, {who}POS {main.pod:.3f}"
        written.append(str(write_team_html_map(html, sc, result=main, title=title) if team
                           else write_html_map(html, sc, result=main, title=title)))
    if export:
        from .missionfile import mission_waypoints, write_mission, write_team_missions

        scs = [sc.replace(platform=p) for p in platforms] if team else [sc]
        missions = [(mission_waypoints(main.of_aircraft(j), asc, start_time), asc) for j, asc in enumerate(scs)]
        for target in export:
            if team:
                written += [str(p) for p in write_team_missions(target, missions, export_format)]
            else:
                path = write_mission(target, missions[0][0], sc, export_format)
                written.append(f"{path} ({len(missions[0][0])} waypoints, {main.planner})")
    if raster:
        from .raster import mission_maps, write_probability_raster

        maps, steps = mission_maps(main)
        written.append(f"{write_probability_raster(raster, sc, maps, steps, start_time, 'belief after each step')} "
                       f"({len(steps)} bands, {main.planner})")
    return written


__all__ = ["write_mission_outputs", "write_plan_outputs"]
