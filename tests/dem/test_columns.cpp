// The documented columns of dem.csv and half_cycles.csv: every column has a meaning, names are
// unique and follow the output convention (lower case, unit suffix, r_u / void_ratio).
// The writers take their header from these lists and reject a row of another length, so
// every DEM run in the suite checks that the documentation matches what is written.
#include <gtest/gtest.h>

#include <cctype>
#include <set>
#include <string>

#include "dem/measures.hpp"
#include "dem/run.hpp"

using namespace liquefy::dem;

namespace {

void expect_documented(const std::vector<liquefy::io::ColumnDoc>& columns) {
  std::set<std::string> seen;
  for (const auto& c : columns) {
    EXPECT_TRUE(seen.insert(c.name).second) << "duplicate column " << c.name;
    EXPECT_FALSE(c.description.empty()) << c.name;
    for (const char ch : c.name)
      EXPECT_TRUE(std::islower(static_cast<unsigned char>(ch)) ||
                  std::isdigit(static_cast<unsigned char>(ch)) || ch == '_')
          << c.name;
    EXPECT_NE(c.name, "ru");
    EXPECT_NE(c.name, "e");
  }
}

}  // namespace

TEST(DemColumns, EveryColumnIsDocumentedOnce) {
  expect_documented(series_column_docs());
  expect_documented(half_cycle_column_docs());
  EXPECT_EQ(series_column_docs().front().name, "time_s");
  // 22 stress/strain columns, 16 coordination/floater columns, 2 wall counts, the contact
  // histogram n_0..n_12, 25 fabric/energy/rate/geometry columns.
  EXPECT_EQ(series_column_docs().size(), 22u + 16u + 2u + (max_histogram_contacts + 1) + 25u);
  EXPECT_EQ(half_cycle_column_docs().size(), 7u);
}
