"""Validation at the boundary, once: every user-supplied value passes one of these checks.

Constructors (``SolveOptions``, ``Platform``, ``Sensor``, ...), file readers and the CLI's argparse converters
call the same functions, so a guard added here protects every path (single aircraft, team, simulate, sweep).
Each check:

* accepts Python and NumPy numbers alike (``np.float32(5)`` is a number of seconds);
* refuses ``bool`` where a number is meant (``True`` is not 1 second), strings, complex and NaN;
* returns the value converted to a plain ``int``/``float``, so nothing downstream sees a NumPy scalar;
* raises :class:`~uavsearch.errors.InputError` naming the field and the value (the CLI prints it on one line
  and exits 2).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from .errors import InputError


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and not _is_bool_like(value)


def _is_bool_like(value: Any) -> bool:
    return type(value).__name__ in ("bool_", "bool") and type(value).__module__ == "numpy"


def number(field: str, value: Any, lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
           hi_open: bool = False, finite: bool = True, allow_none: bool = False) -> float | None:
    """A real number in ``[lo, hi]`` (``lo_open``/``hi_open``: strict); ``finite``: refuse +-inf."""
    if value is None and allow_none:
        return None
    if not _is_number(value):
        raise InputError(field, value, "must be a number" + _range(lo, hi, lo_open, hi_open))
    x = float(value)
    if math.isnan(x) or (finite and math.isinf(x)):
        raise InputError(field, value, "must be a finite number" + _range(lo, hi, lo_open, hi_open))
    if lo is not None and (x < lo or (lo_open and x == lo)) or hi is not None and (x > hi or (hi_open and x == hi)):
        raise InputError(field, value, "must be a number" + _range(lo, hi, lo_open, hi_open))
    return x


def integer(field: str, value: Any, lo: int | None = None, hi: int | None = None, *,
            allow_none: bool = False) -> int | None:
    """An integer in ``[lo, hi]`` (a float with an integral value, ``3.0``, is refused: say ``3``)."""
    if value is None and allow_none:
        return None
    if not isinstance(value, numbers.Integral) or isinstance(value, bool) or _is_bool_like(value):
        raise InputError(field, value, "must be an integer" + _range(lo, hi))
    x = int(value)
    if (lo is not None and x < lo) or (hi is not None and x > hi):
        raise InputError(field, value, "must be an integer" + _range(lo, hi))
    return x


def boolean(field: str, value: Any) -> bool:
    """``True`` or ``False`` (NumPy's included); not 0/1, not ``"yes"``."""
    if isinstance(value, bool) or _is_bool_like(value):
        return bool(value)
    raise InputError(field, value, "must be True or False")


def choice(field: str, value: Any, choices: Iterable[str]) -> str:
    """One of ``choices`` (strings)."""
    options = tuple(choices)
    if not isinstance(value, str) or value not in options:
        raise InputError(field, value, f"must be one of {', '.join(options)}")
    return value


def text(field: str, value: Any, *, allow_none: bool = False, max_len: int = 200) -> str | None:
    """A string (a name, a label) of at most ``max_len`` characters."""
    if value is None and allow_none:
        return None
    if not isinstance(value, str):
        raise InputError(field, value, "must be a string")
    if len(value) > max_len:
        raise InputError(field, value[:40] + "...", f"is longer than {max_len} characters")
    return value


def pair(field: str, value: Any, lo: tuple | None = None, hi: tuple | None = None, *, names: tuple = ("0", "1"),
         allow_none: bool = False) -> tuple[float, float] | None:
    """Two finite numbers (a position, a (lat, lon)); ``lo``/``hi``: bounds of each, ``names`` their names in a
    refusal (``field.name``)."""
    if value is None and allow_none:
        return None
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        raise InputError(field, value, "must be a pair of numbers")
    items = list(value)
    if len(items) != 2:
        raise InputError(field, value, f"must be a pair of numbers, not {len(items)}")
    return tuple(number(f"{field}.{names[i]}", v, None if lo is None else lo[i], None if hi is None else hi[i])
                 for i, v in enumerate(items))


def instance(field: str, value: Any, cls: type | tuple[type, ...], what: str, *, allow_none: bool = False):
    """An object of ``cls`` (a scenario, a problem, a platform ...); ``what`` names it in the refusal."""
    if value is None and allow_none:
        return None
    if not isinstance(value, cls):
        shown = value if value is None or isinstance(value, (bool, int, float, complex, str, bytes)) else type(value).__name__
        raise InputError(field, shown, f"must be {what}")
    return value


def sequence(field: str, value: Any, item: Callable[[str, Any], Any] | None = None, *, min_len: int = 1,
             max_len: int | None = None, allow_none: bool = False) -> list | None:
    """A list, tuple or range (not a string, a mapping or a single value) of ``min_len``..``max_len`` items, each
    checked by ``item(field, value)`` (a refusal names the field and the item at fault)."""
    if value is None and allow_none:
        return None
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        raise InputError(field, value, "must be a list")
    items = list(value)
    if len(items) < min_len or (max_len is not None and len(items) > max_len):
        size = f"{min_len} or more" if max_len is None else f"{min_len} to {max_len}"
        raise InputError(field, value, f"must have {size} items, not {len(items)}")
    return [item(field, v) for v in items] if item is not None else items          # the item names the field


def path(field: str, value: Any):
    """A file name: a string or an ``os.PathLike`` (not empty)."""
    import os

    if not isinstance(value, (str, os.PathLike)) or not os.fspath(value):
        raise InputError(field, value, "must be a file name")
    return value


def options(field: str, given: Mapping[str, Any], schema: Mapping[str, Callable[[str, Any], Any]]) -> dict:
    """Check a ``{name: value}`` mapping of solver options against ``schema`` (name -> check taking
    ``(field, value)``); an unknown name is refused with the names that exist."""
    if not isinstance(given, Mapping):
        raise InputError(field, given, "must be a mapping of option -> value")
    out = {}
    for key, value in given.items():
        if key not in schema:
            raise InputError(f"{field}.{key}", value, f"unknown option; known: {', '.join(sorted(schema)) or 'none'}")
        out[key] = schema[key](f"{field}.{key}", value)
    return out


def from_text(check: Callable[..., Any], text: str, field: str, *args, **kwargs) -> Any:
    """Parse ``text`` (from a command line or a ``KEY=VALUE`` option) as an int, float or bool, then ``check`` it."""
    value: Any = text
    if isinstance(text, str):
        t = text.strip()
        low = t.lower()
        if check is boolean and low in ("true", "false", "1", "0", "yes", "no"):
            value = low in ("true", "1", "yes")
        elif check is integer:
            try:
                value = int(t)
            except ValueError:
                value = t
        elif check is number:
            try:
                value = float(t)
            except ValueError:
                value = t
    return check(field, value, *args, **kwargs)


def key_values(field: str, items) -> dict:
    """``KEY=VALUE`` texts as a dict, each value read as an int, else a float, else ``true``/``false``, else the
    text (the backend's own option table then checks it: :func:`options`)."""
    out: dict = {}
    for item in items or []:
        key, sep, value = str(item).partition("=")
        if not sep or not key.strip():
            raise InputError(field, item, "must be KEY=VALUE")
        v: object = value
        for conv in (int, float):
            try:
                v = conv(value)
                break
            except ValueError:
                continue
        if value.lower() in ("true", "false"):
            v = value.lower() == "true"
        out[key.strip()] = v
    return out


def _fmt(x) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e12 else f"{x:g}"


def _range(lo, hi, lo_open: bool = False, hi_open: bool = False) -> str:
    if lo is None and hi is None:
        return ""
    if hi is None:
        return f" {'>' if lo_open else '>='} {_fmt(lo)}"
    if lo is None:
        return f" {'<' if hi_open else '<='} {_fmt(hi)}"
    return f" in {'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}"


__all__ = ["boolean", "choice", "from_text", "integer", "number", "options"]


#: the largest input file any reader takes (instance, particle, team, solution and result files): 1 GiB
MAX_INPUT_BYTES = 1 << 30


def input_file(field: str, path: Any, what: str = "file", max_bytes: int = MAX_INPUT_BYTES):
    """``path`` as a :class:`~pathlib.Path` that names a readable regular file of at most ``max_bytes``.

    Refused, naming ``field``: a missing file, a folder, a device or FIFO (which would block or read forever), a
    name the system refuses (too long, a symlink loop) and a file too large to read whole."""
    import os
    import stat
    from pathlib import Path

    if path is None or isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):
        raise InputError(field, path, f"must be the path of a {what}")
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise InputError(field, str(p), f"does not exist (a {what} is needed)") from None
    except OSError as exc:
        raise InputError(field, str(p)[:200], f"cannot be opened ({exc.strerror or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(field, str(p), f"is not a regular file (a {what} is needed)")
    if st.st_size > max_bytes:
        raise InputError(field, str(p), f"is {st.st_size / 2**20:,.0f} MiB; a {what} is at most "
                                        f"{max_bytes / 2**20:,.0f} MiB")
    if not os.access(p, os.R_OK):
        raise InputError(field, str(p), "cannot be read (permission denied)")
    return p

