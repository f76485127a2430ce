#!/usr/bin/env bash
# The closed-loop benchmarks of an earlier commit and of this tree, one after the other in one run on
# the same machine (issue 18 item 3: "before/after in one run"). Builds emb_perf of REV in a git
# worktree under build/before-REV (kept for the next run), then runs both with repetitions.
# Usage: perf/before_after.sh [REV] [REPETITIONS]   (default: b01b706, the commit before the speed-up; 5)
set -euo pipefail
cd "$(dirname "$0")/.."
rev=${1:-b01b706}
reps=${2:-5}
filter='ClosedLoopMultiLoopPid$|ClosedLoopMultiLoopPidFieldWeakening|PlantStepOnly|NodeStepOnly|CascadeStepOnly$|RunScenarioStep15k'
wt="build/before-$rev"
if [ ! -d "$wt" ]; then git worktree add -q --detach "$wt" "$rev"; fi
(cd "$wt" && cmake --preset release > /dev/null && cmake --build --preset release -j2 --target emb_perf > /dev/null)
[ -x build/release/perf/emb_perf ] || { cmake --preset release > /dev/null && cmake --build --preset release -j2 --target emb_perf > /dev/null; }
here=$(git rev-parse --short HEAD)
[ -z "$(git status --porcelain -uno)" ] || here="$here+changes"
for side in before after; do
  if [ "$side" = before ]; then bin="$wt/build/release/perf/emb_perf" label=$rev
  else bin=build/release/perf/emb_perf label=$here; fi
  echo "== $side ($label)"
  "$bin" --benchmark_filter="$filter" --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true 2>/dev/null |
    grep -E '_median' || true
done
