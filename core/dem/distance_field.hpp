#pragma once
// A signed distance to a wall surface of any shape, stored sparsely for particle
// contacts: samples on a regular lattice, kept only in blocks of B^3 samples near the
// surface (a narrow band); every other block is "far" and answers no contact. The
// geometry library fills it once at set-up from a triangle mesh (CGAL); the DEM reads it
// in the time loop by trilinear interpolation, with no mesh query per step.
//
// The interpolant is continuous, so the contact force is too; it is exact for a plane
// (the distance is linear) and within h^2 kappa / 8 of a surface of curvature kappa.
// Each wall built from one field gives one contact per particle: at a concave edge of a
// single mesh (a blade meeting its hub) the nearer surface acts (docs/theory.md).
#include <cstdint>
#include <vector>

#include "common/vec3.hpp"

namespace demvof::dem {

class DistanceField {
 public:
  static constexpr int B = 8;  ///< samples per block edge

  DistanceField() = default;
  /// Lattice of `samples` points origin + spacing (i, j, k), all far to begin with.
  DistanceField(const Vec3& origin, double spacing, const Index3& samples, double band);

  const Vec3& origin() const { return origin_; }
  double spacing() const { return h_; }
  const Index3& samples() const { return n_; }
  const Index3& blocks() const { return nb_; }
  /// Distances at least this large are not stored (far blocks, and the clamp).
  double band() const { return band_; }
  long block_count() const { return long(nb_[0]) * nb_[1] * nb_[2]; }
  long stored_blocks() const { return static_cast<long>(values_.size() / (B * B * B)); }
  std::size_t memory_bytes() const { return values_.size() * sizeof(float) + index_.size() * sizeof(std::int32_t); }

  /// Give block (bi, bj, bk) storage (every value = band); no-op when it has it.
  void allocate(int bi, int bj, int bk);
  bool allocated(int bi, int bj, int bk) const { return index_[block_of(bi, bj, bk)] >= 0; }
  /// Mark a far (unstored) block as lying inside the solid.
  void set_far_inside(int bi, int bj, int bk);
  /// Value of sample (i, j, k), which must lie in an allocated block.
  void set(int i, int j, int k, double distance);
  /// Sample (i, j, k): its stored value, or `band` in a far block or off the lattice.
  double value(int i, int j, int k) const;
  Vec3 position(int i, int j, int k) const { return origin_ + h_ * Vec3(i, j, k); }

  /// Trilinear distance at x and its gradient (the interpolant's, per lattice cell).
  /// False when x lies off the lattice or in a far block: no surface within the band.
  bool sample(const Vec3& x, double& distance, Vec3& gradient) const;
  /// Distance where stored; -band in a far block inside the solid, +band elsewhere
  /// (where particles may be placed: clearance >= radius).
  double clearance(const Vec3& x) const;

 private:
  long block_of(int bi, int bj, int bk) const { return bi + nb_[0] * (bj + long(nb_[1]) * bk); }
  /// The lattice cell holding x (lower corner i0, fractions f) and its block's slot, or
  /// kFarOutside off the lattice.
  std::int32_t locate(const Vec3& x, int* i0, double* f) const;
  /// Trilinear value and gradient in cell i0 at fractions f; false at or beyond the band.
  bool interpolate(const int* i0, const double* f, double& distance, Vec3& gradient) const;

  Vec3 origin_ = Vec3::Zero();
  double h_ = 1.0, band_ = 0.0;
  Index3 n_{0, 0, 0}, nb_{0, 0, 0};
  static constexpr std::int32_t kFarOutside = -1, kFarInside = -2;
  std::vector<std::int32_t> index_;  // per block: its slot in values_, or kFarOutside / kFarInside
  std::vector<float> values_;        // B^3 per stored block, i fastest
};

}  // namespace demvof::dem
