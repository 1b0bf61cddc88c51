#include "turbulence/realizability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace demvof {

bool is_realizable(const SymmetricTensor& R, double floor) {
  const double xx = R[0], yy = R[1], zz = R[2], xy = R[3], xz = R[4], yz = R[5];
  if (!(xx >= floor && yy >= floor && zz >= floor)) return false;  // also false for NaN
  if (xy * xy > xx * yy || xz * xz > xx * zz || yz * yz > yy * zz) return false;
  const double det = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
  return det >= 0.0;
}

bool make_realizable(SymmetricTensor& R, double floor) {
  if (is_realizable(R, floor)) return false;
  for (double v : R)
    if (!std::isfinite(v)) {
      R = {floor, floor, floor, 0.0, 0.0, 0.0};
      return true;
    }
  const double trace = R[0] + R[1] + R[2];
  if (!(trace > 3.0 * floor)) {
    R = {floor, floor, floor, 0.0, 0.0, 0.0};
    return true;
  }
  Eigen::Matrix3d m;
  m << R[0], R[3], R[4], R[3], R[1], R[5], R[4], R[5], R[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(m);
  Eigen::Vector3d lambda = es.eigenvalues();
  // clip at a floor that is a small share of the trace (so the projection does not leave
  // a stress of exactly zero that the Schwarz test then trips over again)
  const double lo = std::max(floor, 1e-6 * trace);
  for (int i = 0; i < 3; ++i) lambda[i] = std::max(lambda[i], lo);
  lambda *= trace / lambda.sum();
  const Eigen::Matrix3d r = es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose();
  R = {r(0, 0), r(1, 1), r(2, 2), r(0, 1), r(0, 2), r(1, 2)};
  // round-off can leave an off-diagonal a hair above the Schwarz bound: pull it in
  for (auto [o, a, b] : {std::array<int, 3>{3, 0, 1}, {4, 0, 2}, {5, 1, 2}}) {
    const double bound = std::sqrt(R[a] * R[b]);
    R[o] = std::clamp(R[o], -bound, bound);
  }
  return true;
}

}  // namespace demvof
