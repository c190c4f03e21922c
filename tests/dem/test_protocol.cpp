// Many-particle tests on a 64-sphere sample (soft grains so the whole protocol runs in
// about a second): energy conservation, contact stress vs wall stress, the constant-volume
// protocol, restart and thread-count identity, and the bad-input messages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "dem/checkpoint.hpp"
#include "dem/measures.hpp"
#include "dem/run.hpp"

using namespace liquefy;
using namespace liquefy::dem;

namespace {

RunConfig tiny_config() {
  RunConfig c;
  c.sample.lattice.nx = c.sample.lattice.ny = c.sample.lattice.nz = 4;
  c.sample.seed = 3;
  c.contact.k_n = 1e5;
  c.threads = 1;
  c.protocol.mu_compress = 0.3;
  c.protocol.servo_max_speed = 0.5;
  c.protocol.static_speed = 1e-4;
  c.protocol.static_angular_speed = 0.1;
  c.protocol.static_sliding_fraction = 0.05;
  // A 64-sphere sample keeps a few free rattlers spinning: the static state is the skeleton's.
  c.protocol.static_average = StaticAverage::touching;
  // Resting its rattlers freezes this sample with 12 % of its contacts at the Coulomb limit
  // (mean speed 2e-12 m/s): above the 5 % sliding threshold for ever. Its spinning rattlers
  // keep nudging those contacts off the limit; the tests that need the rest set it.
  c.protocol.rest_rattlers = false;
  c.protocol.stress_tolerance = 0.01;
  c.protocol.v_z = 0.02;
  c.protocol.q_amp = 10e3;
  c.protocol.max_cycles = 10;
  return c;
}

struct TestRun {
  std::unique_ptr<Simulation> sim;
  Protocol protocol{ProtocolConfig{}};
};

TestRun start(const RunConfig& c) {
  Prepared p = prepare(c);
  TestRun r{std::move(p.sim), p.protocol};
  r.protocol.set_contact_duration(shortest_contact_duration(c.contact, r.sim->particles));
  r.sim->initialize();
  r.protocol.begin(*r.sim);
  return r;
}

// The prepared (compressed, static) tiny sample, computed once and copied by each test.
const TestRun& prepared() {
  static const TestRun run = [] {
    TestRun r = start(tiny_config());
    while (r.protocol.state().phase != Phase::shear) r.protocol.advance(*r.sim);
    return r;
  }();
  return run;
}

// Particle-particle contacts of each particle (0: a rattler, unless it touches a wall).
std::vector<int> particle_contact_counts(const Simulation& sim) {
  std::vector<int> count(sim.particles.size(), 0);
  for (std::size_t k = 0; k < sim.pairs().size(); ++k)
    if (sim.pairs().state[k] & Simulation::touching_bit) {
      ++count[sim.pairs().i[k]];
      ++count[sim.pairs().j[k]];
    }
  return count;
}

TestRun copy(const TestRun& r) {
  return {std::make_unique<Simulation>(*r.sim), r.protocol};
}

bool same_bits(const std::vector<V3>& a, const std::vector<V3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(V3)) == 0;
}
bool same_state(const Simulation& a, const Simulation& b) {
  const auto& ha = a.pairs().history;
  const auto& hb = b.pairs().history;
  return same_bits(a.particles.position, b.particles.position) &&
         same_bits(a.particles.velocity, b.particles.velocity) &&
         same_bits(a.particles.angular_velocity, b.particles.angular_velocity) &&
         ha.size() == hb.size() &&
         std::memcmp(ha.data(), hb.data(), ha.size() * sizeof(ContactHistory)) == 0 &&
         std::memcmp(a.walls.data(), b.walls.data(), sizeof(a.walls)) == 0;
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("liquefy_dem_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Kinetic plus normal-spring energy (frictionless, undamped law: no other stores).
double total_energy(const Simulation& sim) {
  const Particles& P = sim.particles;
  double e = 0.0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    e += 0.5 * P.mass(i) * dot(P.velocity[i], P.velocity[i]);
    e += 0.5 / P.inv_inertia[i] * dot(P.angular_velocity[i], P.angular_velocity[i]);
    for (int a = 0; a < 3; ++a) {
      const double lo = P.radius[i] - (P.position[i][a] - sim.walls[2 * a].position);
      const double hi = P.radius[i] - (sim.walls[2 * a + 1].position - P.position[i][a]);
      if (lo > 0) e += 0.5 * sim.contact_params().k_n * lo * lo;
      if (hi > 0) e += 0.5 * sim.contact_params().k_n * hi * hi;
    }
  }
  const auto& Q = sim.pairs();
  for (std::size_t k = 0; k < Q.size(); ++k) {
    const double h =
        P.radius[Q.i[k]] + P.radius[Q.j[k]] - norm(P.position[Q.i[k]] - P.position[Q.j[k]]);
    if (h > 0) e += 0.5 * sim.contact_params().k_n * h * h;
  }
  return e;
}

}  // namespace

TEST(Engine, EnergyIsConservedWithoutDamping) {
  ContactParams p;
  p.k_n = 1e5;
  p.e_n = 1.0 - 1e-12;  // gamma_n -> 0
  p.mu_s = 0.0;
  p.rolling = p.torsion = false;
  p.repulsive_only = false;
  // A hot gas of 64 spheres in a tight box: pair and wall collisions.
  Rng rng(11);
  LatticeSpec spec;
  spec.nx = spec.ny = spec.nz = 4;
  spec.spacing_factor = 2.01;
  spec.max_speed = 1.0;
  Simulation sim(p, {.dt = 1e-7, .skin = 1e-4, .threads = 1});
  generate_lattice(sim, spec, rng);
  const double t_c = shortest_contact_duration(p, sim.particles);
  sim.set_dt(t_c / 50.0);
  sim.initialize();
  const double e0 = total_energy(sim);
  std::size_t collisions_seen = 0;
  double worst = 0.0;
  for (int s = 0; s < 40000; ++s) {
    sim.step();
    collisions_seen += sim.contact_count();
    if (s % 100 == 0) worst = std::max(worst, std::fabs(total_energy(sim) / e0 - 1.0));
  }
  EXPECT_GT(collisions_seen, 2000u);  // contact-steps: about a hundred collisions of ~50 steps
  // Velocity Verlet: bounded, O(dt^2) energy error, no secular drift.
  EXPECT_LT(worst, 2e-3);
  EXPECT_LT(std::fabs(total_energy(sim) / e0 - 1.0), 2e-3);
}

TEST(Protocol, ContactStressEqualsWallStressesAtEquilibrium) {
  const TestRun& r = prepared();
  const Measures m = measure(*r.sim);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(m.stress(a, a) / m.wall_stress[a], 1.0, 0.02) << "axis " << a;
    EXPECT_NEAR(m.wall_stress[a], 100e3, 0.02 * 100e3);
  }
  EXPECT_LT(std::fabs(m.stress(0, 1)), 0.05 * m.p);
  EXPECT_GT(m.z[0], 2.0);
  EXPECT_GT(m.solid_fraction, 0.45);
  EXPECT_LT(m.solid_fraction, 0.70);
}

TEST(Protocol, AllSixWallsServoTheSampleToSigmaW) {
  const TestRun& r = prepared();
  // The lattice's box was [0, 4 * 2.12 R_max]^3; each lower wall moved in as far as its
  // upper partner did, to within a tenth of the closing distance.
  const double start = 4 * 2.12 * 1.2e-3;
  for (int a = 0; a < 3; ++a) {
    const double lower = r.sim->walls[2 * a].position,
                 upper = start - r.sim->walls[2 * a + 1].position;
    EXPECT_GT(lower, 0.0) << "axis " << a;
    EXPECT_NEAR(lower / upper, 1.0, 0.1) << "axis " << a;
    EXPECT_NEAR(r.sim->wall_stress(a, 0), 100e3, 0.02 * 100e3);
    EXPECT_NEAR(r.sim->wall_stress(a, 1), 100e3, 0.02 * 100e3);
  }
}

TEST(Protocol, StaticCriterionAveragesOverAllParticlesByDefault) {
  // A rattler (no particle contact) spinning so that the mean spin over all particles is
  // 1 rad/s blocks the source's criterion (all particles), not the skeleton's (touching).
  const TestRun& r = prepared();
  const Simulation& sim = *r.sim;
  const std::vector<int> count = particle_contact_counts(sim);
  const auto rattler = std::find(count.begin(), count.end(), 0);
  if (rattler == count.end()) GTEST_SKIP() << "the prepared sample has no rattler";
  for (const StaticAverage average : {StaticAverage::all, StaticAverage::touching}) {
    Simulation spun = sim;
    spun.particles.angular_velocity[static_cast<std::size_t>(rattler - count.begin())] = {
        0.0, 0.0, static_cast<double>(sim.particles.size())};
    ProtocolConfig p = tiny_config().protocol;
    p.static_average = average;
    p.static_angular_speed = 0.5;
    p.static_speed = 1e300;
    p.static_sliding_fraction = 1.0;
    p.stress_tolerance = 0.5;
    Protocol protocol(p);
    protocol.state().phase = Phase::equilibrate;
    protocol.state().next_check_time = spun.time;
    protocol.begin(spun);
    protocol.advance(spun);
    EXPECT_EQ(protocol.state().phase == Phase::equilibrate, average == StaticAverage::all)
        << (average == StaticAverage::all ? "all" : "touching");
  }
}

TEST(Protocol, RestingRattlersLetTheAllParticleCriterionHold) {
  // The spinning rattler of the test above blocks the all-particle criterion for ever
  // unless the rattlers are set at rest after each check (the default): then the next
  // check sees the network only, and the particles with a contact keep their motion.
  const TestRun& r = prepared();
  const Simulation& sim = *r.sim;
  const std::vector<int> count = particle_contact_counts(sim);
  const auto found = std::find(count.begin(), count.end(), 0);
  if (found == count.end()) GTEST_SKIP() << "the prepared sample has no rattler";
  const auto rattler = static_cast<std::size_t>(found - count.begin());
  for (const bool rest : {true, false}) {
    Simulation spun = sim;
    spun.particles.angular_velocity[rattler] = {0.0, 0.0,
                                                static_cast<double>(sim.particles.size())};
    ProtocolConfig p = tiny_config().protocol;
    p.static_average = StaticAverage::all;
    p.rest_rattlers = rest;
    p.static_angular_speed = 0.5;
    p.static_speed = 1e300;
    p.static_sliding_fraction = 1.0;
    p.stress_tolerance = 0.5;
    Protocol protocol(p);
    protocol.state().phase = Phase::equilibrate;
    protocol.state().next_check_time = spun.time;
    protocol.begin(spun);
    const double end = spun.time + 3.5 * p.check_interval;
    while (spun.time < end && protocol.state().phase == Phase::equilibrate) protocol.advance(spun);
    EXPECT_EQ(protocol.state().phase == Phase::shear, rest) << "rest_rattlers = " << rest;
  }
  // Only particles without any particle or wall contact are rested.
  Simulation moving = sim;
  for (V3& v : moving.particles.velocity) v = {1e-3, 2e-3, -1e-3};
  const std::size_t rested = Protocol::rest_rattlers(moving);
  std::size_t free_rattlers = 0;
  for (std::size_t i = 0; i < count.size(); ++i) {
    bool on_wall = false;
    for (int a = 0; a < 3; ++a)
      on_wall =
          on_wall ||
          sim.particles.position[i][a] - sim.walls[2 * a].position < sim.particles.radius[i] ||
          sim.walls[2 * a + 1].position - sim.particles.position[i][a] < sim.particles.radius[i];
    const bool free = count[i] == 0 && !on_wall;
    free_rattlers += free ? 1 : 0;
    EXPECT_EQ(norm(moving.particles.velocity[i]) == 0.0, free) << "particle " << i;
  }
  EXPECT_EQ(rested, free_rattlers);
  EXPECT_GT(rested, 0u);
}

TEST(Protocol, AContactAtTheCoulombLimitSlidesOnlyWhenItSlips) {
  // The engine flags a contact whose tangential force is at the limit, moving or not: the
  // static criterion counts it as sliding only when the contact point slips faster than the
  // static speed threshold.
  Simulation sim = *prepared().sim;
  auto& Q = sim.mutable_pairs();
  std::size_t flagged = 0, contacts = 0;
  std::size_t first = Q.size();
  for (std::size_t k = 0; k < Q.size(); ++k) {
    if (!(Q.state[k] & Simulation::touching_bit)) continue;
    ++contacts;
    Q.state[k] |= Simulation::sliding_bit;
    ++flagged;
    if (first == Q.size()) first = k;
  }
  ASSERT_GT(flagged, 1u);
  for (V3& v : sim.particles.velocity) v = V3{};
  for (V3& w : sim.particles.angular_velocity) w = V3{};
  ProtocolConfig p = tiny_config().protocol;
  p.static_speed = 1e-8;
  const Protocol protocol(p);
  EXPECT_EQ(protocol.static_measures(sim).sliding_fraction, 0.0);
  // One particle of the first contact moves tangentially to that contact: its contacts slip.
  const std::size_t i = Q.i[first], j = Q.j[first];
  const V3 d = sim.particles.position[i] - sim.particles.position[j];
  const V3 n = (1.0 / norm(d)) * d;
  const V3 helper = std::fabs(n[0]) < 0.9 ? V3{1.0, 0.0, 0.0} : V3{0.0, 1.0, 0.0};
  const V3 tangent = cross(n, helper);
  sim.particles.velocity[i] = (1e-6 / norm(tangent)) * tangent;
  const double fraction = protocol.static_measures(sim).sliding_fraction;
  EXPECT_GE(fraction, 1.0 / static_cast<double>(contacts));
  EXPECT_LT(fraction, 1.0);
  // The same slip below the threshold does not count.
  sim.particles.velocity[i] = (1e-9 / norm(tangent)) * tangent;
  EXPECT_EQ(protocol.static_measures(sim).sliding_fraction, 0.0);
}

TEST(StaticFloor, AcceptsAFloorAfterAWholeWindowWithoutHalvingAndOnlyThere) {
  // A ratio that halves every 0.6 windows keeps restarting the window: never a floor.
  StaticFloor decaying(1.0, 10.0);
  for (int k = 0; k <= 100; ++k)
    EXPECT_FALSE(decaying.reached(0.1 * k, 8.0 * std::pow(0.5, 0.1 * k / 0.6))) << k;
  // A ratio that fluctuates between 4 and 7 is a floor once a whole window has passed.
  StaticFloor flat(1.0, 10.0);
  int first = -1;
  for (int k = 0; k <= 30 && first < 0; ++k)
    if (flat.reached(0.1 * k, k % 2 == 0 ? 7.0 : 4.0)) first = k;
  EXPECT_EQ(first, 10);
  // Above max_ratio it is not accepted however long it stays; off when the window is 0.
  StaticFloor high(1.0, 10.0), off(0.0, 10.0);
  for (int k = 0; k <= 50; ++k) {
    EXPECT_FALSE(high.reached(0.1 * k, 12.0)) << k;
    EXPECT_FALSE(off.reached(0.1 * k, 2.0)) << k;
  }
}

TEST(Protocol, TheFloorRulePreparesASampleWhoseSpinCannotReachItsThreshold) {
  // A spin threshold no packing reaches (1e-30 rad/s) keeps the source's criterion from ever
  // holding; with the floor rule the sample is prepared once its worst measure has not
  // halved within the window, and the event says so. Without it the phase stays.
  for (const bool floor : {true, false}) {
    Simulation sim = *prepared().sim;
    ProtocolConfig p = tiny_config().protocol;
    p.static_angular_speed = 1e-30;
    p.static_speed = 1e300;
    p.static_sliding_fraction = 1.0;
    p.stress_tolerance = 0.5;
    p.static_floor_window = floor ? 20 * p.check_interval : 0.0;
    p.static_floor_max_ratio = HUGE_VAL;
    Protocol protocol(p);
    protocol.state().phase = Phase::equilibrate;
    protocol.state().next_check_time = sim.time;
    protocol.begin(sim);
    const double end = sim.time + 200 * p.check_interval;
    bool at_floor = false;
    while (sim.time < end && protocol.state().phase == Phase::equilibrate)
      at_floor = protocol.advance(sim).at_floor || at_floor;
    EXPECT_EQ(protocol.state().phase == Phase::shear, floor) << "floor rule " << floor;
    EXPECT_EQ(at_floor, floor);
  }
}

TEST(Protocol, RateControlHoldsTheInertialNumber) {
  TestRun r = copy(prepared());
  ProtocolConfig p = tiny_config().protocol;
  p.rate_control = true;
  p.target_inertial_number = 1e-4;
  p.v_z_min = 1e-6;
  p.v_z_max = 1.0;
  Protocol protocol(p);
  protocol.state() = r.protocol.state();
  protocol.begin(*r.sim);
  for (const double stress : {100e3, 10e3, 1e3}) {
    const double v = protocol.controlled_v_z(*r.sim, stress);
    protocol.state().v_z = v;
    EXPECT_NEAR(protocol.inertial_number(*r.sim, stress), 1e-4, 1e-12) << stress;
  }
  // Ten times less stress, sqrt(10) times slower; bounded below near zero stress.
  EXPECT_NEAR(protocol.controlled_v_z(*r.sim, 100e3) / protocol.controlled_v_z(*r.sim, 10e3),
              std::sqrt(10.0), 1e-12);
  EXPECT_EQ(protocol.controlled_v_z(*r.sim, 0.0), p.v_z_min);
  EXPECT_EQ(protocol.controlled_v_z(*r.sim, 1e-12), p.v_z_min);
  // Shearing under rate control moves the top wall at the controlled speed.
  for (int s = 0; s < 200; ++s) protocol.advance(*r.sim);
  EXPECT_NEAR(std::fabs(r.sim->walls[5].velocity) / protocol.state().v_z, 1.0,
              1e-6);  // v_z of the step before
  EXPECT_NEAR(protocol.state().v_z, protocol.controlled_v_z(*r.sim, protocol.state().p_detect),
              1e-12);
}

TEST(Protocol, ConstantVolumeOverTenCyclesWithReversalAtQamp) {
  TestRun r = copy(prepared());
  const double v0 = r.sim->box_volume();
  double worst = 0.0, q_max = -1e300, q_min = 1e300, last_cycles = 0.0;
  int guard = 0;
  while (!r.protocol.done() && ++guard < 3'000'000) {
    r.protocol.advance(*r.sim);
    // The continuous cycle count (r_u-N plots) never goes back and stays within its half-cycle.
    const double n = r.protocol.continuous_cycles();
    ASSERT_GE(n, last_cycles);
    ASSERT_LT(n, r.protocol.cycles() + 0.5);
    last_cycles = n;
    worst = std::max(worst, std::fabs(r.sim->box_volume() / v0 - 1.0));
    q_max = std::max(q_max, r.protocol.state().q_detect);
    q_min = std::min(q_min, r.protocol.state().q_detect);
  }
  ASSERT_TRUE(r.protocol.done());
  EXPECT_EQ(r.protocol.cycles(), 10.0);
  EXPECT_EQ(r.protocol.continuous_cycles(), 10.0);
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst, 1e-12) << "exact lateral correction keeps the volume to round-off";
  // The deviator reached both reversal thresholds (and did not overshoot wildly).
  EXPECT_GE(q_max, 10e3);
  EXPECT_LE(q_min, -10e3);
  EXPECT_LT(q_max, 20e3);
  // Lateral strains follow -eps_z/2 each.
  const auto e = r.protocol.strains(*r.sim);
  EXPECT_NEAR(e[0], e[1], 1e-12);
  EXPECT_NEAR(e[0] + e[1] + e[2], 0.0, 1e-6 + 2 * e[2] * e[2]);
}

TEST(Protocol, RestartFromCheckpointIsBitwiseIdentical) {
  const auto dir = temp_dir("restart");
  TestRun a = copy(prepared());
  TestRun b = copy(prepared());
  for (int s = 0; s < 3000; ++s) a.protocol.advance(*a.sim);
  CheckpointExtras extras;
  extras.protocol = a.protocol.state();
  save_checkpoint(dir / "mid.ckpt", *a.sim, extras);
  for (int s = 0; s < 3000; ++s) a.protocol.advance(*a.sim);

  // A fresh engine with unrelated settings: everything must come from the file.
  Simulation restored(ContactParams{}, {.dt = 1.0, .skin = 1.0, .threads = 1});
  CheckpointExtras loaded;
  load_checkpoint(dir / "mid.ckpt", restored, loaded);
  Protocol protocol(tiny_config().protocol);
  protocol.state() = loaded.protocol;
  for (int s = 0; s < 3000; ++s) protocol.advance(restored);
  EXPECT_TRUE(same_state(*a.sim, restored));
  EXPECT_EQ(a.sim->steps, restored.steps);
  EXPECT_EQ(a.sim->time, restored.time);
  // And the uninterrupted copy agrees with itself when run separately (sanity of the test).
  for (int s = 0; s < 6000; ++s) b.protocol.advance(*b.sim);
  EXPECT_TRUE(same_state(*a.sim, *b.sim));
}

TEST(Protocol, ResultsDoNotDependOnTheThreadCount) {
  TestRun one = copy(prepared());
  TestRun two = copy(prepared());
  one.sim->set_threads(1);
  two.sim->set_threads(2);
  for (int s = 0; s < 1500; ++s) {
    one.protocol.advance(*one.sim);
    two.protocol.advance(*two.sim);
  }
  EXPECT_TRUE(same_state(*one.sim, *two.sim));
  EXPECT_GT(one.sim->contact_count(), 0u);
}

// The engine with each vector contact kernel against the scalar one over shearing steps of
// the prepared sample (contacts forming, sliding and separating): bitwise the same state.
TEST(Protocol, SimdPairKernelsGiveTheScalarResultsBitForBit) {
  TestRun scalar = copy(prepared());
  scalar.sim->set_pair_kernel(PairKernel::scalar);
  for (int s = 0; s < 1500; ++s) scalar.protocol.advance(*scalar.sim);
  EXPECT_GT(scalar.sim->contact_count(), 0u);
  int tested = 0;
  for (const PairKernel kernel : {PairKernel::avx2, PairKernel::avx512}) {
    if (!pair_kernel_supported(kernel)) continue;
    SCOPED_TRACE(pair_kernel_name(kernel));
    TestRun vector = copy(prepared());
    vector.sim->set_pair_kernel(kernel);
    for (int s = 0; s < 1500; ++s) vector.protocol.advance(*vector.sim);
    EXPECT_TRUE(same_state(*scalar.sim, *vector.sim));
    ++tested;
  }
  if (tested == 0) GTEST_SKIP() << "this CPU has neither AVX2 nor AVX-512";
}

TEST(BadInput, OverlappingParticlesInAFileAreRejected) {
  const auto dir = temp_dir("overlap");
  std::ofstream(dir / "p.txt")
      << "# two spheres 1 mm apart with radius 0.6 mm\n0 0 0 6e-4\n1e-3 0 0 6e-4\n";
  RunConfig c = tiny_config();
  c.sample.source = SampleSource::file;
  c.sample.file = dir / "p.txt";
  c.sample.box_lo = V3{-2e-3, -2e-3, -2e-3};
  c.sample.box_hi = V3{3e-3, 2e-3, 2e-3};
  try {
    (void)prepare(c);
    FAIL() << "overlap accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("particles 0 and 1 overlap"), std::string::npos)
        << e.what();
  }
  c.sample.allowed_overlap = 0.5;  // explicitly allowed (jammed packings from other codes)
  EXPECT_NO_THROW((void)prepare(c));
}

TEST(BadInput, BoxSmallerThanTheLargestParticle) {
  const auto dir = temp_dir("box");
  std::ofstream(dir / "p.txt") << "0 0 0 1e-3\n";
  RunConfig c = tiny_config();
  c.sample.source = SampleSource::file;
  c.sample.file = dir / "p.txt";
  c.sample.box_lo = V3{-0.9e-3, -2e-3, -2e-3};
  c.sample.box_hi = V3{0.9e-3, 2e-3, 2e-3};
  try {
    (void)prepare(c);
    FAIL() << "box accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("smaller than the largest particle"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("box length x"), std::string::npos) << e.what();
  }
}

TEST(BadInput, TimeStepAboveStabilityIsAnErrorAndUnsafeIsAWarning) {
  RunConfig c = tiny_config();
  Prepared p = prepare(c);
  const double t_c = shortest_contact_duration(c.contact, p.sim->particles);
  c.dt = 0.5 * t_c;
  try {
    (void)prepare(c);
    FAIL() << "unstable dt accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "engine.dt");
    EXPECT_NE(std::string(e.what()).find("stability"), std::string::npos);
  }
  c.dt = t_c / 10.0;
  const Prepared warned = prepare(c);
  ASSERT_EQ(warned.warnings.size(), 1u);
  EXPECT_NE(warned.warnings[0].find("t_c/20"), std::string::npos);
  c.dt = t_c / 50.0;
  EXPECT_TRUE(prepare(c).warnings.empty());
}

TEST(BadInput, FastWallWarnsAboutTheInertialNumber) {
  TestRun r = copy(prepared());
  ProtocolConfig fast = tiny_config().protocol;
  fast.v_z = 0.02;
  const double slow_i = Protocol([] {
                          ProtocolConfig p = tiny_config().protocol;
                          p.v_z = 1e-4;
                          return p;
                        }())
                            .inertial_number(*r.sim);
  const double fast_i = Protocol(fast).inertial_number(*r.sim);
  EXPECT_NEAR(fast_i / slow_i, 200.0, 1e-9);
  EXPECT_GT(fast_i, 1e-4);  // the run() driver prints a warning in this case
  EXPECT_LT(slow_i, 1e-4);
}

TEST(BadInput, MissingOrCorruptCheckpoint) {
  const auto dir = temp_dir("ckpt");
  Simulation sim(ContactParams{}, {});
  CheckpointExtras extras;
  try {
    load_checkpoint(dir / "absent.ckpt", sim, extras);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
  const TestRun& r = prepared();
  save_checkpoint(dir / "good.ckpt", *r.sim, extras);
  std::string bytes;
  {
    std::ifstream in(dir / "good.ckpt", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  {
    std::string flipped = bytes;
    flipped[flipped.size() / 2] ^= 0x10;
    std::ofstream(dir / "flipped.ckpt", std::ios::binary) << flipped;
    std::ofstream(dir / "short.ckpt", std::ios::binary) << bytes.substr(0, bytes.size() / 3);
    std::ofstream(dir / "foreign.ckpt", std::ios::binary) << "x y z radius\n0 0 0 1\n";
  }
  for (const char* name : {"flipped.ckpt", "short.ckpt"}) {
    try {
      load_checkpoint(dir / name, sim, extras);
      FAIL() << name;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::input);
      EXPECT_NE(std::string(e.what()).find("corrupt checkpoint"), std::string::npos) << e.what();
    }
  }
  try {
    load_checkpoint(dir / "foreign.ckpt", sim, extras);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a Liquefy DEM checkpoint"), std::string::npos);
  }
  EXPECT_NO_THROW(load_checkpoint(dir / "good.ckpt", sim, extras));
  EXPECT_EQ(sim.particles.size(), r.sim->particles.size());
}

TEST(SampleFile, RoundTripRestoresParticlesSpringsAndForces) {
  const auto dir = temp_dir("sample");
  const Simulation& a = *prepared().sim;  // static, walls at rest: what a shipped sample is
  for (const char* name : {"s.txt", "s.txt.gz"}) {
    SCOPED_TRACE(name);
    write_sample_file(dir / name, a, {"test sample"});
    Simulation b(a.contact_params(), {.dt = a.dt(), .skin = a.skin(), .threads = 1});
    load_sample(b, read_sample_file(dir / name), 2650.0, name);
    ASSERT_EQ(b.particles.size(), a.particles.size());
    EXPECT_EQ(b.contact_count(), a.contact_count());
    double worst_x = 0.0;
    for (std::size_t i = 0; i < a.particles.size(); ++i)
      worst_x = std::max(worst_x, norm(b.particles.position[i] - a.particles.position[i]));
    EXPECT_EQ(worst_x, 0.0) << "positions are written with 17 digits";
    for (int w = 0; w < 6; ++w) {
      EXPECT_EQ(b.walls[w].position, a.walls[w].position);
      // The dashpots see the end-of-step velocities here, the half-step ones in the step.
      EXPECT_NEAR(b.walls[w].force, a.walls[w].force, 1e-3 * std::fabs(a.walls[w].force));
    }
    int checked = 0;
    for (std::size_t k = 0; k < a.pairs().size(); ++k) {
      if (!(a.pairs().state[k] & Simulation::touching_bit)) continue;
      const ContactHistory* h = b.find_history(a.pairs().i[k], a.pairs().j[k]);
      ASSERT_NE(h, nullptr);
      const ContactHistory& g = a.pairs().history[k];
      EXPECT_LE(norm(h->sliding - g.sliding), 1e-8 * norm(g.sliding));
      EXPECT_LE(norm(h->rolling - g.rolling), 1e-8 * norm(g.rolling));
      ++checked;
    }
    EXPECT_GT(checked, 0);
    // Per-pair forces re-evaluated from the file (springs with 9 digits).
    const Measures ma = measure(a), mb = measure(b);
    EXPECT_NEAR(mb.p, ma.p, 1e-3 * ma.p);
    EXPECT_NEAR(mb.q, ma.q, 1e-3 * ma.p);
  }
  std::ofstream(dir / "bad.txt") << "liquefy-dem-sample 1\nbox_lo_m 0 0 0\nbox_hi_m 1 1 "
                                    "1\nparticles 2\n0.5 0.5 0.5 0.1 0 0 0 0 0 0\n";
  try {
    read_sample_file(dir / "bad.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("ends before"), std::string::npos) << e.what();
  }
}
