#pragma once
// Output files are written whole or not at all: into a temporary beside the target, then renamed,
// so a failed run never leaves a half-written file behind.
#include <filesystem>
#include <string>
#include <vector>

#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

void writeFileAtomic(const std::filesystem::path& path, const std::string& content);
[[nodiscard]] std::string traceCsv(const std::vector<TracePoint>& trace);

}  // namespace emb::testbench
