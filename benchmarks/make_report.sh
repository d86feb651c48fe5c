#!/usr/bin/env bash
# Regenerate docs/benchmarks.md, docs/img/*.png and docs/results/*.csv on this machine:
#   bash benchmarks/make_report.sh            (about 2.5 hours on 2 cores; every step resumes after Ctrl-C)
#   bash benchmarks/make_report.sh --report   (only the report, from the committed CSV: no solving)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" != "--report" ]; then
  # 1. The comparison: 5 seeds x K in {6..14} x dense/scattered; bnb and every MILP backend on
  #    paper-corrected, flow, flow-fixed and flow-fixed-bidirectional; a 10 s limit per run (the paper's available
  #    time K x 20 s would take days for the formulations that do not finish); three seeds of each solver that has
  #    one (MIPLIB 2017's performance variability; about 2 hours).
  uavsearch sweep --db results/comparison.sqlite --seeds 5 --K 6,8,10,12,14 \
      --formulations paper-corrected,flow,flow-fixed,flow-fixed-bidirectional --solvers highs,scip,cpsat,cvxpy,bnb \
      --time-limit 10 --solver-seeds 0,1,2 --workers 2 --budget 3
  # 2. The targets: flow-fixed on all 20 seeds, HiGHS at the paper's available time (K x 20 s),
  #    SCIP and CP-SAT at 60 s for K <= 10 on seeds 0-9.
  uavsearch sweep --db results/targets.sqlite --seeds 20 --K 6,8,10,12,14 --formulations flow-fixed \
      --solvers highs,bnb --workers 2
  uavsearch sweep --db results/targets.sqlite --seeds 10 --K 6,8,10 --formulations flow-fixed \
      --solvers scip,cpsat --time-limit 60 --workers 2
  # 4. The lattice-size axis: K = 8, seeds 0-2, the same maps at lattice spacings 4, 3 and 2 (about 10 minutes).
  uavsearch sweep --db results/lattice.sqlite --seeds 3 --K 8 --instances dense,scattered --solvers bnb,highs \
      --formulations flow-fixed --speeds 4,3,2 --time-limit 60 --workers 1
  # 6. Performance variability: flow-fixed on dense seeds 0-2, K = 8 and 10, five solver seeds each (about 15 minutes;
  #    bnb once per instance, the correctness check's reference).
  uavsearch sweep --db results/variability.sqlite --seeds 3 -K 8,10 --instances dense --formulations flow-fixed \
      --solvers highs,scip,cpsat,bnb --solver-seeds 0,1,2,3,4 --time-limit 20 --workers 2
fi
# 3. The report, from the committed CSV exports, each first refreshed from its database if there is one
#    (the comparison and the targets are two designs, measured at different times: each CSV records its versions).
for part in comparison targets; do
  if [ -f "results/$part.sqlite" ]; then
    uavsearch report --db "results/$part.sqlite" --export-csv "docs/results/$part.csv" -o "results/$part.md" \
        > /dev/null
  fi
done
uavsearch report --csv docs/results/comparison.csv --csv docs/results/targets.csv -o docs/benchmarks.md \
    --generated-by "bash benchmarks/make_report.sh" --note "$(cat benchmarks/report_note.md)"
# 5. The lattice-size report, likewise.
LSRC=(--csv docs/results/lattice.csv)
[ -f results/lattice.sqlite ] && LSRC=(--db results/lattice.sqlite --export-csv docs/results/lattice.csv)
uavsearch report "${LSRC[@]}" -o docs/lattice.md --generated-by "bash benchmarks/make_report.sh (step 4)" \
    --note "Solve time against lattice size: the paper's maps flown at lattice spacings 4, 3 and 2 target cells (sweep --speeds). Measured while CI's slow test set ran on this 2-core machine (sweep at nice 5, one worker): read the times as upper bounds."
# 7. The variability report, likewise.
VSRC=(--csv docs/results/variability.csv)
[ -f results/variability.sqlite ] && VSRC=(--db results/variability.sqlite --export-csv docs/results/variability.csv)
uavsearch report "${VSRC[@]}" -o docs/variability.md --generated-by "bash benchmarks/make_report.sh (step 6)" \
    --note "Performance variability over solver seeds (MIPLIB 2017's practice): flow-fixed on dense seeds 0-2, K = 8 and 10, five seeds of each MILP solver, a 20 s limit, two runs at a time on the two cores with nothing else running."
