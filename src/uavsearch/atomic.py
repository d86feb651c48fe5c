"""Whole-or-nothing file writes, one helper for every writer of the package.

:func:`write_atomic` lets a producer write a temporary file beside the target,
checks it (``verify``), flushes it to disk, gives it the mode a normal ``open``
would (``0o666`` less the umask, not ``mkstemp``'s 0600) and renames it into
place, so a reader never sees half a result and a failed write (a full disk,
a writer that reports success on a truncated file) never replaces a good
file.  Targets that are not regular files are handled as users expect:

* a symbolic link is followed: the file it points to is replaced, the link stays;
* a character device or FIFO (``-o /dev/stdout``, a named pipe) is written
  *through*: the finished temporary file is copied into it;
* a directory, or a place that cannot be written, is an
  :class:`~uavsearch.errors.InputError` naming the output field and the path.

Shared by the packages that write files (models' export, scenario files,
bench reports, planning figures); it serves them all, so it stays at the root
of the package (docs/decisions.md).
"""

from __future__ import annotations

import os
import shutil
import stat
import tempfile
from pathlib import Path
from collections.abc import Callable

from .errors import InputError


def _umask_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def check_output_path(path: str | os.PathLike, field: str = "output", suffixes: tuple[str, ...] = ()) -> Path:
    """Refuse, before any work is done, an output path that cannot be written (exit 2, not a traceback)."""
    try:
        return _check_output_path(path, field, suffixes)
    except (OSError, RuntimeError) as exc:          # a name too long, a symlink loop, a path the system refuses
        raise InputError(field, str(path)[:200], f"cannot be written ({_reason(exc)})") from None


def _reason(exc: OSError | RuntimeError) -> str:
    """What the system said, without the path (it is in the message already): ``File name too long``."""
    return exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc).split(":")[0]


def _check_output_path(path, field: str, suffixes: tuple[str, ...]) -> Path:
    target = Path(path)
    if suffixes and target.suffix.lower() not in suffixes:
        raise InputError(field, str(path), f"needs one of the suffixes {', '.join(suffixes)}")
    if target.is_symlink():
        target = target.resolve(strict=True)
    if target.is_dir():
        raise InputError(field, str(path), "is a directory")
    if target.exists() and not target.is_file():
        mode = target.stat().st_mode
        if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
            if not os.access(target, os.W_OK):
                raise InputError(field, str(path), "cannot be written")
            return target
        raise InputError(field, str(path), "is not a regular file, a character device or a FIFO")
    parent = target.parent
    existing = parent
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
        raise InputError(field, str(path), f"its folder {existing} cannot be written")
    if target.exists() and not os.access(target, os.W_OK):
        raise InputError(field, str(path), "cannot be written")
    return target


def check_output_folder(path: str | os.PathLike, field: str = "output") -> Path:
    """An output folder, made if missing; refused (naming ``field``) when it is a file, cannot be made or written."""
    target = Path(path)
    try:
        if target.exists() and not target.is_dir():
            raise InputError(field, str(path), "exists and is not a folder")
        target.mkdir(parents=True, exist_ok=True)
    except (OSError, RuntimeError) as exc:
        raise InputError(field, str(path)[:200], f"cannot be made a folder ({_reason(exc)})") from None
    if not os.access(target, os.W_OK | os.X_OK):
        raise InputError(field, str(path), "cannot be written")
    return target


def write_atomic(path: str | os.PathLike, produce: Callable[[Path], None],
                 verify: Callable[[Path], None] | None = None, field: str = "output") -> Path:
    """Have ``produce(tmp)`` write the content to ``tmp``; ``verify(tmp)`` may raise; then put it in place."""
    target = check_output_path(path, field)
    through = target.exists() and not target.is_file()
    try:
        if through:
            tmpdir = tempfile.mkdtemp(prefix="uavsearch-")
            tmp = Path(tmpdir) / f"out{target.suffix}"
        else:
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=f".tmp{target.suffix}", dir=target.parent)
            os.close(fd)
            tmp = Path(name)
    except OSError as exc:
        raise InputError(field, str(path), f"cannot be written ({exc.strerror or exc})") from None
    try:
        produce(tmp)
        if verify is not None:
            verify(tmp)
        if through:
            with open(tmp, "rb") as src, open(target, "wb") as dst:
                shutil.copyfileobj(src, dst)
            return target
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, target)
    except OSError as exc:
        raise InputError(field, str(path), f"writing failed ({exc.strerror or exc}); nothing was replaced") from None
    finally:
        if through:
            shutil.rmtree(tmp.parent, ignore_errors=True)
        else:
            tmp.unlink(missing_ok=True)
    return target


def write_text_atomic(path: str | os.PathLike, text: str, field: str = "output") -> Path:
    """Write ``text`` (UTF-8) whole or not at all."""
    return write_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"), field=field)


def save_figure_atomic(fig, path: str | os.PathLike, dpi: int = 110, field: str = "plot") -> Path:
    """Save a matplotlib figure whole or not at all; closes the figure."""
    import matplotlib.pyplot as plt

    try:
        return write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=Path(path).suffix.lstrip(".") or None),
                            field=field)
    finally:
        plt.close(fig)
