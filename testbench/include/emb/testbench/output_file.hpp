#pragma once
// Output files are written whole or not at all: into a fresh temporary in the target's folder
// (mkstemp: O_CREAT | O_EXCL, so a planted file or symlink there is never followed), every write
// and the close checked, fsync'd, then renamed over the target. Only a regular file (or nothing)
// is replaced: a device, FIFO, socket, folder or symbolic link at the target is refused, so that
// `--json /dev/null` as root cannot turn /dev/null into a file (issue 12 item 2).
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

// The output could not be written (disk full, I/O error): a failed run (exit 1), not bad input.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws InputError for a target that is not a regular file, OutputError when writing fails.
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);
// A report folder, made if missing, checked before a long run (so that a bad --out never costs the
// results): throws InputError naming `path` when it cannot be made or is not a folder.
void prepareOutputFolder(const std::filesystem::path& path);
// Writes all of `content` to stdout and flushes; throws OutputError on a short or failed write.
void writeStdout(const std::string& content);
[[nodiscard]] std::string traceCsv(const std::vector<TracePoint>& trace);

}  // namespace emb::testbench
