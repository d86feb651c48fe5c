"""A solve whose time limit is kept from outside: the solver runs in a forked child process.

A time limit is a promise about wall time, and MILP solvers do not look at the clock in every phase (SCIP's
exhaustive presolve round ran 56 s past a 10 s limit; HiGHS checks it only between presolve rules, 13-17 s past
a 120 s limit).  :func:`solve_in_child` runs ``solve_here(spec, options, report)`` in a forked child and stops
it from outside at the limit plus a grace of ``max(4 s, 4 %)``:

* the child reports each improving incumbent and dual bound as it finds them (``report("incumbent", x, bound)``,
  ``report("bound", bound)``), so a child stopped from outside still returns the best walk it had and a bound
  it proved, marked ``time_limit``; without an incumbent the result has none (the caller's fallback walk is then
  marked ``primal = fallback``, never passed off as the solver's);
* the result says how it ended (``extra["subprocess"]``, ``extra["stopped_from_outside"]``);
* a Ctrl-C reaches the child too (one process group), and the parent kills it on the way out.
"""

from __future__ import annotations

import time

from .result import RawSolution, SolveOptions, Termination, status_of

#: how often the child may send a new dual bound (the incumbents go at once)
BOUND_EVERY_S = 0.25


def grace(limit: float) -> float:
    """How long past its limit a child may run before it is stopped from outside: the promise is ``T + max(5 s,
    5 % of T)`` for the whole solve, and a second of it is kept for stopping the child and handing back its best
    walk (at 120 s, a grace of 5 % ended 0.1 s past the promise)."""
    return max(4.0, 0.04 * limit)


class Reporter:
    """The child's side of the pipe: ``reporter("incumbent", x, bound)`` or ``reporter("bound", bound)``."""

    def __init__(self, send) -> None:
        self.send, self.last_bound_at = send, 0.0

    def __call__(self, kind: str, *payload) -> None:
        now = time.perf_counter()
        if kind == "bound":
            if now - self.last_bound_at < BOUND_EVERY_S:
                return
            self.last_bound_at = now
        self.send.send((kind, payload))


def _child(solve_here, spec, options, send) -> None:
    try:
        send.send(("ok", solve_here(spec, options, Reporter(send))))
    except BaseException as exc:  # noqa: BLE001 - the parent re-raises it
        send.send(("error", exc))
    finally:
        send.close()


def solve_in_child(name: str, solve_here, spec, options: SolveOptions) -> RawSolution:
    """``solve_here(spec, options, report)`` in a forked child, stopped from outside at ``time_limit + grace``."""
    import multiprocessing as mp

    t0 = time.perf_counter()
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(solve_here, spec, options, send), daemon=True)
    proc.start()
    send.close()
    limit = float(options.time_limit)
    deadline = t0 + limit + grace(limit)
    x = bound = None
    try:
        while True:
            left = deadline - time.perf_counter()
            if left <= 0:
                break
            if recv.poll(min(left, 0.1)):
                try:
                    kind, value = recv.recv()
                except EOFError:
                    raise RuntimeError(f"the {name} child process died (exit code {proc.exitcode})") from None
                if kind == "incumbent":
                    x, bound = value[0], value[1] if value[1] is not None else bound
                elif kind == "bound":
                    bound = value[0] if value[0] is not None else bound
                elif kind == "error":
                    proc.join(timeout=5)
                    raise value
                else:
                    proc.join(timeout=5)
                    value.extra = {**value.extra, "subprocess": True}
                    return value
            elif not proc.is_alive() and not recv.poll():
                raise RuntimeError(f"the {name} child process died (exit code {proc.exitcode})")
    finally:
        if proc.is_alive():
            proc.kill()
            proc.join(timeout=5)
        recv.close()
    elapsed = time.perf_counter() - t0
    kept = "its best incumbent came back" if x is not None else "no solution came back"
    return RawSolution(status=status_of(Termination.TIME_LIMIT, x is not None), x=x, bound=bound, nodes=None,
                       load_seconds=0.0, solve_seconds=elapsed,
                       message=f"{name} did not stop at its {limit:.3g} s limit and was stopped from outside after "
                               f"{elapsed:.3g} s ({kept})",
                       termination=Termination.TIME_LIMIT, raw_status="stopped from outside",
                       extra={"stopped_from_outside": True, "subprocess": True})


__all__ = ["BOUND_EVERY_S", "Reporter", "grace", "solve_in_child"]
