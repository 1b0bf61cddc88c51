#pragma once
// Periodic sides for the particles: along a periodic axis a sphere leaving at one face
// comes back at the other, and pairs interact through the nearest image (the box must be
// longer than two contact cut-offs along such an axis, which the DEM module checks).
#include <array>
#include <cmath>

namespace demvof::dem {

struct PeriodicBox {
  std::array<bool, 3> on{false, false, false};
  std::array<double, 3> lower{0.0, 0.0, 0.0}, length{1.0, 1.0, 1.0};

  bool any() const { return on[0] || on[1] || on[2]; }
  /// The separation a - b turned into its nearest image.
  void nearest_image(double* r) const {
    for (int d = 0; d < 3; ++d)
      if (on[d]) r[d] -= length[d] * std::round(r[d] / length[d]);
  }
  /// A position brought back into [lower, lower + length) along the periodic axes.
  void wrap(double* x) const {
    for (int d = 0; d < 3; ++d)
      if (on[d]) {
        x[d] -= length[d] * std::floor((x[d] - lower[d]) / length[d]);
        if (x[d] >= lower[d] + length[d]) x[d] = lower[d];  // rounding at the upper face
      }
  }
};

}  // namespace demvof::dem
