#include "dem/cpu_features.hpp"

#include <cstdlib>
#include <cstring>

namespace demvof::dem {

bool has_avx512() {
#if defined(__x86_64__)
  static const bool available = [] {
    const char* off = std::getenv("DEMVOF_NO_AVX512");  // the portable kernels, to test or compare them
    if (off && *off && std::strcmp(off, "0") != 0) return false;
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
  }();
  return available;
#else
  return false;
#endif
}

}  // namespace demvof::dem
