"""Solution files and their checker, with the semantics of MIPLIB 2017's solution checker.

A ``.sol`` file is MIPLIB's format: an optional ``=obj= VALUE`` line, then ``NAME VALUE`` per column (columns not
listed are 0).  :func:`check_solution` reads the model (MPS, plain or gzipped, through HiGHS's reader) and
checks, as MIPLIB's ``solchecker`` does:

* **bounds and rows**: every column within its bounds and every row activity within its row bounds, with an
  absolute-or-relative tolerance of ``1e-4`` (``|violation| <= 1e-4 max(1, |bound|)``);
* **integrality**: every integer column within ``1e-4`` of an integer;
* **objective**: the objective the solution achieves equals the ``=obj=`` line, and the reference value of a
  ``.solu`` file when one is given, within ``1e-6`` relative (``|a - b| <= 1e-6 max(1, |b|)``); for an ``=opt=``
  reference the solution must reach it, for ``=best=`` it may exceed it (a better solution is news).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import validate
from ..errors import InputError

FEASIBILITY_TOL = 1e-4
INTEGRALITY_TOL = 1e-4
OBJECTIVE_TOL = 1e-6


@dataclass
class SolutionCheck:
    model: str
    objective: float | None
    reference: tuple[str, float] | None
    violations: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.violations

    def format(self) -> str:
        head = f"{self.model}: {'accepted' if self.ok else 'REJECTED'}"
        if self.objective is not None:
            head += f", objective {self.objective!r}"
        if self.reference is not None:
            head += f" (reference {self.reference[0]} {self.reference[1]!r})"
        return "\n".join([head] + [f"  {v}" for v in self.violations[:20]]
                         + ([f"  ... {len(self.violations) - 20} more"] if len(self.violations) > 20 else []))


def sol_text(names, x: np.ndarray, objective: float) -> str:
    """MIPLIB's ``.sol`` text of the solution ``x`` (nonzero columns only)."""
    lines = [f"=obj= {objective!r}"]
    lines += [f"{n} {float(v)!r}" for n, v in zip(names, x) if v != 0]
    return "\n".join(lines) + "\n"


def read_sol(path: str | Path) -> tuple[dict[str, float], float | None]:
    """``({column: value}, =obj= value or None)`` of a ``.sol`` file (``#`` starts a comment)."""
    p = validate.input_file("solution", path, "solution file (.sol)")
    values: dict[str, float] = {}
    obj = None
    for i, line in enumerate(p.read_text(encoding="utf-8-sig", errors="strict").splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if parts[0] == "=obj=" and len(parts) == 2:
            obj = _float(parts[1], p, i)
            continue
        if parts[0].startswith("=") or len(parts) < 2:
            raise InputError("solution", f"{p.name} line {i}", "must be '=obj= VALUE' or 'COLUMN VALUE'")
        if parts[0] in values:
            raise InputError("solution", f"{p.name} line {i}", f"gives column {parts[0]!r} twice")
        values[parts[0]] = _float(parts[1], p, i)
    return values, obj


def _float(text: str, p: Path, line: int) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError("solution", f"{p.name} line {line}", f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise InputError("solution", f"{p.name} line {line}", f"{text!r} is not a finite number")
    return v


def _close(a: float, b: float, tol: float) -> bool:
    return abs(a - b) <= tol * max(1.0, abs(b))


def check_solution(model_path: str | Path, sol_path: str | Path, solu_path: str | Path | None = None,
                   name: str | None = None) -> SolutionCheck:
    """Check ``sol_path`` against the model ``model_path`` (and the reference value of ``name``, default the
    model's file name less ``.mps[.gz]``, in ``solu_path``)."""
    import highspy

    from .library import read_solu

    mp = validate.input_file("model", model_path, "model file (.mps, .mps.gz)")
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    if h.readModel(str(mp)) == highspy.HighsStatus.kError:
        raise InputError("model", str(mp), "cannot be read as MPS (HiGHS's reader)")
    lp = h.getLp()
    names = list(lp.col_names_)
    values, claimed = read_sol(sol_path)
    base = name or mp.name.removesuffix(".gz").removesuffix(".mps")
    report = SolutionCheck(base, None, None)
    index = {n: j for j, n in enumerate(names)}
    unknown = [n for n in values if n not in index]
    for n in unknown[:5]:
        report.violations.append(f"column {n!r} is not in the model")
    x = np.zeros(lp.num_col_)
    for n, v in values.items():
        if n in index:
            x[index[n]] = v
    lo, up = np.asarray(lp.col_lower_), np.asarray(lp.col_upper_)
    for j in np.flatnonzero((x < lo - FEASIBILITY_TOL * np.maximum(1, np.abs(lo))) |
                            (x > up + FEASIBILITY_TOL * np.maximum(1, np.abs(up)))):
        report.violations.append(f"column {names[j]} = {x[j]!r} outside [{lo[j]!r}, {up[j]!r}]")
    integer = np.array([t == highspy.HighsVarType.kInteger for t in lp.integrality_]) if len(lp.integrality_) \
        else np.zeros(lp.num_col_, dtype=bool)
    frac = np.abs(x - np.round(x))
    for j in np.flatnonzero(integer & (frac > INTEGRALITY_TOL)):
        report.violations.append(f"column {names[j]} = {x[j]!r} is not integral")
    import scipy.sparse as sp

    a = lp.a_matrix_
    A = sp.csc_matrix((np.asarray(a.value_), np.asarray(a.index_), np.asarray(a.start_)),
                      shape=(lp.num_row_, lp.num_col_))
    act = A @ x
    rl, ru = np.asarray(lp.row_lower_), np.asarray(lp.row_upper_)
    rnames = list(lp.row_names_) if len(lp.row_names_) else [f"r{i}" for i in range(lp.num_row_)]
    bad = np.flatnonzero((act < rl - FEASIBILITY_TOL * np.maximum(1, np.abs(np.where(np.isfinite(rl), rl, 0)))) |
                         (act > ru + FEASIBILITY_TOL * np.maximum(1, np.abs(np.where(np.isfinite(ru), ru, 0)))))
    for i in bad:
        report.violations.append(f"row {rnames[i]}: activity {act[i]!r} outside [{rl[i]!r}, {ru[i]!r}]")
    obj = float(np.asarray(lp.col_cost_) @ x + lp.offset_)
    report.objective = obj
    if claimed is not None and not _close(obj, claimed, OBJECTIVE_TOL):
        report.violations.append(f"the =obj= line says {claimed!r}, the solution achieves {obj!r}")
    if solu_path is not None:
        ref = read_solu(solu_path).get(base)
        if ref is None:
            report.violations.append(f"{base} has no =opt= or =best= line in {Path(solu_path).name}")
        else:
            report.reference = ref
            tag, value = ref
            maximise = lp.sense_ == highspy.ObjSense.kMaximize
            better = obj > value if maximise else obj < value
            if not _close(obj, value, OBJECTIVE_TOL) and (tag == "=opt=" or not better):
                report.violations.append(f"objective {obj!r} differs from the {tag} value {value!r}")
    return report


__all__ = ["SolutionCheck", "check_solution", "read_sol", "sol_text"]
