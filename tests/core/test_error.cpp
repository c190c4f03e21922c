#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"

using namespace liquefy;

TEST(Error, MessageNamesFileLineKeyValueAndRange) {
  const Error e = input_error("Poisson's ratio out of range", {.file = "case.toml",
                                                               .line = 12,
                                                               .column = 5,
                                                               .key = "material.nu",
                                                               .value = "0.6",
                                                               .allowed = "[0, 0.5)"});
  EXPECT_STREQ(e.what(),
               "case.toml:12:5: key 'material.nu' = 0.6: Poisson's ratio out of range "
               "(allowed: [0, 0.5))");
  EXPECT_EQ(e.kind(), ErrorKind::input);
  EXPECT_EQ(exit_code(e.kind()), 2);
  EXPECT_EQ(exit_code(ErrorKind::numerical), 1);
}

TEST(Error, WithContextFillsOnlyMissingFields) {
  const Error inner = input_error("must be positive", {.key = "G0", .value = "-1"});
  const Error outer = inner.with_context({.file = "a.toml", .line = 3, .column = 1, .key = "x"});
  EXPECT_EQ(outer.context().key, "G0");
  EXPECT_EQ(outer.context().file, "a.toml");
  EXPECT_EQ(outer.context().line, 3);
  EXPECT_EQ(outer.message(), "must be positive");
}

TEST(Error, DescribeRange) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(describe_range(0, 0.5, false, true), "[0, 0.5)");
  EXPECT_EQ(describe_range(0, inf, true, false), "> 0");
  EXPECT_EQ(describe_range(-inf, 1, false, false), "<= 1");
}
