"""Silence C-level stdout (HiGHS prints a banner when a ``Highs`` object is created)."""

from __future__ import annotations

import contextlib
import os
import sys


@contextlib.contextmanager
def quiet_stdout(active: bool = True):
    if not active:
        yield
        return
    sys.stdout.flush()
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # captured stdout without a file descriptor
        yield
        return
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
            yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, fd)
        os.close(saved)


def new_highs(verbose: bool = False):
    import highspy

    with quiet_stdout(not verbose):
        h = highspy.Highs()
        h.setOptionValue("output_flag", bool(verbose))
    return h
