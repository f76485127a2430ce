#!/usr/bin/env bash
# One shard of an emb-bench comparison campaign, as a task of a Slurm job array (issue 18 item 2).
# Submitted by ci/slurm/submit --kind campaign; by hand:
#   sbatch --array=0-3 --export=ALL,EMB_BENCH=/shared/emb-bench,EMB_RESULTS=/shared/run1,EMB_SHARDS=4,\
#     EMB_ARGS="--plants 200" ci/slurm/campaign.sbatch
# EMB_SHARDS is the shard count N (not SLURM_ARRAY_TASK_COUNT: re-running shard K alone is an array of
# one task, still shard K of N). --resume: a re-queued task continues from its partial file.
#SBATCH --job-name=emb-campaign
#SBATCH --cpus-per-task=2
#SBATCH --output=emb-campaign-%A_%a.out
set -euo pipefail
: "${EMB_BENCH:?path of emb-bench, the same on every node}" "${EMB_RESULTS:?shared results folder}"
: "${EMB_SHARDS:?the shard count N}" "${SLURM_ARRAY_TASK_ID:?submit as a job array}"
# EMB_ARGS is split on spaces on purpose: it holds the campaign's options.
# shellcheck disable=SC2086
exec "$EMB_BENCH" campaign ${EMB_ARGS:-} --shard "$SLURM_ARRAY_TASK_ID/$EMB_SHARDS" --resume \
  --out "$EMB_RESULTS"
