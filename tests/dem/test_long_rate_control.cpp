// Long validation (make validate): rate control at the quasi-static bound I = 1e-4 against
// the source's constant 1 mm/s (I = 3e-5 at p0) on the 125-sphere CI sample at
// q_amp = 30 kPa, both to the first liquefaction (the CLI pair of docs/dem.md, Protocol 3).
//
// Asserted: issue 16's tolerance on the cycles to liquefaction (|dN_liq| <= 0.5; measured
// 11.5 against 12.0), the same stress path while the sample is far from liquefaction
// (N <= 1.5, within 2 kPa), the inertial number held at the target on every shearing row
// where the rate is inside its bounds, more than 2.5x less simulated time to N = 2, and both
// runs liquefying. The agreement is with the source's protocol, not a proof that either run
// is rate-independent: halving the constant rate to 0.5 mm/s moves N_liq to 14.5 on this
// sample (docs/dem.md, Protocol 3, gives the table).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "dem/case_reader.hpp"
#include "dem/run.hpp"
#include "io/case_file.hpp"

using namespace liquefy::dem;
namespace fs = std::filesystem;

namespace {

// The CLI pair of docs/dem.md exactly: examples/dem/00-ci-small.toml read by the case
// reader with the same overrides as `liquefy dem ... --set ...`.
RunConfig ci_sample(const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"protocol.q_amp_kpa=30",
                                   "protocol.max_cycles=400",
                                   "protocol.max_liquefactions=1",
                                   "protocol.v_z_m_per_s=0.001",
                                   "output.record_interval_s=2e-4",
                                   "output.vtk=false",
                                   "engine.threads=1"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  liquefy::io::CaseFile file = liquefy::io::CaseFile::load(
      fs::path(LIQUEFY_EXAMPLES_DIR) / "dem" / "00-ci-small.toml", sets);
  return read_run_config(file.root());
}

struct Series {
  std::vector<double> time_s, cycles, p_kpa, v_z, inertial_number;
};

Series shear_series(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::size_t> column;
  {
    std::stringstream ss(line);
    std::size_t k = 0;
    for (std::string name; std::getline(ss, name, ',');) column[name] = k++;
  }
  Series s;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');)
      v.push_back(std::strtod(cell.c_str(), nullptr));
    if (v[column.at("phase")] < 2.0) continue;
    if (v[column.at("phase")] > 2.0) break;  // done: the walls stand still
    s.time_s.push_back(v[column.at("time_s")]);
    s.cycles.push_back(v[column.at("cycles")]);
    s.p_kpa.push_back(v[column.at("p_kpa")]);
    s.v_z.push_back(v[column.at("v_z_m_per_s")]);
    s.inertial_number.push_back(v[column.at("inertial_number")]);
  }
  return s;
}

// A column at continuous cycle count n (cycles never decreases), linear between rows.
double at_cycles(const Series& s, const std::vector<double>& column, double n) {
  const auto it = std::lower_bound(s.cycles.begin(), s.cycles.end(), n);
  if (it == s.cycles.begin()) return column.front();
  if (it == s.cycles.end()) return column.back();
  const std::size_t k = static_cast<std::size_t>(it - s.cycles.begin());
  const double t = (n - s.cycles[k - 1]) / std::max(s.cycles[k] - s.cycles[k - 1], 1e-300);
  return column[k - 1] + t * (column[k] - column[k - 1]);
}

}  // namespace

TEST(LongDem, RateControlHoldsTheInertialNumberAndTheEarlyStressPath) {
  const fs::path dir = fs::temp_directory_path() / "liquefy_long_rate_control";
  fs::remove_all(dir);
  const double target = 1e-4;
  const RunConfig constant = ci_sample({});
  const RunConfig controlled =
      ci_sample({"protocol.rate_control=true", "protocol.target_inertial_number=1e-4",
                 "protocol.v_z_min_m_per_s=1e-5"});
  const RunSummary a = run(constant, dir / "constant", true);
  const RunSummary b = run(controlled, dir / "controlled", true);
  ASSERT_EQ(a.quantities.count("cycles_to_liquefaction"), 1u) << "constant rate liquefies";
  ASSERT_EQ(b.quantities.count("cycles_to_liquefaction"), 1u) << "rate control liquefies";
  const double n_a = a.quantities.at("cycles_to_liquefaction"),
               n_b = b.quantities.at("cycles_to_liquefaction");
  const Series sa = shear_series(dir / "constant" / "dem.csv"),
               sb = shear_series(dir / "controlled" / "dem.csv");
  ASSERT_GT(sa.cycles.size(), 10u);
  ASSERT_GT(sb.cycles.size(), 10u);

  // The inertial number is held at the target wherever the rate is inside its bounds.
  // (The rate is set from the detection stress at each update, the row's I from the row's
  // contact stress: they differ by what p moves between the two.)
  std::size_t held = 0;
  double worst_i = 0.0;
  for (std::size_t k = 0; k < sb.cycles.size(); ++k) {
    const double v = sb.v_z[k];
    if (!(v > controlled.protocol.v_z_min * 1.001 && v < controlled.protocol.v_z_max * 0.999))
      continue;
    ++held;
    worst_i = std::max(worst_i, std::fabs(sb.inertial_number[k] / target - 1.0));
  }
  EXPECT_GT(held, sb.cycles.size() / 2) << "the rate is inside its bounds on most rows";
  EXPECT_LE(worst_i, 0.01) << "I within 1 % of the target on every row inside the bounds";

  // The same path while both samples are far from liquefaction.
  const double early = 1.5;
  double worst_p = 0.0;
  for (double n = 0.0; n <= early; n += 0.01)
    worst_p = std::max(worst_p, std::fabs(at_cycles(sa, sa.p_kpa, n) - at_cycles(sb, sb.p_kpa, n)));
  EXPECT_LE(worst_p, 2.0) << "p(N) within 2 kPa for N <= 1.5";

  // Speed-up: simulated shearing time (the same dt: the same steps) to N = 2.
  const double speed_up = (at_cycles(sa, sa.time_s, 2.0) - sa.time_s.front()) /
                          (at_cycles(sb, sb.time_s, 2.0) - sb.time_s.front());
  EXPECT_GT(speed_up, 2.5) << "rate control reaches N = 2 at least 2.5x sooner";

  const double steps_a = a.quantities.at("steps") - a.quantities.at("prepared.steps");
  const double steps_b = b.quantities.at("steps") - b.quantities.at("prepared.steps");
  std::printf(
      "rate control at I = %.0e: I within %.2g %% of the target on %zu of %zu shearing rows; "
      "max |dp| %.3g kPa for N <= %.1f; speed-up to N = 2: %.2fx; N_liq constant %.1f, "
      "controlled %.1f; shearing steps to liquefaction %.4g vs %.4g (%.2fx)\n",
      target, 100.0 * worst_i, held, sb.cycles.size(), worst_p, early, speed_up, n_a, n_b, steps_a,
      steps_b, steps_a / steps_b);
  EXPECT_LE(std::fabs(n_a - n_b), 0.5) << "issue 16: cycles to liquefaction within half a cycle";
  fs::remove_all(dir);
}
