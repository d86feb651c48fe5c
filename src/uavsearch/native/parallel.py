"""The native branch and bound on several cores: the root subtrees shared out, one incumbent value shared.

The parent process does the root work once (``prepare()`` of a :class:`DepthFirstSearch`: greedy incumbent, root
prices, the roots sorted best bound first), then forks ``workers`` processes.  Each takes the next root
not yet taken (a shared counter: the roots are handed out best first, so the largest subtrees start
first and the load balances itself) and searches its subtree depth first, pruning against the largest
incumbent value any worker has found (a shared double; a worker's own walk is sent back with its value).

Exactness: every root is searched by exactly one worker, and a subtree is pruned only against a value
some worker holds a walk for, so the best walk returned is optimal when every worker finished.  On the
time limit the proved bound is the largest of the workers' pending bounds and the bounds of the roots
no worker took.

``fork`` is required (the workers inherit the prepared search without pickling it); where it is missing
(Windows, macOS's default spawn), or inside a daemonic worker process, the search runs in one process.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time

from .bounds import NEG


class SearchTimeout(Exception):
    """Raised inside a search when its time limit is reached (caught by :func:`run_search` and the workers)."""


class DepthFirstSearch:
    """What the single-aircraft and the team branch and bound share: the pruning threshold against the
    incumbent (this process's or, in a parallel search, any worker's), the time limit, and the run.

    A subclass sets ``best_value``, ``rel_gap``, ``eps``, ``time_limit``, ``t0`` and ``pending``, calls
    :meth:`_publish` when it finds a better incumbent, and offers ``prepare()`` and ``search_roots(roots)``.
    """

    INCUMBENT = "best_path"          # the attribute a parallel worker sends back with its value
    shared = shared_lock = None      # the incumbent value shared by parallel workers (set by run_search)
    worker_nodes: list[int] | None = None
    workers = 1                      # the processes the run has (set by run_search before prepare)

    def _publish(self, value: float) -> None:
        """Tell the other workers of a parallel search about a better incumbent value."""
        if self.shared is not None:
            with self.shared_lock:
                if value > self.shared.value:
                    self.shared.value = value

    def _threshold(self) -> float:
        best = self.best_value if self.shared is None else max(self.best_value, self.shared.value)
        if best == NEG:
            return NEG                       # no incumbent yet: prune nothing (0 * inf would be nan)
        return best + self.rel_gap * abs(best) + self.eps

    def _expired(self) -> bool:
        return self.time_limit is not None and time.perf_counter() - self.t0 > self.time_limit

    def solve(self, workers: int = 1):
        """``(finished, bound)``: the whole search, on ``workers`` processes (:func:`run_search`)."""
        return run_search(self, workers)

    def proved_bound(self, finished: bool, found: bool, bound: float) -> float:
        """The bound a search that ended so proves on its optimum (``bound``: :meth:`solve`'s, the largest pending
        one).  Subtrees pruned against ``best * (1 + rel_gap)`` are not among the pending bounds, so with a gap
        that is the bound; a finished search within ``PROOF_GAP`` has proved its incumbent, up to that gap."""
        from ..defaults import PROOF_GAP

        best, gap = self.best_value, self.rel_gap
        if finished and not found:
            return bound
        if finished and gap <= PROOF_GAP:
            return max(best, min(bound, best * (1 + gap) + self.eps))
        if found and gap > 0:
            return max(bound, best * (1 + gap) + self.eps)
        return bound


def can_fork() -> bool:
    """Forking workers is possible: a POSIX ``fork`` start method, and not inside a daemonic process (a sweep's
    worker pool), which may not have children."""
    return "fork" in mp.get_all_start_methods() and os.name == "posix" and not mp.current_process().daemon


def fork_map(fn, jobs: list, workers: int = 1) -> list:
    """``[fn(job) for job in jobs]``, on two processes when ``workers >= 2`` and ``fork`` is there: a forked child
    takes every second job and sends its results back (the child inherits ``fn`` and the jobs by the fork, so only
    the results must pickle; they are the same either way).  A failure in the child is raised here."""
    if workers < 2 or len(jobs) < 2 or not can_fork():
        return [fn(job) for job in jobs]
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_map_child, args=(fn, jobs[1::2], send), daemon=True)
    child.start()
    send.close()
    try:
        mine = [fn(job) for job in jobs[0::2]]
        theirs = recv.recv()
    finally:
        child.join(timeout=5)
        if child.is_alive():
            child.terminate()
    if isinstance(theirs, BaseException):
        raise RuntimeError(f"a forked job failed: {theirs!r}")
    out = [None] * len(jobs)
    out[0::2], out[1::2] = mine, theirs
    return out


def _map_child(fn, jobs, send) -> None:
    try:
        send.send([fn(job) for job in jobs])
    except BaseException as exc:                          # report, never hang the parent
        send.send(exc)
    send.close()


def run_search(search, workers: int = 1):
    """Run a :class:`~uavsearch.solvers.bnb.BranchAndBound` (or a
    :class:`~uavsearch.native.team.TeamBranchAndBound`) on ``workers`` processes.

    The search offers ``prepare()`` (the root work, returning the roots best first), ``search_roots(roots)``,
    ``_threshold()``, ``pending`` and ``shared``/``shared_lock``.  Returns ``(finished, bound)``; with one
    worker (or no ``fork``) it runs in this process.  ``search`` ends with the best incumbent, its value and
    the total node count.
    """
    search.workers = workers
    roots = search.prepare()
    if workers < 2 or len(roots) < 2 or not can_fork():
        finished = True
        try:
            search.search_roots(roots)
        except SearchTimeout:
            finished = False
        return finished, max([search.best_value] + [b for level in search.pending for b in level])
    ctx = mp.get_context("fork")
    shared = ctx.RawValue("d", search.best_value)
    lock = ctx.Lock()
    counter = ctx.RawValue("i", 0)
    counter_lock = ctx.Lock()
    search.shared, search.shared_lock = shared, lock
    pipes = []
    procs = []
    for _ in range(workers):
        recv, send = ctx.Pipe(duplex=False)
        p = ctx.Process(target=_worker, args=(search, roots, counter, counter_lock, send), daemon=True)
        p.start()
        send.close()
        pipes.append(recv)
        procs.append(p)
    results = []
    try:
        for recv in pipes:
            results.append(recv.recv())
    except BaseException:                 # Ctrl-C (or a lost worker): stop the workers now, not after the joins
        for p in procs:
            p.terminate()
        raise
    finally:
        for p in procs:
            p.join(timeout=5)
            if p.is_alive():
                p.terminate()
        search.shared = search.shared_lock = None
    errors = [r["error"] for r in results if "error" in r]
    if errors:
        raise RuntimeError(f"a branch-and-bound worker failed: {errors[0]}")
    finished = all(r["finished"] for r in results)
    search.nodes = sum(r["nodes"] for r in results)
    search.worker_nodes = [r["nodes"] for r in results]
    for r in results:
        if r["best_value"] > search.best_value:
            search.best_value = r["best_value"]
            setattr(search, search.INCUMBENT, r["best"])
    # roots no worker took (only when some worker ran out of time) are still open
    untaken = [b for b, *_ in roots[min(counter.value, len(roots)):]]
    bound = max([search.best_value] + [r["pending"] for r in results] + untaken)
    return finished, bound


def _worker(search, roots, counter, counter_lock, send) -> None:
    """One worker: take roots one at a time until none is left (or time is up); send back what it found."""

    search.nodes = 0
    finished = True
    pending = NEG
    try:
        while True:
            with counter_lock:
                i = counter.value
                counter.value = i + 1
            if i >= len(roots):
                break
            if roots[i][0] <= search._threshold():
                continue                                  # pruned by the shared incumbent: nothing to search
            search.search_roots([roots[i]])
    except SearchTimeout:
        finished = False
        pending = max([b for level in search.pending for b in level], default=NEG)
    except BaseException as exc:                          # report, never hang the parent
        send.send({"finished": False, "nodes": search.nodes, "best_value": search.best_value,
                   "best": getattr(search, search.INCUMBENT), "pending": float("inf"), "error": repr(exc)})
        send.close()
        return
    send.send({"finished": finished, "nodes": search.nodes, "best_value": search.best_value,
               "best": getattr(search, search.INCUMBENT), "pending": pending,
               "elapsed": time.perf_counter() - search.t0})
    send.close()
