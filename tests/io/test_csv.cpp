#include "io/csv.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/error.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::io::CsvWriter;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class CsvTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("liquefy_io_csv_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CsvTest, FinalizeRenamesPartialToFinal) {
  const fs::path final_path = dir_ / "sub" / "results.csv";
  CsvWriter w(final_path, {"time_s", "p_kpa", "eps_a"});
  w.row({0.0, 100.0, 0.0});
  w.row({0.5, 99.123456789012, 1e-5});
  w.flush();
  EXPECT_TRUE(fs::exists(w.partial_path()));
  EXPECT_FALSE(fs::exists(final_path));
  w.finalize();
  w.finalize();  // idempotent
  EXPECT_TRUE(fs::exists(final_path));
  EXPECT_FALSE(fs::exists(w.partial_path()));
  EXPECT_EQ(slurp(final_path), "time_s,p_kpa,eps_a\n0,100,0\n0.5,99.12345679,1e-05\n");
  EXPECT_EQ(w.rows(), 2u);
}

TEST_F(CsvTest, NanAndInfinityAreWrittenAsWords) {
  const fs::path final_path = dir_ / "r.csv";
  CsvWriter w(final_path, {"a", "b", "c"});
  w.row({std::nan(""), INFINITY, -INFINITY});
  w.finalize();
  EXPECT_EQ(slurp(final_path), "a,b,c\nnan,inf,-inf\n");
}

TEST_F(CsvTest, FinalNameAbsentBeforeFinalizeAndAfterDestructionWithout) {
  const fs::path final_path = dir_ / "r.csv";
  {
    CsvWriter w(final_path, {"x"}, 2);
    for (int i = 0; i < 5; ++i) w.row({static_cast<double>(i)});
    EXPECT_FALSE(fs::exists(final_path));
    // Two flushes of two rows have reached the file; the fifth row is still buffered.
    EXPECT_EQ(slurp(w.partial_path()), "x\n0\n1\n2\n3\n");
  }
  EXPECT_FALSE(fs::exists(final_path));
  EXPECT_EQ(slurp(dir_ / "r.csv.partial"), "x\n0\n1\n2\n3\n4\n");
}

TEST_F(CsvTest, StaleFinalFileRemovedAtStart) {
  fs::create_directories(dir_);
  std::ofstream(dir_ / "r.csv") << "old\n";
  CsvWriter w(dir_ / "r.csv", {"x"});
  EXPECT_FALSE(fs::exists(dir_ / "r.csv"));
}

TEST_F(CsvTest, WrongRowWidthIsInternalError) {
  CsvWriter w(dir_ / "r.csv", {"x", "y"});
  try {
    w.row({1.0});
    FAIL() << "no error";
  } catch (const liquefy::Error& e) {
    EXPECT_EQ(e.kind(), liquefy::ErrorKind::internal);
  }
}

TEST_F(CsvTest, BadColumnNamesAreInternalErrors) {
  EXPECT_THROW(CsvWriter(dir_ / "r.csv", {"p_kpa", "p_kpa"}), liquefy::Error);
  EXPECT_THROW(CsvWriter(dir_ / "r.csv", {"a,b"}), liquefy::Error);
  EXPECT_THROW(CsvWriter(dir_ / "r.csv", {""}), liquefy::Error);
  EXPECT_THROW(CsvWriter(dir_ / "r.csv", {}), liquefy::Error);
  EXPECT_FALSE(fs::exists(dir_ / "r.csv.partial"));
}

TEST_F(CsvTest, MovedWriterFinalizesOnce) {
  CsvWriter a(dir_ / "r.csv", {"x"});
  a.row({1.0});
  CsvWriter b(std::move(a));
  b.row({2.0});
  b.finalize();
  EXPECT_EQ(slurp(dir_ / "r.csv"), "x\n1\n2\n");
}

TEST_F(CsvTest, UnwritableFolderIsIoError) {
  try {
    CsvWriter w("/proc/liquefy_cannot_exist/r.csv", {"x"});
    FAIL() << "no error";
  } catch (const liquefy::Error& e) {
    EXPECT_EQ(e.kind(), liquefy::ErrorKind::io) << e.what();
  }
}

TEST_F(CsvTest, ChildKilledMidWriteLeavesNoFinalFile) {
  fs::create_directories(dir_);
  const fs::path final_path = dir_ / "killed.csv";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    CsvWriter w(final_path, {"i"}, 1);
    for (long i = 0;; ++i) w.row({static_cast<double>(i)});  // until killed
  }
  const fs::path partial = dir_ / "killed.csv.partial";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::error_code ec;
  while ((!fs::exists(partial) || fs::file_size(partial, ec) < 1000) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_GE(fs::file_size(partial, ec), 1000u);
  EXPECT_FALSE(fs::exists(final_path));
}

TEST_F(CsvTest, WriteFileAtomicallyReplacesWholeFile) {
  const fs::path p = dir_ / "a" / "x.json";
  liquefy::io::write_file_atomically(p, "first");
  liquefy::io::write_file_atomically(p, "second");
  EXPECT_EQ(slurp(p), "second");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_ / "a")) ++entries;
  EXPECT_EQ(entries, 1);  // no temporary left behind
}

}  // namespace
