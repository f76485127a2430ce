#!/usr/bin/env bash
# One shard of a libFuzzer campaign (ci/fuzz-campaign run: blocks b % N == K, each a fixed number of
# runs from its own seed, into RESULTS/block_b), as a task of a Slurm job array (issue 18 item 2).
# Submitted by ci/slurm/submit --kind fuzz; EMB_ARGS: --target T --blocks B --runs R --seed S, the same
# for every task. Needs the fuzz preset built in EMB_ROOT (ci/fuzz builds it). A crash fails the task
# (and so blocks the merge); its reproducer stays in RESULTS/block_b.
#SBATCH --job-name=emb-fuzz
#SBATCH --cpus-per-task=1
#SBATCH --output=emb-fuzz-%A_%a.out
set -euo pipefail
: "${EMB_ROOT:?the source tree, the same path on every node}" "${EMB_RESULTS:?shared results folder}"
: "${EMB_SHARDS:?the shard count N}" "${SLURM_ARRAY_TASK_ID:?submit as a job array}"
# EMB_ARGS is split on spaces on purpose: it holds the campaign's options.
# shellcheck disable=SC2086
exec "$EMB_ROOT/ci/fuzz-campaign" run ${EMB_ARGS:?} --shard "$SLURM_ARRAY_TASK_ID/$EMB_SHARDS" --out "$EMB_RESULTS"
