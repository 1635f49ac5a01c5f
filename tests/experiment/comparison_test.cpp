// Human vs sphere (issue 28): where thresholds are read, what the report flags, levels on their
// grid, and check-design's comparisons, each through the ballistic program.
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.h"

using namespace ballistic::testing;
using nlohmann::json;

namespace {

const fs::path kExamples = fs::path(BALLISTIC_SOURCE_DIR) / "examples";
const fs::path kConfigs = test_data_dir() / "configs";

using ballistic::testing::read_file;

json read_json(const fs::path& p) { return json::parse(read_file(p)); }

// Phi^-1 by bisection on std::erfc, independent of the program's own.
double normal_quantile(double p) {
  double lo = -10, hi = 10;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Simulates `config` and reports it into dir/report; the report's stdout.
std::string simulate_and_report(const fs::path& config, const fs::path& dir, int participants, int seed, const std::string& extra = "") {
  const Outcome sim = run("simulate " + quoted(config) + " --participants " + std::to_string(participants) + " --seed " +
                          std::to_string(seed) + " --out " + quoted(dir / "logs"));
  EXPECT_EQ(sim.status, 0) << sim.err;
  const Outcome rep = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 40 " + extra);
  EXPECT_EQ(rep.status, 0) << rep.err;
  return rep.out;
}

const json& condition(const json& report, const std::string& id) {
  for (const json& c : report["conditions"])
    if (c["id"] == id) return c;
  throw std::runtime_error("no condition " + id);
}

}  // namespace

// A 2AFC 1-up-3-down staircase with equal steps converges where P(correct)^3 = 1/2 (Levitt):
// the report reads its thresholds there by default, says why, and plants Table 1's line solved
// at that d' = sqrt 2 Phi^-1(P) (H_accel: d' = 2.44 |E|), 1.5 times as far for the sphere.
TEST(Comparison, TwoIntervalStaircasesAreReadWhereTheyConverge) {
  const fs::path dir = scratch("converge");
  simulate_and_report(kExamples / "human-vs-sphere.toml", dir, 3, 2);
  const json r = read_json(dir / "report" / "report.json");
  const double levitt = std::pow(0.5, 1.0 / 3.0);
  ASSERT_TRUE(r.contains("target_probability")) << r.dump();
  EXPECT_FALSE(r.contains("target_dprime"));
  EXPECT_NEAR(r["target_probability"].get<double>(), levitt, 1e-6);
  EXPECT_NE(r["target_reason"].get<std::string>().find("1-up-3-down"), std::string::npos);
  const double human = std::sqrt(2.0) * normal_quantile(levitt) / 2.44;
  EXPECT_NEAR(condition(r, "H_accel_human")["planted"].get<double>(), human, 1e-6);
  EXPECT_NEAR(condition(r, "H_accel_sphere")["planted"].get<double>(), 1.5 * human, 1e-6);
  const std::string md = read_file(dir / "report" / "report.md");
  EXPECT_NE(md.find("thresholds at P(correct) = 0.794"), std::string::npos) << md.substr(0, 300);
  // A d' asked for on the command line replaces it.
  const Outcome told = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "told") + " --bootstrap 20 --target-dprime 1");
  ASSERT_EQ(told.status, 0) << told.err;
  EXPECT_EQ(read_json(dir / "told" / "report.json")["target_dprime"].get<double>(), 1.0);
}

// Yes/no is read at the paper's d' = 0.25; a probability is refused there (each participant's
// criterion sets their own); 2AFC with fixed levels only is read at 0.75.
TEST(Comparison, YesNoIsReadAtThePapersDprimeAndFixedTwoIntervalAtThreeQuarters) {
  const fs::path dir = scratch("yes-no-target");
  simulate_and_report(kConfigs / "good.toml", dir, 2, 1);
  const json r = read_json(dir / "report" / "report.json");
  EXPECT_EQ(r["target_dprime"].get<double>(), 0.25);
  EXPECT_FALSE(r.contains("target_probability"));
  const Outcome refused = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "p") + " --target-probability 0.75");
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.err.find("a yes/no threshold is read at a d'"), std::string::npos) << refused.err;

  std::string text = read_file(kConfigs / "error_fraction_in_2afc.toml");
  text = text.substr(0, text.find("[training]"));
  const fs::path fixed = dir / "fixed.toml";
  std::ofstream(fixed) << text;
  simulate_and_report(fixed, dir / "fixed", 2, 1);
  EXPECT_EQ(read_json(dir / "fixed" / "report" / "report.json")["target_probability"].get<double>(), 0.75);
}

// Flagged participant fits (here, slopes at their bound) are left out of the group mean and the
// paired test, and every output says so: report.json, report.md and the terminal.
TEST(Comparison, FlaggedFitsAreLeftOutAndSaidEverywhere) {
  const fs::path dir = scratch("flags");
  const std::string out = simulate_and_report(kExamples / "human-vs-sphere.toml", dir, 12, 11);
  const json r = read_json(dir / "report" / "report.json");
  const std::string md = read_file(dir / "report" / "report.md");
  int flagged = 0;
  std::set<std::string> unpaired;
  for (const json& c : r["conditions"]) {
    int usable = 0;
    for (const json& p : c["per_participant"]) {
      const std::string who = c["id"].get<std::string>() + ", " + p["participant"].get<std::string>();
      if (p["flags"].empty()) {
        usable += !p["threshold"].is_null();
        continue;
      }
      ++flagged;
      unpaired.insert(p["participant"].get<std::string>());
      for (const json& f : p["flags"]) {
        EXPECT_NE(out.find("flagged: " + who + ": " + f.get<std::string>()), std::string::npos) << who;
        EXPECT_NE(md.find("**flagged** " + who + ": " + f.get<std::string>()), std::string::npos) << who;
      }
    }
    EXPECT_EQ(c["group_n"].get<int>(), usable) << c["id"];
  }
  ASSERT_GT(flagged, 0) << "this seed's study has flagged fits";
  const json& comparison = r["comparisons"][0];
  EXPECT_EQ(comparison["participants"].get<int>(), 12 - static_cast<int>(unpaired.size()));
  EXPECT_EQ(comparison["paired_left_out"].size(), unpaired.size());
}

// A staircase's levels are on the grid its steps make (0.5 and steps of 0.1, 0.05 and 0.025:
// multiples of 0.025), written as such in trials.csv, so grouping by the text groups by level.
TEST(Comparison, TrialLevelsAreOnTheirGrid) {
  const fs::path dir = scratch("grid");
  simulate_and_report(kExamples / "human-vs-sphere.toml", dir, 2, 3);
  std::ifstream csv(dir / "report" / "trials.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  for (std::stringstream s(line); std::getline(s, line, ',');) header.push_back(line);
  const auto column = static_cast<std::size_t>(std::find(header.begin(), header.end(), "level") - header.begin());
  ASSERT_LT(column, header.size());
  std::set<std::string> texts;
  std::set<long> steps;
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> fields;
    for (std::stringstream s(line); std::getline(s, line, ',');) fields.push_back(line);
    const double level = std::stod(fields.at(column));
    EXPECT_EQ(level, std::round(level * 40) / 40) << fields.at(column);
    texts.insert(fields.at(column));
    steps.insert(std::lround(level * 40));
    ++rows;
  }
  EXPECT_GT(rows, 100);
  EXPECT_EQ(texts.size(), steps.size());  // one text per level
}

// check-design gives each comparison's power and the coverage of its planted ratio, and says
// that nothing was checked when the config sets no tolerances.
TEST(Comparison, CheckDesignReportsPowerAndRatioCoverage) {
  const fs::path cfg = kExamples / "human-vs-sphere.toml";
  const Outcome j = run("check-design " + quoted(cfg) + " --studies 3 --participants 3 --bootstrap 20 --json");
  ASSERT_EQ(j.status, 0) << j.err;
  const json d = json::parse(j.out);
  ASSERT_EQ(d["comparisons"].size(), 1u);
  const json& c = d["comparisons"][0];
  EXPECT_NEAR(c["planted_ratio"].get<double>(), 1.5, 1e-9);
  for (const char* key : {"power", "ratio_coverage"}) {
    const double v = c[key].get<double>();
    EXPECT_GE(v, 0.0) << key;
    EXPECT_LE(v, 1.0) << key;
    EXPECT_DOUBLE_EQ(v * 3, std::round(v * 3)) << key;  // a share of 3 studies
  }
  EXPECT_FALSE(d["tolerances_set"].get<bool>());
  const Outcome table = run("check-design " + quoted(cfg) + " --studies 2 --participants 2 --bootstrap 20");
  ASSERT_EQ(table.status, 0) << table.err;
  EXPECT_NE(table.out.find("no tolerances set"), std::string::npos) << table.out;
  EXPECT_EQ(table.out.find(" ok\n"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("power"), std::string::npos) << table.out;
}
