#!/bin/bash
# bnb before and after a change, interleaved per instance, two processes each, one fresh process per run
# (benchmarks/measure_one_bnb.py): dense seeds 0-4 proved at K = 24, 20 and 22, then K = 30 with a 10 s limit.
#
#   git worktree add /tmp/before <commit>
#   bash benchmarks/measure_price_before_after.sh /tmp/before LABEL OUT.jsonl
#
# Nothing else may run meanwhile (it takes about 25 minutes here).  The records of docs/results/price-depth-default.jsonl
# are this loop with /tmp/before at d35f808 (label before-d35f808) and this checkout (label after).
set -eu
BEFORE=$1; LABEL=$2; OUT=$3
HERE=$(cd "$(dirname "$0")/.." && pwd)
run() { PYTHONPATH=$1/src python "$HERE/benchmarks/measure_one_bnb.py" "$2" "$3" "$4" 2 "$5" >> "$OUT"; }
for K in 24 20 22; do
  for s in 0 1 2 3 4; do
    run "$BEFORE" "$LABEL" "$K" "$s" none
    run "$HERE" after "$K" "$s" none
  done
done
for s in 0 1 2 3 4; do
  run "$BEFORE" "$LABEL" 30 "$s" 10
  run "$HERE" after 30 "$s" 10
done
