#include "dem/particles.hpp"

namespace demvof::dem {

void ParticleArrays::resize(std::size_t n) {
  for (auto* a : vector_arrays()) a->assign(3 * n, 0.0);
  for (auto* a : scalar_arrays()) a->assign(n, 0.0);
  self_induced.assign(self_induced_stride * n, 0.0);
}

std::size_t ParticleArrays::append(const double* pos, const double* vel, double r, double m, double inertia_, double id_,
                                   double band_) {
  for (auto* a : vector_arrays()) a->insert(a->end(), 3, 0.0);
  for (auto* a : scalar_arrays()) a->push_back(0.0);
  self_induced.insert(self_induced.end(), self_induced_stride, 0.0);  // a new particle has no history
  const std::size_t slot = size() - 1;
  for (std::size_t d = 0; d < 3; ++d) x[3 * slot + d] = pos[d], v[3 * slot + d] = vel[d];
  radius[slot] = r;
  mass[slot] = m;
  inertia[slot] = inertia_;
  id[slot] = id_;
  band[slot] = band_;
  return slot;
}

void ParticleArrays::permute(const std::vector<std::size_t>& perm) {
  for (auto* a : vector_arrays()) permute_blocks(*a, perm, 3);
  for (auto* a : scalar_arrays()) permute_blocks(*a, perm, 1);
  if (self_induced_stride > 0) permute_blocks(self_induced, perm, self_induced_stride);
}

}  // namespace demvof::dem
