#pragma once
// Which vector units this processor has, for the kernels written for one of them
// (near_pair_walk.cpp, half_kick.cpp, contact_kernel_avx512.cpp). Compiled for every x86-64 (the check
// must run where the kernels cannot).

namespace demvof::dem {

/// AVX-512 F, DQ, BW and VL (Intel since Skylake-SP, AMD since Zen 4); false off x86-64,
/// and where the environment sets DEMVOF_NO_AVX512 (to run the portable kernels).
bool has_avx512();

}  // namespace demvof::dem

/// The target attribute of the code that runs only where has_avx512(): the same units.
#define DEMVOF_AVX512_TARGET target("avx512f,avx512dq,avx512bw,avx512vl")

namespace demvof::dem {

}  // namespace demvof::dem
