r"""Rows in the paper's notation, attached to the function that builds them.

Every builder of a constraint family is one small function decorated with :func:`equation`: the
decorator records the family's name, the paper's equation number, the row in LaTeX with its index
set and the section it comes from, and turns the function's :class:`Rows` into a
:class:`~uavsearch.models.spec.ConstraintFamily` that carries that maths (``family.math``).
``BILPSpec.to_latex`` and ``to_markdown`` print it; nothing else holds a copy.

Notation: ``V`` is the reduced node set, ``E`` the elements, ``T`` the times of the ``z_v`` block
(``[-1, 0,] 1..K``), ``N[v]`` the closed and ``N(v)`` the open neighbourhood, ``S`` the
(node, heading) states of the line graph and ``s -> s'`` its arcs.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .spec import ConstraintFamily


@dataclass(frozen=True)
class Rows:
    """What an equation function returns: ``lower <= A x <= upper``, one label per row."""

    A: sp.spmatrix
    lower: np.ndarray
    upper: np.ndarray
    labels: tuple[str, ...]
    description: str


@dataclass(frozen=True)
class Maths:
    """A family's row in general form: LaTeX, index set and where the paper states it."""

    latex: str
    index: str = ""
    source: str = ""

    def display(self) -> str:
        return self.latex + (rf" \quad \forall {self.index}" if self.index else "")


#: every decorated builder, by function name (the tutorial and the docs list them)
EQUATIONS: dict[str, Callable] = {}


def equation(name: str, number: str, latex: str, index: str = "", source: str = "", kind: str = "model"):
    """Declare a builder of family ``name``, equation ``number``, row ``latex`` for all ``index``."""
    maths = Maths(latex, index, source)

    def wrap(fn: Callable[..., Rows | None]):
        @functools.wraps(fn)
        def build(*args, **kwargs):
            rows = fn(*args, **kwargs)
            if rows is None:
                return None
            return ConstraintFamily(name, number, sp.csr_matrix(rows.A), np.asarray(rows.lower, dtype=float),
                                    np.asarray(rows.upper, dtype=float), rows.description, kind=kind,
                                    row_labels=tuple(rows.labels), math=maths)

        build.maths, build.family, build.number = maths, name, number
        EQUATIONS[fn.__name__] = build
        return build

    return wrap
