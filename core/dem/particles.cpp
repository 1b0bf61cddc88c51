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
  const std::size_t n = perm.size();
  std::vector<double> tmp;
  for (auto* a : vector_arrays()) {
    tmp.resize(3 * n);
    for (std::size_t s = 0; s < n; ++s)
      for (int c = 0; c < 3; ++c) tmp[3 * s + c] = (*a)[3 * perm[s] + c];
    a->swap(tmp);
  }
  for (auto* a : scalar_arrays()) {
    tmp.resize(n);
    for (std::size_t s = 0; s < n; ++s) tmp[s] = (*a)[perm[s]];
    a->swap(tmp);
  }
  const std::size_t m = self_induced_stride;
  if (m > 0) {
    tmp.resize(m * n);
    for (std::size_t s = 0; s < n; ++s)
      for (std::size_t c = 0; c < m; ++c) tmp[m * s + c] = self_induced[m * perm[s] + c];
    self_induced.swap(tmp);
  }
}

}  // namespace demvof::dem
