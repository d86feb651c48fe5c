"""HiGHS's process-wide quirks, handled in one place.

* HiGHS prints a banner on C-level stdout when a ``Highs`` object is created
  (it would corrupt ``--json`` output): :func:`quiet_stdout`.
* HiGHS keeps one thread scheduler per process; a model that asks for another
  thread count than the first run used fails with "Not Set".
  :func:`new_highs` always sets the thread count and resets the scheduler
  before each run (CVXPY's HiGHS runs go through :func:`cvxpy_highs_options`).
"""

from __future__ import annotations

import contextlib
import os
import sys


@contextlib.contextmanager
def redirect_stdout(active: bool = True, to_stderr: bool = False):
    """Send C-level (and Python) stdout to ``/dev/null``, or to stderr, while ``active``."""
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
            os.dup2(sys.stderr.fileno() if to_stderr else null.fileno(), fd)
            yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, fd)
        os.close(saved)


@contextlib.contextmanager
def quiet_stderr():
    """C-level stderr (file descriptor 2, whatever Python's ``sys.stderr`` is) to ``/dev/null``: SCIP prints its own
    error lines before it raises on a bad parameter."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def quiet_stdout(active: bool = True):
    return redirect_stdout(active)


#: presolve_rule_off bit of HiGHS's "Enumeration" presolve rule, which returns wrong optima on some of
#: these models (``solvers/highs.py``, ``tests/test_solver_bugs.py``); every HiGHS run switches it off.
PRESOLVE_ENUMERATION_OFF = 1 << 16

def cvxpy_highs_options(threads: int = 1) -> dict:
    """Options for ``cvxpy.Problem.solve(solver="HIGHS", **options)`` (the CVXPY backend and the algebraic
    twin): the scheduler reset for this run's thread count, and the Enumeration presolve rule off."""
    reset_scheduler()
    return {"threads": int(threads), "presolve_rule_off": PRESOLVE_ENUMERATION_OFF}


def reset_scheduler() -> None:
    """Reset the process's HiGHS thread scheduler; called before every HiGHS run.

    Not only when our own thread count changes: anything else in the process (CVXPY's HiGHS interface, a
    user's own ``highspy``) may have started it with another count, and the next run would then fail with
    "Not Set" (it did, after one CVXPY solve with default options). A reset costs well under a microsecond.
    """
    import highspy

    highspy.Highs.resetGlobalScheduler(True)


def new_highs(verbose: bool = False, threads: int = 1):
    """A silent ``Highs`` object whose thread count is consistent with the process's scheduler."""
    import highspy

    reset_scheduler()
    with quiet_stdout(not verbose):
        h = highspy.Highs()
        h.setOptionValue("output_flag", bool(verbose))
        h.setOptionValue("threads", int(threads))
    return h


def run(h):
    """``h.run()``, stoppable by Ctrl-C: in the main thread the solve runs in a worker thread (highspy releases the
    GIL while it solves), so a ``KeyboardInterrupt`` reaches Python at once; it cancels the solve
    (``Highs.cancelSolve``), waits for HiGHS to return, and is raised again (linopy does the same, PR 536).
    Elsewhere (a worker thread of our own) it is ``h.run()``."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return h.run()
    out: dict = {}

    def work():
        try:
            out["status"] = h.run()
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
            out["error"] = exc

    t = threading.Thread(target=work, name="highs-run", daemon=True)
    t.start()
    try:
        while t.is_alive():
            t.join(0.05)
    except KeyboardInterrupt:
        h.cancelSolve()
        t.join(60)
        raise
    if "error" in out:
        raise out["error"]
    return out["status"]
