#!/usr/bin/env bash
# The merge of an emb-bench campaign's N shards (issue 18 item 2), chained after the array by
# ci/slurm/submit --kind campaign with --dependency=afterok: it runs only when every shard succeeded, and
# emb-bench campaign-merge refuses a shard file that is missing or belongs to another campaign.
#SBATCH --job-name=emb-campaign-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=emb-campaign-merge-%j.out
set -euo pipefail
: "${EMB_BENCH:?}" "${EMB_RESULTS:?}" "${EMB_SHARDS:?}"
files=()
for ((k = 0; k < EMB_SHARDS; k++)); do files+=("$EMB_RESULTS/campaign_shard_${k}_of_${EMB_SHARDS}.json"); done
exec "$EMB_BENCH" campaign-merge "${files[@]}" --out "$EMB_RESULTS"
