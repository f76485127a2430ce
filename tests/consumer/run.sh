#!/usr/bin/env bash
# ctest install_consumer: installs the build tree into a scratch prefix, builds tests/consumer
# against it with find_package(emb_guard COMPONENTS node controller supervisor can), runs it, and
# checks its link line: emb_guard's portable libraries (and OpenSSL's libcrypto for SecOC) only.
#   run.sh <build dir> <source dir> [<compiler> <CXX flags> <linker flags>]  (those of the build)
set -euo pipefail
build=$1; src=$2; cxx=${3:-c++}; cxxflags=${4:-}; ldflags=${5:-}
prefix=$build/install-test; work=$build/consumer-test
rm -rf "$prefix" "$work"
cmake --install "$build" --prefix "$prefix" > /dev/null
cmake -S "$src/tests/consumer" -B "$work" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_CXX_FLAGS="$cxxflags" -DCMAKE_EXE_LINKER_FLAGS="$ldflags" > /dev/null
cmake --build "$work" -j2 > "$work.log" 2>&1 || { cat "$work.log"; exit 1; }
ran=$("$work/node_consumer"); echo "$ran"
# The consumer must see the scalar type the libraries were built with (EMB_REAL_FLOAT travels with
# the exported targets): a mismatch would disagree on the size of every struct it passes.
bytes=8; grep -q "^EMB_REAL_FLOAT:BOOL=ON" "$build/CMakeCache.txt" && bytes=4
grep -q "emb::Real of $bytes bytes" <<< "$ran" || { echo "install_consumer: emb::Real should be $bytes bytes here"; exit 1; }
link=$(cat "$work/CMakeFiles/node_consumer.dir/link.txt")
for bad in testbench emb_params emb_sim emb_plant nlohmann CLI11 libfmt; do
  if grep -q "$bad" <<< "$link"; then echo "install_consumer: '$bad' on the link line: $link"; exit 1; fi
done
for lib in emb_node emb_can emb_controller emb_supervisor; do
  grep -q "lib$lib.a" <<< "$link" || { echo "install_consumer: lib$lib.a missing from the link line: $link"; exit 1; }
done
test -x "$prefix/bin/emb-bench" && test -x "$prefix/bin/emb-node" && test -f "$prefix/share/emb_guard/params/calibrated.json"
echo "install_consumer: link line has only the portable node libraries (+ libcrypto): OK"
