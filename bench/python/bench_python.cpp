// The cost of the Python path over the C++ path on the material benchmark's DSS history
// (bench/material/workloads.hpp, CyclicDSS_OttawaReference: Ottawa F-65 reference model,
// σ'v0 102 kPa, e0 0.5836, CSR 0.174, Δγ = 1e-5), with the library's default integration
// options, in one process:
//   C++     the typed loop of bench_material: state = update(params, state, Δε, options)
//   Python  liquefy.Material("sanisand", preset="ottawa-f65", sf=False).drive(history, state)
//           called through the embedded interpreter: the history as an (N, 6) numpy array,
//           stresses written to an (N, 6) array (what a user gets back)
// Rounds alternate C++ and Python (so load from other processes hits both alike) and time
// each with the thread's CPU clock; printed: the median per increment of each and the ratio
// of the medians. Also: one m.update(...) call from a Python loop (what drive() avoids).
//
//   build/release/bench/python/bench_python [ROUNDS]        (default 7)

#include <pybind11/embed.h>
#include <pybind11/numpy.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "../material/workloads.hpp"

namespace py = pybind11;
using namespace liquefy;
using namespace liquefy::material;

namespace {

double thread_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  // `make bench` passes Google Benchmark's --benchmark_* options to every bench_*: ignored.
  int rounds = 7;
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] != '-') rounds = std::max(1, std::atoi(argv[i]));
  }
  const bench::Workload& w =
      bench::benchmark_workloads()[5].history();  // CyclicDSS_OttawaReference
  const IntegrationOptions options{};             // the library's defaults, as liquefy.Material's
  const auto n = w.increments.size();

  py::scoped_interpreter interpreter;
  py::module_::import("sys").attr("path").attr("insert")(0, LIQUEFY_PYTHON_DIR);
  py::module_ liquefy = py::module_::import("liquefy");
  py::object material =
      liquefy.attr("Material")("sanisand", py::arg("preset") = "ottawa-f65", py::arg("sf") = false);
  const Voigt6 sigma0 = tensor::to_voigt_stress(w.start.stress) / 1e3;
  py::array_t<double> sigma({6});
  for (int i = 0; i < 6; ++i) sigma.mutable_at(i) = sigma0(i);
  py::object start = material.attr("initial_state")(sigma, w.start.void_ratio);
  py::array_t<double> history({static_cast<py::ssize_t>(n), py::ssize_t{6}});
  for (std::size_t k = 0; k < n; ++k) {
    const Voigt6 v = tensor::to_voigt_engineering_strain(w.increments[k]);
    for (int i = 0; i < 6; ++i) history.mutable_at(static_cast<py::ssize_t>(k), i) = v(i);
  }

  std::vector<double> cpp_us, python_us;
  Sym3 cpp_final = Sym3::Zero();
  Voigt6 python_final = Voigt6::Zero();
  for (int r = 0; r < rounds; ++r) {
    double t0 = thread_seconds();
    SanisandState state = w.start;
    for (const Sym3& d : w.increments) state = update(w.params, state, d, options).state;
    cpp_us.push_back(1e6 * (thread_seconds() - t0) / static_cast<double>(n));
    cpp_final = state.stress;

    t0 = thread_seconds();
    py::dict out = material.attr("drive")(history, start);
    python_us.push_back(1e6 * (thread_seconds() - t0) / static_cast<double>(n));
    auto stresses = out["sigma"].cast<py::array_t<double>>();
    for (int i = 0; i < 6; ++i)
      python_final(i) = stresses.at(static_cast<py::ssize_t>(n - 1), i) * 1e3;
  }
  // The two paths must compute the same thing: the same final stress, bit for bit (kPa ↔ Pa
  // scaling aside, to the last digit).
  const double difference =
      (python_final - tensor::to_voigt_stress(cpp_final)).cwiseAbs().maxCoeff();

  // One update per Python call, on the first 20,000 increments.
  const std::size_t m = std::min<std::size_t>(n, 20000);
  py::object update = material.attr("update");
  py::list rows;
  for (std::size_t k = 0; k < m; ++k) rows.append(history[py::int_(k)]);
  double t0 = thread_seconds();
  py::object state = start;
  for (std::size_t k = 0; k < m; ++k) {
    py::tuple result = update(state, rows[k], py::arg("tangent") = false);
    state = result[0];
  }
  const double per_call_us = 1e6 * (thread_seconds() - t0) / static_cast<double>(m);

  std::printf(
      "DSS history (CyclicDSS_OttawaReference): %zu increments, %d rounds, thread CPU time\n", n,
      rounds);
  std::printf("C++ typed loop       : %.3f us per increment (median; min %.3f)\n", median(cpp_us),
              *std::min_element(cpp_us.begin(), cpp_us.end()));
  std::printf("Python Material.drive: %.3f us per increment (median; min %.3f)\n",
              median(python_us), *std::min_element(python_us.begin(), python_us.end()));
  std::printf("ratio Python / C++   : %.4f (overhead %.2f %%, target < 10 %%)\n",
              median(python_us) / median(cpp_us),
              100.0 * (median(python_us) / median(cpp_us) - 1.0));
  std::printf("final stress difference: %.3g Pa\n", difference);
  std::printf("Material.update from a Python loop: %.3f us per call (%zu calls)\n", per_call_us, m);
  return difference <= 1e-9 * tensor::to_voigt_stress(cpp_final).cwiseAbs().maxCoeff() ? 0 : 1;
}
