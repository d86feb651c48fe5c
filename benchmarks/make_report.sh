#!/usr/bin/env bash
# Regenerate docs/benchmarks.md and docs/img/*.png on this machine: bash benchmarks/make_report.sh
# (about 30 minutes on 2 cores; every step resumes where an interrupted run stopped).
set -euo pipefail
cd "$(dirname "$0")/.."
DB=results/table1.sqlite
# 1. The paper's Table 1 design for the native solver: 20 seeds x K in {6..14} x dense/scattered, limit K x 20 s.
uavsearch sweep --db "$DB" --solvers bnb --workers 1
# 2. MILP (HiGHS) on the paper's formulation and on the flow formulation: a reduced design (2 seeds, K <= 10,
#    60 s), since a full MILP sweep at the paper's limits takes many hours on 2 cores.
uavsearch sweep --db "$DB" --solvers highs --formulations paper-corrected,flow --seeds 2 --K 6,8,10 \
    --time-limit 60 --workers 1
# 3. pytest-benchmark: preprocessing against grid size and the native solver's bound variants.
python -m pytest benchmarks --benchmark-only -q -p no:cacheprovider -k "preprocessing or bound_variants" \
    --benchmark-json results/bench.json
# 4. The report.
uavsearch report --db "$DB" --bench-json results/bench.json -o docs/benchmarks.md \
    --generated-by "bash benchmarks/make_report.sh" \
    --note "Design: bnb on all 200 Table-1 instances at the paper's limits (K x 20 s); HiGHS on seeds 0-1, K <= 10, 60 s limit."
