// Each module's umbrella header stands on its own, and all of them together in one file.
#include "ballistic/analysis.h"
#include "ballistic/core.h"
#include "ballistic/display.h"
#include "ballistic/experiment.h"
#include "ballistic/logging.h"
#include "ballistic/server.h"
#include "ballistic/staircase.h"
#include "ballistic/stimulus.h"

#include <gtest/gtest.h>

namespace b = ballistic;

TEST(Umbrellas, EveryModuleIsReachableThroughItsOwnHeader) {
  EXPECT_EQ(b::core::kGravity, -9.8);
  EXPECT_EQ(b::stimulus::builtin_jump(1).skeleton.joints.empty(), false);
  EXPECT_EQ(b::staircase::rule_name(b::staircase::parse_rule("3-down-1-up")), "1-up-3-down");
  EXPECT_NEAR(b::analysis::dprime_2afc(b::core::normal_cdf(1.0 / std::sqrt(2.0))), 1.0, 1e-12);
  EXPECT_TRUE(b::logging::valid_participant_id("p-01"));
  EXPECT_EQ(b::experiment::parse_config("[study]\nname = \"x\"\n[[condition]]\nid = \"a\"\nerror = \"horizontal\"\n"
                                        "direction = \"acceleration\"\nstaircase = { start = 0.4 }\n", "inline.toml")
                .conditions.size(),
            1u);
  EXPECT_TRUE(b::server::is_postgres_url("postgresql://127.0.0.1/x"));
  b::display::SceneOptions scene;
  EXPECT_EQ(scene.blur_samples, 2);
}
