"""The one loader of the native solver's compiled kernels (numba), for every module that has some.

numba is found without being imported: importing it costs about a second, which only the native solver should
pay, on its first use.  :func:`load` compiles a module's helpers in place (so its kernels call the compiled
ones) and then its kernels, once per process; ``cache=True`` lets numba load them from its on-disk cache after
the first run of an install.  Without numba the plain Python functions are returned (slow: for tests on tiny
instances), and callers that need speed check :data:`HAVE_NUMBA` first.
"""

from __future__ import annotations

import importlib.util
from contextlib import contextmanager

HAVE_NUMBA = importlib.util.find_spec("numba") is not None
_loaded: dict[str, tuple[dict, dict, tuple[str, ...]]] = {}     # module -> (table, namespace, helpers)
_plain = False


def _py(f):
    return getattr(f, "py_func", f)


def load(module: str, namespace: dict, kernels: tuple[str, ...], helpers: tuple[str, ...] = ()) -> dict:
    """``{name: function}`` of ``module``'s ``kernels`` (and ``helpers``), compiled on the first call."""
    if module not in _loaded:
        if HAVE_NUMBA:
            from numba import njit

            for name in helpers:
                namespace[name] = njit(cache=True)(namespace[name])
            table = {name: njit(cache=True)(namespace[name]) for name in kernels}
        else:
            table = {name: namespace[name] for name in kernels}
        table.update({name: namespace[name] for name in helpers})
        _loaded[module] = (table, namespace, tuple(helpers))
    table = _loaded[module][0]
    return {name: _py(f) for name, f in table.items()} if _plain else table


@contextmanager
def plain_python():
    """Inside the block every kernel runs as the plain Python function it was compiled from (the two versions of
    one function, for the tests that compare them); the compiled ones are back afterwards."""
    global _plain
    saved = {m: {h: ns[h] for h in helpers} for m, (_, ns, helpers) in _loaded.items()}
    _plain = True
    try:
        for _, ns, helpers in _loaded.values():
            for h in helpers:
                ns[h] = _py(ns[h])
        yield
    finally:
        _plain = False
        for m, (_, ns, _h) in _loaded.items():
            ns.update(saved[m])


__all__ = ["HAVE_NUMBA", "load", "plain_python"]
