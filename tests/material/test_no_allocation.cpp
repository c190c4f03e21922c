// update() must not touch the heap (issue 3, performance): this test binary counts every
// global operator new and checks that none happens inside material updates.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "material/material.hpp"
#include "material/sanisand_table.hpp"
#include "triaxial_driver.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

// The replacement pair is malloc/free; GCC cannot see that through inlined `new T` and
// warns of a mismatch, wrongly.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::testing;

TEST(SanisandNoAllocation, UpdatesDoNotAllocate) {
  for (const char* preset : {"toyoura-dm04", "ottawa-f65"}) {
    const MaterialModel model = sanisand_from_table(preset);
    TriaxialStep step{initial_state(model, isotropic(100e3), 0.7), {}, 0, 0};
    const long before = g_allocations.load();
    for (int i = 0; i < 300; ++i) step = undrained_step(model, step, i < 150 ? 1e-4 : -1e-4);
    for (int i = 0; i < 50; ++i) step = drained_step(model, step, 1e-4, 100e3);
    const IntegrationOptions midpoint{.substep_tolerance = 3e-3, .kernel = PlasticKernel::midpoint};
    for (int i = 0; i < 50; ++i) step = drained_step(model, step, 1e-4, 100e3, midpoint);
    const IntegrationOptions step_doubling{.substepping = SubsteppingRule::error_controlled};
    for (int i = 0; i < 50; ++i) step = drained_step(model, step, 1e-4, 100e3, step_doubling);
    for (int i = 0; i < 100; ++i)
      step = undrained_step(model, step, i < 50 ? 1e-4 : -1e-4, step_doubling);
    const IntegrationOptions cutting_plane{.kernel = PlasticKernel::cutting_plane};
    for (int i = 0; i < 50; ++i) step = drained_step(model, step, 1e-4, 100e3, cutting_plane);
    (void)drift_correct(model, step.state, {});
    const long after = g_allocations.load();
    EXPECT_EQ(after - before, 0) << preset;
  }
  // The counter works: a vector allocates.
  const long before = g_allocations.load();
  std::vector<double> v(10);
  EXPECT_GT(g_allocations.load(), before);
}
