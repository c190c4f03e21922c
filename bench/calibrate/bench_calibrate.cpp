// One calibration evaluation with 1 and 2 threads (docs/calibrate.md: a second thread must
// never make an evaluation slower, also on a loaded machine). The evaluation is four SANISAND-Sf
// DSS runs of different lengths (Ottawa F-65, CSR 0.174, Δγ = 1e-4, until l = 0.45 with
// x = 4, 5, 6 and c_l = 100): the pool takes the longest first. Wall time (UseRealTime); the
// benchmarks are interleaved (random interleaving, on by default here) so a load change hits
// both. The ratio threads:2 / threads:1 is what docs/calibrate.md quotes.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "calibrate/evaluation.hpp"
#include "calibrate/spec.hpp"
#include "io/case_file.hpp"

namespace {

using namespace liquefy;

const char* kCase = R"(
[[parameter]]
key = "material.c_l"
min = 50
max = 400
start = 200
[[target]]
metric = "cycles_to_l"
l = 0.45
set = ["stage.0.strain_increment=1e-4"]
sweep = { "material.x" = [4, 5, 6] }
values = [4, 4, 4]
[target.case.material]
preset = "ottawa-f65"
[target.case.initial]
sigma_v0_kpa = 102
sigma_h0_kpa = 51
void_ratio = 0.5836
[[target.case.stage]]
type = "simple_shear"
csr = 0.174
max_cycles = 60
stop = { l = 0.45 }
[[target]]
metric = "cycles_to_l"
l = 0.45
set = ["stage.0.strain_increment=1e-4", "material.c_l=100"]
value = 8
[target.case.material]
preset = "ottawa-f65"
[target.case.initial]
sigma_v0_kpa = 102
sigma_h0_kpa = 51
void_ratio = 0.5836
[[target.case.stage]]
type = "simple_shear"
csr = 0.174
max_cycles = 60
stop = { l = 0.45 }
)";

void BM_Evaluation(benchmark::State& state) {
  io::CaseFile file = io::CaseFile::parse(kCase, "bench_calibrate", {});
  const calibrate::Spec spec = calibrate::read_spec(file);
  calibrate::Evaluator evaluator(spec, static_cast<unsigned>(state.range(0)));
  double objective = 0.0;
  for (auto _ : state) {
    const auto evaluations = evaluator.evaluate({{200.0}});
    objective = evaluations.front().objective;
    benchmark::DoNotOptimize(objective);
  }
  state.counters["runs"] = static_cast<double>(evaluator.runs_per_evaluation());
}
BENCHMARK(BM_Evaluation)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  std::string interleave = "--benchmark_enable_random_interleaving=true";
  args.insert(args.begin() + 1, interleave.data());
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
