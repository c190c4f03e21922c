#include "io/case_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

namespace {

using liquefy::Error;
using liquefy::ErrorKind;
using liquefy::io::CaseFile;
using liquefy::io::closest_match;
using liquefy::io::Range;
using liquefy::io::TableReader;

const char* kCase = R"(name = "demo"
[material]
preset = "toyoura"
nu = 0.25

[[stage]]
csr = 0.1
cycles = 10

[[stage]]
csr = 0.2
)";

/// Runs `body` and returns the input error it throws (fails the test otherwise).
template <class F>
Error expect_input_error(F&& body) {
  try {
    body();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
    return e;
  }
  ADD_FAILURE() << "no error thrown";
  return liquefy::input_error("none");
}

TEST(CaseFile, ReadsTypedValuesAndDefaults) {
  CaseFile file = CaseFile::parse(kCase, "demo.toml", {});
  TableReader root = file.root();
  EXPECT_EQ(root.string("name"), "demo");
  TableReader mat = root.table("material");
  EXPECT_EQ(mat.choice("preset", {"ottawa-f65", "toyoura"}), "toyoura");
  EXPECT_DOUBLE_EQ(mat.real("nu", Range::half_open(0, 0.5)), 0.25);
  EXPECT_DOUBLE_EQ(mat.real("e0", Range::positive(), 0.8), 0.8);
  auto stages = root.tables("stage");
  ASSERT_EQ(stages.size(), 2u);
  EXPECT_EQ(stages[0].table_path(), "stage.0");
  EXPECT_DOUBLE_EQ(stages[1].real("csr", Range::positive()), 0.2);
  EXPECT_EQ(stages[1].integer("cycles", 1, 1000, 50), 50);
  EXPECT_EQ(stages[0].integer("cycles", 1, 1000, 50), 10);
  stages[0].real("csr", Range::positive());
  EXPECT_NO_THROW(root.finish());
  EXPECT_EQ(file.name(), "demo");
}

TEST(CaseFile, IntegersAcceptedAsRealsAndIntegralFloatsAsIntegers) {
  CaseFile file = CaseFile::parse("a = 3\nn = 1e3\nm = 2.5\n", "t.toml", {});
  TableReader root = file.root();
  EXPECT_DOUBLE_EQ(root.real("a", Range::any()), 3.0);
  EXPECT_EQ(root.integer("n", 0, 100000), 1000);
  Error e = expect_input_error([&] { root.integer("m", 0, 10); });
  EXPECT_NE(std::string(e.what()).find("expected an integer, found number"), std::string::npos) << e.what();
}

TEST(CaseFile, OutOfRangeNamesFileLineKeyValueAndRange) {
  CaseFile bad = CaseFile::parse("[material]\nnu = 0.7\n", "bad.toml", {});
  TableReader r = bad.root();
  Error e = expect_input_error([&] { r.table("material").real("nu", Range::half_open(0, 0.5)); });
  EXPECT_EQ(e.context().file, "bad.toml");
  EXPECT_EQ(e.context().line, 2);
  EXPECT_EQ(e.context().column, 6);
  EXPECT_EQ(e.context().key, "material.nu");
  EXPECT_EQ(e.context().value, "0.7");
  EXPECT_EQ(e.context().allowed, "[0, 0.5)");
  EXPECT_STREQ(e.what(), "bad.toml:2:6: key 'material.nu' = 0.7: value out of range (allowed: [0, 0.5))");
}

TEST(CaseFile, FirstExampleValueIsWithinRange) {
  // The header's own example: nu = 0.25 lies in [0, 0.5), 0.5 does not.
  EXPECT_TRUE(Range::half_open(0, 0.5).contains(0.25));
  EXPECT_FALSE(Range::half_open(0, 0.5).contains(0.5));
  EXPECT_FALSE(Range::positive().contains(0.0));
  EXPECT_TRUE(Range::non_negative().contains(0.0));
  EXPECT_FALSE(Range::any().contains(std::nan("")));
  EXPECT_EQ(Range::positive().describe(), "> 0");
}

TEST(CaseFile, WrongTypeNamesExpectedAndFound) {
  CaseFile file = CaseFile::parse("csr = \"high\"\nflag = 1\n", "t.toml", {});
  TableReader root = file.root();
  Error e = expect_input_error([&] { root.real("csr", Range::positive()); });
  EXPECT_NE(std::string(e.what()).find("expected a number, found string"), std::string::npos);
  EXPECT_EQ(e.context().value, "\"high\"");
  e = expect_input_error([&] { root.boolean("flag"); });
  EXPECT_NE(std::string(e.what()).find("expected a boolean, found integer"), std::string::npos);
}

TEST(CaseFile, UnknownKeySuggestsClosestAskedKey) {
  CaseFile file = CaseFile::parse("[[stage]]\ncsr = 0.1\n\n[[stage]]\ncsrr = 0.2\n", "t.toml", {});
  TableReader root = file.root();
  for (auto& s : root.tables("stage")) s.real("csr", Range::positive(), 0.1);
  Error e = expect_input_error([&] { root.finish(); });
  EXPECT_EQ(e.context().key, "stage.1.csrr");
  EXPECT_EQ(e.context().line, 5);
  EXPECT_NE(std::string(e.what()).find("did you mean 'csr'?"), std::string::npos) << e.what();
}

TEST(CaseFile, UnknownKeyWithoutCloseCandidateHasNoSuggestion) {
  CaseFile file = CaseFile::parse("alpha = 1\nzzz = 2\n", "t.toml", {});
  TableReader root = file.root();
  root.real("alpha", Range::any());
  Error e = expect_input_error([&] { root.finish(); });
  EXPECT_EQ(e.context().key, "zzz");
  EXPECT_EQ(std::string(e.what()).find("did you mean"), std::string::npos);
}

TEST(CaseFile, MissingRequiredKeysListedTogether) {
  CaseFile file = CaseFile::parse("[[stage]]\nother = 1\n", "t.toml", {});
  TableReader root = file.root();
  auto stages = root.tables("stage", true);
  stages[0].accept_all();
  EXPECT_TRUE(std::isnan(stages[0].real("csr", Range::positive())));
  stages[0].integer("max_cycles", 1, 100);
  root.string("name");
  Error e = expect_input_error([&] { root.finish(); });
  const std::string what = e.what();
  EXPECT_NE(what.find("'stage.0.csr'"), std::string::npos) << what;
  EXPECT_NE(what.find("'stage.0.max_cycles'"), std::string::npos) << what;
  EXPECT_NE(what.find("'name'"), std::string::npos) << what;
  EXPECT_NE(what.find("missing required keys"), std::string::npos) << what;
}

TEST(CaseFile, SingleMissingKeyNamesItAndItsRange) {
  CaseFile file = CaseFile::parse("[material]\n", "t.toml", {});
  TableReader root = file.root();
  TableReader mat = root.table("material");
  mat.real("nu", Range::half_open(0, 0.5));
  Error e = expect_input_error([&] { mat.finish(); });
  EXPECT_EQ(e.context().key, "material.nu");
  EXPECT_EQ(e.context().line, 1);
  EXPECT_NE(std::string(e.what()).find("number [0, 0.5)"), std::string::npos) << e.what();
}

TEST(CaseFile, MissingRequiredTable) {
  CaseFile file = CaseFile::parse("x = 1\n", "t.toml", {});
  TableReader root = file.root();
  root.real("x", Range::any());
  TableReader mat = root.table("material");
  EXPECT_FALSE(mat.has("nu"));
  Error e = expect_input_error([&] { root.finish(); });
  EXPECT_EQ(e.context().key, "material");
}

TEST(CaseFile, ChoiceSuggests) {
  CaseFile file = CaseFile::parse("preset = \"toyora\"\n", "t.toml", {});
  TableReader root = file.root();
  Error e = expect_input_error([&] { root.choice("preset", {"ottawa-f65", "toyoura"}); });
  EXPECT_NE(std::string(e.what()).find("did you mean \"toyoura\"?"), std::string::npos) << e.what();
  EXPECT_NE(e.context().allowed.find("\"ottawa-f65\""), std::string::npos);
}

TEST(CaseFile, RealsValidatesEveryElement) {
  CaseFile file = CaseFile::parse("v = [1, 2.5, -1]\nw = [1, 2]\n", "t.toml", {});
  TableReader root = file.root();
  EXPECT_EQ(root.reals("w", Range::positive()), (std::vector<double>{1, 2}));
  Error e = expect_input_error([&] { root.reals("v", Range::positive()); });
  EXPECT_EQ(e.context().key, "v[2]");
  EXPECT_EQ(e.context().value, "-1");
  EXPECT_EQ(root.reals("z", Range::any(), {3.0}), std::vector<double>{3.0});
}

TEST(CaseFile, ParseErrorHasLineAndColumn) {
  Error e = expect_input_error([] { CaseFile::parse("a = 1\nb = = 2\n", "broken.toml", {}); });
  EXPECT_EQ(e.context().file, "broken.toml");
  EXPECT_EQ(e.context().line, 2);
  EXPECT_GT(e.context().column, 0);
  EXPECT_NE(std::string(e.what()).find("broken.toml:2:"), std::string::npos) << e.what();
}

TEST(CaseFile, MissingFileNamesThePath) {
  Error e = expect_input_error([] { CaseFile::load("/nonexistent/dir/case.toml", {}); });
  EXPECT_EQ(e.context().file, "/nonexistent/dir/case.toml");
  EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos);
}

TEST(CaseFile, LoadReadsFileAndResolvesPathsRelativeToIt) {
  const auto dir = std::filesystem::temp_directory_path() / ("liquefy_io_case_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "c.toml") << "reference = \"ref/a.csv\"\nabs = \"/tmp/x.csv\"\n";
  }
  CaseFile file = CaseFile::load(dir / "c.toml", {});
  TableReader root = file.root();
  EXPECT_EQ(root.path("reference"), dir / "ref/a.csv");
  EXPECT_EQ(root.path("abs"), std::filesystem::path("/tmp/x.csv"));
  EXPECT_EQ(file.name(), "c");
  std::filesystem::remove_all(dir);
}

TEST(CaseFile, OverridesParseAsTomlOrBareString) {
  CaseFile file = CaseFile::parse(kCase, "demo.toml",
                                  {"material.nu=0.3", "material.preset=ottawa-f65", "stage.1.csr=0.35",
                                   "solver.steps=200", "solver.flags=[1,2]", "solver.on=true",
                                   "solver.label=\"quoted text\""});
  TableReader root = file.root();
  TableReader mat = root.table("material");
  EXPECT_DOUBLE_EQ(mat.real("nu", Range::any()), 0.3);
  EXPECT_EQ(mat.string("preset"), "ottawa-f65");
  auto stages = root.tables("stage");
  EXPECT_DOUBLE_EQ(stages[1].real("csr", Range::any()), 0.35);
  EXPECT_DOUBLE_EQ(stages[0].real("csr", Range::any()), 0.1);
  TableReader solver = root.table("solver");  // created by the override
  EXPECT_EQ(solver.integer("steps", 1, 1000), 200);
  EXPECT_EQ(solver.reals("flags", Range::any()), (std::vector<double>{1, 2}));
  EXPECT_TRUE(solver.boolean("on"));
  EXPECT_EQ(solver.string("label"), "quoted text");
}

TEST(CaseFile, OverrideIndexOutOfRangeIsInputError) {
  Error e = expect_input_error([] { CaseFile::parse(kCase, "demo.toml", {"stage.2.csr=0.1"}); });
  EXPECT_NE(e.context().file.find("--set stage.2.csr=0.1"), std::string::npos);
  EXPECT_EQ(e.context().allowed, "index in [0, 1]");
  e = expect_input_error([] { CaseFile::parse(kCase, "demo.toml", {"phase.0.csr=0.1"}); });
  EXPECT_NE(std::string(e.what()).find("no [[phase]] to index"), std::string::npos) << e.what();
  e = expect_input_error([] { CaseFile::parse(kCase, "demo.toml", {"material.nu.x=1"}); });
  EXPECT_NE(std::string(e.what()).find("'material.nu' is a number"), std::string::npos) << e.what();
  e = expect_input_error([] { CaseFile::parse(kCase, "demo.toml", {"material.nu"}); });
  EXPECT_NE(std::string(e.what()).find("malformed"), std::string::npos);
}

TEST(CaseFile, UnknownOverrideKeyReportedLikeFileKey) {
  CaseFile file = CaseFile::parse(kCase, "demo.toml", {"material.nuu=0.3"});
  TableReader root = file.root();
  root.string("name");
  TableReader mat = root.table("material");
  mat.string("preset");
  mat.real("nu", Range::any());
  for (auto& s : root.tables("stage")) s.accept_all();
  Error e = expect_input_error([&] { root.finish(); });
  EXPECT_EQ(e.context().key, "material.nuu");
  EXPECT_NE(e.context().file.find("--set material.nuu=0.3"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("did you mean 'nu'?"), std::string::npos) << e.what();
}

TEST(CaseFile, OverrideOutOfRangeNamesTheOverride) {
  CaseFile file = CaseFile::parse(kCase, "demo.toml", {"material.nu=0.6"});
  TableReader mat = file.root().table("material");
  Error e = expect_input_error([&] { mat.real("nu", Range::half_open(0, 0.5)); });
  EXPECT_EQ(e.context().file, "demo.toml (--set material.nu=0.6)");
  EXPECT_EQ(e.context().value, "0.6");
}

TEST(CaseFile, ResolvedJsonHasFileValuesAndDefaults) {
  CaseFile file = CaseFile::parse(kCase, "demo.toml", {"stage.0.csr=0.15"});
  TableReader root = file.root();
  TableReader mat = root.table("material");
  mat.real("e0", Range::positive(), 0.8);
  auto stages = root.tables("stage");
  stages[1].integer("cycles", 1, 100, 25);
  stages[1].choice("control", {"stress", "strain"}, "stress");
  const auto j = nlohmann::json::parse(file.resolved_json());
  EXPECT_EQ(j["name"], "demo");
  EXPECT_DOUBLE_EQ(j["material"]["nu"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(j["material"]["e0"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(j["stage"][0]["csr"].get<double>(), 0.15);
  EXPECT_EQ(j["stage"][0]["cycles"], 10);
  EXPECT_EQ(j["stage"][1]["cycles"], 25);
  EXPECT_EQ(j["stage"][1]["control"], "stress");
}

TEST(CaseFile, TomlTextRoundTripsWithOverrides) {
  CaseFile file = CaseFile::parse(kCase, "demo.toml", {"material.nu=0.3"});
  CaseFile again = CaseFile::parse(file.toml_text(), "copy.toml", {});
  EXPECT_DOUBLE_EQ(again.root().table("material").real("nu", Range::any()), 0.3);
  EXPECT_EQ(again.root().tables("stage").size(), 2u);
}

TEST(CaseFile, KeysInFileOrder) {
  CaseFile file = CaseFile::parse("zeta = 1\nalpha = 2\nmid = 3\n", "t.toml", {"added=4"});
  EXPECT_EQ(file.root().keys(), (std::vector<std::string>{"zeta", "alpha", "mid", "added"}));
}

TEST(CaseFile, ForgottenSubTableFinishStillCaught) {
  CaseFile file = CaseFile::parse("[material]\nnu = 0.2\ntypo = 1\n", "t.toml", {});
  TableReader root = file.root();
  root.table("material").real("nu", Range::any());
  Error e = expect_input_error([&] { root.finish(); });
  EXPECT_EQ(e.context().key, "material.typo");
  EXPECT_EQ(e.context().line, 3);
  EXPECT_EQ(e.context().column, 1);  // unknown keys point at the key
}

TEST(CaseFile, UnknownTableIsShownInlineAndShortened) {
  std::string text = "[materail]\nnu = 0.3\npreset = \"toyoura\"\n[data]\nv = [";
  for (int i = 0; i < 100; ++i) text += std::to_string(i) + ",";
  text += "]\n";
  CaseFile file = CaseFile::parse(text, "t.toml", {});
  TableReader root = file.root();
  root.optional_table("material");
  root.table("data").accept_all();
  Error e = expect_input_error([&] { root.finish(); });
  EXPECT_EQ(e.context().key, "materail");
  EXPECT_EQ(e.context().value, "{ nu = 0.3, preset = \"toyoura\" }");
  EXPECT_NE(std::string(e.what()).find("did you mean 'material'?"), std::string::npos) << e.what();
  EXPECT_LE(file.root().context("data").value.size(), 83u);
}

TEST(CaseFile, AcceptAllSkipsUnknownCheck) {
  CaseFile file = CaseFile::parse("[sweep]\nanything = 1\n", "t.toml", {});
  TableReader root = file.root();
  root.table("sweep").accept_all();
  EXPECT_NO_THROW(root.finish());
}

TEST(CaseFile, ContextOfKeyForCallersOwnErrors) {
  CaseFile file = CaseFile::parse("a = 1\n  b = 2\n", "t.toml", {});
  auto c = file.root().context("b");
  EXPECT_EQ(c.line, 2);
  EXPECT_EQ(c.column, 7);  // value errors point at the value
  EXPECT_EQ(c.key, "b");
  EXPECT_EQ(c.value, "2");
}

TEST(ClosestMatch, EditDistanceSuggestions) {
  EXPECT_EQ(closest_match("csrr", {"csr", "cycles"}), "csr");
  EXPECT_EQ(closest_match("p0kpa", {"p0_kpa", "e0"}), "p0_kpa");
  EXPECT_EQ(closest_match("un", {"nu", "e0"}), "nu");  // transposition
  EXPECT_EQ(closest_match("Preset", {"preset"}), "preset");
  EXPECT_EQ(closest_match("xyz", {"nu", "e0"}), "");
  EXPECT_EQ(closest_match("a", {}), "");
}

}  // namespace
