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
``index.csv`` lists each file with its sizes.  Files are written whole or not at all.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

from ..atomic import write_text_atomic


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


def instance_name(instance: str, seed: int, K: int, formulation: str) -> str:
    return f"uav-{instance}-s{seed}-K{K}-{formulation}"


def write_library(out_dir: str | Path, instances=("dense", "scattered"), seeds=range(20), Ks=(6, 8, 10, 12, 14),
                  formulations=("paper-corrected", "flow"), time_limit: float = 60.0,
                  progress: bool = True, models: bool = True) -> list[LibraryEntry]:
    """Write the library; ``models=False`` writes only ``uavsearch.solu`` and ``index.csv`` (sizes still
    computed), for a record of the values without the model files."""
    from tqdm import tqdm

    from ..models import build_spec
    from ..problem import build_problem
    from ..scenario import generate
    from ..solvers import SolveOptions, Status, solve

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    entries: list[LibraryEntry] = []
    jobs = [(i, s, K) for i in instances for K in Ks for s in seeds]
    for inst, seed, K in tqdm(jobs, disable=not progress, unit="instance", desc="library"):
        problem = build_problem(generate(inst, seed), K, dilated=False)   # the paper's reduced graph (Table 1)
        r = solve(problem, "bnb", options=SolveOptions(time_limit=time_limit))
        if r.objective is None:
            raise RuntimeError(f"bnb found no walk for {inst} seed {seed} K={K}")
        proved = r.status == Status.OPTIMAL
        for form in formulations:
            name = instance_name(inst, seed, K, form)
            spec = build_spec(problem, form)
            path = out / f"{name}.mps.gz"
            if models:
                spec.write(path, name=name)
            size = spec.size()
            entries.append(LibraryEntry(name, inst, seed, K, form, path.name, size.variables, size.constraints,
                                        size.nonzeros, float(r.objective), proved))
    write_text_atomic(out / "uavsearch.solu", solu_text(entries))
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["name", "file", "instance", "seed", "K", "formulation", "sense", "variables", "constraints",
                "nonzeros", "value", "status"])
    for e in entries:
        w.writerow([e.name, e.path, e.instance, e.seed, e.K, e.formulation, "max", e.variables, e.constraints,
                    e.nonzeros, repr(e.value), "opt" if e.proved else "best"])
    write_text_atomic(out / "index.csv", buf.getvalue())
    return entries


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
