#!/usr/bin/env bash
# One shard of `emb-bench tune --all` (the tunes i % N == K of the six: three families x two loop
# structures), as a task of a Slurm job array (issue 18 item 2). Submitted by ci/slurm/submit --kind
# tune; EMB_ARGS: --params P --evals E --seed S [--jobs J] (J threads: give the task J CPUs). With more
# than six shards the extra tasks write an empty shard.
#SBATCH --job-name=emb-tune
#SBATCH --cpus-per-task=2
#SBATCH --output=emb-tune-%A_%a.out
set -euo pipefail
: "${EMB_BENCH:?path of emb-bench, the same on every node}" "${EMB_RESULTS:?shared results folder}"
: "${EMB_SHARDS:?the shard count N}" "${SLURM_ARRAY_TASK_ID:?submit as a job array}"
k=$SLURM_ARRAY_TASK_ID
# shellcheck disable=SC2086
exec "$EMB_BENCH" tune --all ${EMB_ARGS:-} --shard "$k/$EMB_SHARDS" --out "$EMB_RESULTS/tune_shard_${k}_of_${EMB_SHARDS}.json"
