// The vector contact kernels against the scalar one, bit for bit, on random overlapping pairs
// that visit every branch: sticking and slipping slots, springs at the limit, zero and tiny
// springs, an approaching dashpot strong enough to be clamped, with the optional slots on
// and off.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "dem/pair_kernel.hpp"

using namespace liquefy::dem;

namespace {

struct RandomPairs {
  std::vector<V3> x, v, w;
  std::vector<double> r;
  std::vector<std::uint32_t> i, j, touching;
  std::vector<PairConstants> constants;
  std::vector<ContactHistory> history;
  std::vector<V3> force_i, torque_i, torque_j;
  std::vector<double> normal_force;
  std::vector<std::uint8_t> state;

  PairKernelData data() {
    return {x.data(),       v.data(),        w.data(),         r.data(),
            i.data(),       j.data(),        constants.data(), history.data(),
            force_i.data(), torque_i.data(), torque_j.data(),  normal_force.data(),
            state.data()};
  }
};

// `pairs` disjoint pairs (2k, 2k+1) of millimetre spheres overlapping by up to 2 %.
RandomPairs random_pairs(std::size_t pairs, const ContactLaw& law, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  auto unit = [&] {
    V3 a{u(rng), u(rng), u(rng)};
    return (1.0 / norm(a)) * a;
  };
  RandomPairs P;
  for (std::size_t k = 0; k < pairs; ++k) {
    const double ra = 1e-3 * (0.8 + 0.4 * u01(rng)), rb = 1e-3 * (0.8 + 0.4 * u01(rng));
    const V3 xa{u(rng), u(rng), u(rng)};
    const V3 n = unit();
    // A third barely touching: their dashpot outweighs the spring and the clamp acts.
    const double overlap = (k % 3 == 0 ? 1e-9 : 0.02 * std::min(ra, rb)) * u01(rng);
    P.x.push_back(xa);
    P.x.push_back(xa - (ra + rb - overlap) * n);
    for (int s = 0; s < 2; ++s) {
      P.v.push_back((0.05 * u01(rng)) * unit());
      P.w.push_back((50.0 * u01(rng)) * unit());
    }
    P.r.push_back(ra);
    P.r.push_back(rb);
    P.i.push_back(static_cast<std::uint32_t>(2 * k));
    P.j.push_back(static_cast<std::uint32_t>(2 * k + 1));
    const double inv_m = 1.0 / (2600.0 * 4.0 / 3.0 * M_PI * ra * ra * ra);
    const double inv_mb = 1.0 / (2600.0 * 4.0 / 3.0 * M_PI * rb * rb * rb);
    P.constants.push_back(pair_constants(law.normal, ra, rb, inv_m, inv_mb));
    // Springs from nothing to far beyond the Coulomb limit (slip), some exactly zero.
    ContactHistory h;
    const int kind = static_cast<int>(k % 4);
    const double scale = kind == 0 ? 0.0 : kind == 1 ? 1e-9 : kind == 2 ? 1e-6 : 1e-4;
    h.sliding = (scale * u01(rng)) * unit();
    h.rolling = (scale * u01(rng)) * unit();
    h.torsion = (scale * u01(rng)) * unit();
    P.history.push_back(h);
  }
  const std::size_t m = P.i.size();
  for (std::uint32_t p = 0; p < m; ++p) P.touching.push_back(p);
  P.force_i.assign(m, V3{});
  P.torque_i.assign(m, V3{});
  P.torque_j.assign(m, V3{});
  P.normal_force.assign(m, 0.0);
  P.state.assign(m, 0);
  return P;
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

void expect_same_as_scalar(PairKernel kernel, const ContactLaw& law) {
  // An odd count: the last batch is padded.
  RandomPairs reference = random_pairs(1001, law, 7);
  RandomPairs vector = reference;
  std::size_t sliding = 0, at_rest = 0;
  for (int step = 0; step < 20; ++step) {
    touching_pair_forces(PairKernel::scalar, law, 1e-6, reference.data(), reference.touching.data(),
                         reference.touching.size(), reference.i.size(), reference.x.size());
    touching_pair_forces(kernel, law, 1e-6, vector.data(), vector.touching.data(),
                         vector.touching.size(), vector.i.size(), vector.x.size());
    ASSERT_TRUE(same_bytes(reference.history, vector.history)) << "step " << step;
    ASSERT_TRUE(same_bytes(reference.force_i, vector.force_i)) << "step " << step;
    ASSERT_TRUE(same_bytes(reference.torque_i, vector.torque_i)) << "step " << step;
    ASSERT_TRUE(same_bytes(reference.torque_j, vector.torque_j)) << "step " << step;
    ASSERT_TRUE(same_bytes(reference.normal_force, vector.normal_force)) << "step " << step;
    ASSERT_TRUE(same_bytes(reference.state, vector.state)) << "step " << step;
    for (std::size_t p = 0; p < reference.state.size(); ++p) {
      sliding += (reference.state[p] & pair_state_sliding) ? 1 : 0;
      at_rest += reference.normal_force[p] == 0.0 ? 1 : 0;
    }
  }
  // The sample really visits both slot branches and the clamp.
  EXPECT_GT(sliding, 100u);
  EXPECT_LT(sliding, 20u * 1001u - 100u);
  if (law.normal.repulsive_only) {
    EXPECT_GT(at_rest, 100u);
  }
}

ContactLaw test_law(bool rolling, bool torsion, bool repulsive_only) {
  ContactParams p;
  p.rolling = rolling;
  p.torsion = torsion;
  p.repulsive_only = repulsive_only;
  p.mu_s = 0.3;
  p.mu_r = 0.1;
  return ContactLaw::from(p);
}

class PairKernels : public ::testing::TestWithParam<PairKernel> {};

TEST_P(PairKernels, MatchTheScalarKernelBitForBit) {
  if (!pair_kernel_supported(GetParam()))
    GTEST_SKIP() << "this CPU has no " << pair_kernel_name(GetParam());
  for (const bool rolling : {true, false})
    for (const bool torsion : {true, false})
      for (const bool repulsive : {true, false}) {
        SCOPED_TRACE(::testing::Message() << "rolling " << rolling << " torsion " << torsion
                                          << " repulsive_only " << repulsive);
        expect_same_as_scalar(GetParam(), test_law(rolling, torsion, repulsive));
      }
}

INSTANTIATE_TEST_SUITE_P(Simd, PairKernels, ::testing::Values(PairKernel::avx2, PairKernel::avx512),
                         [](const auto& param) {
                           return std::string(pair_kernel_name(param.param));
                         });

TEST(PairKernel, AutomaticPicksARunnablePath) {
  const PairKernel k = resolve_pair_kernel(PairKernel::automatic);
  EXPECT_NE(k, PairKernel::automatic);
  EXPECT_TRUE(pair_kernel_supported(k));
}

}  // namespace
