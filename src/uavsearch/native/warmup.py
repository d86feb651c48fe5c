"""Loading the compiled kernels before anything is timed: numba's on-disk cache, filled once per install.

The kernels of :mod:`.kernels` and :mod:`.elementary` are compiled by numba on first use and
cached on disk (``cache=True``); a fresh install compiles them once (about 40 s of one core on this project's
2-core test machine), every later process loads them (well under a second).  This module exercises them in
*groups*, each by a tiny run that touches its kernels and no other group's:

* ``fixed-wing``: the depth-first search, its DP helpers, the beam and the fixed-wing backward pass;
* ``rotary-wing``: the rotary-wing backward pass;
* ``elementary``: the element-memory DP and its root labels;
* ``bidirectional``: the element-memory DP's forward labels and their joins (:mod:`.bidirectional`);
* ``team``: the kept rewards of a team's aircraft (reward updates, the cone DP).

Each group compiles under an inter-process file lock (``fcntl``, where the platform has it), so processes that
start at once (pytest-xdist workers, a parallel sweep) divide the compile between them instead of each doing
all of it: the first to take a group's lock compiles it, the others wait and then load it from the cache.
Taking the groups in another order in each process (:func:`warm_up`'s ``order``) lets two processes compile
two groups at a time.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
import time
from pathlib import Path

from .jit import HAVE_NUMBA


def _tiny(kind: str, K: int = 3):
    from ..problem import build_problem
    from ..scenario import Platform, scattered_instance

    return build_problem(scattered_instance(0, platform=Platform(kind=kind)), K)


def _fixed_wing() -> None:
    from .search import BranchAndBound

    BranchAndBound(_tiny("fixed-wing")).solve(1)


def _rotary_wing() -> None:
    from .search import BranchAndBound

    bb = BranchAndBound(_tiny("rotary-wing"))
    bb.bm.value_to_go(bb.w, 1)


def _elementary() -> None:
    from .elementary import ElementaryBound, root_states
    from .search import BranchAndBound

    bb = BranchAndBound(_tiny("fixed-wing"))
    ElementaryBound(bb.bm, labels=4, words=1, problem=bb.p).dssr(bb.w, bb.w, root_states(bb.p, bb.bm), iterations=2,
                                                                 lb=0.0)


def _bidirectional() -> None:
    from .bidirectional import BidirectionalBound
    from .search import BranchAndBound

    bb = BranchAndBound(_tiny("fixed-wing"))
    both = BidirectionalBound(bb.bm, bb.p, labels=4, words=1, full=True)
    both.dssr(bb.w, bb.w, iterations=2, lb=0.0)
    both.through_all(bb.w, bb.w, both.back.memory, 0.0)


def _team() -> None:
    import numpy as np

    from .search import BranchAndBound, KeptRewards

    bb = BranchAndBound(_tiny("fixed-wing"))
    kept = KeptRewards(bb.bm, bb.w)
    kept.update(np.arange(min(3, bb.w.size), dtype=np.int64), 1)
    kept.value_to_go(1, 0)
    kept.all_to_go()


#: group name -> the tiny run that compiles (or loads) its kernels
GROUPS = {"fixed-wing": _fixed_wing, "rotary-wing": _rotary_wing, "elementary": _elementary,
          "bidirectional": _bidirectional, "team": _team}


def _lock_path() -> Path:
    """One lock file per installed copy of these kernels (their folder) and numba version."""
    import numba

    key = hashlib.sha256(f"{Path(__file__).resolve().parent}|{numba.__version__}".encode()).hexdigest()[:16]
    return Path(tempfile.gettempdir()) / f"uavsearch-kernels-{key}.lock"


@contextlib.contextmanager
def _locked(path: Path, group: str):
    try:
        import fcntl
    except ImportError:                                  # no fcntl (Windows): each process compiles for itself
        yield
        return
    fd = os.open(path.with_suffix(f".{group}.lock"), os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        with contextlib.suppress(OSError):
            fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


#: the groups this process has loaded (a second call for them costs nothing)
_LOADED: set[str] = set()


def groups_for(problem, elementary: bool = False, team: bool = False) -> list[str]:
    """The groups a native solve of ``problem`` (one aircraft's) uses."""
    # the search kernels are in the fixed-wing group whatever the platform; a rotary wing adds its backward pass
    names = ["fixed-wing"] + ["rotary-wing"] * (not problem.structure.fixed_wing)
    return names + ["elementary"] * elementary + ["team"] * team


def pending(groups=None) -> list[str]:
    """The groups of ``groups`` (default: all) this process has not loaded yet (none without numba)."""
    names = list(GROUPS) if groups is None else list(groups)
    unknown = [g for g in names if g not in GROUPS]
    if unknown:
        raise ValueError(f"unknown kernel group(s) {unknown}; the groups are {list(GROUPS)}")
    return [g for g in dict.fromkeys(names) if g not in _LOADED] if HAVE_NUMBA else []


def warm_up(groups=None, order: int = 0) -> dict[str, float]:
    """Compile (first run after an install) or load (every later process) the kernels of ``groups`` (default:
    all of :data:`GROUPS`) this process has not loaded yet; returns the seconds each of them took.  ``order``
    rotates the list, so that processes starting together take different groups first.  Without numba there is
    nothing to load: ``{}``."""
    names = pending(groups)
    if names:
        r = order % len(names)
        names = names[r:] + names[:r]
    lock, spent = _lock_path(), {}
    for name in names:
        t = time.perf_counter()
        with _locked(lock, name):
            GROUPS[name]()
        _LOADED.add(name)
        spent[name] = time.perf_counter() - t
    return spent
