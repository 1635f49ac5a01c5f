#include <gtest/gtest.h>

#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/flight.h"
#include "ballistic/stimulus/source_jump.h"
#include "ballistic/stimulus/synthetic.h"
#include "support.h"

using namespace ballistic::stimulus;
using namespace ballistic::testing;

TEST(Flight, CmuClipsMatchTheManifest) {
  BALLISTIC_REQUIRE_SHARED();
  for (const auto& row : read_tsv(mocap_dir() / "MANIFEST.tsv")) {
    SCOPED_TRACE(row.at("file"));
    const Motion m = read_bvh(mocap_dir() / row.at("file"));
    const FlightDetection d = detect_flights(m);
    ASSERT_EQ(static_cast<int>(d.flights.size()), std::stoi(row.at("n_flights")));
    EXPECT_EQ(d.main().start_frame, std::stoi(row.at("flight_start_frame")));
    EXPECT_EQ(d.main().end_frame, std::stoi(row.at("flight_end_frame")));
    EXPECT_NEAR(d.ground, std::stod(row.at("ground_m")), 0.001);
    EXPECT_NEAR(d.main().duration(m.frame_time), std::stod(row.at("flight_duration_s")), 0.001);
    // The root's fitted gravity over the flight: the manifest's fit_g, within its rounding and
    // the small difference in fitted frames.
    const SourceJump s = prepare_source(m);
    EXPECT_NEAR(-s.root_fit.gravity, std::stod(row.at("fit_g_mps2")), 0.35);
  }
}

TEST(Flight, ThresholdIsConfigurable) {
  const Motion m = builtin_jump(4);
  const FlightPhase seven = detect_flights(m).main();
  FlightOptions options;
  options.clearance = 0.15;
  const FlightPhase fifteen = detect_flights(m, options).main();
  EXPECT_GT(fifteen.start_frame, seven.start_frame);
  EXPECT_LT(fifteen.end_frame, seven.end_frame);
}

TEST(Flight, NoFlightIsReported) {
  const Motion m = read_bvh(test_data_dir() / "noflight.bvh");
  const FlightDetection d = detect_flights(m);
  EXPECT_TRUE(d.flights.empty());
  EXPECT_THROW(d.main(), std::runtime_error);
  EXPECT_THROW(prepare_source(m), std::runtime_error);
}

TEST(Flight, SeveralFlightsAreAllListed) {
  // Heights of a lowest joint: two airborne spells of 0.2 s and 0.3 s at 100 Hz, one 0.02 s glitch.
  std::vector<double> h(200, 0.0);
  for (int i = 20; i < 40; ++i) h[i] = 0.2;
  for (int i = 60; i < 62; ++i) h[i] = 0.2;
  for (int i = 100; i < 130; ++i) h[i] = 0.2;
  const FlightDetection d = detect_flights(h, 0.01);
  ASSERT_EQ(d.flights.size(), 2u);
  EXPECT_EQ(d.flights[0].start_frame, 20);
  EXPECT_EQ(d.flights[0].end_frame, 40);
  EXPECT_EQ(d.main().start_frame, 100);
}
