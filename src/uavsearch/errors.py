"""Exceptions that name what is wrong, so that no bad input reaches a solver."""

from __future__ import annotations

from typing import Any


class UavsearchError(Exception):
    """Base class of every error this package raises on purpose."""


class InputError(UavsearchError, ValueError):
    """A user-supplied field has a bad value.

    The message always starts with the field and the offending value, e.g.
    ``prior: total mass 1.2 exceeds 1``.
    """

    def __init__(self, field: str, value: Any, problem: str) -> None:
        self.field = field
        self.value = value
        # one line, whatever a library's own message carried (pybind11 puts its argument list on lines of its own)
        self.problem = " ".join(str(problem).split()) if "\n" in str(problem) else problem
        super().__init__(f"{field}={_short(value)}: {self.problem}")

    def __reduce__(self):
        # picklable with its fields (a solve in a child process raises it in the parent), the value as shown
        return type(self), (self.field, _short(self.value), self.problem)


class SolverNotAvailable(UavsearchError):
    """A backend was asked for whose Python package is not installed."""

    def __init__(self, solver: str, package: str, detail: str = "") -> None:
        self.solver = solver
        self.package = package
        extra = f" ({detail})" if detail else ""
        super().__init__(
            f"solver={solver!r} needs the Python package {package!r}, which is not importable{extra}; "
            f"install it with: pip install {package}"
        )


class ModelTooLarge(UavsearchError):
    """A backend cannot take a model this large here (e.g. Gurobi without a licence file: 2000 variables and rows);
    said before the solve, with the sizes, instead of being reported as a solver failure."""

    def __init__(self, solver: str, detail: str) -> None:
        self.solver = solver
        super().__init__(f"solver={solver}: {detail}")


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
