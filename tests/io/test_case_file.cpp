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
  EXPECT_NE(std::string(e.what()).find("expected an integer, found number"), std::string::npos)
      << e.what();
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
  EXPECT_STREQ(e.what(),
               "bad.toml:2:6: key 'material.nu' = 0.7: value out of range (allowed: [0, 0.5))");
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
  const auto dir =
      std::filesystem::temp_directory_path() / ("liquefy_io_case_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "c.toml") << "reference = \"ref/a.csv\"\nabs = \"/tmp/x.csv\"\n"; }
  CaseFile file = CaseFile::load(dir / "c.toml", {});
  TableReader root = file.root();
  EXPECT_EQ(root.path("reference"), dir / "ref/a.csv");
  EXPECT_EQ(root.path("abs"), std::filesystem::path("/tmp/x.csv"));
  EXPECT_EQ(file.name(), "c");
  std::filesystem::remove_all(dir);
}

TEST(CaseFile, OverridesParseAsTomlOrBareString) {
  CaseFile file = CaseFile::parse(
      kCase, "demo.toml",
      {"material.nu=0.3", "material.preset=ottawa-f65", "stage.1.csr=0.35", "solver.steps=200",
       "solver.flags=[1,2]", "solver.on=true", "solver.label=\"quoted text\""});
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
  // A table is named as it is written, not quoted as a value.
  EXPECT_EQ(e.context().line, 1);
  EXPECT_NE(std::string(e.what()).find("unknown table [materail]; did you mean [material]?"),
            std::string::npos)
      << e.what();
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

// Every number read is finite: inf and nan are never inside a Range, whatever its bounds.
TEST(CaseFile, InfinityAndNanAreRejectedEverywhere) {
  CaseFile file =
      CaseFile::parse("a = inf\nb = -inf\nc = nan\nd = [1.0, inf]\ne = 1e308\n", "t.toml", {});
  TableReader root = file.root();
  for (const char* key : {"a", "b", "c"}) {
    Error e = expect_input_error([&] { root.real(key, Range::any()); });
    EXPECT_NE(std::string(e.what()).find("not a finite number"), std::string::npos) << e.what();
    expect_input_error([&] { root.real(key, Range::positive(), 1.0); });
  }
  Error e = expect_input_error([&] { root.reals("d", Range::any()); });
  EXPECT_EQ(e.context().key, "d[1]");
  EXPECT_DOUBLE_EQ(root.real("e", Range::any()), 1e308);
  EXPECT_FALSE(Range::any().contains(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(Range::at_least(0).contains(std::numeric_limits<double>::quiet_NaN()));
}

// inf means "off" only where a range admits it; it then survives into the resolved case as
// "inf" (JSON has no infinity; null would read as "missing").
TEST(CaseFile, InfinityOnlyWhereAdmittedAndKeptInTheResolvedCase) {
  CaseFile file = CaseFile::parse("tol = inf\n", "t.toml", {});
  auto root = file.root();
  EXPECT_EQ(root.real("tol", Range::positive().or_infinite()),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(
      root.real("off", Range::positive().or_infinite(), std::numeric_limits<double>::infinity()),
      std::numeric_limits<double>::infinity());
  const auto resolved = nlohmann::json::parse(file.resolved_json());
  EXPECT_EQ(resolved["tol"], "inf");
  EXPECT_EQ(resolved["off"], "inf");
  EXPECT_FALSE(Range::positive().or_infinite().contains(-std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(Range::positive().or_infinite().contains(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(Range::positive().or_infinite().describe(), "> 0, or inf (off)");
}

// A typo in a table that declares its keys is reported before any value is looked at, even
// when a value of the same table is also wrong.
TEST(CaseFile, DeclaredKeysReportTyposBeforeValues) {
  CaseFile file = CaseFile::parse("[[stage]]\ncsrr = 0.1\ncsr = 7\n", "t.toml", {});
  TableReader stage = file.root().tables("stage")[0];
  Error e = expect_input_error([&] { stage.expect_keys({"type", "csr", "max_cycles"}); });
  EXPECT_EQ(e.context().key, "stage.0.csrr");
  EXPECT_EQ(e.context().line, 2);
  EXPECT_NE(std::string(e.what()).find("unknown key; did you mean 'csr'?"), std::string::npos)
      << e.what();
  // Declared but unread keys are still refused by finish() (another variant's key).
  CaseFile other = CaseFile::parse("csr = 0.1\n", "t.toml", {});
  TableReader root = other.root();
  EXPECT_NO_THROW(root.expect_keys({"csr", "q_amplitude_kpa"}));
  expect_input_error([&] { root.finish(); });
}

// After another error, an unread key one edit from a key a reader looked for in vain is
// the error to report: "csrr" hides behind "needs an ending rule" otherwise.
TEST(CaseFile, LikelyTypoFindsMisspeltKeysAndTables) {
  CaseFile file = CaseFile::parse(
      "[intial]\nvoid_ration = 0.7\n[[stage]]\ntype = \"simple_shear\"\ncsrr = 0.1\n"
      "max_cycles = 3\n",
      "t.toml", {});
  TableReader root = file.root();
  EXPECT_FALSE(root.optional_table("initial"));
  auto stage = root.tables("stage")[0];
  (void)stage.choice("type", {"simple_shear"});
  EXPECT_FALSE(stage.has("csr"));
  // max_cycles is legal but not read yet (the reading stopped): never a typo.
  auto typo = file.likely_typo();
  ASSERT_TRUE(typo);
  EXPECT_NE(std::string(typo->what()).find("unknown table [intial]; did you mean [initial]?"),
            std::string::npos)
      << typo->what();
  CaseFile only_stage = CaseFile::parse(
      "[[stage]]\ntype = \"simple_shear\"\ncsrr = 0.1\nmax_cycles = 3\n", "t.toml", {});
  auto s = only_stage.root().tables("stage")[0];
  (void)s.choice("type", {"simple_shear"});
  (void)s.has("csr");
  typo = only_stage.likely_typo();
  ASSERT_TRUE(typo);
  EXPECT_EQ(typo->context().key, "stage.0.csrr");
  EXPECT_NE(std::string(typo->what()).find("did you mean 'csr'?"), std::string::npos);
  // Nothing close to an absent key: no typo to report (max_cycles stays legal).
  CaseFile clean = CaseFile::parse("[[stage]]\ncsr = 0.1\nmax_cycles = 3\n", "t.toml", {});
  auto c = clean.root().tables("stage")[0];
  (void)c.real("csr", Range::positive());
  (void)c.has("max_strain");
  EXPECT_FALSE(clean.likely_typo());
}

TEST(CaseFile, MissingRequiredChoiceThrowsAtOnce) {
  CaseFile file = CaseFile::parse("[[stage]]\ncsr = 0.1\n", "t.toml", {});
  auto stage = file.root().tables("stage")[0];
  Error e = expect_input_error([&] { stage.choice("type", {"triaxial", "simple_shear"}); });
  EXPECT_EQ(e.context().key, "stage.0.type");
  EXPECT_NE(std::string(e.what()).find("missing required key"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("\"triaxial\""), std::string::npos) << e.what();
}

TEST(CaseFile, WarningsNameKeyAndValueOnce) {
  CaseFile file = CaseFile::parse("[initial]\nvoid_ratio = 0.45\n", "t.toml", {});
  auto initial = file.root().table("initial");
  const double e = initial.real("void_ratio", Range::positive());
  initial.warn_outside("void_ratio", e, Range::closed(0.5, 0.9), "below e_min (D_r > 100 %)");
  initial.warn_outside("void_ratio", e, Range::closed(0.5, 0.9), "below e_min (D_r > 100 %)");
  initial.warn_outside("void_ratio", e, Range::closed(0.4, 0.9), "never printed");
  ASSERT_EQ(file.warnings().size(), 1u);
  EXPECT_EQ(file.warnings()[0],
            "t.toml:2:14: key 'initial.void_ratio' = 0.45: outside the usual range [0.5, 0.9]: "
            "below e_min (D_r > 100 %)");
}

TEST(CaseFile, ReadKeysAndSuggestionsForSweeps) {
  CaseFile file = CaseFile::parse("[material]\nsf = true\n[[stage]]\ncsr = 0.1\n", "t.toml", {});
  auto root = file.root();
  auto material = root.table("material");
  (void)material.boolean("sf", false);
  (void)material.real("e0", Range::positive(), 0.7);  // a default counts as read
  (void)root.tables("stage")[0].real("csr", Range::positive());
  EXPECT_TRUE(file.was_read("stage.0.csr"));
  EXPECT_TRUE(file.was_read("material.e0"));
  EXPECT_FALSE(file.was_read("csr"));
  (void)material.has("overshooting");
  EXPECT_FALSE(file.was_read("material.overshooting"));
  EXPECT_TRUE(file.is_known("material.overshooting"));
  EXPECT_FALSE(file.is_known("material.undershooting"));
  EXPECT_EQ(file.suggest_read_key("csr"), "stage.0.csr");
  EXPECT_EQ(file.suggest_read_key("material.ef"), "material.sf");
  EXPECT_EQ(file.suggest_read_key("foo"), "");
  EXPECT_EQ(file.read_keys(), (std::vector<std::string>{"material", "material.sf", "material.e0",
                                                        "stage", "stage.0.csr"}));
}

}  // namespace
