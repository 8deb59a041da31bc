#include "unfurl/world/scene_script.hpp"

#include <gtest/gtest.h>

namespace unfurl::world {
namespace {

TEST(SceneScript, ParsesTheKnownSteps) {
  auto steps = parse_script("pick-up, grasp-lowest,spread,lay-down");
  ASSERT_TRUE(steps.ok()) << steps.error().message;
  EXPECT_EQ(*steps, (std::vector<SceneStep>{SceneStep::pick_up, SceneStep::grasp_lowest,
                                            SceneStep::spread, SceneStep::lay_down}));
}

TEST(SceneScript, NamesTheBadStep) {
  auto steps = parse_script("pick-up,grasp-highest");
  ASSERT_FALSE(steps.ok());
  EXPECT_NE(steps.error().message.find("step 2"), std::string::npos) << steps.error().message;
  EXPECT_NE(steps.error().message.find("grasp-highest"), std::string::npos);
  EXPECT_FALSE(parse_script("").ok());
}

}  // namespace
}  // namespace unfurl::world
