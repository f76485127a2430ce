#!/usr/bin/env bash
# The merge of a property campaign's N shards (issue 18 item 2), after the array with afterok. A shard
# that found a failing property still exits 0 (campaign.py's 1 means "a property failed", which the
# merge reports); only a shard that could not run fails its task and so blocks the merge. Exit 1 here
# when a property failed, 2 when a shard is missing or foreign.
#SBATCH --job-name=emb-properties-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=emb-properties-merge-%j.out
set -euo pipefail
: "${EMB_ROOT:?}" "${EMB_RESULTS:?}" "${EMB_SHARDS:?}"
files=()
for ((k = 0; k < EMB_SHARDS; k++)); do files+=("$EMB_RESULTS/property_shard_${k}_of_${EMB_SHARDS}.json"); done
exec /usr/bin/python3 "$EMB_ROOT/tests/properties/campaign.py" merge "${files[@]}" --out "$EMB_RESULTS/properties.json"
