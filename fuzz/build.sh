#!/usr/bin/env bash
# OSS-Fuzz / ClusterFuzzLite build script: builds every target with $CXX / $CXXFLAGS and the
# engine in $LIB_FUZZING_ENGINE, and copies targets, seed corpora (<target>_seed_corpus.zip) and
# dictionaries to $OUT. Locally, ci/fuzz uses the `fuzz` CMake preset instead.
set -euo pipefail
SRC=${SRC:-$(cd "$(dirname "$0")/.." && pwd)}
OUT=${OUT:?set OUT (OSS-Fuzz does)}
CXX=${CXX:-clang++}
CXXFLAGS=${CXXFLAGS:--fsanitize=fuzzer-no-link,address,undefined}
LIB_FUZZING_ENGINE=${LIB_FUZZING_ENGINE:--fsanitize=fuzzer}
build=${WORK:-/tmp}/emb-fuzz-build
cmake -S "$SRC" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CXX" \
  -DCMAKE_CXX_FLAGS="$CXXFLAGS" -DEMB_BUILD_TESTS=OFF -DEMB_BUILD_PERF=OFF -DEMB_BUILD_FUZZ=ON -DEMB_WERROR=OFF
cmake --build "$build" -j"$(nproc)"
for t in scenario_loader param_loader fuzzy_engine supervisor can_frame; do
  cp "$build/fuzz/fuzz_$t" "$OUT/"
  (cd "$SRC/fuzz/corpus/$t" && zip -q -r "$OUT/fuzz_${t}_seed_corpus.zip" .)
  [ -f "$SRC/fuzz/json.dict" ] && case $t in scenario_loader|param_loader) cp "$SRC/fuzz/json.dict" "$OUT/fuzz_$t.dict" ;; esac
done
