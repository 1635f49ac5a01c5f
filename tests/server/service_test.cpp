// The study server's API without sockets (StudyService over a real database): every bad
// request is refused with a 4xx and a message and changes nothing; answers are idempotent;
// two services on one database (two server processes) stay in step through it. The same suite
// runs on SQLite and, through scripts/with-postgres.sh, on PostgreSQL.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ballistic/experiment/config.h"
#include "ballistic/experiment/session.h"
#include "ballistic/server/service.h"
#include "ballistic/server/store.h"
#include "ballistic/server/wire.h"
#include "support.h"

namespace {

namespace fs = std::filesystem;
using namespace ballistic;
using namespace ballistic::server;
using nlohmann::json;

const char* const kAdmin = "admin-token-for-tests";

std::string answer_body(int index, const std::string& response = "error", double rt = 0.5) {
  return json{{"response", response}, {"reaction_time", rt}, {"started", index * 3.0}, {"ended", index * 3.0 + 2.5}}.dump();
}

// A database for one test: a SQLite file in a fresh folder, or with BALLISTIC_POSTGRES_URL (the
// Postgres suites) that database, emptied first.
class Database : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "postgres") {
      const char* url = std::getenv("BALLISTIC_POSTGRES_URL");
      ASSERT_NE(url, nullptr) << "the PostgreSQL suite runs through scripts/with-postgres.sh, which sets BALLISTIC_POSTGRES_URL";
      url_ = url;
      auto db = connect_database(url_);
      db->execute("DROP TABLE IF EXISTS trials");
      db->execute("DROP TABLE IF EXISTS sessions");
      db->execute("DROP TABLE IF EXISTS schema_version");
    } else {
      std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();  // "Name/0"
      std::replace(name.begin(), name.end(), '/', '-');
      dir_ = fs::temp_directory_path() / ("ballistic-service-" + std::to_string(::getpid()) + "-" + name);
      fs::remove_all(dir_);
      fs::create_directories(dir_);
      url_ = (dir_ / "study.sqlite").string();
    }
    config_ = experiment::load_config(ballistic::testing::test_data_dir() / "configs" / "good.toml");
    sources_ = experiment::load_sources(config_);
    store_ = std::make_unique<StudyStore>(url_, 4);
    service_ = std::make_unique<StudyService>(config_, sources_, *store_, ServiceOptions{kAdmin});
  }
  void TearDown() override {
    service_.reset();
    store_.reset();
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  Response call(const std::string& method, const std::string& path, const std::string& body = "", const std::string& secret = "",
                StudyService* service = nullptr) {
    return (service ? *service : *service_).handle({method, path, body, secret.empty() ? "" : "Bearer " + secret});
  }
  // Starts participant `id`; returns its secret.
  std::string start(const std::string& id) {
    const Response r = call("POST", "/api/v1/sessions", json{{"participant", id}}.dump());
    EXPECT_EQ(r.status, 201) << r.body;
    return json::parse(r.body).at("secret").get<std::string>();
  }

  fs::path dir_;
  std::string url_;
  experiment::StudyConfig config_;
  experiment::Sources sources_;
  std::unique_ptr<StudyStore> store_;
  std::unique_ptr<StudyService> service_;
};

struct BadRequest {
  const char* what;
  std::string method, path, body;
  std::string secret;  // "p01", "p02" (their secrets), "admin", "wrong" or ""
  int status;
};

// A browser's refresh statistics for trial 1's answer (their fields then `more`), and an answer
// body holding `frames`.
std::string good_frames(const std::string& more) {
  return R"({"refresh_rate": 60, "mean_interval": 0.0167, "sd_interval": 0.0001, "longer_than_1_5": 0, "longer_than_1_2": 0,
             "refresh_times": [0, 0.0167, 0.0333])" + more + "}";
}
// `text` with its first `from` replaced by `to`.
std::string swapped(std::string text, const std::string& from, const std::string& to) {
  return text.replace(text.find(from), from.size(), to);
}
std::string frames_body(const std::string& frames) { return R"({"response": "error", "frames": )" + frames + "}"; }

TEST_P(Database, EveryBadRequestIsRefusedWithAMessageAndChangesNothing) {
  const std::string p01 = start("p01"), p02 = start("p02");
  ASSERT_EQ(call("PUT", "/api/v1/sessions/p01/trials/0", answer_body(0), p01).status, 200);
  const std::string wrong(64, 'a');
  const std::string s = "/api/v1/sessions", t = "/api/v1/sessions/p01/trials/";
  const std::vector<BadRequest> table = {
      {"an unknown version", "GET", "/api/v2/study", "", "", 404},
      {"an unknown route", "GET", "/api/v1/nothing", "", "", 404},
      {"the root", "GET", "/", "", "", 404},
      {"a route too deep", "PUT", t + "1/more", answer_body(1), "p01", 404},
      {"the wrong method for the study", "DELETE", "/api/v1/study", "", "", 405},
      {"the wrong method for a start", "GET", s, "", "", 405},
      {"the wrong method for an answer", "POST", t + "1", answer_body(1), "p01", 405},
      {"a start that is not JSON", "POST", s, "{\"participant\": ", "", 400},
      {"a start that is a list", "POST", s, "[\"p03\"]", "", 400},
      {"a start without an id", "POST", s, "{}", "", 400},
      {"an id that is a number", "POST", s, "{\"participant\": 5}", "", 400},
      {"an id that is a path", "POST", s, "{\"participant\": \"../p03\"}", "", 400},
      {"an id that is an option", "POST", s, "{\"participant\": \"--help\"}", "", 400},
      {"an empty id", "POST", s, "{\"participant\": \"\"}", "", 400},
      {"an id of 65 characters", "POST", s, json{{"participant", std::string(65, 'p')}}.dump(), "", 400},
      {"a start with an unknown field", "POST", s, "{\"participant\": \"p03\", \"admin\": true}", "", 400},
      {"a start with a secret that is not hex", "POST", s, "{\"participant\": \"p03\", \"secret\": \"xyz\"}", "", 400},
      {"a second start of a session in progress", "POST", s, "{\"participant\": \"p01\"}", "", 409},
      {"a resume with the wrong secret", "POST", s, json{{"participant", "p01"}, {"secret", wrong}}.dump(), "", 409},
      {"a body over the limit", "POST", s, json{{"participant", std::string(kMaxBodyBytes, 'p')}}.dump(), "", 413},
      {"a state without a secret", "GET", s + "/p01", "", "", 401},
      {"a state with the wrong secret", "GET", s + "/p01", "", "wrong", 401},
      {"another participant's state", "GET", s + "/p01", "", "p02", 401},
      {"the state of nobody", "GET", s + "/p09", "", "p01", 404},
      {"an id in the path that breaks the rules", "GET", s + "/-p01", "", "p01", 404},
      {"bytes in the path that are not UTF-8", "PUT", s + "/p\xff/trials/\xfe", answer_body(1), "p01", 404},
      {"an answer without a secret", "PUT", t + "1", answer_body(1), "", 401},
      {"an answer with another participant's secret", "PUT", t + "1", answer_body(1), "p02", 401},
      {"an answer for nobody", "PUT", s + "/p09/trials/0", answer_body(0), "p01", 404},
      {"an index out of order", "PUT", t + "5", answer_body(5), "p01", 409},
      {"a stored index with another answer", "PUT", t + "0", answer_body(0, "no error"), "p01", 409},
      {"a stored index with another reaction time", "PUT", t + "0", answer_body(0, "error", 0.7), "p01", 409},
      {"an index that is not a number", "PUT", t + "abc", answer_body(1), "p01", 400},
      {"a negative index", "PUT", t + "-1", answer_body(1), "p01", 400},
      {"an index too large", "PUT", t + "99999999", answer_body(1), "p01", 400},
      {"an answer that is not JSON", "PUT", t + "1", "response=error", "p01", 400},
      {"an answer without a response", "PUT", t + "1", "{\"reaction_time\": 0.5}", "p01", 400},
      {"a response the scheme does not know", "PUT", t + "1", "{\"response\": \"maybe\"}", "p01", 400},
      {"a 2AFC response in a yes/no study", "PUT", t + "1", "{\"response\": \"1\"}", "p01", 400},
      {"a rating in a study without ratings", "PUT", t + "1", "{\"response\": \"error\", \"rating\": 5}", "p01", 400},
      {"a rating out of range", "PUT", t + "1", "{\"response\": \"error\", \"rating\": 12}", "p01", 400},
      {"a negative reaction time", "PUT", t + "1", "{\"response\": \"error\", \"reaction_time\": -1}", "p01", 400},
      {"a reaction time that is text", "PUT", t + "1", "{\"response\": \"error\", \"reaction_time\": \"fast\"}", "p01", 400},
      {"an end before the start", "PUT", t + "1", "{\"response\": \"error\", \"started\": 5, \"ended\": 4}", "p01", 400},
      {"an answer with an unknown field", "PUT", t + "1", "{\"response\": \"error\", \"positive\": true}", "p01", 400},
      {"anticipations that are not a list", "PUT", t + "1", "{\"response\": \"error\", \"anticipations\": 3}", "p01", 400},
      {"dropped frames that are fractional", "PUT", t + "1", "{\"response\": \"error\", \"dropped_frames\": 1.5}", "p01", 400},
      {"frames that are not an object", "PUT", t + "1", frames_body("[]"), "p01", 400},
      {"frames without refresh times", "PUT", t + "1", frames_body(R"({"refresh_rate": 60, "mean_interval": 0.0167, "sd_interval": 0,
          "longer_than_1_5": 0, "longer_than_1_2": 0})"), "p01", 400},
      {"frames with a field the API does not know", "PUT", t + "1", frames_body(good_frames(R"(, "vsync": true)")), "p01", 400},
      {"frames at a refresh rate of 0 Hz", "PUT", t + "1", frames_body(swapped(good_frames(""), "\"refresh_rate\": 60", "\"refresh_rate\": 0")), "p01", 400},
      {"refresh times that go back", "PUT", t + "1", frames_body(swapped(good_frames(""), "[0, 0.0167, 0.0333]", "[0, 0.0333, 0.0167]")), "p01", 400},
      {"a count of long frames that is fractional", "PUT", t + "1", frames_body(swapped(good_frames(""), "\"longer_than_1_5\": 0", "\"longer_than_1_5\": 0.5")),
       "p01", 400},
      {"a simulated participant where the study takes none", "POST", s, R"({"participant": "p03", "observer": "sdtyn:alpha=0.3,beta=1"})", "", 403},
      {"an empty observer", "POST", s, R"({"participant": "p03", "observer": ""})", "", 400},
      {"admin status without the token", "GET", "/api/v1/admin/status", "", "", 401},
      {"admin status with a participant's secret", "GET", "/api/v1/admin/status", "", "p01", 401},
      {"admin export with the wrong token", "GET", "/api/v1/admin/export", "", "wrong", 401},
      {"an unknown admin endpoint", "GET", "/api/v1/admin/delete", "", "admin", 404},
  };
  ASSERT_GE(table.size(), 30u);
  const std::vector<std::string> lines_before = store_->trial_lines(config_.name, "p01");
  const std::vector<SessionRow> sessions_before = store_->sessions(config_.name);  // p01 and p02, every field
  for (const BadRequest& b : table) {
    const std::string secret = b.secret == "p01" ? p01 : b.secret == "p02" ? p02 : b.secret == "admin" ? kAdmin : b.secret == "wrong" ? wrong : "";
    const Response r = call(b.method, b.path, b.body, secret);
    EXPECT_EQ(r.status, b.status) << b.what << ": " << r.body;
    const json j = json::parse(r.body, nullptr, false);
    EXPECT_TRUE(j.is_object() && j.contains("error") && !j.at("error").get<std::string>().empty()) << b.what << ": " << r.body;
    EXPECT_EQ(store_->trial_lines(config_.name, "p01"), lines_before) << b.what;
    EXPECT_TRUE(store_->sessions(config_.name) == sessions_before) << b.what;
  }
  // ... and the service goes on serving.
  const Response next = call("PUT", t + "1", answer_body(1), p01);
  EXPECT_EQ(next.status, 200) << next.body;
  EXPECT_EQ(store_->session(config_.name, "p01")->trials, 2);
}

// A browser's answer: its refresh statistics go into the trial's record as they came.
TEST_P(Database, ABrowsersFrameTimingIsInTheTrialsRecord) {
  const std::string secret = start("p01");
  const Response r = call("PUT", "/api/v1/sessions/p01/trials/0", frames_body(good_frames("")), secret);
  ASSERT_EQ(r.status, 200) << r.body;
  const logging::TrialRecord stored = logging::from_json_line(store_->trial_lines(config_.name, "p01").at(0));
  ASSERT_TRUE(stored.frames.has_value());
  EXPECT_EQ(stored.frames->refresh_rate, 60.0);
  EXPECT_EQ(stored.frames->refresh_times, (std::vector<double>{0, 0.0167, 0.0333}));
  EXPECT_EQ(stored.frames->sd_interval, 0.0001);
}

TEST_P(Database, AnAnswerSentAgainIsStoredOnceAndAResumeGetsTheRecords) {
  const std::string secret = start("p01");
  for (int i = 0; i < 3; ++i) {
    const Response first = call("PUT", "/api/v1/sessions/p01/trials/" + std::to_string(i), answer_body(i), secret);
    ASSERT_EQ(first.status, 200) << first.body;
    EXPECT_TRUE(json::parse(first.body).at("stored").get<bool>());
    const Response again = call("PUT", "/api/v1/sessions/p01/trials/" + std::to_string(i), answer_body(i), secret);
    ASSERT_EQ(again.status, 200) << again.body;
    EXPECT_FALSE(json::parse(again.body).at("stored").get<bool>());
    EXPECT_EQ(json::parse(again.body).at("next"), json::parse(first.body).at("next"));
  }
  EXPECT_EQ(store_->trial_lines(config_.name, "p01").size(), 3u);
  // A reload: the start again with the secret resumes, with the three records and trial 3 next.
  const Response resumed = call("POST", "/api/v1/sessions", json{{"participant", "p01"}, {"secret", secret}}.dump());
  ASSERT_EQ(resumed.status, 200) << resumed.body;
  const json j = json::parse(resumed.body);
  EXPECT_EQ(j.at("trials"), 3);
  ASSERT_EQ(j.at("records").size(), 3u);
  EXPECT_EQ(j.at("records")[2].at("index"), 2);
  EXPECT_EQ(j.at("next").at("index"), 3);
  // The records are the log's: their chain verifies line by line.
  std::uint32_t crc = 0;
  for (const std::string& line : store_->trial_lines(config_.name, "p01")) {
    std::uint32_t stored = 0;
    EXPECT_NO_THROW(logging::unseal_line(line, crc, stored));
    crc = stored;
  }
  EXPECT_EQ(store_->session(config_.name, "p01")->last_crc, crc);
}

TEST_P(Database, TwoServicesOnOneDatabaseStayInStepThroughIt) {
  StudyService other(config_, sources_, *store_, ServiceOptions{kAdmin});  // a second server process
  const std::string secret = start("p01");
  ASSERT_EQ(call("PUT", "/api/v1/sessions/p01/trials/0", answer_body(0), secret, &other).status, 200);  // the other holds trial 0 now
  ASSERT_EQ(call("PUT", "/api/v1/sessions/p01/trials/1", answer_body(1), secret).status, 200);         // this one stores trial 1
  // The other's engine is a trial behind; it catches up from the database before it answers.
  EXPECT_EQ(call("PUT", "/api/v1/sessions/p01/trials/1", answer_body(1, "no error"), secret, &other).status, 409);
  EXPECT_EQ(call("PUT", "/api/v1/sessions/p01/trials/1", answer_body(1), secret, &other).status, 200);
  const Response two = call("PUT", "/api/v1/sessions/p01/trials/2", answer_body(2), secret, &other);
  ASSERT_EQ(two.status, 200) << two.body;
  EXPECT_EQ(json::parse(call("GET", "/api/v1/sessions/p01", "", secret).body).at("trials"), 3);
  EXPECT_EQ(store_->trial_lines(config_.name, "p01").size(), 3u);
}

TEST_P(Database, OfTwoStoresAppendingOneTrialTheSecondChangesNothing) {
  StudyStore other(url_, 2);  // another process's connections
  start("p01");
  const std::string a = R"({"index":0,"a":1})", b = R"({"index":0,"b":2})";
  EXPECT_TRUE(store_->append_trial(config_.name, "p01", 0, a, 11, nullptr));
  EXPECT_FALSE(other.append_trial(config_.name, "p01", 0, b, 22, nullptr));
  EXPECT_FALSE(other.append_trial(config_.name, "p01", 2, b, 22, nullptr));  // not the next either
  EXPECT_EQ(store_->trial_lines(config_.name, "p01"), std::vector<std::string>{a});
  EXPECT_EQ(other.session(config_.name, "p01")->last_crc, 11u);
  const SessionEnd end{"complete", "{}"};
  EXPECT_TRUE(other.append_trial(config_.name, "p01", 1, b, 33, &end));
  EXPECT_FALSE(store_->append_trial(config_.name, "p01", 2, a, 44, nullptr));  // the session has ended
  EXPECT_EQ(store_->session(config_.name, "p01")->state, "complete");
  EXPECT_EQ(store_->trial_lines(config_.name, "p01").size(), 2u);
}

TEST_P(Database, TwoProcessesRacingOnOneParticipantStoreEachTrialOnce) {
  StudyStore other_store(url_, 4);
  StudyService other(config_, sources_, other_store, ServiceOptions{kAdmin});  // a second process, its own connections
  const std::string secret = start("p01");
  std::atomic<int> refused{0}, answered{0};
  const auto racer = [&](StudyService* service) {
    for (int k = 0; k < 60; ++k) {
      const Response state = call("GET", "/api/v1/sessions/p01", "", secret, service);
      if (state.status != 200) {
        ++refused;
        continue;
      }
      const json j = json::parse(state.body);
      if (j.at("next").is_null()) return;
      const int i = j.at("trials").get<int>();  // perhaps stored by the other before this one's answer arrives: then a no-op
      const Response r = call("PUT", "/api/v1/sessions/p01/trials/" + std::to_string(i), answer_body(i), secret, service);
      r.status == 200 ? ++answered : ++refused;
    }
  };
  std::thread a(racer, service_.get()), b(racer, &other);
  a.join();
  b.join();
  EXPECT_EQ(refused.load(), 0);
  const std::vector<std::string> lines = store_->trial_lines(config_.name, "p01");
  EXPECT_GE(lines.size(), 60u);
  std::uint32_t crc = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::uint32_t stored = 0;
    const logging::TrialRecord r = logging::unseal_line(lines[i], crc, stored);
    EXPECT_EQ(r.index, static_cast<int>(i));
    crc = stored;
  }
  EXPECT_EQ(store_->session(config_.name, "p01")->trials, static_cast<int>(lines.size()));
  EXPECT_EQ(store_->session(config_.name, "p01")->last_crc, crc);
}

TEST_P(Database, ASessionRunsToItsEndAndACompleteParticipantIsRefused) {
  const std::string secret = start("p01");
  int i = 0;
  for (;; ++i) {
    const Response r = call("PUT", "/api/v1/sessions/p01/trials/" + std::to_string(i), answer_body(i, i % 2 ? "error" : "no error"), secret);
    ASSERT_EQ(r.status, 200) << r.body;
    if (json::parse(r.body).at("next").is_null()) break;
    ASSERT_LT(i, 1000);
  }
  const SessionRow row = *store_->session(config_.name, "p01");
  EXPECT_EQ(row.state, "complete");
  EXPECT_EQ(row.trials, i + 1);
  const logging::Manifest m = logging::parse_manifest(row.manifest);
  EXPECT_EQ(m.state, logging::SessionState::Complete);
  EXPECT_EQ(m.trials, i + 1);
  EXPECT_EQ(m.log_crc, logging::crc_hex(row.last_crc));
  EXPECT_EQ(call("PUT", "/api/v1/sessions/p01/trials/" + std::to_string(i + 1), answer_body(i + 1), secret).status, 409);
  const Response again = call("POST", "/api/v1/sessions", json{{"participant", "p01"}, {"secret", secret}}.dump());
  EXPECT_EQ(again.status, 409) << again.body;
  const json status = json::parse(call("GET", "/api/v1/admin/status", "", kAdmin).body);
  EXPECT_EQ(status.at("complete"), 1);
  EXPECT_EQ(status.at("trials"), i + 1);
}

TEST_P(Database, ANewerSchemaIsRefused) {
  store_.reset();
  {
    auto db = connect_database(url_);
    db->execute("UPDATE schema_version SET version = $1", {std::to_string(kSchemaVersion + 1)});
  }
  try {
    StudyStore newer(url_, 1);
    FAIL() << "a database of a newer schema was opened";
  } catch (const DatabaseError& e) {
    EXPECT_NE(std::string(e.what()).find("newer than this program's"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Sqlite, Database, ::testing::Values("sqlite"));
INSTANTIATE_TEST_SUITE_P(Postgres, Database, ::testing::Values("postgres"));

}  // namespace
