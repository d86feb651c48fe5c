"""uavsearch: plan the search path of an aircraft looking for a drifting target, and compare MILP solvers on it.

Exit status: 0 success; 1 a solver failed or backends disagree; 2 bad input (one line naming the field);
130 interrupted.  `uavsearch COMMAND --help` tells more.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

from . import validate
from .defaults import DEFAULT_FORMULATION, MAX_K, MAX_SENSOR_W, MAX_TIME_LIMIT
from .problem.team import MAX_TEAM
from .errors import InputError, SolverNotAvailable, UavsearchError

EXIT_OK, EXIT_FAIL, EXIT_INPUT = 0, 1, 2
#: the sensor's FOV radius in target cells, at most (a footprint far larger than any map is a typo)
MAX_FOV_RADIUS = 1e4
#: most seeds or mission steps a command accepts
MAX_COUNT = 10_000


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse's own errors are bad input too: one line, exit 2
        print(f"uavsearch: error: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(EXIT_INPUT)


def _checked(check, field: str, *bounds, **kw):
    """An argparse ``type=``: the text parsed and checked by :mod:`uavsearch.validate` (the same checks as the
    Python API), a refusal naming the field and the value."""
    def convert(text: str):
        try:
            return validate.from_text(check, text, field, *bounds, **kw)
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = field                      # argparse names the type in its messages
    return convert


def _start_time(text: str):
    from .field.missionfile import parse_start_time

    try:
        return parse_start_time(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


_int = lambda field, lo=None, hi=None: _checked(validate.integer, field, lo, hi)              # noqa: E731
_num = lambda field, lo=None, hi=None, **kw: _checked(validate.number, field, lo, hi, **kw)  # noqa: E731
_seconds = lambda field: _num(field, 0, MAX_TIME_LIMIT, lo_open=True)                         # noqa: E731


def _add_instance_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("instance")
    g.add_argument("--instance", default="dense", help="dense | scattered | path to an instance JSON file")
    g.add_argument("--seed", type=_int("seed", 0, 2**31 - 1), default=0, help="generator seed (dense/scattered)")
    g.add_argument("-K", "--lookahead", dest="K", type=_int("K", 1, MAX_K), default=8, help="planning horizon K (>= 1)")
    g.add_argument("--platform", action="append", default=None, metavar="KIND[:SPEED[:START]]",
                   help="override the instance's platform (fixed-wing | rotary-wing); repeated: a team, one aircraft "
                        "each, e.g. --platform fixed-wing:4 --platform rotary-wing:4:30,10")
    g.add_argument("--start", default="free",
                   help="free (s_reloc = M, the paper's setting) | X,Y (relocate from a point) | "
                        "X,Y,HEADING (start state: connecting constraints)")
    g.add_argument("--relocation-speed", type=_num("relocation_speed", 0, None, lo_open=True), help="s_reloc for --start X,Y (default: instance's)")
    g.add_argument("--tau", type=_num("tau", 0, 1), default=None,
                   help="reduced-graph threshold, relative to the map's mass (default 1e-4; 0 keeps the whole lattice)")
    g.add_argument("--reduction", choices=["exact", "paper"], default="exact",
                   help="exact: grow the kept nodes by K-1 moves so no walk between islands of mass is cut; "
                        "paper: Sect. 3.2's threshold alone (may cut walks; said when it might have)")
    g.add_argument("--fov-radius", type=_num("fov_radius", 0, MAX_FOV_RADIUS, lo_open=True), help="sensor FOV radius (default 2.5, W derived at eta)")
    g.add_argument("--sensor-w", type=_num("sensor_w", 0, MAX_SENSOR_W, lo_open=True), help="sensor quality W (the paper prints 0.735)")
    g.add_argument("--eta", type=_num("eta", 0, 1, lo_open=True, hi_open=True), default=None, help="FOV threshold eta (default 0.5)")
    g.add_argument("--particles", default=None, metavar="FILE",
                   help="target motion from a particle cloud (.csv or OpenDrift-style .nc) instead of the drift; "
                        "the prior becomes the particles' map at step 0")
    geo = p.add_argument_group("position on the Earth (overrides the instance's geo section)")
    geo.add_argument("--origin", default=None, metavar="LAT,LON",
                     help="latitude, longitude (WGS 84) of the grid's south-west corner")
    geo.add_argument("--cell-size-m", type=_num("cell_size_m", 0, 1e5, lo_open=True), default=None, help="side of a cell in metres (with --origin)")
    geo.add_argument("--altitude-m", type=_num("altitude_m", 0, 20000), default=None, help="flight altitude above home (default 100)")
    geo.add_argument("--speed-kn", type=_num("speed_kn", 0, 2e4, lo_open=True), default=None,
                     help="ground speed in knots; sets the step duration (default: 20 s per step)")


def _add_export_args(p: argparse.ArgumentParser, required: bool = False) -> None:
    p.add_argument("--html", default=None, metavar="FILE",
                   help="an interactive map of the result (one HTML file, works offline: Leaflet inlined, no tiles)")
    p.add_argument("--export", action="append", default=None, required=required, metavar="FILE",
                   help="write the walk as a mission file: .plan (QGroundControl), .waypoints (QGC WPL 110), "
                        ".geojson or .kml; repeatable (several files from one solve); needs a position on the "
                        "Earth (--origin or the instance's geo)")
    p.add_argument("--start-time", default=None, metavar="ISO8601", type=_start_time,
                   help="the mission's start (step 0), e.g. 2026-12-17T06:00:00Z: GeoJSON and KML waypoints get "
                        "absolute UTC times (.plan and .waypoints have no time field)")
    p.add_argument("--format", dest="export_format", choices=["plan", "wpl", "geojson", "kml"], default=None,
                   help="mission-file format (default: from the suffix)")


def _add_solver_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("solver")
    g.add_argument("--solver", default="bnb",
                   help="bnb (native exact, default) | highs | scip | cpsat | cvxpy | enumerate | all")
    g.add_argument("--formulation", default=None,
                   help="one of `uavsearch formulations` (paper-corrected, paper, paper-reduced, paper-fixed, flow, "
                        "flow-occupancy, flow-fixed), or all (default: paper-corrected)")
    g.add_argument("--root-lp", action="store_true",
                   help="also solve each model's LP relaxation (root bound), and the LP over walks (the strongest "
                        "bound any prices on the elements give: the Lagrangian dual of bnb's bound)")
    g.add_argument("--warm-start", action="store_true", help="give each MILP backend a greedy walk as MIP start")
    g.add_argument("--time-limit", type=_seconds("time_limit"), default=None, help="seconds per solve (> 0)")
    g.add_argument("--threads", type=_int("threads", 1, 256), default=1, help="threads (MILP backends) or processes (bnb) per solve")
    g.add_argument("--gap", type=_num("gap", 0, 1, hi_open=True), default=1e-6, help="relative optimality gap")
    g.add_argument("--verbose", action="store_true", help="show the solver's log (the solver prints it, on standard output)")
    g.add_argument("--solver-seed", type=_int("solver_seed", 0, 2**31 - 1), default=0, help="the solver's own random seed (--seed is the instance's)")
    g.add_argument("--solver-option", action="append", default=[], metavar="KEY=VALUE",
                   help="an option passed to the solver as it is (repeatable), e.g. mip_heuristic_effort=0.1")


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Each default printed once: appended only where the help does not already speak of it, and never for
    flags, empty defaults or None."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (action.default in (None, False, [], "", argparse.SUPPRESS) or action.nargs == 0
                or "default" in text.lower() or not action.option_strings):
            return text
        return text + " (default: %(default)s)"


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = _Parser(prog="uavsearch", description=__doc__.split("\n\nExit status")[0],
                     epilog="Exit status" + __doc__.split("\n\nExit status")[1], formatter_class=_HelpFormatter)
    parser.add_argument("--version", action="version", version=f"uavsearch {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser, title="commands",
                                metavar="COMMAND")
    _defaults = {"formatter_class": _HelpFormatter}
    s = sub.add_parser("solve", **_defaults, help="solve one planning stage and print the walk")
    _add_instance_args(s)
    _add_solver_args(s)
    s.add_argument("--json", action="store_true", help="print the whole result as one JSON object")
    s.add_argument("--plot", default=None, metavar="PNG",
                   help="draw the lattice, the drifted map at each step, the FOV discs and the walk (.png/.pdf/.svg)")
    s.add_argument("--without", default="", metavar="FAMILY[,FAMILY]",
                   help="drop constraint families (e.g. kinematics) and show the walk the relaxed model flies "
                        "and the rules it breaks (MILP solvers only)")
    _add_export_args(s)
    _add_team_args(s, "a team of aircraft (joint plan; the solver may be bnb, highs, scip, cpsat, cvxpy, "
                      "sequential, enumerate)")
    pl = sub.add_parser("plan", **_defaults, help="plan one stage and write it as a mission file (solve with --export)")
    _add_instance_args(pl)
    _add_solver_args(pl)
    pl.add_argument("--json", action="store_true", help="print the whole result as one JSON object")
    pl.add_argument("--plot", default=None, metavar="PNG", help="draw the stage, as solve --plot")
    pl.add_argument("--without", default="", help=argparse.SUPPRESS)
    _add_export_args(pl, required=True)
    _add_team_args(pl, "a team of aircraft (one mission file per aircraft and --export: NAME-a1.ext, NAME-a2.ext, ...)")
    e = sub.add_parser("export", **_defaults, help="write the BILP of an instance as MPS or LP")
    _add_instance_args(e)
    e.add_argument("--formulation", default=None, help="the formulation to write (default: paper-corrected)")
    e.add_argument("--format", choices=["mps", "lp"], default=None, help="default: the output file's suffix")
    e.add_argument("-o", "--output", required=True, help="the file to write: .mps, .mps.gz or .lp")
    i = sub.add_parser("instance", **_defaults, help="generate an instance and save it as JSON")
    i.add_argument("--instance", default="dense", choices=["dense", "scattered"], help="the paper's generator")
    i.add_argument("--seed", type=_int("seed", 0, 2**31 - 1), default=0, help="generator seed")
    i.add_argument("--platform", choices=["fixed-wing", "rotary-wing"], help="the platform (default: fixed-wing)")
    i.add_argument("-o", "--output", required=True, help="the instance JSON file to write")
    w = sub.add_parser("sweep", **_defaults, help="run the paper's Table 1 design into a results database (resumable)")
    w.add_argument("--db", required=True, help="SQLite results database (created if missing)")
    w.add_argument("--instances", default="dense,scattered", help="instance types, comma-separated")
    w.add_argument("--seeds", type=_int("seeds", 1, MAX_COUNT), default=20, help="seeds 0..N-1 per K and instance type")
    w.add_argument("-K", "--lookahead", "--K", dest="K", default="6,8,10,12,14", help="comma-separated lookaheads")
    w.add_argument("--formulations", default="paper-corrected,flow", help="formulations, comma-separated")
    w.add_argument("--solvers", default="highs,bnb", help="backends, comma-separated")
    w.add_argument("--time-limit", type=_seconds("time_limit"), default=None, help="seconds per run (default: the paper's K x 20 s)")
    w.add_argument("--platform", choices=["fixed-wing", "rotary-wing"], default="fixed-wing", help="the platform")
    w.add_argument("--speeds", default=None, metavar="S[,S...]",
                   help="lattice spacings (platform speeds, target cells per step), comma-separated: the lattice-size "
                        "axis (default: the generator's speed, 4)")
    w.add_argument("--workers", type=_int("workers", 1, 256), default=None, help="local processes (default: all cores)")
    w.add_argument("--scheduler", default=None, help="a dask.distributed scheduler address, e.g. tcp://host:8786")
    w.add_argument("--no-progress", action="store_true", help="no progress bar")
    w.add_argument("--dry-run", action="store_true",
                   help="print the planned runs and the worst-case time (every run at its limit); run nothing")
    w.add_argument("--budget", type=_num("budget", 0, None, lo_open=True), default=None,
                   help="hours the sweep may take at worst; a plan over it is refused (or flagged by --dry-run)")
    sh = sub.add_parser("show", **_defaults, help="print the model as algebra: an overview, or rows of one family")
    _add_instance_args(sh)
    sh.add_argument("--formulation", default=DEFAULT_FORMULATION, help="the formulation to show")
    sh.add_argument("--family", default=None, help="print rows of this constraint family (default: the overview)")
    sh.add_argument("--rows", type=_int("rows", 1, 1_000_000), default=5, help="how many rows of the family")
    sh.add_argument("--first", type=_int("first", 0, None), default=0, help="the first row to print")
    lb = sub.add_parser("library", **_defaults, help="write the Table 1 instances as .mps.gz files with a MIPLIB-style .solu file")
    lb.add_argument("-o", "--output", required=True, help="folder to write (created if missing)")
    lb.add_argument("--formulation", "--formulations", dest="formulation", action="append", default=None,
                    help="formulations to write, comma-separated (repeatable too; default: paper-corrected,flow)")
    lb.add_argument("--instances", default="dense,scattered", help="instance types, comma-separated")
    lb.add_argument("--seeds", type=_int("seeds", 1, MAX_COUNT), default=20, help="seeds 0..N-1 per K and instance type")
    lb.add_argument("-K", "--lookahead", "--K", dest="K", default="6,8,10,12,14", help="comma-separated lookaheads")
    lb.add_argument("--time-limit", type=_seconds("time_limit"), default=60.0,
                    help="seconds bnb may take to prove each optimum (=opt=); an unproved incumbent is =best=")
    lb.add_argument("--solu-only", action="store_true", help="write only uavsearch.solu and index.csv, no model files")
    lb.add_argument("--no-progress", action="store_true", help="no progress bar")
    rp = sub.add_parser("report", **_defaults, help="tables and plots from a results database and/or pytest-benchmark JSON")
    rp.add_argument("--db", default=None, help="SQLite results database (read only)")
    rp.add_argument("--csv", default=None, help="a CSV export of a results database (as --export-csv writes)")
    rp.add_argument("--export-csv", default=None, help="also write the runs as CSV (small; commit it beside the report)")
    rp.add_argument("--bench-json", default=None, help="a pytest-benchmark JSON file (--benchmark-json) to report")
    rp.add_argument("-o", "--output", dest="out", default="results/benchmarks.md",
                    help="the report's markdown file (its plots go to img/ beside it)")
    rp.add_argument("--generated-by", default=None, help="the command to name in the report's header")
    rp.add_argument("--note", default="", help="a line on the design, printed under the header")
    m = sub.add_parser("simulate", **_defaults, help="fly a search mission: plan, observe, update, replan (Sect. 4)")
    _add_instance_args(m)
    m.add_argument("--planner", default="bilp", help="bilp | apf | greedy | parallel | square")
    m.add_argument("--solver", default="bnb", help="the BILP planner's backend")
    m.add_argument("--steps", type=_int("steps", 1, MAX_COUNT), default=60, help="mission length in time steps")
    m.add_argument("--mode", choices=["expected", "sampled"], default="expected",
                   help="expected: update on the expected observation; sampled: draw the target and its detections")
    m.add_argument("--seconds-per-step", type=_seconds("seconds_per_step"), default=20.0, help="stage budget per step of flight")
    m.add_argument("--sensor-range", type=_num("sensor_range", 0, MAX_FOV_RADIUS, lo_open=True),
                   default=None, help="feedback sensor range (default FOV radius)")
    m.add_argument("--compare", default="", help="also fly these planners, e.g. apf,greedy,sweep,square")
    m.add_argument("--plot", default=None, help="PNG of map snapshots with path and FOV footprints")
    m.add_argument("--gif", default=None, help="animated GIF of the mission")
    m.add_argument("--pod-plot", default=None, help="PNG of the cumulative POS (probability of success) over time, every planner")
    m.add_argument("--json", action="store_true", help="print the whole mission as one JSON object")
    m.add_argument("--trials", type=_int("trials", 1, MAX_COUNT), default=None,
                   help="with --mode sampled: draw this many seeded targets and report the time to detection")
    m.add_argument("--trials-plot", default=None, metavar="PNG", help="POS over time and time to detection, per planner")
    _add_export_args(m)
    _add_team_args(m, "a team of aircraft (planners: joint, sequential, independent, parallel; bilp means joint)")
    x = sub.add_parser("experiment", **_defaults, help="the paper's Figs. 10-11: BILP against APF on 200 instances (resumable)")
    x.add_argument("-o", "--output", "--out", dest="out", default="results/experiment.json",
                   help="results JSON (resumable: runs with the same options are reused)")
    x.add_argument("--seeds", type=_int("seeds", 1, MAX_COUNT), default=20, help="seeds 0..N-1 per K and instance type")
    x.add_argument("-K", "--lookahead", "--K", dest="K", default="6,8,10,12,14", help="comma-separated lookaheads")
    x.add_argument("--instances", default="dense,scattered", help="instance types, comma-separated")
    x.add_argument("--steps", type=_int("steps", 1, MAX_COUNT), default=60, help="mission length in time steps")
    x.add_argument("--solver", default="bnb", help="the BILP planner's backend")
    x.add_argument("--figure", default=None, help="PNG like Figs. 10-11")
    x.add_argument("--aircraft", type=_int("aircraft", 1, MAX_TEAM), default=None,
                   help="fly the design with a team of N copies of the platform: joint, sequential, independent, "
                        "split parallel tracks and one aircraft (planning/team_experiment.py)")
    x.add_argument("--seconds-per-step", type=_seconds("seconds_per_step"), default=20.0,
                   help="stage budget per step of flight (the paper's 20 s; a K-step stage gets K times this)")
    x.add_argument("--no-progress", action="store_true", help="no progress bar")
    va = sub.add_parser("validate", **_defaults,
                        help="check a solution file against an MPS model, as MIPLIB's solution checker does")
    va.add_argument("model", help="the model: .mps or .mps.gz")
    va.add_argument("solution", help="the solution: MIPLIB's .sol format (=obj= VALUE, then COLUMN VALUE lines)")
    va.add_argument("--solu", default=None, metavar="FILE",
                    help="a .solu file whose =opt=/=best= value the objective must match (1e-6 relative)")
    va.add_argument("--name", default=None, help="the instance's name in the .solu file (default: the model's file name)")
    cf = sub.add_parser("conformance", **_defaults,
                        help="run the conformance cases on a backend (any registered one, a plug-in too) against "
                             "enumeration; exit 1 on any failure")
    cf.add_argument("--solver", required=True, help="the backend to check (uavsearch solvers lists them)")
    cf.add_argument("--formulation", action="append", default=None,
                    help="formulations to check, comma-separated or repeated (default: every one; for a native "
                         "solver, paper-corrected)")
    cf.add_argument("--quick", action="store_true", help="one case per corner and the maps of mass 1e-6 (8 cases)")
    cf.add_argument("--case", action="append", default=None, metavar="ID",
                    help="only this case (repeatable; an unknown id lists them all)")
    cf.add_argument("--json", action="store_true", help="print every case's row as JSON")
    sub.add_parser("solvers", **_defaults, help="list the backends, whether they are installed, and what they support")
    sub.add_parser("formulations", **_defaults, help="list the formulations")
    return parser


def _add_team_args(parser, title: str) -> None:
    tg = parser.add_argument_group(title)
    tg.add_argument("--team", default=None, metavar="FILE",
                    help='JSON {"aircraft": [{"kind": "fixed-wing", "speed": 4, "start": "free"}, ...], '
                         '"separation": true}')
    tg.add_argument("--aircraft", type=_int("aircraft", 1, MAX_TEAM), default=None, help="a team of N copies of the instance's platform, free starts")
    tg.add_argument("--no-separation", action="store_true", help="allow two aircraft on one node at one step")


def _is_team(args) -> bool:
    return bool(getattr(args, "team", None) or getattr(args, "aircraft", None) is not None
                or getattr(args, "team_platforms", None))


def _split_platform_option(args) -> None:
    """One ``--platform KIND`` overrides the instance's platform; two or more make a team (``team_platforms``)."""
    specs = getattr(args, "platform", None)
    args.team_platforms = None
    if not isinstance(specs, list):          # commands whose --platform is one kind (instance, sweep)
        return
    if len(specs) == 1:
        if specs[0] not in ("fixed-wing", "rotary-wing"):
            raise InputError("platform", specs[0], "must be fixed-wing or rotary-wing (KIND:SPEED:START specs are "
                                                   "for a team: give --platform once per aircraft)")
        args.platform = specs[0]
        return
    if not hasattr(args, "no_separation"):
        raise InputError("platform", ",".join(specs), f"is given once: {args.command} plans one aircraft")
    args.team_platforms, args.platform = specs, None


def load_instance(args):
    """The instance of ``--instance``/``--seed`` with the command's overrides (:mod:`uavsearch.scenario.overrides`)."""
    from .scenario.overrides import open_instance, with_overrides

    names = ("platform", "relocation_speed", "eta", "fov_radius", "sensor_w", "origin", "cell_size_m", "altitude_m",
             "speed_kn", "particles")
    return with_overrides(open_instance(args.instance, args.seed), **{n: getattr(args, n, None) for n in names})


def build_from_args(args):
    from .problem import DEFAULT_TAU, build_problem, parse_start

    sc = load_instance(args)
    return sc, build_problem(sc, args.K, parse_start(args.start), DEFAULT_TAU if args.tau is None else args.tau,
                             dilated=getattr(args, "reduction", "exact") == "exact")


def _formulations(args, team: bool = False) -> list[str]:
    """The formulations of ``--formulation`` (``all``: every one, or for a team every one with a team version)."""
    from .models import DEFAULT_FORMULATION, FORMULATIONS
    from .models.team import TEAM_FORMULATIONS

    name = args.formulation or DEFAULT_FORMULATION
    if name == "all":
        return list(TEAM_FORMULATIONS if team else FORMULATIONS)
    if name not in FORMULATIONS:
        raise InputError("formulation", name, f"unknown; choose one of {', '.join(FORMULATIONS)}, all")
    if team and name not in TEAM_FORMULATIONS:
        raise InputError("formulation", name, f"has no team version; choose {', '.join(TEAM_FORMULATIONS)}")
    return [name]


def _stdout_to_stderr(active: bool):
    """Send C-level and Python stdout to stderr while ``active`` (keeps ``--json`` output valid)."""
    from ._highs import redirect_stdout

    return redirect_stdout(active, to_stderr=True)


def _solver_options(args) -> dict:
    return validate.key_values("solver_option", getattr(args, "solver_option", None))


def _solvers(args, team: bool = False) -> list[str]:
    """The backends of ``--solver``: one name, a comma list, or ``all`` (the installed exact ones; for a team, those
    that plan teams)."""
    from .solvers import available_backends, backend_names, get_backend_class

    if args.solver == "all":
        from .solvers.registry import INSTALL_HINT, missing_backends

        names = [n for n in available_backends() if not team or get_backend_class(n).teams]
        if not names:
            raise SolverNotAvailable("all", "highspy")
        for m in missing_backends():
            print(f"uavsearch: note: backend {m} is not installed and is skipped ({INSTALL_HINT[m]})",
                  file=sys.stderr)
        return names
    names = [s.strip() for s in args.solver.split(",") if s.strip()]
    for name in names or [args.solver]:
        if name not in backend_names():
            raise InputError("solver", name, f"unknown; choose one of {', '.join(backend_names())}, all")
        if team and not get_backend_class(name).teams:
            takes = ", ".join(n for n in backend_names() if get_backend_class(n).teams)
            raise InputError("solver", name, f"plans single aircraft only; for a team use one of {takes}")
    return names


def _team_from_args(args, sc):
    """``(platforms, starts, separation)`` of ``--team FILE``, ``--aircraft N`` or a repeated ``--platform``."""
    from .problem.team import team_from_options

    return team_from_options(sc, args.team, args.aircraft, args.team_platforms, not args.no_separation)


def _solve_target(args):
    """``(scenario, problem)``: one aircraft's problem, or the team of ``--team``/``--aircraft``/``--platform`` x N
    (a single aircraft is a team of one; these options only change what is built)."""
    if not _is_team(args):
        return build_from_args(args)
    from .problem import DEFAULT_TAU
    from .problem.team import build_team

    sc = load_instance(args)
    platforms, starts, separation = _team_from_args(args, sc)
    if args.start != "free":
        raise InputError("start", args.start, "a team's starts are given per aircraft (--team FILE or "
                                              "--platform KIND:SPEED:START)")
    tau = DEFAULT_TAU if args.tau is None else args.tau
    return sc, build_team(sc, platforms, args.K, starts, tau, dilated=args.reduction == "exact",
                          separation=separation)


def cmd_solve(args) -> int:
    """``solve``: one stage of one aircraft or of a team, with every solver and formulation asked."""
    from .atomic import check_output_path
    from .field.outputs import write_plan_outputs
    from .solvers import SolveOptions
    from .solvers.report import compare_stage

    team = _is_team(args)
    forms, solvers = _formulations(args, team), _solvers(args, team)
    if args.plot:
        check_output_path(args.plot, "plot", (".png", ".pdf", ".svg"))
    _check_export(args)
    without = tuple(w.strip() for w in args.without.split(",") if w.strip())
    if team and args.warm_start:
        raise InputError("warm_start", True, "is a greedy walk of one aircraft; a team's MILP starts from the "
                                             "sequential plan")
    sc, problem = _solve_target(args)
    if args.export and sc.geo is None:
        from .field.missionfile import require_geo

        require_geo(sc)
    warm = None
    if args.warm_start:
        from .native.search import greedy_walk

        warm = greedy_walk(problem)
    options = SolveOptions(time_limit=args.time_limit, threads=args.threads, rel_gap=args.gap, verbose=args.verbose,
                           warm_start=warm, seed=args.solver_seed, solver_options=_solver_options(args))
    want_root = args.root_lp or args.formulation == "all"
    with _stdout_to_stderr(args.json):       # solver logs (SCIP prints even when asked not to) never mix with JSON
        report = compare_stage(sc, problem, solvers, forms, options, root_lp=want_root, walk_lp=want_root,
                               progress=not args.json and sys.stderr.isatty(), without=without, rel_gap=args.gap)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2, allow_nan=False))
    else:
        print(report.text())
        for msg in report.disagreements:
            print(f"DISAGREEMENT: {msg}" if len(report.results) > 1 else f"FAILED: {msg}", file=sys.stderr)
    written = write_plan_outputs(report, args.plot, args.export or (), args.export_format, args.html,
                                 args.start_time, without)
    for p in written:
        print(f"wrote {p}", file=sys.stderr if args.json else sys.stdout)
    warning = report.reduction_warning(getattr(args, "reduction", "exact"))
    if warning:
        print(f"uavsearch: warning: {warning}", file=sys.stderr)
    return EXIT_FAIL if report.disagreements else EXIT_OK


def _check_export(args) -> None:
    """Refuse a bad mission-file or HTML path or format before any work."""
    if getattr(args, "html", None):
        from .atomic import check_output_path

        check_output_path(args.html, "html", (".html", ".htm"))
    if getattr(args, "export", None):
        from .atomic import check_output_path
        from .field.missionfile import format_of

        if len(set(args.export)) != len(args.export):
            raise InputError("export", ",".join(args.export), "names one file twice")
        for target in args.export:
            format_of(target, args.export_format)
            check_output_path(target, "export")


def cmd_export(args) -> int:
    from .models import build_spec

    forms = _formulations(args)
    if len(forms) != 1:
        raise InputError("formulation", args.formulation, "export writes one formulation")
    _, problem = build_from_args(args)
    spec = build_spec(problem, forms[0])
    path = spec.write(args.output, args.format)
    print(f"wrote {path} ({spec.size().format()})")
    return EXIT_OK


def cmd_instance(args) -> int:
    from dataclasses import replace

    from .scenario import generate, save_scenario

    sc = generate(args.instance, args.seed)
    if args.platform:
        sc = sc.replace(platform=replace(sc.platform, kind=args.platform))
    print(f"wrote {save_scenario(sc, args.output)}")
    return EXIT_OK


def _csv(text: str, field: str, cast=str) -> list:
    try:
        items = [cast(t.strip()) for t in text.split(",") if t.strip()]
    except ValueError:
        raise InputError(field, text, "must be a comma-separated list") from None
    if not items:
        raise InputError(field, text, "must not be empty")
    return items


def _design(args) -> tuple[list[str], list[int], range]:
    """``(instance types, lookaheads, seeds)`` of a multi-instance command (sweep, library, experiment), checked."""
    from .scenario import GENERATORS

    instances = _csv(args.instances, "instances")
    for i in instances:
        if i not in GENERATORS:
            raise InputError("instances", i, f"must be among {', '.join(GENERATORS)}")
    Ks = _csv(args.K, "K", int)
    if min(Ks) < 1 or max(Ks) > MAX_K:
        raise InputError("K", args.K, f"every lookahead must lie in 1..{MAX_K}")
    if not 1 <= args.seeds <= MAX_COUNT:
        raise InputError("seeds", args.seeds, f"must lie in 1..{MAX_COUNT}")
    return instances, Ks, range(args.seeds)


def _check_steps(steps: int) -> None:
    if not 1 <= steps <= MAX_COUNT:
        raise InputError("steps", steps, f"the mission length must be an integer in 1..{MAX_COUNT}")


def cmd_sweep(args) -> int:
    from .bench import ResultStore, plan_table1, run_sweep
    from .bench.sweep import check_budget, plan_text

    instances, Ks, seeds = _design(args)
    speeds = _csv(args.speeds, "speeds") if args.speeds is not None else [None]
    plan = plan_table1(instances, seeds, Ks, _csv(args.formulations, "formulations"), _csv(args.solvers, "solvers"),
                       time_limit=args.time_limit, platform=args.platform,
                       speeds=[None if v is None else validate.from_text(validate.number, v, "speeds") for v in speeds])
    if args.budget is not None and not args.budget > 0:
        raise InputError("budget", args.budget, "must be a number of hours > 0")
    workers = args.workers or max(1, os.cpu_count() or 1)
    if args.dry_run:
        print(plan_text(plan, args.db, workers, args.budget))
        return EXIT_OK
    if args.budget is not None:
        check_budget(plan, args.db, workers, args.budget)
    store = ResultStore(args.db)
    try:
        counts = run_sweep(plan, store, workers=args.workers, scheduler=args.scheduler,
                           progress=not args.no_progress)
    except KeyboardInterrupt:
        print(f"\ninterrupted: {store.count()} finished runs are stored in {args.db}; "
              "run the same command again to resume", file=sys.stderr)
        return 130
    finally:
        store.close()
    print(f"sweep: {counts['ran']} runs done, {counts['skipped']} already in {args.db}, {counts['total']} planned")
    return EXIT_OK


def cmd_report(args) -> int:
    from .atomic import check_output_path, write_text_atomic
    from .bench.report import load_bench_json, summarize, table_markdown, write_report
    from .bench.store import read_rows, rows_from_csv, rows_to_csv

    if not args.db and not args.bench_json and not args.csv:
        raise InputError("db", None, "give --db, --csv and/or --bench-json")
    check_output_path(args.out, "output", (".md",))
    rows = []
    if args.db:
        rows = read_rows(validate.input_file("db", args.db, "results database"))
    if args.csv:
        rows += rows_from_csv(validate.input_file("csv", args.csv, "results CSV"))
    bench = load_bench_json(args.bench_json) if args.bench_json else None
    command = args.generated_by or ("uavsearch " + " ".join(sys.argv[1:]))
    path = write_report(rows, args.out, command, bench, note=args.note)
    if args.export_csv:
        write_text_atomic(args.export_csv, rows_to_csv(rows), field="export_csv")
        print(f"wrote {args.export_csv} ({len(rows)} runs)")
    if rows:
        print(table_markdown(summarize(rows)))
    print(f"wrote {path}")
    return EXIT_OK


def _print_missions(args, results, header: str) -> None:
    """The missions flown, as JSON (``--json``) or a header and one line per planner."""
    from .planning.mission import missions_text

    if args.json:
        print(json.dumps([r.to_dict() for r in results], indent=1, default=float))
    else:
        print(missions_text(results, header, args.mode))


def cmd_simulate(args) -> int:
    """``simulate``: a mission of one aircraft or of a team (``--aircraft``/``--team``/``--platform`` x N), with
    each planner asked; one loop (``planning.simulate``), a team of one being one aircraft."""
    from .atomic import check_output_path
    from .planning import make_planner, simulate
    from .problem import DEFAULT_TAU, FreeStart, Relocation, parse_start

    team = _is_team(args)
    if team:
        for field in ("gif", "trials"):
            if getattr(args, field, None):
                raise InputError(field, getattr(args, field), "is drawn for one aircraft; a team's mission draws "
                                                              "--plot, --pod-plot and --html and exports one file "
                                                              "per aircraft")
    if args.trials is not None and args.mode != "sampled":
        raise InputError("trials", args.trials, "needs --mode sampled")
    if args.trials_plot and args.trials is None:
        raise InputError("trials_plot", args.trials_plot, "needs --trials N")
    for field, path, suffixes in (("plot", args.plot, (".png", ".pdf", ".svg")), ("gif", args.gif, (".gif",)),
                                  ("pod_plot", args.pod_plot, (".png", ".pdf", ".svg")),
                                  ("trials_plot", args.trials_plot, (".png", ".pdf", ".svg"))):
        if path:
            check_output_path(path, field, suffixes)    # before the mission is flown, not after
    _check_export(args)
    names = [args.planner] + (_csv(args.compare, "compare") if args.compare else [])
    sc = load_instance(args)
    launch, separation = None, True
    if team:
        platforms, starts, separation = _team_from_args(args, sc)
        if (starts is not None and any(not isinstance(st, FreeStart) for st in starts)) or args.start != "free":
            raise InputError("start", args.start if args.start != "free" else "team",
                             "a team's mission starts free (each aircraft's start is planned)")
    else:
        platforms = [sc.platform]
        start = parse_start(args.start)
        if not isinstance(start, (FreeStart, Relocation)):
            raise InputError("start", args.start, "a mission starts free or from a launch point X,Y (no heading)")
        launch = (start.x, start.y) if isinstance(start, Relocation) else None
    n = len(platforms)
    tau = DEFAULT_TAU if args.tau is None else args.tau
    # trials fly the expected mission once and draw the targets against it (planning/trials.py)
    mode = "expected" if args.trials is not None else args.mode
    results = []
    with _stdout_to_stderr(args.json):
        for name in names:
            planner = make_planner(name, K=args.K, solver=args.solver, seconds_per_step=args.seconds_per_step,
                                   tau=tau, launch=launch, dilated=args.reduction == "exact", aircraft=n,
                                   separation=separation)
            results.append(simulate(sc, planner, args.steps, mode, seed=args.seed, keep_maps=not team,
                                    sensor_range=args.sensor_range, platforms=platforms))
    if args.trials is not None:
        return _report_trials(args, sc, results)
    from .field.outputs import write_mission_outputs

    written = write_mission_outputs(sc, results, platforms, args.K, args.plot, args.gif, args.pod_plot, args.html,
                                    args.export or (), args.export_format, args.start_time)
    who = f"team of {n}, " if team else ""
    kinds = ", ".join(p.kind for p in platforms)
    _print_missions(args, results, f"instance {sc.name}, {who + '(' + kinds + ')' if team else kinds}, "
                                   f"{args.steps} steps, mode {args.mode}")
    for p in written:
        print(f"wrote {p}", file=sys.stderr if args.json else sys.stdout)
    return EXIT_OK


def _report_trials(args, sc, results) -> int:
    from .field import plots
    from .planning.trials import run_trials, trials_table

    trials = [run_trials(sc, r, args.trials, seed=args.seed, sensor_range=args.sensor_range) for r in results]
    rows = [t.summary() for t in trials]
    if args.trials_plot:
        plots.trials_figure(trials, args.trials_plot, sc, title=f"{sc.name}: {args.trials} sampled targets, K={args.K}")
    print(json.dumps(rows, indent=1) if args.json else trials_table(rows, sc, args.steps, args.seed))
    if args.trials_plot and not args.json:
        print(f"wrote {args.trials_plot}")
    return EXIT_OK


def cmd_experiment(args) -> int:
    from .planning.experiment import figure, run_experiment, summary_table

    from .atomic import check_output_path

    instances, Ks, seeds = _design(args)
    _check_steps(args.steps)

    check_output_path(args.out, "output", (".json",))
    if args.figure:
        check_output_path(args.figure, "figure", (".png", ".pdf", ".svg"))
    if not (math.isfinite(args.seconds_per_step) and args.seconds_per_step > 0):
        raise InputError("seconds_per_step", args.seconds_per_step, "must be a number of seconds > 0")
    if args.aircraft is not None:
        from .planning import team_experiment
        from .problem.team import MAX_TEAM

        if not 2 <= args.aircraft <= MAX_TEAM:
            raise InputError("aircraft", args.aircraft, f"a team experiment flies 2 to {MAX_TEAM} aircraft")
        rows = team_experiment.run_team_experiment(args.out, instances, Ks, seeds, args.steps, args.aircraft,
                                                   args.seconds_per_step, progress=not args.no_progress)
        print(team_experiment.summary_table(rows))
        if args.figure:
            print(f"wrote {team_experiment.figure(rows, args.figure)}")
        return EXIT_OK
    rows = run_experiment(args.out, instances, Ks, seeds, args.steps,
                          args.solver, args.seconds_per_step, progress=not args.no_progress)
    print(summary_table(rows))
    if args.figure:
        print(f"wrote {figure(rows, args.figure)}")
    return EXIT_OK


def cmd_show(args) -> int:
    from .models import build_spec

    if args.rows < 1 or args.first < 0:
        raise InputError("rows", args.rows, "--rows must be >= 1 and --first >= 0")
    _, problem = build_from_args(args)
    spec = build_spec(problem, args.formulation)
    if args.family is None:
        print(spec)
    else:
        print(spec.show(args.family, slice(args.first, args.first + args.rows)))
    return EXIT_OK


def cmd_library(args) -> int:
    from .bench.library import write_library
    from .models import FORMULATIONS

    forms = [f.strip() for item in (args.formulation or ["paper-corrected,flow"]) for f in item.split(",") if f.strip()]
    for f in forms:
        if f not in FORMULATIONS:
            raise InputError("formulation", f, f"unknown; choose among {', '.join(FORMULATIONS)}")
    instances, Ks, seeds = _design(args)
    from .atomic import check_output_folder

    out = check_output_folder(args.output)
    entries = write_library(out, instances, seeds, Ks, forms, args.time_limit,
                            progress=not args.no_progress, models=not args.solu_only)
    proved = sum(e.proved for e in entries)
    print(f"library: {len(entries)} files in {out} ({proved} with =opt=, {len(entries) - proved} with =best=); "
          f"values in {out / 'uavsearch.solu'}, sizes in {out / 'index.csv'}")
    return EXIT_OK


def cmd_conformance(args) -> int:
    from .bench.conformance import run, table

    forms = [f.strip() for item in args.formulation or [] for f in item.split(",") if f.strip()] or None

    def progress(i, n, row):
        if not args.json and sys.stderr.isatty():
            print(f"\r[{i}/{n}] {row.outcome}: {row.formulation} on {row.case}".ljust(100), end="", file=sys.stderr,
                  flush=True)

    with _stdout_to_stderr(args.json):
        rows = run(args.solver, forms, args.quick, progress, args.case)
    if not args.json and sys.stderr.isatty():
        print(file=sys.stderr)
    failed = sum(r.outcome == "FAIL" for r in rows)
    if args.json:
        print(json.dumps([r.to_dict() for r in rows], indent=1))
    else:
        print(f"conformance of {args.solver}: {len(rows)} (case, formulation) pairs against enumeration")
        print(table(rows))
        print(f"\n{'FAILED' if failed else 'passed'}: {sum(r.outcome == 'pass' for r in rows)} pass, {failed} fail, "
              f"{sum(r.outcome == 'not covered' for r in rows)} not covered")
    return EXIT_FAIL if failed else EXIT_OK


def cmd_solvers(args) -> int:
    from .solvers.registry import INSTALL_HINT, backend_classes

    print("| solver | installed | version | package | supports | description |")
    print("|---|---|---|---|---|---|")
    for name, cls in backend_classes().items():
        ok = cls.available()
        print(f"| {name} | {'yes' if ok else 'no: ' + INSTALL_HINT[name]} | {cls.version() if ok else '-'} | "
              f"{cls.package} | {', '.join(sorted(cls.supports)) or '-'} | {cls.description} |")
    return EXIT_OK


def cmd_formulations(args) -> int:
    from .models import FORMULATIONS

    for name, (_, text) in FORMULATIONS.items():
        print(f"{name:18s} {text}")
    return EXIT_OK


def cmd_validate(args) -> int:
    """``validate MODEL SOLUTION``: exit 0 when accepted, 1 when rejected (each violation printed), 2 bad input."""
    from .bench.validate import check_solution

    report = check_solution(args.model, args.solution, args.solu, args.name)
    print(report.format())
    return EXIT_OK if report.ok else EXIT_FAIL


COMMANDS = {"conformance": cmd_conformance,
            "validate": cmd_validate, "show": cmd_show, "library": cmd_library, "solve": cmd_solve, "plan": cmd_solve, "export": cmd_export,
            "instance": cmd_instance, "sweep": cmd_sweep, "report": cmd_report, "simulate": cmd_simulate,
            "experiment": cmd_experiment, "solvers": cmd_solvers, "formulations": cmd_formulations}


def _negative_values(argv: list[str]) -> list[str]:
    """``--start -2.0,-2.0`` -> ``--start=-2.0,-2.0`` (and ``--origin -33.9,151.2``): a leading minus of a value
    is not an option."""
    out, it = [], iter(argv)
    for a in it:
        if a in ("--start", "--origin"):
            nxt = next(it, None)
            if nxt is not None and nxt.startswith("-") and len(nxt) > 1 and (nxt[1].isdigit() or nxt[1] == "."):
                out.append(f"{a}={nxt}")
                continue
            out.append(a)
            if nxt is not None:
                out.append(nxt)
            continue
        out.append(a)
    return out


def main(argv: list[str] | None = None) -> int:
    argv = _negative_values(list(sys.argv[1:] if argv is None else argv))
    try:
        return _main(argv)
    except SystemExit as exc:         # argparse's refusals (exit 2), --help and --version (exit 0) as return codes
        return exc.code if isinstance(exc.code, int) else EXIT_INPUT
    except BrokenPipeError:           # `uavsearch ... | head`: the reader went away; not an error of ours
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return EXIT_OK
    except KeyboardInterrupt:
        print("uavsearch: interrupted", file=sys.stderr)
        return 130


def _main(argv: list[str]) -> int:
    args = build_parser().parse_args(argv)
    if getattr(args, "time_limit", None) is not None and not (math.isfinite(args.time_limit) and args.time_limit > 0):
        print(f"uavsearch: error: time_limit={args.time_limit}: must be a number of seconds > 0", file=sys.stderr)
        return EXIT_INPUT
    try:
        _split_platform_option(args)
        return COMMANDS[args.command](args)
    except (InputError, SolverNotAvailable) as exc:
        print(f"uavsearch: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except UavsearchError as exc:
        print(f"uavsearch: error: {exc}", file=sys.stderr)
        return EXIT_FAIL
    except OSError as exc:
        # the last net under the readers' and writers' own checks: a file the system will not read or write is
        # reported in one line; a name, a permission or a device is the user's input (exit 2), a full disk is not
        import errno

        where = f"{exc.filename}: " if exc.filename else ""
        print(f"uavsearch: error: {where}{exc.strerror or exc}", file=sys.stderr)
        bad_input = exc.errno in (errno.ENAMETOOLONG, errno.ELOOP, errno.EIO, errno.EACCES, errno.EPERM, errno.ENOENT,
                                  errno.EISDIR, errno.ENOTDIR, errno.EINVAL, errno.EROFS, errno.ENXIO)
        return EXIT_INPUT if bad_input else EXIT_FAIL


if __name__ == "__main__":
    sys.exit(main())
