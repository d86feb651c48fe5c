"""Model-size reductions shared by formulations: merging identical elements (b)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def merge_identical_rows(C: sp.csr_matrix, weights: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
    """Merge rows of ``C`` with the same sparsity pattern (elements with identical cover sets).

    Returns ``(C_merged, summed_weights, group)`` where ``group[e]`` is the merged row of element
    ``e``.  Empty rows (elements no feasible walk can see) are dropped (``group = -1``).

    >>> C = sp.csr_matrix(np.array([[1, 0, 1], [1, 0, 1], [0, 1, 0], [0, 0, 0]]))
    >>> M, w, g = merge_identical_rows(C, np.array([0.1, 0.2, 0.3, 0.4]))
    >>> M.toarray().tolist(), w.tolist(), g.tolist()
    ([[1, 0, 1], [0, 1, 0]], [0.30000000000000004, 0.3], [0, 0, 1, -1])
    """
    C = C.tocsr()
    C.sort_indices()
    keys = {}
    group = np.full(C.shape[0], -1, dtype=np.int64)
    ip, ix = C.indptr, C.indices
    first = []
    for e in range(C.shape[0]):  # one dictionary look-up per row (rows, not nonzeros)
        if ip[e] == ip[e + 1]:
            continue
        key = ix[ip[e]:ip[e + 1]].tobytes()
        g = keys.get(key)
        if g is None:
            g = keys[key] = len(first)
            first.append(e)
        group[e] = g
    merged = C[first]
    merged.data[:] = 1.0
    ok = group >= 0
    w = np.bincount(group[ok], weights=weights[ok], minlength=len(first))
    return merged.tocsr(), w, group
