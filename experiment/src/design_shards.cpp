// check-design's shards: a part of the studies as JSON lines, and the parts put back together.
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "ballistic/core/file_read.h"
#include "ballistic/core/hash.h"
#include "ballistic/experiment/design_check.h"
#include "formatting.h"

namespace ballistic::experiment {
namespace {

using nlohmann::json;
constexpr const char* kShardKey = "ballistic_check_design_shard";  // its value: the format's version
constexpr std::size_t kMaxShardBytes = std::size_t{256} << 20;

double number(const json& j) { return j.is_null() ? NAN : j.get<double>(); }
std::array<double, 2> pair(const json& j) { return {number(j.at(0)), number(j.at(1))}; }

json study_json(const StudyResult& s) {
  json conditions = json::array(), comparisons = json::array();
  for (const StudyResult::Condition& c : s.conditions)
    conditions.push_back({{"group_threshold", number_or_null(c.group_threshold)}, {"group_ci", interval_or_null(c.group_ci)},
                          {"planted", c.has_planted ? json(c.planted) : json(nullptr)}, {"zero", c.zero}, {"n_trials", c.n_trials}});
  for (const StudyResult::Comparison& c : s.comparisons)
    comparisons.push_back({{"a", c.a}, {"b", c.b}, {"ratio", number_or_null(c.ratio)}, {"ratio_ci", interval_or_null(c.ratio_ci)},
                           {"p_threshold", number_or_null(c.p_threshold)}});
  return {{"study", s.index}, {"conditions", conditions}, {"comparisons", comparisons}};
}

StudyResult study_from(const json& j) {
  StudyResult s;
  s.index = j.at("study").get<int>();
  for (const json& c : j.at("conditions")) {
    StudyResult::Condition r;
    r.group_threshold = number(c.at("group_threshold"));
    r.group_ci = pair(c.at("group_ci"));
    r.has_planted = !c.at("planted").is_null();
    r.planted = r.has_planted ? c.at("planted").get<double>() : 0.0;
    r.zero = c.at("zero").get<double>();
    r.n_trials = c.at("n_trials").get<int>();
    s.conditions.push_back(r);
  }
  for (const json& c : j.at("comparisons"))
    s.comparisons.push_back({c.at("a").get<std::string>(), c.at("b").get<std::string>(), number(c.at("ratio")), number(c.at("p_threshold")),
                             pair(c.at("ratio_ci"))});
  return s;
}

// One shard file: its header and studies. Throws "FILE:LINE: why".
struct Shard {
  json header;
  std::vector<StudyResult> studies;
};
Shard read_shard(const std::filesystem::path& file) {
  std::istringstream in(core::read_regular_file(file, {kMaxShardBytes, "a check-design shard"}));
  Shard s;
  std::string line;
  int number = 0;
  const auto fail = [&](const std::string& why) { throw std::runtime_error(file.string() + ":" + std::to_string(number) + ": " + why); };
  while (std::getline(in, line)) {
    ++number;
    json j;
    try {
      j = json::parse(line);
      if (number == 1) {
        if (!j.is_object() || !j.contains(kShardKey)) fail("not a check-design shard (no header line)");
        if (j.at(kShardKey).get<int>() != 1) fail("a shard of another format version");
        s.header = j;
      } else {
        s.studies.push_back(study_from(j));
      }
    } catch (const json::exception& e) {
      fail(std::string("malformed: ") + e.what());
    }
  }
  if (number == 0) fail("empty: not a check-design shard");
  return s;
}

}  // namespace

std::string study_result_json(const StudyResult& s) { return study_json(s).dump(); }

StudyResult parse_study_result(const std::string& line) {
  try {
    return study_from(json::parse(line));
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("a study result: ") + e.what());
  }
}

std::string design_check_json(const DesignCheck& d) {
  nlohmann::json conditions = nlohmann::json::array();
  for (const ConditionCheck& c : d.conditions)
    conditions.push_back({{"id", c.id},
                          {"unit", c.unit},
                          {"truth", c.has_truth ? nlohmann::json(c.truth) : nlohmann::json(nullptr)},
                          {"mean", number_or_null(c.mean)},
                          {"bias", number_or_null(c.bias)},
                          {"sd", number_or_null(c.sd)},
                          {"coverage", number_or_null(c.coverage)},
                          {"mean_trials", c.mean_trials},
                          {"fitted", c.fitted},
                          {"failures", c.failures}});
  nlohmann::json comparisons = nlohmann::json::array();
  for (const ComparisonCheck& c : d.comparisons)
    comparisons.push_back({{"a", c.a},
                           {"b", c.b},
                           {"planted_ratio", number_or_null(c.truth)},
                           {"mean_ratio", number_or_null(c.mean_ratio)},
                           {"power", number_or_null(c.power)},
                           {"ratio_coverage", number_or_null(c.ratio_coverage)},
                           {"tested", c.tested}});
  const json out = {{"studies", d.studies},       {"participants", d.participants}, {"ok", d.ok()},
                    {"tolerances_set", d.tolerances_set}, {"conditions", conditions},   {"comparisons", comparisons}};
  return out.dump(2);
}

std::string shard_lines(const StudyConfig& config, const DesignCheckOptions& o, const std::vector<StudyResult>& studies) {
  const json header = {{kShardKey, 1},
                       {"config", config.path.filename().string()},
                       {"config_hash", core::hex64(core::fnv1a64(config.text))},
                       {"config_text", config.text},
                       {"seed", o.seed},
                       {"studies", o.studies},
                       {"participants", o.participants},
                       {"bootstrap", o.bootstrap},
                       {"shard", o.shard},
                       {"shards", o.shards}};
  std::string out = header.dump() + "\n";
  for (const StudyResult& s : studies) out += study_json(s).dump() + "\n";
  return out;
}

MergedShards merge_shards(const std::vector<std::filesystem::path>& files) {
  if (files.empty()) throw std::runtime_error("check-design merge: no shards given");
  std::map<int, std::filesystem::path> given;  // shard index: its file
  std::map<int, StudyResult> studies;
  json first;
  for (const std::filesystem::path& file : files) {
    Shard s = read_shard(file);
    const json& h = s.header;
    if (first.is_null()) first = h;
    for (const char* key : {"config_hash", "seed", "studies", "participants", "bootstrap", "shards"})
      if (h.at(key) != first.at(key))
        throw std::runtime_error(file.string() + ": its " + key + " (" + h.at(key).dump() + ") differs from " + files.front().string() +
                                 "'s (" + first.at(key).dump() + "): shards of one check only");
    const int shard = h.at("shard").get<int>(), shards = h.at("shards").get<int>();
    if (const auto twice = given.find(shard); twice != given.end())
      throw std::runtime_error(file.string() + ": shard " + std::to_string(shard) + "/" + std::to_string(shards) + " is given twice (also " +
                               twice->second.string() + ")");
    given[shard] = file;
    for (StudyResult& r : s.studies) {
      if (r.index % shards != shard || r.index >= h.at("studies").get<int>() || studies.count(r.index))
        throw std::runtime_error(file.string() + ": study " + std::to_string(r.index) + " does not belong to shard " + std::to_string(shard));
      studies[r.index] = std::move(r);
    }
  }
  const int shards = first.at("shards").get<int>(), count = first.at("studies").get<int>();
  for (int k = 0; k < shards; ++k)
    if (!given.count(k)) throw std::runtime_error("check-design merge: shard " + std::to_string(k) + "/" + std::to_string(shards) + " is missing");
  if (static_cast<int>(studies.size()) != count)
    throw std::runtime_error("check-design merge: the shards hold " + std::to_string(studies.size()) + " of " + std::to_string(count) +
                             " studies");
  MergedShards m;
  m.config = parse_config(first.at("config_text").get<std::string>(), first.at("config").get<std::string>());
  m.options.seed = first.at("seed").get<std::uint64_t>();
  m.options.studies = count;
  m.options.participants = first.at("participants").get<int>();
  m.options.bootstrap = first.at("bootstrap").get<int>();
  for (auto& [index, r] : studies) m.studies.push_back(std::move(r));
  return m;
}

}  // namespace ballistic::experiment
