"""An instance library for the solver community: MPS files and a MIPLIB-style ``.solu`` file.

``write_library(out_dir, ...)`` writes, for every Table 1 instance (type x seed x K)
and formulation, ``<name>.mps.gz`` (maximisation, stated in the file's ``OBJSENSE``
section; the ``NAME`` line is the instance name; columns and rows carry the spec's
names) and one line per file in ``uavsearch.solu``::

    =opt=  uav-dense-s0-K6-paper-corrected  0.2287891362046787
    =best= uav-dense-s3-K14-flow  0.4402...

``=opt=`` values are proved by the native solver ``bnb`` within ``time_limit``;
``=best=`` marks an incumbent whose optimality was not proved in that time.  Every
formulation of one instance has the same optimum, so the values repeat across them.
``<name>.sol`` is the walk bnb found, as the model's solution (MIPLIB's format); ``index.csv`` lists each file
with MIPLIB's collection columns; ``LICENSE.txt`` states the licence; ``uavsearch validate MODEL SOLUTION``
checks any solver's solution with MIPLIB's checker semantics (:mod:`.validate`).  Files are written whole or
not at all.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

from ..atomic import write_text_atomic
from .validate import sol_text


@dataclass(frozen=True)
class LibraryEntry:
    name: str
    instance: str
    seed: int
    K: int
    formulation: str
    path: str
    variables: int
    constraints: int
    nonzeros: int
    value: float
    proved: bool
    binaries: int = 0
    platform: str = "fixed-wing"
    grid: str = ""
    speed: float | None = None          # the lattice spacing in target cells (None: the generator's)
    lattice_nodes: int = 0


def instance_name(instance: str, seed: int, K: int, formulation: str, speed: float | None = None) -> str:
    """``uav-dense-s0-K6-flow``; on another lattice spacing ``uav-dense-s0-K6-sp3-flow``."""
    lattice = "" if speed is None else f"-sp{speed:g}"
    return f"uav-{instance}-s{seed}-K{K}{lattice}-{formulation}"


def write_library(out_dir: str | Path, instances=("dense", "scattered"), seeds=range(20), Ks=(6, 8, 10, 12, 14),
                  formulations=("paper-corrected", "flow"), time_limit: float = 60.0,
                  progress: bool = True, models: bool = True, speeds=(None,)) -> list[LibraryEntry]:
    """Write the library; ``models=False`` writes only ``uavsearch.solu`` and ``index.csv`` (sizes still
    computed), for a record of the values without the model files.  ``speeds``: the lattice spacings (platform
    speeds in target cells per step) of a lattice-size axis, each on the same maps (None: the generator's 4; the
    other spacings add ``-sp<S>`` to the name)."""
    from tqdm import tqdm

    from .. import validate
    from ..defaults import MAX_TIME_LIMIT
    from ..models import FORMULATIONS, build_spec
    from ..problem import build_problem
    from ..scenario import Platform, check_design, generate
    from ..solvers import SolveOptions, Status, solve
    from .sweep import check_speeds

    instances, Ks, seeds = check_design(instances, Ks, seeds)
    formulations = validate.sequence("formulations", formulations, lambda f, v: validate.choice(f, v, FORMULATIONS))
    time_limit = validate.number("time_limit", time_limit, 0, MAX_TIME_LIMIT, lo_open=True)
    speeds = check_speeds(speeds)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    entries: list[LibraryEntry] = []
    jobs = [(i, s, K, sp) for i in instances for K in Ks for s in seeds for sp in speeds]
    for inst, seed, K, speed in tqdm(jobs, disable=not progress, unit="instance", desc="library"):
        sc = generate(inst, seed) if speed is None else generate(inst, seed, platform=Platform(speed=speed))
        problem = build_problem(sc, K, dilated=False)                      # the paper's reduced graph (Table 1)
        r = solve(problem, "bnb", options=SolveOptions(time_limit=time_limit))
        if r.objective is None:
            raise RuntimeError(f"bnb found no walk for {inst} seed {seed} K={K}")
        proved = r.status == Status.OPTIMAL
        for form in formulations:
            name = instance_name(inst, seed, K, form, speed)
            spec = build_spec(problem, form)
            path = out / f"{name}.mps.gz"
            if models:
                spec.write(path, name=name)
                # the walk bnb found, as this model's solution (MIPLIB's .sol: nonzero columns)
                x = spec.encode(r.walk)
                write_text_atomic(out / f"{name}.sol", sol_text(spec.column_names(), x, spec.objective_value(x)))
            size = spec.size()
            entries.append(LibraryEntry(name, inst, seed, K, form, path.name, size.variables, size.constraints,
                                        size.nonzeros, float(r.objective), proved, size.binaries,
                                        problem.scenario.platform.kind, "x".join(map(str, problem.scenario.shape)),
                                        speed, int(problem.lattice.num_nodes)))
    write_text_atomic(out / "uavsearch.solu", solu_text(entries))
    write_text_atomic(out / "index.csv", index_text(entries, time_limit))
    write_text_atomic(out / "LICENSE.txt", LICENCE)
    return entries


#: The library's licence statement (the instances are generated by this package, under its licence).
LICENCE = """The uavsearch instance library (MPS models, .sol solutions, uavsearch.solu, index.csv) is generated by the
uavsearch package from the paper's instance generators and is distributed under the package's MIT licence:
use, copy, modify and redistribute freely, with this notice.
"""


def index_text(entries: list[LibraryEntry], time_limit: float) -> str:
    """``index.csv`` with MIPLIB 2017's collection columns: name, rows, columns, nonzeros, binaries, integers,
    continuous, objective, status and tags.  Status by the collection's rule, with bnb in the role of the
    solvers: ``easy`` when proved within the library's time limit, ``open`` when not (no instance here is
    solved by a longer run only, so none is ``hard``)."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["name", "file", "rows", "columns", "nonzeros", "binaries", "integers", "continuous", "objective",
                "status", "sense", "tags", "instance", "seed", "K", "formulation", "platform", "grid", "spacing",
                "lattice_nodes", "licence"])
    for e in entries:
        spacing = 4.0 if e.speed is None else e.speed                # the generators' platform flies 4 cells a step
        tags = (f"K={e.K};type={e.instance};formulation={e.formulation};platform={e.platform};grid={e.grid};"
                f"spacing={spacing:g};lattice_nodes={e.lattice_nodes}")
        w.writerow([e.name, e.path, e.constraints, e.variables, e.nonzeros, e.binaries, 0,
                    e.variables - e.binaries, repr(e.value), "easy" if e.proved else "open", "max", tags,
                    e.instance, e.seed, e.K, e.formulation, e.platform, e.grid, f"{spacing:g}", e.lattice_nodes, "MIT"])
    return buf.getvalue()


def solu_text(entries: list[LibraryEntry]) -> str:
    return "".join(f"{'=opt=' if e.proved else '=best='}  {e.name}  {e.value!r}\n" for e in entries)


def read_solu(path: str | Path) -> dict[str, tuple[str, float]]:
    """``{name: (tag, value)}`` of a ``.solu`` file (``=opt=``, ``=best=``; ``=inf=`` lines have no value)."""
    out: dict[str, tuple[str, float]] = {}
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0] in ("=opt=", "=best="):
            out[parts[1]] = (parts[0], float(parts[2]))
    return out
