"""Names and defaults in one place (as cvxpy's ``settings.py`` and linopy's ``constants.py``).

Every layer reads its defaults from here, so a default changes in one line.
"""

from __future__ import annotations

#: The formulation ``solve``, the CLI and the planners use when none is named.
DEFAULT_FORMULATION = "paper-corrected"

#: A relative gap at most this is a proof of optimality (what "optimal" means in every table).
PROOF_GAP = 1e-6

#: The paper's planning time per lookahead step (Sect. 5: a K-step plan is given K x 20 s).
SECONDS_PER_STEP = 20.0

#: Heading slots of a fixed-wing state: headings 0..5 into a node, and slot 6 = no heading yet (a free start).
HEADING_SLOTS = 7

#: The least time a solver (or bnb's search) is given once the build (or node fixing) has used up the limit: it
#: still returns what it has.
MIN_SOLVER_SECONDS = 0.05

#: Where bnb's search takes the smaller of the plain and the Lagrangian-priced bound (``native/search.py``): at the
#: first ``PRICE_DEPTH_MIN`` steps, and wherever more than ``PRICE_STEPS_TO_GO`` steps are still to go (the priced
#: bound pays where the rest of the walk is long enough to loop back over mass it saw; dense seeds 0-1, one process:
#: K = 20 best at depth 6, K = 22 at 8, K = 24 at 10; docs/solvers.md).
PRICE_DEPTH_MIN = 3
PRICE_STEPS_TO_GO = 14

#: Price bands (``native/bands.py``): from K = ``BAND_MIN_K`` on, bnb fits one price vector per band of
#: ``BAND_STEPS`` steps to ``BAND_SAMPLES`` of the nodes ``BAND_DIVES`` random dives down its tree meet there
#: (``BAND_ITERATIONS`` subgradient steps each), and uses it where it cuts the plain bound's excess over the
#: incumbent on those samples by ``BAND_MIN_GAIN`` or more (docs/solvers.md, "Price bands").
BAND_MIN_K = 22
BAND_STEPS = 6
BAND_DIVES = 400
BAND_SAMPLES = 120
BAND_ITERATIONS = 30
BAND_ROUNDS = 2
BAND_MIN_GAIN = 0.05
#: ... aiming at this share below the incumbent (bounds pushed right onto it would be pruned or kept by rounding).
BAND_AIM_BELOW = 1e-4
#: ... and under a time limit the fit stops after this share of it (the bands fitted so far are used).
BAND_TIME_SHARE = 0.1

#: Wentges' smoothing of the team master's column generation (``native/team_lp.py``, ``native/team_bp.py``): each
#: iteration also prices ``TEAM_SMOOTHING * best + (1 - TEAM_SMOOTHING) * current`` duals.  0.85 rather than 0.5:
#: 7-20 % fewer iterations to the same bound (five aircraft at dense K = 12, three at K = 10, seeds 0-2; docs/solvers.md).
TEAM_SMOOTHING = 0.85

#: The share of what a team solve's sequential plan leaves of its time limit that the coordinate ascent on it may
#: take (``solvers/team.py::bnb_team``: each aircraft, then each pair re-planned); the search and the master have the
#: rest.
TEAM_ASCENT_SHARE = 1 / 2

#: The share of a team solve's time limit the native search leaves for the set-packing master over the members'
#: walks (``native/team_lp.py``), which certifies the best plan when the search stops at its own share.
TEAM_MASTER_SHARE = 1 / 3

#: Rank-1 cuts on element triples for the team's master (``native/team_cuts.py``): the rounds of separation, the
#: heaviest covered elements the triples are drawn from, the cuts added per round, and how many cuts of a round one
#: element may be in (the settings of the measurement that sized them, docs/solvers.md "Rank-1 cuts on element
#: triples").
CUT_ROUNDS = 3
CUT_CANDIDATES = 150
CUT_PER_ROUND = 100
CUT_PER_ELEMENT = 3

#: Bound-based fixing (the formulations' state fixing, ``models/fixing.py``, and the search's, ``native/search.py``):
#: a (state, step) pair is kept when its bound reaches the incumbent less this share of the map's total mass.
FIX_TOLERANCE = 1e-9

#: The share of a solve's time limit a formulation's own presolve may take (``flow-fixed-bidirectional``'s element-memory
#: DP stops its rounds there, ``models/fixing.py``); the solver has the rest.
FIXING_SHARE = 1 / 2

#: The longest time limit accepted (a week): beyond it a limit is a typo, and timers overflow.
MAX_TIME_LIMIT = 7 * 24 * 3600.0

#: The platform's speed (lattice spacing, target cells per step) and the sensor's range are bounded: a lattice far
#: finer than the grid, or a footprint larger than any map, is a typo, and their sizes overflow.
MIN_SPEED, MAX_SPEED = 0.05, 1e6
MAX_SENSOR_W = 1e6

#: A target cell's side in metres or any length unit: below 1e-6 or above 1e6 (a cell wider than a country), the
#: coordinates of a mission file leave the globe or lose their precision.
MIN_CELL_SIZE, MAX_CELL_SIZE = 1e-6, 1e6

#: What a problem may be (checked before it is built, ``problem/size.py``): the lookahead, the target cells, the
#: lattice nodes and the (state, step) pairs; beyond them a build takes minutes or exhausts memory.
MAX_K = 200
MAX_CELLS = 4_000_000
MAX_LATTICE_NODES = 2_000_000
MAX_STATE_STEPS = 20_000_000
#: The longest mission ``simulate`` flies (the command line's ``--steps`` and the Python API alike).
MAX_MISSION_STEPS = 10_000

#: The version of the layout of every machine-readable result (``--json``, result CSVs): docs/results-format.md.
RESULT_SCHEMA_VERSION = "1"

__all__ = ["CUT_CANDIDATES", "CUT_PER_ELEMENT", "CUT_PER_ROUND", "CUT_ROUNDS", "DEFAULT_FORMULATION", "FIXING_SHARE",
           "FIX_TOLERANCE", "HEADING_SLOTS", "MAX_CELLS", "MAX_CELL_SIZE", "MAX_K", "MAX_LATTICE_NODES",
           "MAX_MISSION_STEPS", "MAX_SENSOR_W", "MAX_SPEED", "MAX_STATE_STEPS", "MAX_TIME_LIMIT", "MIN_CELL_SIZE",
           "MIN_SOLVER_SECONDS", "MIN_SPEED", "PROOF_GAP", "RESULT_SCHEMA_VERSION", "SECONDS_PER_STEP",
           "TEAM_ASCENT_SHARE", "TEAM_MASTER_SHARE"]
