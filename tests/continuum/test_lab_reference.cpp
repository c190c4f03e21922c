// The reference curves of the single-zone examples (examples/continuum/08*) come from the
// element laboratory. This test reruns the lab cases under examples/continuum/reference/,
// trims and renames their results the same way, and requires the committed CSVs to equal
// them, so a reference cannot drift from the lab (a model or driver change shows up here
// first, with the file to regenerate).
//
// Regenerate after an intended change:
//   LIQUEFY_WRITE_REFERENCE=1 build/<dir>/tests/continuum/test_continuum
//   --gtest_filter='LabReference.*'
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/case_file.hpp"
#include "io/check.hpp"
#include "lab/case.hpp"
#include "lab/output.hpp"

namespace fs = std::filesystem;
using namespace liquefy;

namespace {

fs::path source_dir() {
  const char* dir = std::getenv("LIQUEFY_SOURCE_DIR");
  return dir != nullptr ? fs::path(dir) : fs::current_path();
}

/// One reference column: the slope recorder's name, the lab column and the factor between
/// them. The slope's stresses are compression positive like the lab's, its strains are the
/// solver's (tension positive): node uz = −ε_zz H (H = 1 m), zone ε_v and γ_xz change sign.
struct Column {
  std::string name;
  std::string lab;
  double factor = 1.0;
};

/// The continuum examples step Δε = 1e-5 every Δt = 1e-4 s, the lab cases 1e-5 per step.
/// Central differences strain a zone in step n with the velocities of the half step before
/// (v^{n-1/2}; v^{-1/2} = 0), so the zone holds the lab's step-k strain at t = (k + 1) Δt.
/// That clock lets the examples compare whole cyclic histories over time (past the
/// reversals, where stress is not a function of strain).
constexpr double kZoneTimestep = 1e-4;

fs::path run_lab(const std::string& case_name) {
  const fs::path case_path = source_dir() / "examples/continuum/reference" / case_name;
  io::CaseFile file = io::CaseFile::load(case_path, {});
  io::TableReader root = file.root();
  const lab::LabCase lab_case = lab::read_lab_case(root);
  const fs::path out =
      fs::temp_directory_path() / fmt::format("liquefy_lab_reference_{}", case_name);
  fs::remove_all(out);
  lab::run_case(lab_case, out, {});
  return out / "results.csv";
}

std::string reference_text(const std::string& case_name, const std::vector<Column>& columns) {
  const io::CsvColumns lab = io::read_csv(run_lab(case_name));
  std::string text = fmt::format(
      "# Element-laboratory curve for the single-zone example: `liquefy lab` on reference/{}\n"
      "# (lab::run_case), columns renamed to the slope recorders' names; time_s = (lab step + 1) x "
      "{} s,\n"
      "# the zone's time at the same strain (its strain lags the prescribed velocity by one "
      "step).\n"
      "# Written and checked by the gtest LabReference.* "
      "(tests/continuum/test_lab_reference.cpp):\n"
      "# LIQUEFY_WRITE_REFERENCE=1 test_continuum --gtest_filter='LabReference.*'\n",
      case_name, kZoneTimestep);
  text += "time_s";
  for (const Column& c : columns) text += "," + c.name;
  text += "\n";
  const std::vector<double>& step = lab.columns.at("step");
  for (std::size_t i = 0; i < lab.rows(); ++i) {
    text += fmt::format("{:.10g}", (step[i] + 1) * kZoneTimestep);
    for (const Column& c : columns)
      text += fmt::format(",{:.10g}", c.factor * lab.columns.at(c.lab)[i]);
    text += "\n";
  }
  return text;
}

/// Regenerates the reference and compares it with the committed file value by value (to
/// 1e-9 of each column's largest magnitude: the lab is deterministic, but the CI and release
/// builds may round differently in the last digits).
void check_reference(const std::string& case_name, const std::string& csv_name,
                     const std::vector<Column>& columns) {
  const std::string text = reference_text(case_name, columns);
  const fs::path committed = source_dir() / "examples/continuum/reference" / csv_name;
  if (std::getenv("LIQUEFY_WRITE_REFERENCE") != nullptr) {
    std::ofstream(committed) << text;
  }
  const fs::path fresh = fs::temp_directory_path() / ("liquefy_lab_reference_" + csv_name);
  std::ofstream(fresh) << text;
  const io::CsvColumns want = io::read_csv(fresh);
  const io::CsvColumns have = io::read_csv(committed);
  ASSERT_EQ(have.names, want.names) << committed;
  ASSERT_EQ(have.rows(), want.rows())
      << committed << " has another number of rows than the lab gives";
  for (const std::string& name : want.names) {
    const std::vector<double>& w = want.columns.at(name);
    const std::vector<double>& h = have.columns.at(name);
    double scale = 0;
    for (double v : w) scale = std::max(scale, std::abs(v));
    for (std::size_t i = 0; i < w.size(); ++i) {
      ASSERT_NEAR(h[i], w[i], 1e-9 * scale + 1e-300)
          << committed << " column " << name << " row " << i + 1
          << " drifted from the lab; regenerate with LIQUEFY_WRITE_REFERENCE=1";
    }
  }
}

}  // namespace

TEST(LabReference, PlaneStrain) {
  check_reference("08a-plane-strain-lab.toml", "08a-plane-strain.csv",
                  {{"top.uz_m", "eps_zz", -1.0},
                   {"zone.sig_xx_kpa", "sig_xx_kpa"},
                   {"zone.sig_yy_kpa", "sig_yy_kpa"},
                   {"zone.sig_zz_kpa", "sig_zz_kpa"},
                   {"zone.eps_v", "eps_v"}});
}

TEST(LabReference, SimpleShear) {
  check_reference("08b-simple-shear-lab.toml", "08b-simple-shear.csv",
                  {{"zone.gamma_xz", "gamma_xz"},
                   {"zone.tau_xz_kpa", "tau_xz_kpa"},
                   {"zone.sig_zz_kpa", "sig_zz_kpa"}});
}

TEST(LabReference, CyclicSimpleShearSf) {
  check_reference("08c-cyclic-sf-lab.toml", "08c-cyclic-sf.csv",
                  {{"zone.gamma_xz", "gamma_xz"},
                   {"zone.tau_xz_kpa", "tau_xz_kpa"},
                   {"zone.sig_zz_kpa", "sig_zz_kpa"},
                   {"zone.l", "l"}});
}
