#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <string>
#include <thread>

#include "core/cancel.hpp"
#include "core/progress.hpp"

using namespace liquefy;

namespace {
std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string out;
  char buffer[512];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) out.append(buffer, n);
  return out;
}
}  // namespace

TEST(Progress, PlainModePrintsPercentageRateAndEta) {
  std::FILE* f = std::tmpfile();
  {
    Progress progress("lab", 100, "steps",
                      {.plain_interval = 0.0, .stream = f, .force_terminal = 0});
    progress.update(1);  // first call always samples the clock
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    progress.finish("ok");
  }
  const std::string text = read_all(f);
  std::fclose(f);
  EXPECT_NE(text.find("lab:   1.0%"), std::string::npos) << text;
  EXPECT_NE(text.find("ETA"), std::string::npos);
  EXPECT_NE(text.find("[ok]"), std::string::npos);
  EXPECT_EQ(text.find('\r'), std::string::npos) << "plain mode must not redraw";
}

TEST(Progress, QuietPrintsNothing) {
  std::FILE* f = std::tmpfile();
  {
    Progress progress("x", 10, "", {.quiet = true, .stream = f});
    progress.update(5);
  }
  EXPECT_TRUE(read_all(f).empty());
  std::fclose(f);
}

TEST(Progress, EtaIsProportionalToRemainingWork) {
  Progress progress("x", 100, "", {.quiet = true});
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const double eta = progress.eta_seconds(50);
  EXPECT_GT(eta, 0.04);
  EXPECT_LT(eta, 5.0);
  EXPECT_LT(progress.eta_seconds(0), 0.0);
}

TEST(Progress, FormatDuration) {
  EXPECT_EQ(format_duration(12.34), "12.3s");
  EXPECT_EQ(format_duration(185), "3m05s");
  EXPECT_EQ(format_duration(3720), "1h02m");
}

TEST(Cancel, SigintSetsTheFlag) {
  cancel::reset();
  cancel::install_signal_handler();
  EXPECT_FALSE(cancel::requested());
  std::raise(SIGINT);
  EXPECT_TRUE(cancel::requested());
  cancel::reset();
  EXPECT_FALSE(cancel::requested());
}
