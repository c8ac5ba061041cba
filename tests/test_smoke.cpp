#include <gtest/gtest.h>

#include "ModelLoader.h"

TEST(Model, LoadsDefault) {
  auto m = crawlsim::loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  EXPECT_NEAR(m.totalMass(), 22.55, 1e-9);
}
