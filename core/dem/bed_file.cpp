#include "dem/bed_file.hpp"

#include <cmath>
#include <sstream>

#include "common/error.hpp"
#include "io/hdf5_file.hpp"

namespace demvof::dem {

std::vector<Vec3> read_bed_positions(const CaseParameters& p, const std::string& key) {
  const std::string path = p.existing_file(key,
                                            "a stirred-tank bed is poured by scripts/validation/stirred_tank.py "
                                            "--pour CASE, and any run's particles/particles_N.h5 serves");
  std::vector<double> xyz;
  try {
    xyz = h5::File::open_read(path).read("/position");
  } catch (const std::exception& e) {
    p.fail(key, path + " is not a particles file of demvof (HDF5 with /position): " + e.what());
  }
  if (xyz.empty() || xyz.size() % 3 != 0)
    p.fail(key, path + ": /position holds " + std::to_string(xyz.size()) + " values, not n x 3");
  const Vec3 lo = p.vec3("domain.origin"), hi = lo + p.vec3("domain.size");
  std::vector<Vec3> x(xyz.size() / 3);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    bool inside = true;
    for (int d = 0; d < 3; ++d) inside = inside && std::isfinite(x[i][d]) && x[i][d] >= lo[d] && x[i][d] <= hi[d];
    if (!inside) {
      std::ostringstream m;
      m << path << ": particle " << i << " at (" << x[i][0] << ", " << x[i][1] << ", " << x[i][2]
        << ") lies outside the domain";
      p.fail(key, m.str());
    }
  }
  return x;
}

}  // namespace demvof::dem
