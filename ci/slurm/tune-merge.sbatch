#!/usr/bin/env bash
# The merge of a tune's N shards into RESULTS/tuned.json and RESULTS/tuned.tuning.json (emb-bench
# tune-merge: the file tune --all writes, byte for byte), after the array with afterok (issue 18 item 2).
# A missing, repeated or foreign shard: exit 2, nothing written.
#SBATCH --job-name=emb-tune-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=emb-tune-merge-%j.out
set -euo pipefail
: "${EMB_BENCH:?}" "${EMB_RESULTS:?}" "${EMB_SHARDS:?}"
files=()
for ((k = 0; k < EMB_SHARDS; k++)); do files+=("$EMB_RESULTS/tune_shard_${k}_of_${EMB_SHARDS}.json"); done
exec "$EMB_BENCH" tune-merge "${files[@]}" --out "$EMB_RESULTS/tuned.json"
