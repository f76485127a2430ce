#!/usr/bin/env bash
# The merge of a fuzz campaign's blocks (ci/fuzz-campaign merge: libFuzzer -merge=1 of every block's
# corpus, in block order, into RESULTS/merged), after the array with afterok (issue 18 item 2). It
# refuses a missing block (exit 2), so a withheld shard cannot pass unnoticed.
#SBATCH --job-name=emb-fuzz-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=emb-fuzz-merge-%j.out
set -euo pipefail
: "${EMB_ROOT:?}" "${EMB_RESULTS:?}"
# shellcheck disable=SC2086
exec "$EMB_ROOT/ci/fuzz-campaign" merge ${EMB_ARGS:?} --out "$EMB_RESULTS"
