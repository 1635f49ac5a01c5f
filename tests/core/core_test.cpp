#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "ballistic/core.h"
#include "support.h"

using namespace ballistic::core;
using namespace ballistic::testing;
namespace fs = std::filesystem;

// Student's t quantiles against printed tables (97.5 % and 99.5 % points).
TEST(StudentT, QuantilesMatchTheTables) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.7062047, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.3026527, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 3), 3.1824463, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.7764451, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 5), 2.5705818, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 11), 2.2009852, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 30), 2.0422725, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.995, 10), 3.1692727, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.95, 7), 1.8945786, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.025, 11), -2.2009852, 1e-6);  // symmetric
  EXPECT_NEAR(student_t_quantile(0.975, 1000000), normal_quantile(0.975), 1e-5);
  EXPECT_THROW(student_t_quantile(0.975, 0), std::domain_error);
  EXPECT_THROW(student_t_quantile(1.0, 5), std::domain_error);
}

TEST(Normal, QuantileInvertsTheCdf) {
  for (double p : {1e-10, 1e-4, 0.01, 0.02425, 0.1, 0.31, 0.5, 0.69, 0.9, 0.99, 1 - 1e-6}) {
    const double z = normal_quantile(p);
    EXPECT_NEAR(normal_cdf(z), p, 1e-12 * std::max(1.0, p / (1 - p))) << p;
  }
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-12);
  EXPECT_THROW(normal_quantile(0.0), std::domain_error);
}

TEST(Names, EveryTableRoundTripsAndRefusesOthersAlike) {
  for (Family f : {Family::CumulativeNormal, Family::Logistic, Family::Weibull, Family::SignalDetection, Family::SignalDetectionLinear})
    EXPECT_EQ(parse_family(family_name(f)), f);
  for (Task t : {Task::TwoInterval, Task::YesNo}) EXPECT_EQ(parse_task(task_name(t)), t);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(static_cast<int>(parse_condition(condition_name(static_cast<PaperCondition>(i)))), i);
  EXPECT_EQ(family_name(Family::SignalDetectionLinear), "sdt-linear");
  EXPECT_EQ(task_name(Task::TwoInterval), "2afc");
  try {
    parse_task("3afc");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "task '3afc' is not 2afc or yesno");
  }
  try {
    parse_family("probit");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "family 'probit' is not cumnorm, logistic, weibull, gumbel, sdt or sdt-linear");
  }
}

TEST(Paper, Table1LinesAreTheReferenceTable) {
  BALLISTIC_REQUIRE_SHARED();
  const auto rows = read_tsv(shared_dir() / "reference" / "table1_sensitivity.tsv");
  ASSERT_EQ(rows.size(), 6u);
  for (const auto& row : rows) {
    const RegressionLine l = table1_line(parse_condition(row.at("condition")));
    EXPECT_DOUBLE_EQ(l.intercept, std::stod(row.at("intercept"))) << row.at("condition");
    EXPECT_DOUBLE_EQ(l.slope, std::stod(row.at("slope"))) << row.at("condition");
  }
}

TEST(Random, SeedsAreSplitmix64AndStreamsDiffer) {
  // splitmix64's first outputs from state 0 (Vigna's reference implementation).
  EXPECT_EQ(mix_seed(0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(mix_seed(0x9e3779b97f4a7c15ULL), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(derive_seed(5, {1}), mix_seed(5 ^ mix_seed(1)));
  EXPECT_NE(derive_seed(5, {1, 2}), derive_seed(5, {2, 1}));
  std::set<std::uint64_t> seen;
  for (std::uint64_t i = 0; i < 1000; ++i) seen.insert(derive_seed(7, {i}));
  EXPECT_EQ(seen.size(), 1000u);
}

TEST(Random, SplitMix64IsTheReferenceGenerator) {
  // Vigna's splitmix64.c from state 0: e220a8397b1dcdaf, 6e789e6aa1b965f4, 06c45d188009454f.
  SplitMix64 g(0);
  EXPECT_EQ(g(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(g(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(g(), 0x06c45d188009454fULL);
  SplitMix64 h(11);
  const int n = 100000;
  double sum = 0, squares = 0;
  for (int i = 0; i < n; ++i) {
    const double u = uniform_unit(h);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    squares += u * u;
  }
  EXPECT_NEAR(sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(squares / n, 1.0 / 3, 4 * std::sqrt(4.0 / 45 / n));  // Var(U^2) = 1/5 - 1/9
}

TEST(Random, DrawsAreUniformInTheirRange) {
  std::mt19937_64 rng(3);
  std::vector<int> counts(7, 0);
  const int n = 70000;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t k = uniform_below(rng, 7);
    ASSERT_LT(k, 7u);
    ++counts[k];
    const double u = uniform_unit(rng);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  double chi2 = 0;
  for (int c : counts) chi2 += (c - n / 7.0) * (c - n / 7.0) / (n / 7.0);
  EXPECT_LT(chi2, 22.5);  // chi-squared(6) beyond 22.5: p < 0.001
  EXPECT_NEAR(sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  EXPECT_THROW(uniform_below(rng, 0), std::invalid_argument);
}

TEST(Psychometric, TheFormulaHasEachFamilysClosedForm) {
  const double x = 0.3, a = 0.25, b = 0.1, l = 0.02, g = 0.2;
  const double phi = 0.5 * std::erfc(-((x - a) / b) / std::sqrt(2.0));
  EXPECT_NEAR(probability(Family::CumulativeNormal, Task::YesNo, a, b, l, g, x), g + (1 - g - l) * phi, 1e-15);
  EXPECT_NEAR(probability(Family::CumulativeNormal, Task::TwoInterval, a, b, l, g, x), 0.5 + (0.5 - l) * phi, 1e-15);
  EXPECT_NEAR(probability(Family::Logistic, Task::YesNo, a, b, l, g, x), g + (1 - g - l) / (1 + std::exp(-(x - a) / b)), 1e-15);
  EXPECT_NEAR(probability(Family::Weibull, Task::YesNo, a, 3.0, l, g, x), g + (1 - g - l) * (1 - std::exp(-std::pow(x / a, 3.0))), 1e-15);
  EXPECT_EQ(probability(Family::Weibull, Task::YesNo, a, 3.0, l, g, 0.0), g);
  // sdt: d' = (x / alpha)^beta; yes/no P = lapse/2 + (1 - lapse) Phi(d' - c), 2AFC Phi(d' / sqrt 2).
  const double d = std::pow(x / a, 1.5), c = 0.7;
  EXPECT_NEAR(probability(Family::SignalDetection, Task::YesNo, a, 1.5, l, c, x), l / 2 + (1 - l) * normal_cdf(d - c), 1e-15);
  EXPECT_NEAR(probability(Family::SignalDetection, Task::TwoInterval, a, 1.5, l, c, x), l / 2 + (1 - l) * normal_cdf(d / std::sqrt(2.0)), 1e-15);
  // sdt-linear: d' = beta + x / alpha, never below 0; an unchanged motion has d' = 0.
  EXPECT_NEAR(probability(Family::SignalDetectionLinear, Task::YesNo, a, -0.2, 0.0, c, x), normal_cdf(-0.2 + x / a - c), 1e-15);
  EXPECT_NEAR(probability(Family::SignalDetectionLinear, Task::YesNo, a, -0.2, 0.0, c, 0.01), normal_cdf(-c), 1e-15);
  EXPECT_NEAR(probability(Family::SignalDetectionLinear, Task::YesNo, a, 0.4, 0.0, c, 0.0), normal_cdf(-c), 1e-15);
  EXPECT_NEAR(sdt_dprime(a, 2.0, 0.1, -x), 0.1 + (x / a) * (x / a), 1e-15);
}

TEST(AtomicFile, WritesWholeFilesAndLeavesNothingOnFailure) {
  const fs::path dir = fs::temp_directory_path() / ("ballistic-atomic-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "out.txt";
  write_file_atomically(file, "first\n");
  write_file_atomically(file, "second, longer\n");
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "second, longer\n");
  // A writer that fails keeps the old file and leaves no temporary behind.
  EXPECT_THROW(replace_file_atomically(file, [](const fs::path& tmp) {
                 std::ofstream(tmp) << "half";
                 throw std::runtime_error("disk full");
               }),
               std::runtime_error);
  std::ifstream again(file);
  std::stringstream kept;
  kept << again.rdbuf();
  EXPECT_EQ(kept.str(), "second, longer\n");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file();
  EXPECT_EQ(entries, 1);
  // A folder that does not exist: the message names the file.
  try {
    write_file_atomically(dir / "missing" / "x.txt", "x");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "missing" / "x.txt").string()), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// The published FNV-1a 64 test vectors (Fowler, Noll and Vo's reference: "", "a", "foobar").
TEST(Hash, Fnv1a64MatchesThePublishedVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(hex64(fnv1a64("foobar")), "85944171f73967e8");
  EXPECT_EQ(hex64(0), "0000000000000000");
  // Continuing from a hash is hashing the concatenation.
  EXPECT_EQ(fnv1a64("bar", fnv1a64("foo")), fnv1a64("foobar"));
}

// Every sigmoid family's F and 1 - F add to 1, each computed on its own, and the inverse gives
// the level back. The Gumbel is the Weibull of the log level: F_gumbel(log x; log alpha, 1 / beta)
// = F_weibull(x; alpha, beta); and its complement stays exact where F rounds to 1.
TEST(Families, SigmoidsComplementsAndInversesAgree) {
  for (Family f : all_families()) {
    const FamilyTraits& t = traits(f);
    EXPECT_EQ(t.family, f);
    EXPECT_EQ(parse_family(t.name), f);
    if (t.sdt) continue;
    SCOPED_TRACE(std::string(t.name));
    const double alpha = 0.4, beta = t.exponent ? 2.5 : 0.1;
    for (double x : {0.05, 0.2, 0.4, 0.55, 0.8}) {
      const double F = sigmoid(f, alpha, beta, x), Q = sigmoid_complement(f, alpha, beta, x);
      EXPECT_NEAR(F + Q, 1.0, 1e-15) << x;
      if (F < 1 - 1e-6) {  // else F has lost x's digits
        EXPECT_NEAR(sigmoid_inverse(f, alpha, beta, F), x, 1e-9) << x;
      }
      EXPECT_NEAR(probability(f, Task::YesNo, alpha, beta, 0.03, 0.1, x) + probability_complement(f, Task::YesNo, alpha, beta, 0.03, 0.1, x),
                  1.0, 1e-15);
    }
    EXPECT_THROW(sigmoid_inverse(f, alpha, beta, 1.0), std::domain_error);
  }
  for (double x : {0.05, 0.3, 1.0, 2.0})
    EXPECT_NEAR(sigmoid(Family::Gumbel, std::log(0.5), 1 / 3.0, std::log(x)), sigmoid(Family::Weibull, 0.5, 3.0, x), 1e-14) << x;
  // Far above threshold 1 - F is exp(-exp(z)): about 1e-24 at z = 4, where 1 - F in doubles is 0.
  const double z = 4.0;
  EXPECT_NEAR(sigmoid_complement(Family::Gumbel, 0.0, 1.0, z) / std::exp(-std::exp(z)), 1.0, 1e-12);
  EXPECT_EQ(1.0 - sigmoid(Family::Gumbel, 0.0, 1.0, z), 0.0);
  EXPECT_THROW(sigmoid_inverse(Family::SignalDetection, 1, 1, 0.5), std::invalid_argument);
}
