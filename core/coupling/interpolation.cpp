#include "coupling/interpolation.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace demvof::coupling {

namespace {

// The eight-point stencil of a point on one staggered grid: flat index of its low corner
// and the fractional position inside the stencil along each axis.
struct Stencil {
  long base;
  double frac[3];
};

// shift[d]: where node i of the grid sits along d, in cells (0.5 for centres, 0 along the
// normal of a face grid). lo[d]: the lowest padded index the low corner may take (-g, or
// -g + 1 where the sampled value reads one slot further back). The point is wrapped on a
// periodic axis and otherwise clamped, so the stencil never leaves the padded box.
Stencil locate(const Grid& g, const Vec3& x, const std::array<double, 3>& shift, const std::array<int, 3>& lo) {
  int corner[3];
  Stencil s{};
  for (int d = 0; d < 3; ++d) {
    const int n = g.n(d);
    double t = (x[d] - g.origin()[d]) / g.h();
    if (g.boundary(d) == BoundaryKind::periodic) t -= n * std::floor(t / n);
    const int hi = n + g.ghost() - 1;  // last padded slot
    t = std::clamp(t - shift[d], static_cast<double>(lo[d]), static_cast<double>(hi));
    const int i0 = std::min(static_cast<int>(std::floor(t)), hi - 1);
    corner[d] = i0;
    s.frac[d] = t - i0;
  }
  s.base = g.index(corner[0], corner[1], corner[2]);
  return s;
}

// Trilinear blend of sample(c) over the stencil's eight nodes.
template <class Sample>
double trilinear(const Grid& g, const Stencil& s, Sample&& sample) {
  const long sy = g.stride(1), sz = g.stride(2);
  const double fx = s.frac[0], fy = s.frac[1], fz = s.frac[2];
  auto row = [&](long c) { return (1.0 - fx) * sample(c) + fx * sample(c + 1); };
  const double y0 = (1.0 - fy) * row(s.base) + fy * row(s.base + sy);
  const double y1 = (1.0 - fy) * row(s.base + sz) + fy * row(s.base + sz + sy);
  return (1.0 - fz) * y0 + fz * y1;
}

constexpr std::array<double, 3> kCentre{0.5, 0.5, 0.5};

std::array<double, 3> face_shift(int d) {
  std::array<double, 3> s = kCentre;
  s[d] = 0.0;
  return s;
}

std::array<int, 3> lowest(const Grid& g) { return {-g.ghost(), -g.ghost(), -g.ghost()}; }

}  // namespace

Vec3 interpolate_velocity(const Grid& g, const std::vector<double>& ux, const std::vector<double>& uy,
                          const std::vector<double>& uz, const Vec3& x) {
  const std::vector<double>* u[3] = {&ux, &uy, &uz};
  Vec3 v;
  for (int d = 0; d < 3; ++d) {
    const double* f = u[d]->data();
    v[d] = trilinear(g, locate(g, x, face_shift(d), lowest(g)), [f](long c) { return f[c]; });
  }
  return v;
}

double interpolate_cell(const Grid& g, const std::vector<double>& f, const Vec3& x) {
  const double* p = f.data();
  return trilinear(g, locate(g, x, kCentre, lowest(g)), [p](long c) { return p[c]; });
}

Vec3 interpolate_gradient(const Grid& g, const std::vector<double>& f, const Vec3& x) {
  const double* p = f.data();
  const double inv_h = 1.0 / g.h();
  Vec3 grad;
  for (int d = 0; d < 3; ++d) {
    // Face d of cell c carries (f[c] - f[c - stride]) / h, so the low corner must keep one
    // slot behind it inside the padded box.
    std::array<int, 3> lo = lowest(g);
    lo[d] += 1;
    const long back = g.stride(d);
    auto difference = [p, back, inv_h](long c) { return (p[c] - p[c - back]) * inv_h; };
    grad[d] = trilinear(g, locate(g, x, face_shift(d), lo), difference);
  }
  return grad;
}

std::array<Vec3, 3> interpolate_velocity_gradient(const Grid& g, const std::vector<double>& ux,
                                                  const std::vector<double>& uy, const std::vector<double>& uz,
                                                  const Vec3& x) {
  return {interpolate_gradient(g, ux, x), interpolate_gradient(g, uy, x), interpolate_gradient(g, uz, x)};
}

Vec3 interpolate_curl(const Grid& g, const std::vector<double>& ux, const std::vector<double>& uy,
                      const std::vector<double>& uz, const Vec3& x) {
  return curl(interpolate_velocity_gradient(g, ux, uy, uz, x));
}

}  // namespace demvof::coupling
