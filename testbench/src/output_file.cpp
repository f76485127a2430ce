#include "emb/testbench/output_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "emb/testbench/params.hpp"

namespace emb::testbench {

namespace {

// All of [data, data + n) to fd, through short writes and EINTR.
bool writeAll(int fd, const char* data, std::size_t n, int& err) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      err = errno;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

std::string reason(int err) { return std::strerror(err); }

}  // namespace

void writeFileAtomic(const std::filesystem::path& path, const std::string& content) {
  const std::string name = path.string();
  struct stat st {};
  if (::lstat(name.c_str(), &st) == 0) {
    if (S_ISLNK(st.st_mode))
      throw InputError(name + ": is a symbolic link; refusing to replace it (give the real path)");
    if (!S_ISREG(st.st_mode))
      throw InputError(name + ": not a regular file (a device, FIFO, socket or folder); refusing to replace it");
  } else if (errno != ENOENT) {
    throw InputError(name + ": " + reason(errno));
  }
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  std::string leaf(".");  // built by append: GCC 12 -Wrestrict misfires on "." + s + "..."
  leaf.append(path.filename().string()).append(".XXXXXX");
  std::string tmpl = (dir / leaf).string();
  const int fd = ::mkstemp(tmpl.data());  // O_CREAT | O_EXCL, mode 0600
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT || e == ENOTDIR || e == EACCES || e == EROFS)
      throw InputError(name + ": cannot create a file in " + dir.string() + ": " + reason(e));
    throw OutputError(name + ": cannot create a temporary file: " + reason(e));
  }
  const auto fail = [&](const std::string& what, int e) {
    ::close(fd);
    ::unlink(tmpl.c_str());
    throw OutputError(name + ": " + what + ": " + reason(e));
  };
  // The permissions an ordinary create would have given (0666 less the umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0666 & ~mask) != 0) fail("cannot set permissions", errno);
  int err = 0;
  if (!writeAll(fd, content.data(), content.size(), err)) fail("write failed", err);
  if (::fsync(fd) != 0) fail("write failed (fsync)", errno);
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmpl.c_str());
    throw OutputError(name + ": write failed (close): " + reason(e));
  }
  if (::rename(tmpl.c_str(), name.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmpl.c_str());
    throw OutputError(name + ": cannot rename into place: " + reason(e));
  }
}

void writeStdout(const std::string& content) {
  std::fflush(stdout);  // nothing of ours is buffered there, but keep the order if anything is
  int err = 0;
  if (!writeAll(STDOUT_FILENO, content.data(), content.size(), err))
    throw OutputError("standard output: write failed: " + reason(err));
}

std::string traceCsv(const std::vector<TracePoint>& trace) {
  std::string s =
      "t_s,reference_N,force_N,force_measured_N,clearance_mm,i_q_A,i_q_ref_A,omega_rad_s,"
      "omega_ref_rad_s,v_q_V,mode,state,i_d_A,i_d_ref_A,v_d_V,winding_C,winding_measured_C,current_limit_A,bus_V,"
      "chopper_on\n";
  s.reserve(trace.size() * 170);
  for (const auto& p : trace) {
    s += fmt::format(
        "{:.4f},{:.1f},{:.2f},{:.1f},{:.5f},{:.4f},{:.4f},{:.3f},{:.3f},{:.3f},{},{},{:.4f},{:.4f},{:.3f},{:.3f},{:.1f}"
        ","
        "{:.3f},{:.3f},{}\n",
        p.t_s, p.reference_N, p.force_N, p.force_measured_N, p.clearance_mm, p.i_q_A, p.i_q_ref_A, p.omega_rad_s,
        p.omega_ref_rad_s, p.v_q_V, p.mode, p.state, p.i_d_A, p.i_d_ref_A, p.v_d_V, p.winding_C, p.winding_measured_C,
        p.current_limit_A, p.bus_V, p.chopper_on);
  }
  return s;
}

void prepareOutputFolder(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec || !std::filesystem::is_directory(path))
    throw InputError("--out: cannot use '" + path.string() + "' as the report folder" +
                     (ec ? " (" + ec.message() + ")" : std::string(" (not a folder)")));
}

}  // namespace emb::testbench
