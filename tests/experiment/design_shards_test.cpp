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
  std::ofstream(dir / "junk.jsonl") << "{\"a\": 1}\n";
  refused(" " + quoted(dir / "junk.jsonl"), "junk.jsonl:1: not a check-design shard");
}
