#include "emb/testbench/output_file.hpp"

#include <fstream>

#include <fmt/format.h>

#include "emb/testbench/node_params.hpp"

namespace emb::testbench {

void writeFileAtomic(const std::filesystem::path& path, const std::string& content) {
  const auto tmp = std::filesystem::path(path.string() + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string() + ": cannot open for writing");
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw InputError(path.string() + ": write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(path.string() + ": cannot rename into place");
  }
}

std::string traceCsv(const std::vector<TracePoint>& trace) {
  std::string s =
      "t_s,reference_N,force_N,force_measured_N,clearance_mm,i_q_A,i_q_ref_A,omega_rad_s,"
      "omega_ref_rad_s,v_q_V,mode,state\n";
  s.reserve(trace.size() * 110);
  for (const auto& p : trace) {
    s += fmt::format("{:.4f},{:.1f},{:.2f},{:.1f},{:.5f},{:.4f},{:.4f},{:.3f},{:.3f},{:.3f},{},{}\n", p.t_s,
                     p.reference_N, p.force_N, p.force_measured_N, p.clearance_mm, p.i_q_A, p.i_q_ref_A,
                     p.omega_rad_s, p.omega_ref_rad_s, p.v_q_V, p.mode, p.state);
  }
  return s;
}

}  // namespace emb::testbench
