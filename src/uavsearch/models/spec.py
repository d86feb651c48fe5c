"""The solver-neutral BILP specification.

A formulation turns a :class:`~uavsearch.problem.SearchProblem` into one
:class:`BILPSpec`: variables in named blocks, constraint families named after
the paper's equations, each a scipy.sparse matrix with row bounds, and a linear
objective.  This is the single place where the model becomes ``A``, bounds and
``c``; every backend compiles from here (as linopy does), in one call.

>>> from uavsearch.scenario import scattered_instance
>>> from uavsearch.problem import build_problem
>>> from uavsearch.models import build_spec
>>> spec = build_spec(build_problem(scattered_instance(0), K=3), "paper-corrected")
>>> [f.name for f in spec.families][:3]
['coverage', 'one_node_per_step', 'walk_continues']
>>> spec.variable_name(spec.variable("z_v[1,0]"))
'z_v[t=1,v=0]'
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp

from .. import validate
from ..errors import InputError

#: the objective (9), as every formulation states it
OBJECTIVE = r"\max \sum_{e \in E} w_e\, z_e"


@dataclass(frozen=True, eq=False)
class VariableBlock:
    """A named block of variables, ``name[i, j, ...]`` laid out row-major from ``offset``."""

    name: str
    offset: int
    shape: tuple[int, ...]
    labels: tuple[np.ndarray, ...]   # label of each index along each axis (step k, lattice id, ...)
    description: str
    binary: bool = True
    #: names of the axes (``("t", "v")`` prints ``z_v[t=1,v=17]``); empty: the labels say it themselves
    axes: tuple[str, ...] = ()

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    @property
    def columns(self) -> slice:
        return slice(self.offset, self.offset + self.size)


@dataclass(frozen=True, eq=False)
class ConstraintFamily:
    """Rows ``lower <= A x <= upper`` of one equation of the paper (or of a tighter formulation)."""

    name: str
    equation: str
    A: sp.csr_matrix
    lower: np.ndarray
    upper: np.ndarray
    description: str
    #: "model" rows define the feasible set; "cut" rows are valid inequalities that every optimal
    #: solution satisfies (an objective cutoff): a backend may relax them, never tighten them.
    kind: str = "model"
    #: one readable label per row in the paper's indices, e.g. ``(13)[t=3,v=17]`` (None: ``name[i]``)
    row_labels: tuple[str, ...] | None = None
    #: the row in general form (:class:`uavsearch.models.algebra.Maths`), set by the equation's builder
    math: object | None = None

    def label(self, i: int) -> str:
        return self.row_labels[i] if self.row_labels is not None else f"{self.name}[{i}]"

    @property
    def rows(self) -> int:
        return int(self.A.shape[0])

    @property
    def nnz(self) -> int:
        return int(self.A.nnz)


@dataclass(frozen=True)
class ModelSize:
    variables: int
    binaries: int
    constraints: int
    nonzeros: int

    def format(self) -> str:
        return (f"{self.variables} variables ({self.binaries} binary), {self.constraints} constraints, "
                f"{self.nonzeros} nonzeros")


@dataclass(eq=False)
class BILPSpec:
    """``max c x + offset  s.t.  row_lower <= A x <= row_upper,  col_lower <= x <= col_upper``, some ``x`` integer."""

    name: str
    formulation: str
    blocks: tuple[VariableBlock, ...]
    families: tuple[ConstraintFamily, ...]
    objective: np.ndarray
    col_lower: np.ndarray
    col_upper: np.ndarray
    integrality: np.ndarray                      # bool per column
    decode_path: Callable[[np.ndarray], tuple[list[int], list[int]]]
    encode_walk: Callable[[list[int], list[int]], np.ndarray]
    problem: object = None
    implied_integer: np.ndarray | None = None   # continuous columns integral at every vertex of interest
    objective_offset: float = 0.0
    sense: str = "max"
    notes: tuple[str, ...] = ()
    meta: dict = field(default_factory=dict)

    # -- sizes --------------------------------------------------------------------------------------------
    @property
    def num_vars(self) -> int:
        return int(self.objective.size)

    @cached_property
    def A(self) -> sp.csr_matrix:
        mats = [f.A for f in self.families if f.rows]
        if not mats:
            return sp.csr_matrix((0, self.num_vars))
        A = sp.vstack(mats, format="csr")
        A.sum_duplicates()
        A.sort_indices()
        return A

    @cached_property
    def row_lower(self) -> np.ndarray:
        return np.concatenate([f.lower for f in self.families] or [np.empty(0)]).astype(float)

    @cached_property
    def row_upper(self) -> np.ndarray:
        return np.concatenate([f.upper for f in self.families] or [np.empty(0)]).astype(float)

    @property
    def num_rows(self) -> int:
        return int(self.A.shape[0])

    def size(self) -> ModelSize:
        return ModelSize(self.num_vars, int(self.integrality.sum()), self.num_rows, int(self.A.nnz))

    def __repr__(self) -> str:
        size = self.size()
        return (f"<BILPSpec {self.formulation} of {self.name}: {size.variables} variables, {size.constraints} rows, "
                f"{size.nonzeros} nonzeros, {len(self.families)} families>")

    def __str__(self) -> str:
        """A short overview: the objective and one line per family (equation, meaning, rows, nonzeros)."""
        lines = [f"{self.formulation} ({self.name}): {self.size().format()}",
                 f"  (9)  {self.sense} sum_e w_e z_e over {sum(b.size for b in self.blocks if b.name == 'z_e')} elements"]
        for f in self.families:
            lines.append(f"  {f.equation:9s} {f.name:20s} {f.rows:7d} rows {f.nnz:9d} nnz  {f.description}")
        return "\n".join(lines)

    def show(self, family: str, rows=slice(0, 5)) -> str:
        """Rows of one family as equations with variable names, e.g. ``spec.show("adjacency", slice(0, 3))``."""
        fam = next((f for f in self.families if isinstance(family, str) and f.name == family), None)
        if fam is None:
            raise InputError("family", family, f"unknown; families are {', '.join(f.name for f in self.families)}")
        idx = _row_indices(rows, fam.rows)
        A = fam.A.tocsr()
        out = []
        for i in idx:
            sl = slice(A.indptr[i], A.indptr[i + 1])
            terms = []
            for j, a in zip(A.indices[sl], A.data[sl]):
                coef = "+ " if a == 1 else "- " if a == -1 else (f"+ {a:g} " if a > 0 else f"- {-a:g} ")
                terms.append(f"{coef}{self.variable_name(int(j))}")
            lhs = " ".join(terms).removeprefix("+ ") or "0"
            lo, up = fam.lower[i], fam.upper[i]
            if np.isfinite(lo) and np.isfinite(up) and lo == up:
                rel = f"= {lo:g}"
            elif np.isfinite(lo) and np.isfinite(up):
                rel = f"in [{lo:g}, {up:g}]"
            elif np.isfinite(lo):
                rel = f">= {lo:g}"
            else:
                rel = f"<= {up:g}"
            out.append(f"{fam.label(i)}: {lhs} {rel}")
        return "\n".join(out)

    def to_latex(self) -> str:
        """The whole model in the paper's notation: objective (9) and each family in general form with its
        index set (``family.math``, from the equation's builder), as one ``align*`` environment."""
        lines = [r"\begin{align*}", rf"  & {OBJECTIVE} && \text{{(9)}} \\", r"  \text{s.t.}"]
        for f in self.families:
            row = f.math.display() if f.math is not None else rf"\text{{{f.description}}}"
            lines.append(rf"  & {row} && \text{{{f.equation} {f.name.replace('_', ' ')}}} \\")
        kinds = sorted({"binary" if b.binary else "continuous" for b in self.blocks})
        names = ", ".join(b.name.replace("_", r"\_") for b in self.blocks)
        lines.append(rf"  & \text{{{names}: {' / '.join(kinds)}}} && \text{{(18)}}")
        lines.append(r"\end{align*}")
        return "\n".join(lines)

    def to_markdown(self) -> str:
        """The same as :meth:`to_latex`, one display formula per family, for a notebook or a README."""
        out = [f"**{self.formulation}** ({self.size().format()})", "", f"$$ {OBJECTIVE} \\qquad (9) $$"]
        for f in self.families:
            if f.math is None:
                out.append(f"- {f.equation} `{f.name}`: {f.description} ({f.rows} rows)")
            else:
                out.append(f"- {f.equation} `{f.name}`, {f.rows} rows: $ {f.math.display()} $")
        return "\n".join(out)

    def summary(self) -> str:
        """A table of blocks and constraint families with their sizes."""
        lines = [f"formulation {self.formulation}: {self.size().format()}", "",
                 "| variable block | size | type | meaning |", "|---|---:|---|---|"]
        for b in self.blocks:
            kind = "binary" if b.binary else "continuous"
            lines.append(f"| {b.name}[{','.join(str(s) for s in b.shape)}] | {b.size} | {kind} | {b.description} |")
        lines += ["", "| constraint family | eq. | rows | nonzeros | meaning |", "|---|---|---:|---:|---|"]
        for f in self.families:
            lines.append(f"| {f.name} | {f.equation} | {f.rows} | {f.nnz} | {f.description} |")
        lines += [f"- {n}" for n in self.notes]
        return "\n".join(lines)

    # -- names --------------------------------------------------------------------------------------------
    def variable_name(self, j: int) -> str:
        for b in self.blocks:
            if b.offset <= j < b.offset + b.size:
                idx = np.unravel_index(j - b.offset, b.shape)
                names = b.axes or ("",) * len(b.shape)
                return f"{b.name}[{','.join((f'{a}=' if a else '') + str(lab[i]) for a, lab, i in zip(names, b.labels, idx))}]"
        raise IndexError(j)

    def variable(self, name: str) -> int:
        """Column of a variable given as printed, ``z_v[t=3,v=117]``, or by its labels alone, ``z_v[3,117]``."""
        m = re.fullmatch(r"\s*(\w+)\s*\[(.*)\]\s*", name)
        if not m:
            raise InputError("variable", name, "must look like block[label,...], e.g. z_v[t=1,v=17]")
        block = next((b for b in self.blocks if b.name == m.group(1)), None)
        if block is None:
            raise InputError("variable", name, f"unknown block; blocks are {', '.join(b.name for b in self.blocks)}")
        if len(block.shape) == 1 and not block.axes:
            parts = [m.group(2).strip()]               # one label that may itself hold commas (k=1,v=17,h=60deg)
        else:
            parts = [p.strip() for p in m.group(2).split(",")]
            parts = [p.split("=", 1)[1].strip() if a and p.startswith(f"{a}=") else p
                     for a, p in zip(block.axes or ("",) * len(parts), parts)]
        if len(parts) != len(block.shape):
            raise InputError("variable", name, f"{block.name} takes {len(block.shape)} labels")
        idx = []
        for lab, p in zip(block.labels, parts):
            hit = np.flatnonzero(lab.astype(str) == p)
            if hit.size == 0:
                raise InputError("variable", name, f"label {p!r} does not occur in {block.name}")
            idx.append(int(hit[0]))
        return block.offset + int(np.ravel_multi_index(idx, block.shape))

    def column_names(self) -> list[str]:
        """File-safe names for export (MPS/LP): ``z_v[-1,17]`` becomes ``z_v_m1_17``."""
        names: list[str] = []
        for b in self.blocks:
            grids = np.meshgrid(*[np.char.replace(lab.astype(str), "-", "m") for lab in b.labels], indexing="ij")
            flat = [g.ravel() for g in grids]
            names += [_SAFE.sub("_", f"{b.name}_{'_'.join(t)}") for t in zip(*flat)]
        return names

    def row_names(self) -> list[str]:
        return [f"{f.name}_{i}" for f in self.families for i in range(f.rows)]

    # -- solutions ----------------------------------------------------------------------------------------
    def objective_value(self, x: np.ndarray) -> float:
        return float(self.objective @ x + self.objective_offset)

    def violation(self, x: np.ndarray) -> float:
        """Largest violation of a row, bound or integrality by ``x`` (0 when feasible)."""
        ax = self.A @ x
        worst = [np.max(self.row_lower - ax, initial=0.0), np.max(ax - self.row_upper, initial=0.0),
                 np.max(self.col_lower - x, initial=0.0), np.max(x - self.col_upper, initial=0.0)]
        xi = x[self.integrality]
        worst.append(np.max(np.abs(xi - np.round(xi)), initial=0.0))
        return float(max(worst))

    def decode(self, x: np.ndarray):
        """The walk of a solution vector."""
        from ..problem.walk import make_walk

        steps, nodes = self.decode_path(np.asarray(x, dtype=float))
        return make_walk(self.problem, steps, nodes)

    def encode(self, walk) -> np.ndarray:
        """A solution vector for ``walk`` (a MIP start); covered elements set to 1."""
        from ..problem.walk import model_path

        return self.encode_walk(walk.steps, model_path(self.problem, walk))

    # -- change the model (teaching: drop or replace a family and re-solve) ------------------------------
    def _with_families(self, families, note: str) -> BILPSpec:
        return replace(self, families=tuple(families), notes=self.notes + (note,), meta=dict(self.meta))

    def without(self, *names: str) -> BILPSpec:
        """The same model without the named families, e.g. ``spec.without("kinematics")``.

        Solve it with ``solve(problem, solver, spec=..., check="warn")`` to see the walk the relaxed model
        chooses and the rules it breaks.
        """
        known = {f.name for f in self.families}
        for n in names:
            if not isinstance(n, str) or n not in known:
                raise InputError("family", n, f"unknown; families are {', '.join(sorted(known))}")
        return self._with_families([f for f in self.families if f.name not in names], f"without {', '.join(names)}")

    def replace(self, family: ConstraintFamily) -> BILPSpec:
        """The same model with ``family`` in place of the family of the same name (or added, if new)."""
        if family.A.shape[1] != self.num_vars:
            raise InputError("family", family.name, f"has {family.A.shape[1]} columns; the model has {self.num_vars}")
        fams = [family if f.name == family.name else f for f in self.families]
        if family.name not in {f.name for f in self.families}:
            fams.append(family)
        return self._with_families(fams, f"{family.name} replaced")

    # -- numerics -----------------------------------------------------------------------------------------
    def objective_scale(self) -> float:
        """A power of two ``s`` with ``s * sum|c|`` about 1: solvers' absolute tolerances (1e-6 to 1e-9)
        then mean the same on a map of mass 1e-6 as on one of mass 1 (exact to undo: a power of two)."""
        total = float(np.abs(self.objective).sum())
        if not math.isfinite(total) or total <= 0:
            return 1.0
        return float(2.0 ** round(-math.log2(total)))

    def scaled(self, s: float) -> BILPSpec:
        """The same model with objective (and the objective cutoff row) multiplied by ``s``."""
        s = validate.number("scale", s, 0, lo_open=True)
        if s == 1.0:
            return self
        fams = tuple(replace(f, A=(f.A * s).tocsr(), lower=f.lower * s, upper=f.upper * s)
                     if f.equation == "(cutoff)" else f for f in self.families)
        return replace(self, families=fams, objective=self.objective * s, objective_offset=self.objective_offset * s,
                       meta={**self.meta, "objective_scale": s})

    # -- export -------------------------------------------------------------------------------------------
    def to_highs_lp(self, names: bool = False):
        """The whole model as one ``highspy.HighsLp`` (column-wise, as HiGHS stores it)."""
        import highspy

        lp = highspy.HighsLp()
        A = self.A.tocsc()
        lp.num_col_, lp.num_row_ = self.num_vars, self.num_rows
        lp.col_cost_ = np.asarray(self.objective, dtype=np.float64)
        lp.col_lower_ = np.asarray(self.col_lower, dtype=np.float64)
        lp.col_upper_ = np.asarray(self.col_upper, dtype=np.float64)
        lp.row_lower_ = np.where(np.isinf(self.row_lower), -highspy.kHighsInf, self.row_lower)
        lp.row_upper_ = np.where(np.isinf(self.row_upper), highspy.kHighsInf, self.row_upper)
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.start_ = A.indptr.astype(np.int32)
        lp.a_matrix_.index_ = A.indices.astype(np.int32)
        lp.a_matrix_.value_ = A.data.astype(np.float64)
        lp.a_matrix_.num_col_, lp.a_matrix_.num_row_ = self.num_vars, self.num_rows
        lp.integrality_ = [highspy.HighsVarType.kInteger if b else highspy.HighsVarType.kContinuous
                           for b in self.integrality]
        lp.sense_ = highspy.ObjSense.kMaximize if self.sense == "max" else highspy.ObjSense.kMinimize
        lp.offset_ = float(self.objective_offset)
        if names:
            lp.col_names_ = self.column_names()
            lp.row_names_ = self.row_names()
        return lp

    def write(self, path: str | os.PathLike, fmt: str | None = None, name: str | None = None) -> Path:
        """Export to MPS or LP (by HiGHS's writer), whole or not at all; ``.gz`` compresses.

        ``fmt`` defaults to the suffix (``model.mps``, ``model.mps.gz``, ``model.lp``); ``name``
        goes on the MPS ``NAME`` line (default: the spec's name).  The written file is checked to
        end as its format requires, so a writer that reports success on a full disk is caught.
        """
        import gzip
        import shutil

        import highspy

        from .._highs import new_highs
        from ..atomic import write_atomic

        from ..atomic import check_output_path

        target = Path(validate.path("path", path))
        check_output_path(target)
        suffixes = [s.lower() for s in target.suffixes]
        gz = bool(suffixes) and suffixes[-1] == ".gz"
        if fmt is None:
            inner = suffixes[-2] if gz and len(suffixes) >= 2 else (suffixes[-1] if suffixes else "")
            fmt = inner.lstrip(".")
        if not isinstance(fmt, str):
            raise InputError("format", fmt, "must be mps or lp")
        fmt = fmt.lower()
        if fmt not in ("mps", "lp"):
            raise InputError("format", fmt, "must be mps or lp (from --format or the suffix .mps, .lp, .mps.gz, .lp.gz)")
        lp = self.to_highs_lp(names=True)
        lp.model_name_ = re.sub(r"[^A-Za-z0-9_.\-]", "_", name or self.name or "uavsearch")

        def produce(tmp: Path) -> None:
            plain = tmp.with_name(tmp.name + f".{fmt}")
            try:
                h = new_highs()
                h.passModel(lp)
                if h.writeModel(str(plain)) != highspy.HighsStatus.kOk:
                    raise OSError(f"HiGHS could not write the {fmt.upper()} file")
                with open(plain, "rb") as fh:
                    fh.seek(max(0, plain.stat().st_size - 64))
                    tail = fh.read().decode("ascii", "replace").strip().lower()
                if not tail.endswith("endata" if fmt == "mps" else "end"):
                    raise OSError(f"the {fmt.upper()} file came out truncated (disk full?)")
                if gz:
                    # level 6 (gzip's own default): Python's 9 took 11 s for the 72 MB MPS of the README's dense-0 K = 8
                    # model, level 6 takes 1.4 s for a file 20 % larger (measured here, 2026-12-17)
                    with open(plain, "rb") as src, gzip.GzipFile(tmp, "wb", compresslevel=GZIP_LEVEL, mtime=0) as dst:
                        shutil.copyfileobj(src, dst, 1 << 20)
                else:
                    os.replace(plain, tmp)
            finally:
                plain.unlink(missing_ok=True)

        return write_atomic(target, produce)


#: compression of ``.mps.gz`` / ``.lp.gz`` exports (gzip's default level)
GZIP_LEVEL = 6

_SAFE = re.compile(r"[^A-Za-z0-9_.]")


def inf_array(n: int, sign: float = 1.0) -> np.ndarray:
    return np.full(n, sign * math.inf)


def _row_indices(rows, n: int) -> list[int]:
    """The rows ``show`` prints: a slice, one row number, or a list of them, each within ``0..n-1``."""
    if isinstance(rows, slice):
        for part in (rows.start, rows.stop, rows.step):
            validate.integer("rows", part, allow_none=True)
        if rows.step == 0:
            raise InputError("rows", rows, "a slice's step must not be 0")
        return list(range(n)[rows])
    items = [rows] if validate._is_number(rows) or isinstance(rows, bool) else validate.sequence("rows", rows, min_len=0)
    # a row number in -n..n-1, as Python indexes (with no rows every number is refused, before the modulo)
    return [validate.integer("rows", r, -n, n - 1) % n for r in items]
