// emb-node's command line (CAN-006): every bad invocation gives one line on stderr naming the
// problem and exit 2. The interface checks that need a CAN kernel run in ci/can-vm-test.
#include <sys/wait.h>

#include <array>
#include <catch2/catch.hpp>
#include <cstdio>
#include <string>

namespace {
struct Run {
  int rc = -1;
  std::string out;
};
Run run(const std::string& args) {
  Run r;
  const std::string cmd = std::string(EMB_NODE_PATH) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) r.out += buf.data();
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}
int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n' ? 1 : 0;
  return n;
}
}  // namespace

TEST_CASE("emb-node: bad arguments give one clear line and exit 2", "[can][CAN-006]") {
  struct Case {
    const char* args;
    const char* says;
  };
  const Case cases[] = {
      {"", "--iface is required"},
      {"--iface vcan0 --node-id 7", "--node-id"},
      {"--iface vcan0 --node-id x", "--node-id"},
      {"--iface vcan0 --plant hil", "--plant"},
      {"--iface vcan0 --period-ms 0.1", "--period-ms"},
      {"--iface vcan0 --period-ms 0.55", "not a multiple of the base tick"},
      {"--iface vcan0 --controller lqr", "--controller"},
      {"--iface vcan0 --params nosuchset", "nosuchset"},
      {"--iface vcan0 --clearance-mm nan", "--clearance-mm"},
      {"--iface vcan0 --rt-priority 120", "--rt-priority"},
      {"--iface vcan0 --bogus", "bogus"},
      {"--iface vcan0 --cpu -5", "--cpu"},                      // issue 12 item 9
      {"--iface vcan0 --seed -1", "--seed"},                    // wrapped to 2^64-1 before
      {"--iface vcan0 --seed 18446744073709551616", "--seed"},  // 2^64: wrapped to 0 before
      {"--iface 'a-name-much-longer-than-ifnamsiz' --no-secoc", "not a valid interface name"},
      {"--iface vcan0", "give --secoc-key-file F"},  // issue 12 item 14: an explicit choice
      {"--iface vcan0 --secoc-key-file /nonexistent/key", "--secoc-key-file: cannot open"},
      {"--iface vcan0 --secoc-key-file /dev/null", "a key is 32 hex digits"},
      {"--iface vcan0 --secoc-key-file /dev/null --no-secoc", "excludes"},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const Run r = run(c.args);
    CHECK(r.rc == 2);
    CHECK(lines(r.out) == 1);
    CHECK(r.out.find(c.says) != std::string::npos);
  }
  // A well-formed call on an interface this machine lacks: exit 2, naming why (no CAN support in
  // the kernel, or no such interface).
  const Run r = run("--iface embnosuch0 --no-secoc");
  CHECK(r.rc == 2);
  CHECK(lines(r.out) == 1);
  CHECK((r.out.find("no interface 'embnosuch0'") != std::string::npos ||
         r.out.find("cannot open a CAN socket") != std::string::npos));
}
