#pragma once
// `emb-bench compare`: every built-in scenario x controller x loop structure x parameter set,
// metrics into DIR/runs.json, traces into DIR/traces/, then testbench/report.py (Debian's
// /usr/bin/python3 + matplotlib) writes DIR/report.md, DIR/report.html and the PNG plots.
#include <string>

namespace emb::testbench {

// Returns the process exit code (0, or 1 when the report step failed).
int runCompare(const std::string& out_dir, const std::string& sets, std::uint64_t seed);

}  // namespace emb::testbench
