// The walk over a near list (dem/near_pair_walk.hpp): the vector walk (AVX-512) gives the
// batch the same contacts, in the same order, with the same values to the last bit, and
// leaves the same flags, springs and row sums as the scalar walk. The engine's test
// DemNeighbors.NearListsGiveTheSameRunBitForBit holds the walk to the force loop's rows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "dem/cpu_features.hpp"
#include "dem/near_pair_walk.hpp"

using namespace demvof;
using namespace demvof::dem;

namespace {

// A near list over spheres on a jittered lattice of spacing about a diameter, so that
// about half the listed pairs touch; flags set at random, so contacts are made and lost.
struct Scene {
  std::vector<double> x, radius, type, motion, force, torque, springs;
  std::vector<std::uint32_t> partner;
  std::vector<std::uint32_t> slot;
  std::vector<unsigned char> holds;
  NearWalk walk;

  Scene(std::size_t stride, std::size_t types, bool periodic) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int side = 14;  // 14^3 spheres
    const double spacing = 1.97e-3, length = side * spacing;
    const std::size_t n = side * side * side;
    for (std::size_t i = 0; i < n; ++i) {
      const double c[3] = {static_cast<double>(i % side), static_cast<double>(i / side % side), static_cast<double>(i / (side * side))};
      for (double e : c) x.push_back(spacing * (e + 0.5) + 0.15 * spacing * (u(rng) - 0.5));
      radius.push_back(1e-3 * (0.95 + 0.1 * u(rng)));
      type.push_back(static_cast<double>(static_cast<std::size_t>(u(rng) * static_cast<double>(types)) % types));
      for (std::size_t v = 0; v < motion::kStride; ++v) motion.push_back(v == motion::kRecordMass ? 1e-5 * (1.0 + u(rng)) : 0.0);
    }
    force.assign(3 * n, -1.0), torque.assign(3 * n, -1.0);
    // rows downwards, each with its lattice neighbours above it in x, y and z (and across
    // the periodic sides), a fifth left out: rows of 0 to 3 pairs
    for (std::size_t i = n; i-- > 0;)
      for (std::size_t j = i + 1; j < n; ++j) {
        double d2 = 0.0;
        for (int e = 0; e < 3; ++e) {
          double r = x[3 * i + e] - x[3 * j + e];
          if (periodic) r -= length * std::round(r / length);
          d2 += r * r;
        }
        if (d2 > (1.25 * spacing) * (1.25 * spacing) || u(rng) < 0.2) continue;
        partner.push_back(static_cast<std::uint32_t>(j));
        slot.push_back(static_cast<std::uint32_t>(i));
        const bool held = u(rng) < 0.5;
        holds.push_back(held ? 1 : 0);
        for (std::size_t v = 0; v < stride; ++v) springs.push_back(held ? 1e-6 * (u(rng) - 0.5) : 0.0);
      }
    walk.partner = partner.data(), walk.slot = slot.data(), walk.springs = springs.data(), walk.holds = holds.data();
    walk.size = partner.size(), walk.stride = stride;
    walk.x = x.data(), walk.radius = radius.data(), walk.type = type.data(), walk.types = types;
    walk.motion = motion.data(), walk.force = force.data(), walk.torque = torque.data();
    walk.gravity[2] = -9.81;
    walk.periodic = periodic;
    walk.box.on = {periodic, periodic, periodic};
    walk.box.length = {length, length, length};
  }
};

// Every batch the walk fills (its contacts' inputs, as the force loop then finds them),
// the batch evaluated kSize at a time as the force loop does.
template <class Walk>
std::vector<double> batches(Scene& s, Walk walk, std::size_t& touching) {
  std::vector<double> seen;
  PairBatch b{};
  std::size_t next_row = s.x.size() / 3;
  touching = 0;
  const auto take = [&](int lanes) {
    for (int q = 0; q < lanes; ++q) {
      const double values[] = {b.rx[q], b.ry[q], b.rz[q], b.ri[q], b.rj[q], b.hx[q], b.hy[q], b.hz[q],
                               static_cast<double>(b.slot_i[q]), static_cast<double>(b.slot_j[q]),
                               static_cast<double>(b.entry[q]), static_cast<double>(b.pair[q])};
      seen.insert(seen.end(), std::begin(values), std::end(values));
      if (s.walk.stride >= 6) seen.insert(seen.end(), {b.mrx[q], b.mry[q], b.mrz[q]});
    }
    touching += static_cast<std::size_t>(lanes);
    b.carry_over(lanes, b.count);
  };
  for (std::size_t m = 0; m < s.walk.size;) {
    m = walk(s.walk, m, next_row, b);
    seen.push_back(static_cast<double>(m));  // where it stopped
    if (b.count >= PairBatch::kSize) take(PairBatch::kSize);
  }
  take(b.count);
  seen.push_back(static_cast<double>(next_row));
  return seen;
}

void expect_same_walks(std::size_t stride, std::size_t types, bool periodic) {
  if (!has_avx512()) GTEST_SKIP() << "no AVX-512 here: the scalar walk is the only one";
  Scene scalar(stride, types, periodic), vector(stride, types, periodic);
  std::size_t touching_scalar = 0, touching_vector = 0;
  const auto a = batches(scalar, walk_near_pairs_scalar, touching_scalar);
  const auto b = batches(vector, walk_near_pairs, touching_vector);
  // a scene that tests something: about half the pairs touch, some contacts are lost
  // and some made (the flags were drawn at random)
  ASSERT_GT(scalar.walk.size, 5000u);
  EXPECT_GT(touching_scalar, scalar.walk.size / 4);
  EXPECT_LT(touching_scalar, 3 * scalar.walk.size / 4);
  EXPECT_EQ(touching_scalar, touching_vector);
  ASSERT_EQ(a.size(), b.size());
  std::size_t differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k) differing += std::memcmp(&a[k], &b[k], sizeof(double)) != 0;
  EXPECT_EQ(differing, 0u) << "of " << a.size() << " values";
  EXPECT_EQ(scalar.holds, vector.holds);
  EXPECT_EQ(0, std::memcmp(scalar.springs.data(), vector.springs.data(), sizeof(double) * scalar.springs.size()));
  EXPECT_EQ(0, std::memcmp(scalar.force.data(), vector.force.data(), sizeof(double) * scalar.force.size()));
  EXPECT_EQ(0, std::memcmp(scalar.torque.data(), vector.torque.data(), sizeof(double) * scalar.torque.size()));
  // every flag now says whether its pair touches, and a lost contact's springs are zero
  std::size_t held = 0;
  for (std::size_t m = 0; m < vector.walk.size; ++m) {
    held += vector.holds[m];
    if (vector.holds[m] != 0) continue;
    for (std::size_t v = 0; v < stride; ++v) EXPECT_EQ(vector.springs[stride * m + v], 0.0) << "pair " << m;
  }
  EXPECT_EQ(held, touching_vector);
}

}  // namespace

TEST(DemNearWalk, TheVectorWalkGivesTheScalarWalksBatchesBitForBit) { expect_same_walks(3, 1, false); }
TEST(DemNearWalk, TheVectorWalkAgreesWithRollingSpringsTypesAndPeriodicSides) { expect_same_walks(6, 3, true); }
