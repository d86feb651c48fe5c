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

__all__ = ["DEFAULT_FORMULATION", "HEADING_SLOTS", "PROOF_GAP", "SECONDS_PER_STEP"]
