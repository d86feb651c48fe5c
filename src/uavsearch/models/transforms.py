"""Model-size reductions shared by formulations: merging identical elements (b).

The merge itself lives with the elements (:func:`uavsearch.problem.elements.merge_identical_rows`), since a
particle cloud's elements are merged the same way when they are built.
"""

from __future__ import annotations

from ..problem.elements import merge_identical_rows

__all__ = ["merge_identical_rows"]
