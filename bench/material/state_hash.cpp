// Bitwise fingerprint of the SANISAND update on the workloads of bench_material: every state
// (all bytes), the status, sub-increment and iteration counts and, where requested, the
// tangent of every increment are hashed (FNV-1a) along the replay. An optimisation of the
// kernel that claims to leave results unchanged must leave every line of this output unchanged.
// The histories are recorded with explicit options (not the defaults, which may change) so the
// fingerprint depends only on the kernel.
//
//   build/release/bench/material/state_hash > before.txt   (then after; diff the two)
//
// Compare two builds of this same source only: the fingerprint of the very same histories was
// seen to change with how the executable is linked (this file when it linked liquefy::material
// alone printed other hashes than an ad-hoc build against the same library; not explained yet).

#include <cstdint>
#include <cstdio>

#include "io/binary.hpp"
#include "workloads.hpp"

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::bench;

namespace {
struct Fingerprint {
  std::uint64_t h = io::fnv1a(nullptr, 0);
  template <class T>
  void add(const T& value) {
    h = io::fnv1a(reinterpret_cast<const char*>(&value), sizeof(T), h);
  }
};

std::uint64_t replay_hash(const Workload& w, const IntegrationOptions& options) {
  Fingerprint fnv;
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
  struct Case {
    const char* name;
    IntegrationOptions options;
  };
  IntegrationOptions midpoint3 = kCuttingPlane;
  midpoint3.substep_tolerance = 3e-3;
  midpoint3.kernel = PlasticKernel::midpoint;
  IntegrationOptions midpoint7 = midpoint3;
  midpoint7.substep_tolerance = 7e-3;
  const Case cases[] = {{"cutting_plane_1e-3", kCuttingPlane},
                        {"midpoint_3e-3", midpoint3},
                        {"midpoint_7e-3", midpoint7},
                        {"cutting_plane_1e-3_tangent", with_tangent(kCuttingPlane)}};
  for (const NamedWorkload& workload : issue_workloads()) {
    const Workload& w = workload.history();
    for (const Case& c : cases) {
      std::printf("%-32s %-28s %zu %016llx\n", workload.name, c.name, w.increments.size(),
                  static_cast<unsigned long long>(replay_hash(w, c.options)));
    }
  }
  return 0;
}
