#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ballistic/logging/log.h"

using namespace ballistic::logging;
namespace fs = std::filesystem;

namespace {

TrialRecord sample_record() {
  TrialRecord r;
  r.index = 41;
  r.block = 2;
  r.condition = "H_accel";
  r.staircase = 3;
  r.level = 0.1234567890123;
  r.level_unit = "m/s";
  r.error = "horizontal";
  r.error_horizontal = 0.1234567890123;
  r.error_vertical = 0;
  r.error_gravity = -9.8;
  r.source = "clips/jump \"best\", take 2.bvh";
  r.kind = ballistic::core::TrialKind::Catch;
  r.interval_with_error = 0;
  r.put_back = true;
  r.response = "no error";
  r.positive = false;
  r.rating = 7;
  r.reaction_time = 0.8125;
  r.dropped_frames = 1;
  r.started = 12.5;
  r.ended = 15.25;
  r.render = ballistic::core::Render::Sphere;
  r.anticipations = std::vector<KeyEvent>{{"X", 0.25}, {"KP_3", 1.5}};
  r.fast = true;
  r.reshown = 1;
  r.other_source = "builtin:3";
  r.achieved_gravity = -12.31;
  r.frames = ballistic::logging::FrameStats{59.94, 0.0167, 0.0004, 1, 2, {0.0, 0.0167, 0.05}};
  return r;
}

std::string run_python(const std::string& script) {
  FILE* p = popen(("/usr/bin/python3 -c '" + script + "'").c_str(), "r");
  if (!p) return "";
  std::string out;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  pclose(p);
  return out;
}

}  // namespace

TEST(TrialRecord, EveryFieldSurvivesAJsonLine) {
  const TrialRecord r = sample_record();
  const TrialRecord back = from_json_line(to_json_line(r));
  EXPECT_EQ(to_json_line(back), to_json_line(r));
  EXPECT_EQ(back.source, r.source);
  EXPECT_EQ(back.level, r.level);
  EXPECT_EQ(back.put_back, true);
  EXPECT_EQ(back.rating, 7);
  const nlohmann::json j = nlohmann::json::parse(to_json_line(r));
  EXPECT_EQ(j.size(), 28u);
  EXPECT_EQ(back.frames, r.frames);  // a browser's refreshes
  EXPECT_EQ(j["frames"]["refresh_times"][2], 0.05);
  nlohmann::json bad_frames = j;
  bad_frames["frames"]["refresh_times"][1] = "soon";
  EXPECT_THROW(from_json_line(bad_frames.dump()), std::invalid_argument);
  bad_frames = j;
  bad_frames["frames"].erase("sd_interval");
  EXPECT_THROW(from_json_line(bad_frames.dump()), std::invalid_argument);
  EXPECT_EQ(back.other_source, std::optional<std::string>("builtin:3"));
  EXPECT_EQ(back.achieved_gravity, std::optional<double>(-12.31));
  EXPECT_EQ(back.anticipations, r.anticipations);  // a person's keys during the stimulus, with their times
  EXPECT_EQ(back.fast, std::optional<bool>(true));
  EXPECT_EQ(back.reshown, std::optional<int>(1));
  EXPECT_EQ(j["anticipations"][1]["key"], "KP_3");
  nlohmann::json bad_keys = j;
  bad_keys["anticipations"] = nlohmann::json::array({{{"key", "X"}}});  // no time
  EXPECT_THROW(from_json_line(bad_keys.dump()), std::invalid_argument);
  nlohmann::json missing = j;
  missing.erase("reaction_time");
  try {
    from_json_line(missing.dump());
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "missing field 'reaction_time'");
  }
}

// R and pandas read trials.csv with an RFC 4180 reader: Python's csv module gives back every
// field as written, commas and quotes included.
TEST(TrialsCsv, PythonsCsvModuleReadsBackTheSameFields) {
  const fs::path dir = fs::temp_directory_path() / ("ballistic-csv-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path csv = dir / "trials.csv";
  const TrialRecord r = sample_record();
  write_trials_csv(csv, {{"study1", "p, \"one\"", "session-001", r}, {"study1", "p2", "session-001", TrialRecord{}}});
  const std::string out =
      run_python("import csv, json, sys; rows = list(csv.DictReader(open(\"" + csv.string() + "\", newline=\"\"))); print(json.dumps(rows))");
  ASSERT_FALSE(out.empty()) << "no output from /usr/bin/python3";
  const nlohmann::json rows = nlohmann::json::parse(out);
  ASSERT_EQ(rows.size(), 2u);
  const nlohmann::json& row = rows[0];
  EXPECT_EQ(row.size(), 31u);  // study, participant, session and the record's 28 fields
  EXPECT_EQ(row["frames"], "rate=59.94;mean=0.0167;sd=4e-04;over_1.5=1;over_1.2=2");
  EXPECT_EQ(rows[1]["frames"], "");
  EXPECT_EQ(row["other_source"], "builtin:3");
  EXPECT_EQ(std::stod(row["achieved_gravity"].get<std::string>()), -12.31);
  EXPECT_EQ(rows[1]["achieved_gravity"], "");
  EXPECT_EQ(row["anticipations"], "X@0.25;KP_3@1.5");
  EXPECT_EQ(row["fast"], "1");
  EXPECT_EQ(row["reshown"], "1");
  EXPECT_EQ(rows[1]["fast"], "");  // not a person's trial
  EXPECT_EQ(row["participant"], "p, \"one\"");
  EXPECT_EQ(row["source"], r.source);
  EXPECT_EQ(row["condition"], "H_accel");
  EXPECT_EQ(row["response"], "no error");
  EXPECT_EQ(std::stod(row["level"].get<std::string>()), r.level);
  EXPECT_EQ(row["put_back"], "1");
  EXPECT_EQ(row["rating"], "7");
  EXPECT_EQ(rows[1]["participant"], "p2");
  EXPECT_EQ(rows[1]["source"], "");
  EXPECT_EQ(row["render"], "sphere");
  EXPECT_EQ(rows[1]["render"], "");  // not recorded
  EXPECT_EQ(row["kind"], "catch");
  EXPECT_EQ(rows[1]["kind"], "test");
  // A line from before the field reads with it unset; one written without it leaves it out.
  const std::string line = to_json_line(TrialRecord{});
  EXPECT_EQ(line.find("render"), std::string::npos);
  EXPECT_FALSE(from_json_line(line).render.has_value());
  EXPECT_EQ(from_json_line(to_json_line(r)).render, std::optional(ballistic::core::Render::Sphere));
  fs::remove_all(dir);
}

// A record's kind and render mode, and a manifest's state, are written by name and read back
// only from their names: any other string is refused, naming the field.
TEST(TrialRecord, KindsRenderModesAndStatesAreNamed) {
  TrialRecord r = sample_record();
  r.kind = ballistic::core::TrialKind::Training;
  const std::string line = to_json_line(r);
  EXPECT_NE(line.find("\"kind\":\"training\""), std::string::npos) << line;
  EXPECT_NE(line.find("\"render\":\"sphere\""), std::string::npos) << line;
  EXPECT_EQ(from_json_line(line).kind, ballistic::core::TrialKind::Training);
  for (const auto& [field, bad] : {std::pair{"kind", "Test"}, {"kind", "practice"}, {"render", "cube"}}) {
    nlohmann::json j = nlohmann::json::parse(line);
    j[field] = bad;
    try {
      from_json_line(j.dump());
      ADD_FAILURE() << field << " = " << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + field + "'"), std::string::npos) << e.what();
    }
  }
  Manifest m;
  m.state = SessionState::Aborted;
  const fs::path path = fs::temp_directory_path() / ("ballistic-state-" + std::to_string(::getpid()) + ".json");
  write_manifest(path, m);
  EXPECT_EQ(read_manifest(path).state, SessionState::Aborted);
  nlohmann::json j = nlohmann::json::parse(std::ifstream(path));
  EXPECT_EQ(j["state"], "aborted");
  j["state"] = "finished";
  EXPECT_THROW(parse_manifest(j.dump()), std::invalid_argument);
  fs::remove(path);
}

// A simulation's log (fsync'd once, at close) still writes each record at once: a program that
// dies between two trials leaves every record before it readable, and a second log resuming it
// chains on.
TEST(TrialLog, RecordsWrittenOnCloseDurabilityAreReadableAtOnce) {
  const fs::path dir = fs::temp_directory_path() / ("ballistic_log_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "trials.jsonl";
  TrialRecord r = sample_record();
  std::uint32_t crc = 0;
  {
    TrialLog log(path, 0, Durability::OnClose);
    for (int i = 0; i < 3; ++i) {
      r.index = i;
      log.append(r);
      EXPECT_EQ(read_log(path).trials.size(), static_cast<std::size_t>(i + 1));  // before any fsync or close
    }
    crc = log.last_crc();
  }  // destroyed without close(), as when a session throws
  {
    TrialLog log(path, crc, Durability::EveryRecord);
    r.index = 3;
    log.append(r);
    log.close();
    log.close();  // a second close does nothing
  }
  const RecoveredLog back = read_log(path);
  ASSERT_EQ(back.trials.size(), 4u);
  EXPECT_TRUE(back.damage.empty()) << back.damage;
  EXPECT_EQ(back.trials[3].index, 3);
  fs::remove_all(dir);
}

// The participant's stream is written when known and may be missing (manifests before 0.2).
TEST(Manifest, TheParticipantStreamIsOptional) {
  Manifest m;
  m.study = "s";
  m.participant = "p";
  m.session = "session-001";
  m.participant_stream = 18446744073709551557ULL;  // needs all 64 bits
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("ballistic-manifest-" + std::to_string(::getpid()) + ".json");
  write_manifest(path, m);
  const Manifest back = read_manifest(path);
  ASSERT_TRUE(back.participant_stream.has_value());
  EXPECT_EQ(*back.participant_stream, 18446744073709551557ULL);
  m.participant_stream.reset();
  write_manifest(path, m);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text.find("participant_stream"), std::string::npos);
  EXPECT_FALSE(read_manifest(path).participant_stream.has_value());
  std::string wrong = text;
  wrong.insert(wrong.find('{') + 1, "\"participant_stream\": -3,");
  EXPECT_THROW(parse_manifest(wrong), std::invalid_argument);
  std::filesystem::remove(path);
}

// A finished session's manifest vouches for its config text by config_hash: the standard FNV-1a
// 64 now, and the hash manifests before 0.3 wrote (its offset basis one digit short; the value
// below was worked out apart from this code, by that formula) still verifies. A hash of another
// text does not.
TEST(Manifest, TheConfigHashIsStandardFnv1aAndOldManifestsStillVerify) {
  const std::string text = "[study]\nname = \"tiny\"\n";
  EXPECT_EQ(config_hash(text), "b379e85fc7c5172c");
  EXPECT_EQ(config_hash(""), "cbf29ce484222325");  // FNV-1a 64's offset basis
  const fs::path root = fs::temp_directory_path() / ("ballistic-hash-" + std::to_string(::getpid()));
  const fs::path dir = root / "tiny" / "p" / "session-001";  // where the program puts it
  fs::remove_all(root);
  fs::create_directories(dir);
  std::uint32_t crc = 0;
  {
    TrialLog log(dir / "trials.jsonl");
    log.append(sample_record());
    crc = log.last_crc();
  }
  Manifest m;
  m.study = "tiny";
  m.participant = "p";
  m.session = "session-001";
  m.config = text;
  m.state = SessionState::Complete;
  m.trials = 1;
  m.log_crc = crc_hex(crc);
  for (const char* hash : {"b379e85fc7c5172c", "e42c565a4f0091ea"}) {
    m.config_hash = hash;
    write_manifest(dir / "manifest.json", m);
    const SessionCheck check = check_session(dir);
    EXPECT_TRUE(check.ok()) << hash << ": " << check.problem;
  }
  m.config_hash = config_hash(text + " ");
  write_manifest(dir / "manifest.json", m);
  const SessionCheck edited = check_session(dir);
  EXPECT_FALSE(edited.ok());
  EXPECT_NE(edited.problem.find("config_hash"), std::string::npos) << edited.problem;
  fs::remove_all(root);
}

// Sessions are ordered by number, not by name: after session-999 comes session-1000, which
// is the latest (and --resume continues it); a new session takes the number after it, and never
// an existing one.
TEST(Sessions, SortByNumber) {
  const fs::path out = fs::temp_directory_path() / ("ballistic-sessions-" + std::to_string(::getpid()));
  fs::remove_all(out);
  for (const char* name : {"session-002", "session-999", "session-1000", "session-010"})
    fs::create_directories(out / "s" / "p" / name);
  const std::vector<fs::path> all = sessions(out, "s", "p");
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].filename(), "session-002");
  EXPECT_EQ(all[1].filename(), "session-010");
  EXPECT_EQ(all[2].filename(), "session-999");
  EXPECT_EQ(all[3].filename(), "session-1000");
  EXPECT_EQ(latest_session(out, "s", "p")->filename(), "session-1000");
  EXPECT_EQ(next_session_number(out, "s", "p"), 1001u);
  EXPECT_EQ(create_session(out, "s", "p", 1001).filename(), "session-1001");
  EXPECT_EQ(latest_session(out, "s", "p")->filename(), "session-1001");
  EXPECT_THROW(create_session(out, "s", "p", 1001), std::runtime_error);  // never an existing one
  fs::remove_all(out);
}
