#include "emb/vehicle/tyre.hpp"

#include <cmath>

namespace emb::vehicle {

double Surface::mu(double slip) const {
  const double s = std::fmin(std::fabs(slip), 1.0);
  const double m = scale * (c1 * (1.0 - std::exp(-c2 * s)) - c3 * s);
  return slip < 0.0 ? -m : m;
}

double Surface::peakSlip() const {
  // d mu / ds = c1 c2 exp(-c2 s) - c3 = 0
  if (c3 <= 0.0 || c1 * c2 <= c3) return 1.0;
  return std::fmin(1.0, std::log(c1 * c2 / c3) / c2);
}

std::vector<Surface> mineSurfaces() {
  // Shapes: dry concrete for a dry concrete roadway, wet asphalt for a wet one, snow for mud (a sharp
  // peak at low slip and a low plateau); each scaled to the peak we assume for the mine surface.
  const auto scaled = [](std::string name, double c1, double c2, double c3, double peak) {
    Surface s{std::move(name), c1, c2, c3, 1.0};
    s.scale = peak / s.peakMu();
    return s;
  };
  return {scaled("concrete_dry", 1.1973, 25.168, 0.5373, 0.7), scaled("roadway_wet", 0.857, 33.822, 0.347, 0.45),
          scaled("roadway_muddy", 0.1946, 94.129, 0.0646, 0.2)};
}

const Surface* surfaceByName(const std::vector<Surface>& all, const std::string& name) {
  for (const auto& s : all)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace emb::vehicle
