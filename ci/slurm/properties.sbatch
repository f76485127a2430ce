#!/usr/bin/env bash
# One shard of a property-test campaign (tests/properties/campaign.py), as a task of a Slurm job array
# (issue 18 item 2). Submitted by ci/slurm/submit --kind properties. EMB_SHARDS is the shard count N;
# EMB_ARGS the campaign's options (--blocks B --cases C --seed S [--filter F], the same for
# every task); the property binary is single-threaded, so one CPU per task.
#SBATCH --job-name=emb-properties
#SBATCH --cpus-per-task=1
#SBATCH --output=emb-properties-%A_%a.out
set -euo pipefail
: "${EMB_ROOT:?the source tree, the same path on every node}" "${EMB_RESULTS:?shared results folder}"
: "${EMB_SHARDS:?the shard count N}" "${SLURM_ARRAY_TASK_ID:?submit as a job array}"
k=$SLURM_ARRAY_TASK_ID
# EMB_ARGS is split on spaces on purpose (the filter, if any, is passed as EMB_PROPERTY_FILTER).
# shellcheck disable=SC2086
exec /usr/bin/python3 "$EMB_ROOT/tests/properties/campaign.py" run ${EMB_ARGS:?} \
  ${EMB_PROPERTY_FILTER:+--filter "$EMB_PROPERTY_FILTER"} --binary "${EMB_PROPERTY_BINARY:?}" \
  --shard "$k/$EMB_SHARDS" --out "$EMB_RESULTS/property_shard_${k}_of_${EMB_SHARDS}.json" || [ $? -eq 1 ]
