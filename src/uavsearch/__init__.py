"""uavsearch: search-path planning for an aerial vehicle looking for a drifting target.

Pipeline: scenario -> graphs -> problem -> models (BILP spec) -> solvers -> planning.
"""

__version__ = "0.1.0"
