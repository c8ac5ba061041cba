// The scripting layer's one door into a run (sim/ScenarioPort.h): marks pending before a
// run and entering it on attach, reads refused before a run, the rules and the oscillators
// as the simulation has them; and the layer check that keeps bindings/ behind the door.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "ModelLoader.h"
#include "sim/ScenarioPort.h"
#include "sim/Simulation.h"
#include "support/Process.h"

namespace crawlsim {
namespace {

const RobotModel& defaultModel() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  return m;
}

Mark markAt(const std::string& id, double x, double y) {
  Mark m;
  m.id = id, m.x = x, m.y = y;
  return m;
}

}  // namespace

TEST(ScenarioPort, MarksWaitUntilARunIsAttachedThenEnterItInOrder) {
  ControllerParams params;
  ScenarioPort port(params);
  EXPECT_FALSE(port.isRunning());
  EXPECT_EQ(port.getTime(), 0.0);
  port.addMark(markAt("a", 0.6, 0.1));
  port.addMark(markAt("b", 0.9, -0.1));
  port.addMark(markAt("c", 1.2, 0.0));
  ASSERT_NE(port.findMark("b"), nullptr);
  EXPECT_EQ(port.findMark("b")->x, 0.9);
  EXPECT_EQ(port.findMark("z"), nullptr);
  EXPECT_TRUE(port.removeMark("b"));  // pending: dropped
  EXPECT_FALSE(port.removeMark("b"));
  EXPECT_EQ(port.findMark("b"), nullptr);
  EXPECT_EQ(port.getMarks().size(), 2u);
  EXPECT_THROW(port.getSensors(), std::logic_error);
  EXPECT_THROW(port.getMetrics(), std::logic_error);
  EXPECT_THROW(port.updRules(), std::logic_error);

  Simulation sim(defaultModel(), &params, PhysicsOptions{});
  sim.initialize();
  port.attach(&sim);
  ASSERT_TRUE(port.isRunning());
  const auto& marks = sim.controller().decision().marks();
  ASSERT_EQ(marks.size(), 2u);
  EXPECT_EQ(marks[0].id, "a");
  EXPECT_EQ(marks[1].id, "c");
  EXPECT_EQ(&port.getMarks(), &marks) << "once running, the port's marks are the decision layer's";
  port.addMark(markAt("d", 1.5, 0.0));
  EXPECT_EQ(sim.controller().decision().findMark("d"), 2);
  EXPECT_TRUE(port.removeMark("a"));  // running: made inactive, kept for the summary
  ASSERT_NE(port.findMark("a"), nullptr);
  EXPECT_FALSE(port.findMark("a")->active);
  EXPECT_EQ(port.getPendingMarks().size(), 2u) << "attach copies the pending marks, it does not consume them";
}

TEST(ScenarioPort, ReadsWhatTheSimulationHas) {
  ControllerParams params;
  ScenarioPort port(params);
  Simulation sim(defaultModel(), &params, PhysicsOptions{});
  sim.initialize();
  port.attach(&sim);
  for (int i = 0; i < 250; ++i) sim.step();
  EXPECT_EQ(port.getTime(), sim.getTime());
  EXPECT_EQ(&port.getSensors(), &sim.getSensors());
  EXPECT_EQ(&port.getMetrics(), &sim.metrics());
  for (int l = 0; l < kNumLimbs; ++l) {
    const OscillatorState& o = sim.controller().getCpgState()[l];
    EXPECT_EQ(port.getOscillator(limbAt(l)).x, o.x);
    EXPECT_EQ(port.getOscillator(limbAt(l)).y, o.y);
    EXPECT_EQ(port.isInStance(limbAt(l)), o.y > 0);
    EXPECT_EQ(port.calcPhase(limbAt(l)), sim.controller().calcPhase(limbAt(l)));
  }
  EXPECT_EQ(&port.updParams(), &params);
  // A rule changed through the port is the decision layer's.
  port.updRules().release_before_reached = true;
  EXPECT_TRUE(sim.controller().decision().getRules().release_before_reached);
}

TEST(ScenarioPort, LayerCheckRefusesBindingsReachingPastThePort) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / "crawlsim_port_layers";
  fs::remove_all(root);
  fs::create_directories(root / "bindings");
  fs::create_directories(root / "src" / "sim");
  std::ofstream(root / "src" / "sim" / "Simulation.h") << "#pragma once\n";
  std::ofstream(root / "bindings" / "Good.cpp") << "#include \"sim/ScenarioPort.h\"\n";
  const std::string check = "python3 " CRAWLSIM_SOURCE_DIR "/tools/check_layers.py " + root.string();
  const auto ok = test::runShell(check);
  EXPECT_EQ(ok.code, 0) << ok.output;
  std::ofstream(root / "bindings" / "Bad.cpp") << "#include \"sim/Simulation.h\"\n";
  const auto bad = test::runShell(check);
  EXPECT_EQ(bad.code, 1) << bad.output;
  EXPECT_NE(bad.output.find("bindings/Bad.cpp: includes \"sim/Simulation.h\""), std::string::npos) << bad.output;
  fs::remove_all(root);
}

// natural_landing(hand, after) is a plain crawl's touchdown: the scenario gets, to the last
// bit, the first touchdown after `after` that an independent plain crawl here records, and
// with a live parameter changed before the call, that crawl's (a longer stride moves it).
TEST(ScenarioPort, NaturalLandingIsThePlainCrawlsTouchdown) {
  namespace fs = std::filesystem;
  auto plainTouchdown = [](double mu, const char* limb, double after) {
    ControllerParams params;
    params.cpg.mu = mu;
    Simulation sim(defaultModel(), &params, PhysicsOptions{});
    sim.initialize();
    while (sim.getTime() < after + 3.0 - 1e-9) sim.step();
    for (const auto& td : sim.metrics().touchdowns())
      if (td.limb == limb && td.t > after) return td;
    ADD_FAILURE() << "no " << limb << " touchdown after " << after;
    return Touchdown{};
  };
  const Touchdown left = plainTouchdown(0.3, "left_arm", 4.5), right = plainTouchdown(0.3, "right_arm", 5.0);
  const Touchdown shortLeft = plainTouchdown(0.2, "left_arm", 4.5);
  ASSERT_GT(std::abs(shortLeft.x - left.x), 0.01) << "the changed parameter must move the landing";
  const fs::path dir = fs::temp_directory_path() / "crawlsim_natural_landing";
  fs::create_directories(dir);
  char text[1024];
  std::snprintf(text, sizeof text,
                "scenario{ name = 'nl', duration = 0.01 }\n"
                "local x, y, t = natural_landing('left', 4.5)\n"
                "assert(x == %.17g and y == %.17g and t == %.17g, 'left')\n"
                "x, y = natural_landing('right', 5.0)\n"
                "assert(x == %.17g and y == %.17g, 'right')\n"
                "cpg.mu = 0.2\n"
                "x = natural_landing('left', 4.5)\n"
                "assert(x == %.17g, 'after cpg.mu = 0.2')\n",
                left.x, left.y, left.t, right.x, right.y, shortLeft.x);
  std::ofstream(dir / "nl.lua") << text;
  const auto ok = test::runCrawlsim("run " + (dir / "nl.lua").string() + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(ok.code, 0) << ok.output;
  std::ofstream(dir / "bad.lua") << "scenario{ name = 'bad' }\nnatural_landing('middle')\n";
  const auto bad = test::runCrawlsim("run " + (dir / "bad.lua").string() + " --quiet --out " + (dir / "out_bad").string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.lua:2: natural_landing: hand must be \"left\" or \"right\", got \"middle\""),
            std::string::npos)
      << bad.output;
}

}  // namespace crawlsim
