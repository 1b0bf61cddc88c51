#include "dem/distance_field.hpp"

#include <cmath>
#include <stdexcept>

namespace demvof::dem {

DistanceField::DistanceField(const Vec3& origin, double spacing, const Index3& samples, double band)
    : origin_(origin), h_(spacing), band_(band), n_(samples) {
  if (!(spacing > 0.0) || !(band > 0.0)) throw std::invalid_argument("distance field: spacing and band must be positive");
  for (int d = 0; d < 3; ++d) {
    if (samples[d] < 2) throw std::invalid_argument("distance field: at least two samples per axis");
    nb_[d] = (samples[d] + B - 1) / B;
  }
  index_.assign(static_cast<std::size_t>(block_count()), kFarOutside);
}

void DistanceField::allocate(int bi, int bj, int bk) {
  auto& slot = index_[static_cast<std::size_t>(block_of(bi, bj, bk))];
  if (slot >= 0) return;
  slot = static_cast<std::int32_t>(values_.size() / (B * B * B));
  values_.resize(values_.size() + B * B * B, static_cast<float>(band_));
}

void DistanceField::set_far_inside(int bi, int bj, int bk) {
  auto& slot = index_[static_cast<std::size_t>(block_of(bi, bj, bk))];
  if (slot < 0) slot = kFarInside;
}

double DistanceField::clearance(const Vec3& x) const {
  int i0[3];
  double f[3];
  const std::int32_t slot = locate(x, i0, f);
  if (slot == kFarInside) return -band_;
  double dist;
  Vec3 grad;
  return slot >= 0 && interpolate(i0, f, dist, grad) ? dist : band_;
}

void DistanceField::set(int i, int j, int k, double distance) {
  const std::int32_t slot = index_[static_cast<std::size_t>(block_of(i / B, j / B, k / B))];
  if (slot < 0) throw std::logic_error("distance field: sample set in a far block");
  values_[static_cast<std::size_t>(slot) * B * B * B + static_cast<std::size_t>(i % B + B * (j % B + B * (k % B)))] =
      static_cast<float>(distance);
}

double DistanceField::value(int i, int j, int k) const {
  if (i < 0 || j < 0 || k < 0 || i >= n_[0] || j >= n_[1] || k >= n_[2]) return band_;
  const std::int32_t slot = index_[static_cast<std::size_t>(block_of(i / B, j / B, k / B))];
  if (slot < 0) return band_;
  return values_[static_cast<std::size_t>(slot) * B * B * B + static_cast<std::size_t>(i % B + B * (j % B + B * (k % B)))];
}

std::int32_t DistanceField::locate(const Vec3& x, int* i0, double* f) const {
  for (int d = 0; d < 3; ++d) {
    const double q = (x[d] - origin_[d]) / h_;
    if (!(q >= 0.0) || q > n_[d] - 1) return kFarOutside;  // also NaN
    i0[d] = std::min(static_cast<int>(q), n_[d] - 2);
    f[d] = q - i0[d];
  }
  return index_[static_cast<std::size_t>(block_of(i0[0] / B, i0[1] / B, i0[2] / B))];
}

bool DistanceField::sample(const Vec3& x, double& distance, Vec3& gradient) const {
  int i0[3];
  double f[3];
  // the cell's own block decides: a far block holds no surface within the band
  return locate(x, i0, f) >= 0 && interpolate(i0, f, distance, gradient);
}

bool DistanceField::interpolate(const int* i0, const double* f, double& distance, Vec3& gradient) const {
  double c[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int e = 0; e < 2; ++e) c[a][b][e] = value(i0[0] + a, i0[1] + b, i0[2] + e);
  const double gx = 1.0 - f[0], gy = 1.0 - f[1], gz = 1.0 - f[2];
  // along x first, then y, then z; the derivatives of the same products
  double cy[2][2], dcy[2][2];
  for (int b = 0; b < 2; ++b)
    for (int e = 0; e < 2; ++e) {
      cy[b][e] = gx * c[0][b][e] + f[0] * c[1][b][e];
      dcy[b][e] = c[1][b][e] - c[0][b][e];
    }
  const double z0 = gy * cy[0][0] + f[1] * cy[1][0], z1 = gy * cy[0][1] + f[1] * cy[1][1];
  distance = gz * z0 + f[2] * z1;
  gradient[0] = (gz * (gy * dcy[0][0] + f[1] * dcy[1][0]) + f[2] * (gy * dcy[0][1] + f[1] * dcy[1][1])) / h_;
  gradient[1] = (gz * (cy[1][0] - cy[0][0]) + f[2] * (cy[1][1] - cy[0][1])) / h_;
  gradient[2] = (z1 - z0) / h_;
  return distance < band_;
}

}  // namespace demvof::dem
