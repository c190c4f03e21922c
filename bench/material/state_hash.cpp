// Bitwise fingerprint of the SANISAND update on the workloads of bench_material: every state
// (all bytes), the status, sub-increment and iteration counts and, where requested, the
// tangent of every increment are hashed (FNV-1a) along the replay. An optimisation of the
// kernel that claims to leave results unchanged must leave every line of this output unchanged.
// The histories are recorded with explicit options (not the defaults, which may change) so the
// fingerprint depends only on the kernel.
//
//   build/release/bench/material/state_hash > before.txt   (then after; diff the two)

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "material/sanisand_table.hpp"

using namespace liquefy;
using namespace liquefy::material;

namespace {
struct Workload {
  const char* name;
  SanisandParams params;
  SanisandState start;
  std::vector<Sym3> increments;
};

const IntegrationOptions kCuttingPlane{
    .substep_tolerance = 1e-3, .substep_floor_ratio = 0.03, .kernel = PlasticKernel::cutting_plane};

Sym3 axisymmetric(double axial, double lateral) {
  return tensor::from_components(lateral, lateral, axial, 0, 0, 0);
}

Workload drained_triaxial() {
  Workload w{"DrainedTriaxial_ToyouraDM04",
             sanisand_from_table("toyoura-dm04", {}, {.sf = false}),
             {},
             {}};
  const double p0 = 100e3, d_axial = 1e-5;
  w.start = sanisand_initial_state(w.params, p0 * Sym3::Identity(), 0.833);
  SanisandState state = w.start;
  IntegrationOptions options = kCuttingPlane;
  options.tangent = TangentKind::elastoplastic;
  for (double axial = 0; axial < 0.25; axial += d_axial) {
    double lateral = -0.3 * d_axial;
    UpdateResult<SanisandState> r;
    for (int it = 0; it < 20; ++it) {
      r = update(w.params, state, axisymmetric(d_axial, lateral), options);
      const double residual = r.state.stress(0, 0) - p0;
      if (std::abs(residual) < 1e-7 * p0) break;
      lateral -= residual / (r.tangent(0, 0) + r.tangent(0, 1));
    }
    w.increments.push_back(axisymmetric(d_axial, lateral));
    state = r.state;
  }
  return w;
}

Workload undrained_triaxial(const char* name, const char* preset, bool sf) {
  Workload w{name, sanisand_from_table(preset, {}, {.sf = sf}), {}, {}};
  w.start = sanisand_initial_state(w.params, 100e3 * Sym3::Identity(), 0.833);
  w.increments.assign(25000, axisymmetric(1e-5, -0.5e-5));
  return w;
}

Workload cyclic_triaxial(const char* name, const char* preset, bool sf) {
  Workload w{name, sanisand_from_table(preset, {}, {.sf = sf}), {}, {}};
  w.start = sanisand_initial_state(w.params, 293e3 * Sym3::Identity(), 0.808);
  SanisandState state = w.start;
  double direction = 1.0, axial = 0.0;
  for (int i = 0; i < 400000 && std::abs(axial) < 0.05; ++i) {
    const Sym3 d = direction * axisymmetric(1e-5, -0.5e-5);
    state = update(w.params, state, d, kCuttingPlane).state;
    axial += direction * 1e-5;
    w.increments.push_back(d);
    const double q = state.stress(2, 2) - state.stress(0, 0);
    if (direction * q >= 114.2e3) direction = -direction;
  }
  return w;
}

Workload cyclic_dss(const char* name, bool sf) {
  Workload w{name, sanisand_from_table("ottawa-f65", {}, {.sf = sf}), {}, {}};
  const double sigma_v = 102e3, sigma_h = 51e3;
  w.start = sanisand_initial_state(
      w.params, tensor::from_components(sigma_h, sigma_h, sigma_v, 0, 0, 0), 0.5836);
  SanisandState state = w.start;
  double direction = 1.0, gamma = 0.0;
  int reversals = 0;
  while (reversals < 80 && std::abs(gamma) < 0.1 && w.increments.size() < 2000000) {
    const Sym3 d = tensor::from_components(0, 0, 0, 0, 0, 0.5 * direction * 1e-5);
    state = update(w.params, state, d, kCuttingPlane).state;
    gamma += direction * 1e-5;
    w.increments.push_back(d);
    if (direction * state.stress(0, 2) >= 0.174 * sigma_v) {
      direction = -direction;
      ++reversals;
    }
  }
  return w;
}

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) h = (h ^ bytes[i]) * 1099511628211ull;
  }
  template <class T>
  void add(const T& value) {
    add(&value, sizeof(T));
  }
};

std::uint64_t replay_hash(const Workload& w, const IntegrationOptions& options) {
  Fnv fnv;
  SanisandState state = w.start;
  for (const Sym3& d : w.increments) {
    const auto r = update(w.params, state, d, options);
    state = r.state;
    fnv.add(state);
    fnv.add(r.info.status);
    fnv.add(r.info.substeps);
    fnv.add(r.info.iterations);
    fnv.add(r.info.yield_ratio);
    if (options.tangent != TangentKind::none) fnv.add(r.tangent);
  }
  return fnv.h;
}
}  // namespace

int main() {
  std::vector<Workload> workloads;
  workloads.push_back(drained_triaxial());
  workloads.push_back(undrained_triaxial("UndrainedTriaxial_ToyouraDM04", "toyoura-dm04", false));
  workloads.push_back(undrained_triaxial("UndrainedTriaxial_ToyouraSf", "toyoura", true));
  workloads.push_back(cyclic_triaxial("CyclicTriaxial_ToyouraDM04", "toyoura-dm04", false));
  workloads.push_back(cyclic_triaxial("CyclicTriaxial_ToyouraSf", "toyoura", true));
  workloads.push_back(cyclic_dss("CyclicDSS_OttawaReference", false));
  workloads.push_back(cyclic_dss("CyclicDSS_OttawaSf", true));

  struct Case {
    const char* name;
    IntegrationOptions options;
  };
  IntegrationOptions midpoint3 = kCuttingPlane;
  midpoint3.substep_tolerance = 3e-3;
  midpoint3.kernel = PlasticKernel::midpoint;
  IntegrationOptions midpoint7 = midpoint3;
  midpoint7.substep_tolerance = 7e-3;
  IntegrationOptions tangent = kCuttingPlane;
  tangent.tangent = TangentKind::elastoplastic;
  const Case cases[] = {{"cutting_plane_1e-3", kCuttingPlane},
                        {"midpoint_3e-3", midpoint3},
                        {"midpoint_7e-3", midpoint7},
                        {"cutting_plane_1e-3_tangent", tangent}};
  for (const Workload& w : workloads) {
    for (const Case& c : cases) {
      std::printf("%-32s %-28s %zu %016llx\n", w.name, c.name, w.increments.size(),
                  static_cast<unsigned long long>(replay_hash(w, c.options)));
    }
  }
  return 0;
}
