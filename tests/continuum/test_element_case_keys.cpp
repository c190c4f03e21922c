// Case keys behind the single-zone and footing examples (08*, 09): a homogeneous initial
// stress, a piecewise-linear velocity table and the resultant reaction of a node group.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>

#include "continuum/slope_case.hpp"
#include "core/error.hpp"

using namespace liquefy;

namespace {
// An elastic zone, 1 m × 1 m, compressed oedometrically from an anisotropic initial stress:
// base fixed, sides on rollers, top pushed down by the velocity table.
const char* kZone = R"(
gravity = 0.0
[mesh]
x_max = 1.0
zones_wide = 1
[[mesh.layer]]
name = "soil"
top_z = [1.0]
zones_high = 1
[[material]]
name = "soil"
model = "linear_elastic"
bulk_modulus_mpa = 40.0
shear_modulus_mpa = 20.0
density = 20
void_ratio = 0.6
initial_stress_kpa = [30.0, 40.0, 100.0]
[[motion]]
name = "push"
kind = "velocity_table"
time_s = [0.0, 0.01, 1.0]
velocity_m_s = [0.0, 0.01, 0.01]
[[recorder]]
name = "zone"
at = "zone"
x = 0.5
z = 0.5
[[recorder]]
name = "top"
at = "group"
group = "surface"
[[stage]]
mode = "dynamic"
duration_s = 0.2
timestep_s = 1e-4
[[stage.fix]]
group = "base"
axis = "both"
[[stage.fix]]
group = "left"
axis = "x"
[[stage.fix]]
group = "right"
axis = "x"
[[stage.velocity]]
group = "surface"
axis = "z"
motion = "push"
scale = -1.0
)";

std::filesystem::path fresh_dir(const std::string& name) {
  // ctest runs the tests of this file as parallel processes: the pid keeps their folders apart.
  auto dir = std::filesystem::temp_directory_path() /
             ("liquefy_element_keys_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::map<std::string, double> run(const std::vector<std::string>& overrides) {
  io::CaseFile file = io::CaseFile::parse(kZone, "zone.toml", overrides);
  io::TableReader root = file.root();
  return continuum::run_slope_case(root, fresh_dir("run"), true).quantities;
}

std::string input_error_key(const std::vector<std::string>& overrides) {
  try {
    run(overrides);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
    return e.context().key;
  }
  ADD_FAILURE() << "no error";
  return {};
}
}  // namespace

TEST(ElementCaseKeys, InitialStressVelocityTableAndGroupReaction) {
  const auto q = run({});
  // The velocity ramps to 0.01 m/s over 0.01 s, then holds: settlement 0.01 (0.2 − 0.005).
  const double settlement = 0.01 * (0.2 - 0.005);
  EXPECT_NEAR(q.at("top.uz_m.final"), -settlement, 1e-4 * settlement);
  // Oedometric loading from the given initial stress: Δσ_zz = M ε, Δσ_xx = Δσ_yy = λ ε.
  const double k = 40e3, g = 20e3;  // kPa
  const double m = k + 4 * g / 3, lambda = k - 2 * g / 3;
  // The zone's strain lags the top node by one step (central differences).
  const double strain = settlement - 0.01 * 1e-4;
  EXPECT_NEAR(q.at("zone.sig_zz_kpa.final"), 100 + m * strain, 1e-3 * m * strain);
  EXPECT_NEAR(q.at("zone.sig_xx_kpa.final"), 30 + lambda * strain, 1e-3 * lambda * strain);
  EXPECT_NEAR(q.at("zone.sig_yy_kpa.final"), 40 + lambda * strain, 1e-3 * lambda * strain);
  // The reaction on the pushed top balances σ_zz over its 1 m² (it acts upward on the
  // soil's boundary nodes as the negative of the zone forces there).
  EXPECT_NEAR(std::abs(q.at("top.fz_kn.final")), q.at("zone.sig_zz_kpa.final"),
              0.01 * q.at("zone.sig_zz_kpa.final"));
  EXPECT_NEAR(q.at("top.fx_kn.final"), 0.0, 1e-9);
}

TEST(ElementCaseKeys, BadInputNamesTheKey) {
  EXPECT_EQ(input_error_key({"material.0.initial_stress_kpa=[1.0, 2.0]"}),
            "material.0.initial_stress_kpa");
  EXPECT_EQ(input_error_key({"motion.0.time_s=[0.0, 0.5, 0.5]"}), "motion.0.time_s");
  EXPECT_EQ(input_error_key({"motion.0.velocity_m_s=[0.0, 1.0]"}), "motion.0.velocity_m_s");
  EXPECT_EQ(input_error_key({"recorder.1.group=\"nowhere\""}), "recorder.1.group");
}
