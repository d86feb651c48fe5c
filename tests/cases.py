"""The conformance cases live in the package (``uavsearch.bench.cases``), so ``uavsearch conformance`` runs them on
any backend; the tests import them from here as before."""

from uavsearch.bench.cases import CASES, Case, paper_scale_scattered  # noqa: F401
