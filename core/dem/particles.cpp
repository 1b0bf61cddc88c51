#include "dem/particles.hpp"

namespace demvof::dem {

void ParticleArrays::permute(const std::vector<std::size_t>& perm) {
  const std::size_t n = perm.size();
  std::vector<double> tmp;
  for (auto* a : {&x, &v, &w, &f, &t, &fluid_force, &fluid_velocity, &virtual_mass_force, &step_start_velocity, &fluid_spin}) {
    tmp.resize(3 * n);
    for (std::size_t s = 0; s < n; ++s)
      for (int c = 0; c < 3; ++c) tmp[3 * s + c] = (*a)[3 * perm[s] + c];
    a->swap(tmp);
  }
  for (auto* a : {&radius, &mass, &inertia, &id, &band, &contacts, &drag_beta, &added_mass, &rotation_beta,
                  &magnus_coefficient}) {
    tmp.resize(n);
    for (std::size_t s = 0; s < n; ++s) tmp[s] = (*a)[perm[s]];
    a->swap(tmp);
  }
}

}  // namespace demvof::dem
