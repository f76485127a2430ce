#include "emb/controller/fuzzy.hpp"

#include <cmath>

namespace emb::controller::fuzzy {

namespace {

// Area and first moment of one term clipped at h: the rising edge over [a, b] and the falling
// edge over [b, c] in closed form (t = position along the edge, y = min(h, t)):
//   int_0^1 min(h, t) dt = h - h^2/2,   int_0^1 t min(h, t) dt = h/2 - h^3/6.
struct AreaMoment {
  Real area = R(0.0);
  Real moment = R(0.0);
};

AreaMoment clippedTerm(const Triangle& tr, Real h) {
  const Real i0 = h - R(0.5) * h * h;
  const Real i1 = R(0.5) * h - h * h * h / R(6.0);
  const Real left = tr.b - tr.a;
  const Real right = tr.c - tr.b;
  AreaMoment r;
  r.area = (left + right) * i0;
  r.moment = left * (tr.a * i0 + left * i1) + right * (tr.c * i0 - right * i1);
  return r;
}

// A Ruspini partition: term k's falling edge and term k+1's rising edge span the same interval,
// and no other terms overlap. Then max(f_k, f_k+1) = f_k + f_k+1 - min(f_k, f_k+1) there, and
// min(f_k, f_k+1) = min(m, t, 1 - t) on that interval with m the smaller clip.
bool isPartition(const Variable& v) {
  for (int k = 0; k + 1 < v.n_terms; ++k) {
    const auto& p = v.terms[static_cast<std::size_t>(k)];
    const auto& q = v.terms[(static_cast<std::size_t>(k) + 1)];
    if (p.c != q.b || q.a != p.b || !(p.c > p.b)) return false;
  }
  return v.terms[0].a == v.min && v.terms[static_cast<std::size_t>(v.n_terms - 1)].c == v.max;
}

Real aggregateAt(const Variable& v, const std::array<Real, kMaxTerms>& clip, Real x) {
  Real y = R(0.0);
  for (int k = 0; k < v.n_terms; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (clip[i] <= R(0.0)) continue;
    const Real m = v.terms[i].membership(x);
    const Real c = m < clip[i] ? m : clip[i];
    if (c > y) y = c;
  }
  return y;
}

// General exact centroid: collect every kink of the aggregate (vertices, clip points, pairwise
// crossings of the pieces of overlapping terms), sort, and integrate each linear piece with
// Simpson's rule (exact for y and x y when y is linear). Bounded: at most kMaxPoints points.
constexpr int kMaxPoints = 2 + kMaxTerms * 5 + (kMaxTerms * (kMaxTerms - 1) / 2) * 9;

Real centroidGeneral(const Variable& v, const std::array<Real, kMaxTerms>& clip) {
  std::array<Real, kMaxPoints> pts{};
  int n = 0;
  const auto add = [&](Real x) {
    if (n < kMaxPoints && x >= v.min && x <= v.max && std::isfinite(x)) pts[static_cast<std::size_t>(n++)] = x;
  };
  add(v.min);
  add(v.max);
  // Each term's pieces as lines y = s x + o over their span: rising, falling, the clip level.
  struct Line {
    Real s, o, lo, hi;
    bool valid;
  };
  std::array<std::array<Line, 3>, kMaxTerms> lines{};
  for (int k = 0; k < v.n_terms; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Real h = clip[i];
    if (h <= R(0.0)) continue;
    const Triangle& t = v.terms[i];
    add(t.a);
    add(t.b);
    add(t.c);
    if (t.b > t.a) {
      add(t.a + h * (t.b - t.a));
      lines[i][0] = {R(1.0) / (t.b - t.a), -t.a / (t.b - t.a), t.a, t.b, true};
    }
    if (t.c > t.b) {
      add(t.c - h * (t.c - t.b));
      lines[i][1] = {-R(1.0) / (t.c - t.b), t.c / (t.c - t.b), t.b, t.c, true};
    }
    lines[i][2] = {R(0.0), h, t.a, t.c, true};
  }
  for (int p = 0; p < v.n_terms; ++p) {
    for (int q = p + 1; q < v.n_terms; ++q) {
      const auto ip = static_cast<std::size_t>(p);
      const auto iq = static_cast<std::size_t>(q);
      if (clip[ip] <= R(0.0) || clip[iq] <= R(0.0)) continue;
      for (const Line& l1 : lines[ip]) {
        for (const Line& l2 : lines[iq]) {
          if (!l1.valid || !l2.valid || l1.s == l2.s) continue;
          const Real x = (l2.o - l1.o) / (l1.s - l2.s);
          if (x >= l1.lo && x <= l1.hi && x >= l2.lo && x <= l2.hi) add(x);
        }
      }
    }
  }
  for (int i = 1; i < n; ++i) {  // insertion sort, n <= kMaxPoints
    const Real x = pts[static_cast<std::size_t>(i)];
    int j = i - 1;
    while (j >= 0 && pts[static_cast<std::size_t>(j)] > x) {
      pts[(static_cast<std::size_t>(j) + 1)] = pts[static_cast<std::size_t>(j)];
      --j;
    }
    pts[(static_cast<std::size_t>(j) + 1)] = x;
  }
  Real area = R(0.0);
  Real moment = R(0.0);
  for (int i = 0; i + 1 < n; ++i) {
    const Real x0 = pts[static_cast<std::size_t>(i)];
    const Real x1 = pts[(static_cast<std::size_t>(i) + 1)];
    const Real w = x1 - x0;
    if (!(w > R(0.0))) continue;
    const Real xm = R(0.5) * (x0 + x1);
    const Real y0 = aggregateAt(v, clip, x0);
    const Real ym = aggregateAt(v, clip, xm);
    const Real y1 = aggregateAt(v, clip, x1);
    area += w * (y0 + R(4.0) * ym + y1) / R(6.0);
    moment += w * (x0 * y0 + R(4.0) * xm * ym + x1 * y1) / R(6.0);
  }
  return area > R(0.0) ? moment / area : R(0.5) * (v.min + v.max);
}

}  // namespace

Real centroid(const Variable& v, const std::array<Real, kMaxTerms>& clip) {
  if (!isPartition(v)) return centroidGeneral(v, clip);
  Real area = R(0.0);
  Real moment = R(0.0);
  for (int k = 0; k < v.n_terms; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (clip[i] <= R(0.0)) continue;
    const AreaMoment am = clippedTerm(v.terms[i], clip[i]);
    area += am.area;
    moment += am.moment;
    if (k + 1 < v.n_terms && clip[i + 1] > R(0.0)) {
      // Subtract the double-counted overlap min(m, t, 1 - t) on [b_k, b_k+1]; symmetric in t.
      const Real m = clip[i] < clip[i + 1] ? clip[i] : clip[i + 1];
      const Real w = v.terms[i].c - v.terms[i].b;
      const Real ov = w * (m < R(0.5) ? m - m * m : R(0.25));
      area -= ov;
      moment -= ov * R(0.5) * (v.terms[i].b + v.terms[i].c);
    }
  }
  return area > R(0.0) ? moment / area : R(0.5) * (v.min + v.max);
}

std::array<Real, kMaxTerms> fuzzify(const Variable& v, Real x) {
  std::array<Real, kMaxTerms> mu{};
  const Real xc = v.clamp(x);
  for (int k = 0; k < v.n_terms; ++k)
    mu[static_cast<std::size_t>(k)] = v.terms[static_cast<std::size_t>(k)].membership(xc);
  return mu;
}

std::array<Real, kMaxTerms> activation(const RuleTable& rules, const std::array<Real, kMaxTerms>& mu1, int n1,
                                       const std::array<Real, kMaxTerms>& mu2, int n2) {
  std::array<Real, kMaxTerms> act{};
  for (int i = 0; i < n1; ++i) {
    const Real a = mu1[static_cast<std::size_t>(i)];
    if (a <= R(0.0)) continue;
    for (int j = 0; j < n2; ++j) {
      const Real b = mu2[static_cast<std::size_t>(j)];
      if (b <= R(0.0)) continue;
      const Real w = a < b ? a : b;  // AND = min
      auto& slot = act[rules[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]];
      if (w > slot) slot = w;  // aggregation = max (implication min is the clip in centroid())
    }
  }
  return act;
}

Inference3 infer(const System<3>& sys, Real x1, Real x2) {
  Inference3 r;
  if (!std::isfinite(x1) || !std::isfinite(x2)) return r;
  const auto mu1 = fuzzify(sys.in1, x1);
  const auto mu2 = fuzzify(sys.in2, x2);
  for (std::size_t o = 0; o < 3; ++o) {
    r.value[o] = centroid(sys.out[o], activation(*sys.rules[o], mu1, sys.in1.n_terms, mu2, sys.in2.n_terms));
  }
  r.ok = true;
  return r;
}

std::array<Real, 2> infer2(const System<2>& sys, Real x1, Real x2, bool& ok) {
  std::array<Real, 2> r{};
  ok = std::isfinite(x1) && std::isfinite(x2);
  if (!ok) return r;
  const auto mu1 = fuzzify(sys.in1, x1);
  const auto mu2 = fuzzify(sys.in2, x2);
  for (std::size_t o = 0; o < 2; ++o) {
    r[o] = centroid(sys.out[o], activation(*sys.rules[o], mu1, sys.in1.n_terms, mu2, sys.in2.n_terms));
  }
  return r;
}

System<3> paperGainSystem() {
  System<3> s;
  s.in1 = uniformVariable(-R(1.0), R(1.0));
  s.in2 = uniformVariable(-R(1.0), R(1.0));
  s.out = {uniformVariable(-R(1.0), R(1.0)), uniformVariable(-R(0.1), R(0.1)), uniformVariable(-R(0.002), R(0.002))};
  s.rules = {&kTableDeltaKp, &kTableDeltaKi, &kTableDeltaKd};
  return s;
}

}  // namespace emb::controller::fuzzy
