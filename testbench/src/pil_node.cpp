#include "emb/testbench/pil_node.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "emb/testbench/simulation.hpp"

namespace emb::testbench {

namespace pil = target::pil;

namespace {

constexpr int kMessageTimeout_ms = 30000;  // a tick takes microseconds; this only catches a hang
constexpr int kBootTimeout_ms = 20000;

// QEMU's last words without its register dump ("R00=... R01=...", "s00=... d00=...", "FPSCR: ...").
std::string lastLines(const std::string& path, int n) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    const std::string first = line.substr(0, line.find(' '));
    const bool reg = first.find('=') != std::string::npos || first == "FPSCR:" || first == "XPSR" || first.empty();
    if (!reg) lines.push_back(line);
  }
  std::string out;
  for (std::size_t i = lines.size() > static_cast<std::size_t>(n) ? lines.size() - static_cast<std::size_t>(n) : 0;
       i < lines.size(); ++i)
    out += "\n  qemu: " + lines[i];
  return out;
}

}  // namespace

PilNode::PilNode(const std::string& firmware_elf, const std::string& qemu) {
  if (!std::filesystem::is_regular_file(firmware_elf))
    throw params::InputError("pil: no firmware at " + firmware_elf +
                             " (build it: cmake --preset cortex-m4 && cmake --build --preset cortex-m4)");
  // A write to a FIFO whose reader died must be an error (EPIPE), not the end of the bench.
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;  // NOLINT(cppcoreguidelines-pro-type-union-access)
  sigaction(SIGPIPE, &ignore, nullptr);

  std::string tmpl = (std::filesystem::temp_directory_path() / "emb-pil-XXXXXX").string();
  if (mkdtemp(tmpl.data()) == nullptr) throw RunFailure(std::string("pil: mkdtemp: ") + std::strerror(errno));
  dir_ = tmpl;
  const std::string down = dir_ + "/down", up = dir_ + "/up", log = dir_ + "/qemu.log";
  if (mkfifo(down.c_str(), 0600) != 0 || mkfifo(up.c_str(), 0600) != 0)
    fail(std::string("mkfifo: ") + std::strerror(errno));

  const std::string semi = "enable=on,target=native,arg=pil,arg=" + down + ",arg=" + up;
  // -icount: a virtual clock of exactly 2^shift ns per instruction, which the firmware's SysTick
  // reads (instruction counts, pil_protocol.hpp Stats); align=off: run as fast as the host can.
  const std::string icount = "shift=" + std::to_string(kIcountShift) + ",align=off";
  std::vector<std::string> argv_s = {qemu,      "-M",      "mps2-an386", "-nographic",          "-monitor",
                                     "none",    "-serial", "none",       "-semihosting-config", semi,
                                     "-icount", icount,    "-kernel",    firmware_elf};
  qemu_pid_ = fork();
  if (qemu_pid_ < 0) fail(std::string("fork: ") + std::strerror(errno));
  if (qemu_pid_ == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
    }
    const int null = open("/dev/null", O_RDONLY);
    if (null >= 0) dup2(null, STDIN_FILENO);
    std::vector<char*> argv;
    argv.reserve(argv_s.size() + 1);
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  // The reader end first, without blocking; then the writer end, which opens once QEMU's firmware
  // has opened the FIFO for reading (ENXIO until then).
  up_fd_ = open(up.c_str(), O_RDONLY | O_NONBLOCK);
  if (up_fd_ < 0) fail(std::string("open up FIFO: ") + std::strerror(errno));
  const auto t0 = std::chrono::steady_clock::now();
  while ((down_fd_ = open(down.c_str(), O_WRONLY | O_NONBLOCK)) < 0) {
    int status = 0;
    if (errno != ENXIO) fail(std::string("open down FIFO: ") + std::strerror(errno));
    if (waitpid(qemu_pid_, &status, WNOHANG) == qemu_pid_) {
      qemu_pid_ = -1;
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      fail(code == 127 ? "cannot run " + qemu + " (not installed? ci/deps installs qemu-system-arm)"
                       : "QEMU exited before the firmware opened its link (status " + std::to_string(code) + ")");
    }
    if (std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(kBootTimeout_ms))
      fail("the firmware did not open its link within 20 s");
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  fcntl(down_fd_, F_SETFL, fcntl(down_fd_, F_GETFL) & ~O_NONBLOCK);

  pil::Hello hello{};
  receive(pil::MsgType::kHello, &hello, sizeof hello);
  if (hello.magic != pil::kMagic || hello.version != pil::kVersion)
    fail("the firmware speaks another protocol (magic/version)");
  const pil::Layout mine = pil::layoutOfThisBuild();
  if (std::memcmp(&hello.layout, &mine, sizeof mine) != 0) {
    std::ostringstream os;
    os << "the firmware's structs differ from the host's (a different build or scalar type); sizes target/host:";
    for (std::size_t i = 0; i < std::size(mine.values); ++i)
      os << " " << hello.layout.values[i] << "/" << mine.values[i];
    fail(os.str());
  }
}

PilNode::~PilNode() { shutdown(); }

void PilNode::shutdown() {
  if (down_fd_ >= 0 && qemu_pid_ > 0) {
    const pil::Header h{static_cast<std::uint32_t>(pil::MsgType::kQuit), 0};
    (void)!write(down_fd_, &h, sizeof h);
  }
  if (down_fd_ >= 0) close(down_fd_);
  if (up_fd_ >= 0) close(up_fd_);
  down_fd_ = up_fd_ = -1;
  if (qemu_pid_ > 0) {
    // kQuit ends the firmware and QEMU with it; a QEMU that does not stop within 2 s is killed.
    int status = 0;
    for (int i = 0; i < 200 && waitpid(qemu_pid_, &status, WNOHANG) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (waitpid(qemu_pid_, &status, WNOHANG) == 0) {
      kill(qemu_pid_, SIGKILL);
      waitpid(qemu_pid_, &status, 0);
    }
    qemu_pid_ = -1;
  }
  if (!dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
    dir_.clear();
  }
}

void PilNode::fail(const std::string& what) {
  std::string msg = "pil: " + what;
  if (!dir_.empty()) msg += lastLines(dir_ + "/qemu.log", 5);
  shutdown();
  throw RunFailure(msg);
}

void PilNode::send(pil::MsgType type, const void* payload, std::size_t n) {
  const pil::Header h{static_cast<std::uint32_t>(type), static_cast<std::uint32_t>(n)};
  auto writeAll = [&](const void* src, std::size_t len) {
    const auto* p = static_cast<const char*>(src);
    while (len > 0) {
      const ssize_t w = write(down_fd_, p, len);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) fail(std::string("the firmware stopped reading (") + std::strerror(errno) + ")");
      p += w;
      len -= static_cast<std::size_t>(w);
    }
  };
  writeAll(&h, sizeof h);
  if (n > 0) writeAll(payload, n);
}

void PilNode::receive(pil::MsgType type, void* payload, std::size_t n) {
  pil::Header h{};
  auto readExact = [&](void* dst, std::size_t len) {
    auto* p = static_cast<char*>(dst);
    while (len > 0) {
      pollfd pfd{up_fd_, POLLIN, 0};
      const int r = poll(&pfd, 1, kMessageTimeout_ms);
      if (r < 0 && errno == EINTR) continue;
      if (r == 0) fail("the firmware did not answer within 30 s");
      const ssize_t got = read(up_fd_, p, len);
      if (got < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (got <= 0) fail("the firmware closed its link (it exited or faulted)");
      p += got;
      len -= static_cast<std::size_t>(got);
    }
  };
  readExact(&h, sizeof h);
  if (h.type != static_cast<std::uint32_t>(type) || h.length != n)
    fail("unexpected message " + std::to_string(h.type) + " of " + std::to_string(h.length) + " bytes (wanted " +
         std::to_string(static_cast<std::uint32_t>(type)) + " of " + std::to_string(n) + ")");
  readExact(payload, n);
}

void PilNode::start(const node::NodeParams& params, node::LawSelection law, const supervisor::ForceCurve* restored) {
  auto msg = std::make_unique<pil::StartMsg>();
  msg->params = params;
  msg->law = law;
  msg->has_curve = restored != nullptr ? 1 : 0;
  msg->curve = restored != nullptr ? *restored : supervisor::ForceCurve{};
  send(pil::MsgType::kStart, msg.get(), sizeof *msg);
  pil::StartedMsg reply{};
  receive(pil::MsgType::kStarted, &reply, sizeof reply);
  reply.why[sizeof reply.why - 1] = '\0';
  if (reply.ok != 1) fail(std::string("the target refused the parameters: ") + reply.why);
  dt_s_ = R(1.0) / params.cascade.base_rate_hz;  // as Cascade::dt_s()
  started_ = true;
}

node::NodeOutput PilNode::step(const supervisor::BrakeCommand& command, const controller::SensorFrame& raw) {
  if (!started_) fail("step before start");
  const pil::StepMsg m{command, raw};
  send(pil::MsgType::kStep, &m, sizeof m);
  node::NodeOutput out{};
  receive(pil::MsgType::kOutput, &out, sizeof out);
  return out;
}

supervisor::SupervisorState PilNode::supervisorState() {
  send(pil::MsgType::kGetState, nullptr, 0);
  supervisor::SupervisorState s{};
  receive(pil::MsgType::kState, &s, sizeof s);
  return s;
}

pil::Stats PilNode::stats() {
  send(pil::MsgType::kGetStats, nullptr, 0);
  pil::Stats s{};
  receive(pil::MsgType::kStats, &s, sizeof s);
  return s;
}

}  // namespace emb::testbench
