#pragma once
// Tyre-road friction against longitudinal slip (issue 20 item 1): Burckhardt's curve
//   mu(s) = k (c1 (1 - exp(-c2 s)) - c3 s),  s = (v - omega r) / max(|v|, v_min) in [0, 1] braking,
// with c1..c3 of Burckhardt's road shapes (M. Burckhardt, Fahrwerktechnik: Radschlupf-Regelsysteme,
// Vogel 1993, as tabulated in U. Kiencke, L. Nielsen, Automotive Control Systems, Springer 2005) and k
// scaling the shape to the peak a mine roadway gives. The paper has no tyre or road data; the mine
// surfaces and their peaks (0.2-0.7, issue 20) are our assumption, stated in surfaceByName's table.
#include <string>
#include <vector>

namespace emb::vehicle {

struct Surface {
  std::string name;
  double c1 = 1.1973;  // dry concrete's shape (Burckhardt)
  double c2 = 25.168;
  double c3 = 0.5373;
  double scale = 1.0;                          // k: mu(s) of the shape times this
  [[nodiscard]] double mu(double slip) const;  // odd in slip: a driven wheel's slip gives the opposite force
  [[nodiscard]] double peakSlip() const;       // where mu(s) peaks on [0, 1]
  [[nodiscard]] double peakMu() const { return mu(peakSlip()); }
  [[nodiscard]] double slidingMu() const { return mu(1.0); }  // a locked wheel
};

// The mine surfaces: "concrete_dry" (peak 0.7), "roadway_wet" (0.45), "roadway_muddy" (0.2). Empty for
// an unknown name.
[[nodiscard]] std::vector<Surface> mineSurfaces();
[[nodiscard]] const Surface* surfaceByName(const std::vector<Surface>& all, const std::string& name);

}  // namespace emb::vehicle
