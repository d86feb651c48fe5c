"""The native exact solver, in one room: the bounds and their compiled kernels, the searches (one aircraft and
a team), the heuristics that give them incumbents (greedy, beam), and the relaxations built on the bounds
(the LP over walks, the element-memory DP).

It depends on the problem (``problem/``) only, so the formulations (``models/fixing.py``: state fixing) and the
solvers (``solvers/bnb.py``: the registered backend) both build on it and data still flows one way::

    scenario -> graphs -> problem -> native -> models -> solvers -> planning -> bench

Modules:

* :mod:`.bounds`: the pairwise longest-path bound of every state (:class:`StateBound`), the through-state
  bounds of state fixing (:class:`ThroughBounds`), the subgradient step rule (:class:`StepSize`);
* :mod:`.elementary`: the element-memory DP, a bound that pays each remembered element once;
* :mod:`.kernels`: the compiled backward pass of :class:`StateBound` (one per platform, on the cone of a node or
  on every node; the numpy version is in :mod:`.bounds`), the depth-first search, beam and reward updates;
* :mod:`.jit`: the one loader of every compiled kernel (numba, or the plain functions without it);
* :mod:`.search`: :class:`BranchAndBound` (one aircraft), the greedy walk and bound-based node fixing;
* :mod:`.team`: :class:`TeamBranchAndBound`; :mod:`.parallel`: the search on several processes;
* :mod:`.beam`: the beam incumbent; :mod:`.walk_lp`: the LP over walks (column generation).

Nothing is imported here eagerly: importing numba costs about a second, paid on first use only.
"""
