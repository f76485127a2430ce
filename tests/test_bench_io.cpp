// The bench's own input and output (issue 12 items 2, 6-9; TOOL-001): results are written whole or
// not at all, never over a device, FIFO or symlink, and every bad input file is refused by name.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "emb/testbench/output_file.hpp"
#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"

using namespace emb::testbench;
namespace fs = std::filesystem;

namespace {
struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "emb-io-XXXXXX").string();
    REQUIRE(::mkdtemp(t.data()) != nullptr);
    path = t;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}
}  // namespace

TEST_CASE("Outputs replace only regular files, through a fresh temporary, and never follow a symlink",
          "[bench-io][TOOL-001]") {
  TempDir d;
  const fs::path out = d.path / "out.json";
  writeFileAtomic(out, "one\n");
  CHECK(slurp(out) == "one\n");
  writeFileAtomic(out, "two\n");  // an existing regular file is replaced whole
  CHECK(slurp(out) == "two\n");
  // A symlink planted at the old fixed temporary name is not followed.
  const fs::path victim = d.path / "victim";
  write(victim, "victim");
  fs::create_symlink(victim, d.path / "out.json.tmp");
  writeFileAtomic(out, "three\n");
  CHECK(slurp(victim) == "victim");
  CHECK(slurp(out) == "three\n");
  // Targets that are not regular files are refused, and stay what they were.
  REQUIRE(::mkfifo((d.path / "fifo").c_str(), 0600) == 0);
  CHECK(errorOf([&] { writeFileAtomic(d.path / "fifo", "x"); }).find("not a regular file") != std::string::npos);
  CHECK(fs::is_fifo(d.path / "fifo"));
  fs::create_symlink(victim, d.path / "link.json");
  CHECK(errorOf([&] { writeFileAtomic(d.path / "link.json", "x"); }).find("symbolic link") != std::string::npos);
  CHECK(slurp(victim) == "victim");
  CHECK(errorOf([&] { writeFileAtomic(d.path, "x"); }).find("not a regular file") != std::string::npos);
  CHECK(errorOf([&] { writeFileAtomic(d.path / "no" / "such.json", "x"); }).find("cannot create") != std::string::npos);
  // Nothing else was left in the folder (no temporaries).
  int n = 0;
  for (const auto& e : fs::directory_iterator(d.path))
    n += e.path().filename().string().rfind(".out.json", 0) == 0 ? 1 : 0;
  CHECK(n == 0);
}

TEST_CASE("Input files: regular, bounded, no duplicate keys, numbers in range, one-line errors",
          "[bench-io][TOOL-001]") {
  TempDir d;
  const auto err = [&](const std::string& text) {
    write(d.path / "f.json", text);
    return errorOf([&] { (void)loadScenarioFile(d.path / "f.json"); });
  };
  CHECK(err(R"({"duration_s": 1e309, "segments": []})").find("a number out of range") != std::string::npos);
  CHECK(err(R"({"duration_s": 1, "duration_s": 2, "segments": []})").find("duplicate key 'duration_s'") !=
        std::string::npos);
  CHECK(err(R"({"duration_s": 0.0004, "segments": [{"t_s": 0, "type": "release"}]})").find("[0.001, 900]") !=
        std::string::npos);
  const std::string nl = err("{\"duration_s\": 1, \"segments\": [{\"t_s\": 0, \"type\": \"a\\nb\"}]}");
  CHECK(nl.find("'a\\nb'") != std::string::npos);
  CHECK(nl.find('\n') == std::string::npos);
  CHECK(errorOf([&] { (void)loadScenarioFile(d.path); }).find("not a regular file") != std::string::npos);
  write(d.path / "big.json", std::string(kMaxJsonFileBytes + 10, ' '));
  CHECK(errorOf([&] { (void)loadParamFile(d.path / "big.json"); }).find("larger than") != std::string::npos);
  CHECK(escapeControl(std::string("x\ty\x1b")) == "x\\ty\\x1B");
}
