#pragma once
// The pairs' contact kernel in AVX-512 vectors of eight contacts, for one particle type
// (contact_kernel_avx512.cpp). The kernel of contact_batch.hpp, written for one lane and
// vectorised by the compiler, takes its square roots and reciprocals from the divider:
// 8 a contact, and the divider takes 16 cycles for a vector of eight. Here they come from
// the processor's estimates (14 bits) refined by two Newton steps, in multiplies and
// adds, to a few units of the last place: the same contact law (contact_law), to rounding.
#include "dem/contact_batch.hpp"
#include "dem/cpu_features.hpp"

namespace demvof::dem {

/// Whether this build has the kernel: the file compiled for AVX-512 (x86-64). Data, not a
/// function: nothing of that file may run before the processor is known to run it.
extern const bool avx512_contact_kernel_built;
/// hertz_mindlin_batch for one particle type (the constants s.constants[0]) in AVX-512
/// vectors; only where avx512_contact_kernel_built and has_avx512().
double hertz_mindlin_batch_avx512(PairBatch& batch, const SphereState& s, double dt, double inv_dt, RollingModel model);

}  // namespace demvof::dem
