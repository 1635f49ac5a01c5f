// check-design in shards (issue 33): four shards merged give the unsharded check's JSON to the
// last digit; a missing shard, a doubled one and shards of two configs are refused.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cli_support.h"

using namespace ballistic::testing;

namespace {

const fs::path kConfig = fs::path(BALLISTIC_SOURCE_DIR) / "examples" / "human-vs-sphere.toml";
const std::string kSize = " --studies 8 --participants 2 --bootstrap 20 --seed 5";

// Shard k of 4 of `config` into dir/shard-k.jsonl.
fs::path shard(const fs::path& config, const fs::path& dir, int k, const std::string& name = "shard") {
  const fs::path out = dir / (name + "-" + std::to_string(k) + ".jsonl");
  const Outcome r = run("check-design " + quoted(config) + kSize + " --shard " + std::to_string(k) + "/4");
  EXPECT_EQ(r.status, 0) << r.err;
  std::ofstream(out) << r.out;
  return out;
}

}  // namespace

TEST(DesignShards, FourShardsMergedAreTheUnshardedCheck) {
  const fs::path dir = scratch("shards");
  const Outcome whole = run("check-design " + quoted(kConfig) + kSize + " --json");
  ASSERT_EQ(whole.status, 0) << whole.err;
  std::string files;
  for (int k = 0; k < 4; ++k) files += " " + quoted(shard(kConfig, dir, k));
  const Outcome merged = run("check-design merge" + files + " --json");
  ASSERT_EQ(merged.status, 0) << merged.err;
  EXPECT_EQ(merged.out, whole.out);
  const Outcome table = run("check-design " + quoted(kConfig) + kSize);
  EXPECT_EQ(run("check-design merge" + files).out, table.out);

  const auto refused = [&](const std::string& shards, const std::string& why) {
    const Outcome r = run("check-design merge" + shards);
    EXPECT_EQ(r.status, 1) << shards;
    EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
  };
  const std::string s0 = quoted(dir / "shard-0.jsonl"), s1 = quoted(dir / "shard-1.jsonl"), s2 = quoted(dir / "shard-2.jsonl"),
                    s3 = quoted(dir / "shard-3.jsonl");
  refused(" " + s0 + " " + s1 + " " + s2, "shard 3/4 is missing");
  refused(" " + s0 + " " + s1 + " " + s1 + " " + s2 + " " + s3, "shard 1/4 is given twice");
  const fs::path other = dir / "other.toml";
  std::ifstream in(kConfig);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("seed = 7"), 8, "seed = 8");
  std::ofstream(other) << text;
  refused(" " + s0 + " " + s1 + " " + s2 + " " + quoted(shard(other, dir, 3, "other")), "config_hash");
  // A shard written to a full disk fails; the part it left is refused.
  const Outcome full = run("check-design " + quoted(kConfig) + kSize + " --shard 0/4 > /dev/full");
  EXPECT_EQ(full.status, 1);
  EXPECT_NE(full.err.find("cannot be written"), std::string::npos) << full.err;
  std::string part;
  {
    std::ifstream whole_shard(dir / "shard-3.jsonl");
    part.assign(std::istreambuf_iterator<char>(whole_shard), {});
  }
  std::ofstream(dir / "part.jsonl") << part.substr(0, part.size() - 40);
  refused(" " + s0 + " " + s1 + " " + s2 + " " + quoted(dir / "part.jsonl"), "part.jsonl:");
  std::ofstream(dir / "junk.jsonl") << "{\"a\": 1}\n";
  refused(" " + quoted(dir / "junk.jsonl"), "junk.jsonl:1: not a check-design shard");
}

// A grid of participant counts: one check per count, in the JSON's grid and as a table each,
// and power and precision against the counts as a PNG.
TEST(DesignShards, AGridChecksEachParticipantCount) {
  const fs::path dir = scratch("grid");
  const Outcome j = run("check-design " + quoted(kConfig) + " --studies 2 --participants 2,3 --bootstrap 20 --json");
  ASSERT_EQ(j.status, 0) << j.err;
  const std::string out = j.out;
  EXPECT_NE(out.find("\"grid\": ["), std::string::npos) << out;
  EXPECT_NE(out.find("\"participants\": 2"), std::string::npos) << out;
  EXPECT_NE(out.find("\"participants\": 3"), std::string::npos) << out;
  // Each point is the single check of its count.
  const Outcome three = run("check-design " + quoted(kConfig) + " --studies 2 --participants 3 --bootstrap 20 --json");
  ASSERT_EQ(three.status, 0) << three.err;
  EXPECT_NE(out.find(three.out.substr(0, three.out.size() - 1)), std::string::npos);
  const Outcome plot = run("check-design " + quoted(kConfig) + " --studies 2 --participants 2,3 --bootstrap 20 --plot " + quoted(dir / "grid.png"));
  ASSERT_EQ(plot.status, 0) << plot.err;
  EXPECT_NE(plot.out.find("2 studies of 2 participants"), std::string::npos) << plot.out;
  EXPECT_NE(plot.out.find("2 studies of 3 participants"), std::string::npos) << plot.out;
  EXPECT_GT(fs::file_size(dir / "grid.png"), 1000u);
  const Outcome bad = run("check-design " + quoted(kConfig) + " --participants 2,x");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("--participants 2,x: 'x' is not a count"), std::string::npos) << bad.err;
  EXPECT_EQ(run("check-design " + quoted(kConfig) + " --participants 2,3 --shard 0/2").status, 1);
}
