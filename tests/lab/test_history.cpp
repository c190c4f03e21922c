// Imposed histories (`type = "history"`): closed forms on linear elasticity, linear
// interpolation landing on every row, a recorded standard test replayed to round-off, and
// bad tables named by file, row and key.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/case_file.hpp"
#include "lab/case.hpp"
#include "lab/output.hpp"
#include "lab/protocol.hpp"

namespace liquefy::lab {
namespace {

namespace fs = std::filesystem;

constexpr double kBulk = 80e6, kShear = 45e6;

const std::string kElastic = R"(
[material]
model = "linear_elastic"
bulk_modulus_mpa = 80
shear_modulus_mpa = 45
[initial]
p0_kpa = 100
void_ratio = 0.6
)";

const std::string kOttawaSf = R"(
[material]
preset = "ottawa-f65"
sf = true
[initial]
sigma_v0_kpa = 102
sigma_h0_kpa = 51
void_ratio = 0.5836
)";

class History : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           fmt::format("liquefy_test_history_{}_{}", ::getpid(),
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  /// The case text parsed as a file in the test folder (so `file = "h.csv"` resolves there).
  LabCase parse(const std::string& text) const {
    io::CaseFile file = io::CaseFile::load(write("case.toml", text), {});
    auto root = file.root();
    LabCase c = read_lab_case(root);
    root.finish();
    return c;
  }
  Error input_failure(const std::string& text) const {
    try {
      (void)parse(text);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
      return e;
    }
    ADD_FAILURE() << "accepted:\n" << text;
    return Error(ErrorKind::internal, "accepted");
  }
  static std::vector<StepRecord> run(const LabCase& c) {
    std::vector<StepRecord> records;
    RunHooks hooks;
    hooks.on_step = [&records](const StepRecord& r) { records.push_back(r); };
    (void)run_test(c.test, hooks);
    return records;
  }

  fs::path dir_;
};

TEST_F(History, StressColumnGivesTheElasticClosedForm) {
  write("h.csv", "time,sig_zz_kpa\n0,0\n1,30\n");
  const auto records = run(parse(kElastic + R"(
[[stage]]
type = "history"
file = "h.csv"
substeps = 10
)"));
  ASSERT_EQ(records.size(), 11u);  // step 0 and ten interpolated steps
  const double young = 9.0 * kBulk * kShear / (3.0 * kBulk + kShear);
  const double nu = (3.0 * kBulk - 2.0 * kShear) / (2.0 * (3.0 * kBulk + kShear));
  for (std::size_t k = 1; k < records.size(); ++k) {
    const double sigma = 30e3 * static_cast<double>(k) / 10.0;  // linear between the rows
    const StepRecord& r = records[k];
    EXPECT_NEAR(r.stress(2), 100e3 + sigma, 1e-6);
    EXPECT_NEAR(r.stress(0), 100e3, 1e-6);  // absent normal components: stress held
    EXPECT_NEAR(r.strain(2), sigma / young, 1e-12);
    EXPECT_NEAR(r.strain(0), -nu * sigma / young, 1e-12);
    EXPECT_NEAR(r.strain(5), 0.0, 1e-15);  // absent shear components: strain held
  }
}

TEST_F(History, MixedControlPerColumnAndRowsLandExactly) {
  // ε_zz prescribed and τ_xz prescribed in the same table; three rows, a reversal of τ.
  write("h.csv", "step,eps_zz,tau_xz_kpa\n0,0,0\n2,1e-4,20\n3,2e-4,-10\n");
  const LabCase c = parse(kElastic + R"(
[[stage]]
type = "history"
file = "h.csv"
time = "step"
time_increment = 0.5
hold_strain = ["xx", "yy"]
)");
  const auto records = run(c);
  // ⌈2 / 0.5⌉ = 4 steps over the first interval, ⌈1 / 0.5⌉ = 2 over the second.
  ASSERT_EQ(records.size(), 7u);
  EXPECT_DOUBLE_EQ(records[4].strain(2), 1e-4);
  EXPECT_NEAR(records[4].stress(5), 20e3, 1e-6);
  EXPECT_DOUBLE_EQ(records[6].strain(2), 2e-4);
  EXPECT_NEAR(records[6].stress(5), -10e3, 1e-6);
  EXPECT_NEAR(records[6].strain(5), -10e3 / kShear, 1e-12);  // γ = τ / G
  // Oedometric ε_zz with ε_xx = ε_yy = 0: Δσ_zz = (K + 4G/3) ε_zz.
  EXPECT_NEAR(records[6].stress(2) - 100e3, (kBulk + 4.0 * kShear / 3.0) * 2e-4, 1e-5);
  EXPECT_NEAR(records[2].strain(2), 0.5e-4, 1e-18);  // interpolated halfway along row 0 → 1
}

TEST_F(History, ReplayOfARecordedUndrainedDssMatchesToRoundOff) {
  // Record a standard test (reversals landing on τ = ±CSR σ'v0 with fractional steps), write its
  // shear strain at full precision and replay it as a history of γ_xz with the other strains
  // held: the same increments, so the same states to round-off. With the library's low-stress
  // cut-off (1e-4): the preset's 0.02 holds p' at p_min = 2.03 kPa for many steps after
  // liquefaction, where round-off decides whether a trial is cut, and l then ends 6e-5 apart
  // after these 3 cycles (measured) — a property of the cut-off, not of the replay.
  const std::string kLibraryCutoff = "[integration]\nlow_stress_ratio = 1e-4\n";
  const LabCase standard = parse(kOttawaSf + kLibraryCutoff + R"(
[[stage]]
type = "simple_shear"
strain_increment = 1e-4
csr = 0.2
max_cycles = 3
)");
  const auto recorded = run(standard);
  ASSERT_GT(recorded.size(), 100u);
  std::string csv = "time,gamma_xz\n";
  for (const StepRecord& r : recorded) csv += fmt::format("{},{:.17g}\n", r.step, r.strain(5));
  write("dss.csv", csv);
  const auto replayed = run(parse(kOttawaSf + kLibraryCutoff + R"(
[[stage]]
type = "history"
file = "dss.csv"
hold_strain = ["xx", "yy", "zz"]
)"));
  ASSERT_EQ(replayed.size(), recorded.size());
  // The increments of the replay are differences of the recorded totals, equal to the
  // original increments to the last bit of the totals (≈ 1e-14 relative): the states agree to
  // round-off (measured ≤ 7e-9 Pa) until p' approaches zero; at p' ≈ 0.18 kPa after
  // liquefaction the round-off flips a discrete choice of the integrator (sub-increment
  // count) and the replay differs by up to 0.24 Pa (3.6e-6 p'0), then stays within it.
  const double p0 = recorded.front().stress.head<3>().mean();
  double before_apex = 0.0, largest = 0.0;
  bool near_apex = false;
  for (std::size_t k = 0; k < recorded.size(); ++k) {
    const double d = (replayed[k].stress - recorded[k].stress).cwiseAbs().maxCoeff();
    near_apex = near_apex || recorded[k].stress.head<3>().mean() < 1e3;
    if (!near_apex) before_apex = std::max(before_apex, d);
    largest = std::max(largest, d);
    EXPECT_NEAR(replayed[k].strain(5), recorded[k].strain(5), 1e-15);
  }
  EXPECT_TRUE(near_apex) << "the test is meant to pass through liquefaction";
  EXPECT_LT(before_apex, 1e-6) << "largest stress difference [Pa] before p' < 1 kPa";
  EXPECT_LT(largest, 1e-5 * p0) << "largest stress difference [Pa] over " << recorded.size()
                                << " steps";
  EXPECT_NEAR(replayed.back().l, recorded.back().l, 1e-6);
}

TEST_F(History, ReplayOfADrainedTriaxialMatchesWithinTheSolverTolerance) {
  const LabCase standard = parse(kOttawaSf + R"(
[[stage]]
type = "triaxial"
strain_increment = 1e-4
target_axial_strain = 0.02
)");
  const auto recorded = run(standard);
  std::string csv = "time,eps_zz\n";
  for (const StepRecord& r : recorded) csv += fmt::format("{},{:.17g}\n", r.step, r.strain(2));
  write("tx.csv", csv);
  const auto replayed = run(parse(kOttawaSf + R"(
[[stage]]
type = "history"
file = "tx.csv"
)"));
  ASSERT_EQ(replayed.size(), recorded.size());
  for (std::size_t k = 0; k < recorded.size(); ++k) {
    // Both aim at σ'_xx held within the lab's stated tolerance, 1e-6 max(p', 1 kPa).
    const double tolerance = 2e-6 * recorded[k].stress.head<3>().mean();
    ASSERT_NEAR(replayed[k].stress(2), recorded[k].stress(2), tolerance) << "step " << k;
    ASSERT_NEAR(replayed[k].stress(0), recorded[k].stress(0), tolerance) << "step " << k;
  }
}

TEST_F(History, BadTablesNameTheFileRowAndKey) {
  const std::string stage = "\n[[stage]]\ntype = \"history\"\nfile = \"h.csv\"\n";
  write("h.csv", "time,eps_zz,sig_zz_kpa\n0,0,0\n1,1e-3,10\n");
  Error e = input_failure(kElastic + stage);
  EXPECT_EQ(e.context().key, "stage.0.file");
  EXPECT_NE(e.message().find("imposed twice"), std::string::npos) << e.what();

  write("h.csv", "time,eps_zz\n0,0\n1,1e-3\n1,2e-3\n");
  e = input_failure(kElastic + stage);
  EXPECT_EQ(e.context().key, "stage.0.file.time");
  EXPECT_EQ(e.context().line, 4);

  write("h.csv", "time,eps_zz\n0,0\n1,abc\n");
  e = input_failure(kElastic + stage);
  EXPECT_EQ(e.context().line, 3);
  EXPECT_EQ(e.context().value, "abc");

  write("h.csv", "time,eps_zz\n0,0\n");
  EXPECT_NE(input_failure(kElastic + stage).message().find("at least two rows"), std::string::npos);

  write("h.csv", "time,eps_zz\n0,0\n1,1e-3\n");
  e = input_failure(kElastic + stage + "hold_strain = [\"zz\"]\n");
  EXPECT_EQ(e.context().key, "stage.0.hold_strain");
  // Undrained with three normal components free and one constraint.
  write("g.csv", "time,gamma_xz\n0,0\n1,1e-3\n");
  e = input_failure(
      kElastic + "\n[[stage]]\ntype = \"history\"\nfile = \"g.csv\"\ndrainage = \"undrained\"\n");
  EXPECT_EQ(e.context().key, "stage.0.drainage");
  e = input_failure(kElastic + "\n[[stage]]\ntype = \"history\"\nfile = \"missing.csv\"\n");
  EXPECT_EQ(e.context().key, "stage.0.file");
  e = input_failure(kElastic +
                    "\n[[stage]]\ntype = \"history\"\nfile = \"h.csv\"\ncolumns = [\"eps_q\"]\n");
  EXPECT_EQ(e.context().key, "stage.0.file.columns");
}

TEST_F(History, UndrainedTriaxialHistoryKeepsTheVolume) {
  // ε_zz there and back with Δεv = 0 and equal lateral strains: the undrained triaxial's
  // conditions, the absent normal components free for the two constraints.
  write("h.csv", "time,eps_zz\n0,0\n1,2e-3\n2,-1e-3\n");
  const auto records = run(parse(kOttawaSf + R"(
[[stage]]
type = "history"
file = "h.csv"
drainage = "undrained"
equal_lateral = true
substeps = 20
)"));
  ASSERT_EQ(records.size(), 41u);
  const double p0 = records.front().stress.head<3>().mean();
  for (const StepRecord& r : records) {
    EXPECT_NEAR(r.strain.head<3>().sum(), 0.0, 1e-15);
    EXPECT_NEAR(r.strain(0), r.strain(1), 1e-15);
    EXPECT_NEAR(r.ru, (p0 - r.stress.head<3>().mean()) / p0, 1e-12);  // undrained: Δu / p'0
  }
  EXPECT_DOUBLE_EQ(records[20].strain(2), 2e-3);
  EXPECT_DOUBLE_EQ(records[40].strain(2), -1e-3);
}

}  // namespace
}  // namespace liquefy::lab
