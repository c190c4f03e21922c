// bench_dem: particle-steps per second of the stepping loop on the dense 4913-sphere jammed
// packing (issue parameters), for 1 and 2 threads, and its scaling with N at fixed density.
//   bench_dem                                  all default benchmarks
//   bench_dem --benchmark_filter=Dense         the headline numbers
//   bench_dem --benchmark_filter=Scaling       N = 4913, 39304, 132651 on 1 and 2 threads
//   LIQUEFY_BENCH_1E6=1 bench_dem --benchmark_filter=Scaling   adds 10^6 spheres (100 steps, ~2 GB)
//   LIQUEFY_PAIR_KERNEL=scalar|avx2|avx512 bench_dem ...      one contact kernel (default: widest)
// The packing is cached in $LIQUEFY_BENCH_DIR (default build/<preset>/bench/dem/data).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "dense_packing.hpp"

using namespace liquefy::dem;

namespace {
std::filesystem::path data_dir() {
  if (const char* d = std::getenv("LIQUEFY_BENCH_DIR")) return d;
  return std::filesystem::path(LIQUEFY_DEM_BENCH_DATA);
}
const bench::Packing& packing() {
  static const bench::Packing p = bench::dense_packing(data_dir());
  return p;
}

void step_loop(benchmark::State& state, const bench::Packing& p, int threads) {
  Simulation sim = bench::benchmark_simulation(p, threads);
  if (const char* k = std::getenv("LIQUEFY_PAIR_KERNEL")) {
    for (const PairKernel kernel : {PairKernel::scalar, PairKernel::avx2, PairKernel::avx512})
      if (std::string(k) == pair_kernel_name(kernel)) sim.set_pair_kernel(kernel);
  }
  state.SetLabel(pair_kernel_name(sim.pair_kernel()));
  for (int s = 0; s < 20; ++s) sim.step();  // warm caches and the pair list
  const std::uint64_t rebuilds = sim.rebuilds;
  for (auto _ : state) sim.step();
  const double n = static_cast<double>(sim.particles.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * sim.particles.size()));
  state.counters["particles"] = n;
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(n * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["contacts_per_particle"] = 2.0 * static_cast<double>(sim.contact_count()) / n;
  state.counters["contacts"] = static_cast<double>(sim.contact_count());
  double solid = 0.0;
  for (const double r : sim.particles.radius) solid += 4.0 / 3.0 * M_PI * r * r * r;
  state.counters["solid_fraction"] = solid / sim.box_volume();
  state.counters["rebuilds"] = static_cast<double>(sim.rebuilds - rebuilds);
  state.counters["listed_pairs"] = static_cast<double>(sim.pairs().size());
}

void BM_Dense4913(benchmark::State& state) {
  step_loop(state, packing(), static_cast<int>(state.range(0)));
}
BENCHMARK(BM_Dense4913)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime()
    ->MinTime(3.0);

// N = 4913 * copies^3 at the same density (copies side by side, the inner walls removed):
// 4913, 39304, 132651 (~1e5); 1061208 (~1e6) on request. 1 and 2 threads each.
void BM_Scaling(benchmark::State& state) {
  const bench::Packing p = bench::tiled(packing(), static_cast<int>(state.range(0)));
  step_loop(state, p, static_cast<int>(state.range(1)));
}
BENCHMARK(BM_Scaling)
    ->ArgsProduct({{1, 2, 3}, {1, 2}})
    ->ArgNames({"copies", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);
}  // namespace

int main(int argc, char** argv) {
  // 10^6 spheres (~1 GB, a minute of setup) only on request: LIQUEFY_BENCH_1E6=1.
  if (const char* big = std::getenv("LIQUEFY_BENCH_1E6"); big && std::string(big) == "1")
    for (const int threads : {1, 2})
      benchmark::RegisterBenchmark(
          ("BM_Scaling/copies:6/threads:" + std::to_string(threads)).c_str(),
          [threads](benchmark::State& state) {
            step_loop(state, bench::tiled(packing(), 6), threads);
          })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->Iterations(100);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
