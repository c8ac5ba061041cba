// The step planner's forecast (planner.forecast, StepPlanner.h, Simulation::step): at a plan
// the run is branched, crawled on with the plan's factors and put back. Checked against an
// independent computation: the run itself, put in the same forced schedule right after, lands
// exactly where the branch said (so the branch started from the run's whole state and the
// put-back left nothing of it); and nothing of a branch reaches the run's record (no event
// or touchdown stamped later than the step that reports it).
#include <gtest/gtest.h>

#include "CourseRun.h"

namespace crawlsim {
namespace {
using namespace course;

// Seeded course `seed` (course::layCourse on the plain crawl's tracks) added to sim's marks.
void addSeededCourse(Simulation& sim, unsigned seed) {
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX);
  for (const auto& m : layCourse(seed, startX, leftY, rightY)) sim.controller().decision().addMark(m);
}

TEST(StepPlannerForecast, TheRunPutInTheForecastsScheduleLandsWhereTheBranchSaid) {
  ControllerParams params = courseParams();
  params.planner.replan_period = 0;  // forecasts at touchdowns only
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  addSeededCourse(sim, 3);
  int checked = 0;
  for (long k = 0, n = std::lround(12.0 / sim.getStepSize()); k < n && checked < 3; ++k) {
    const auto before = sim.controller().planner().getLastForecast().points;
    sim.step();
    const auto given = sim.controller().planner().getLastForecast();
    if (given.points == before || sim.getTime() < 4.0) continue;  // no new forecast at this step
    ASSERT_FALSE(given.points[0].empty() && given.points[1].empty());
    // The run itself, from here, in the branch's mode: the same steps as the branch took.
    const SimulationSnapshot back = sim.saveState();
    sim.controller().updPlanner().beginForecast();
    for (long j = 0; j < std::lround(2.5 / sim.getStepSize()) && !sim.controller().planner().isForecastDone(); ++j) sim.step();
    const auto seen = sim.controller().planner().getForecastLandings();
    for (int h = 0; h < 2; ++h) {
      ASSERT_EQ(seen.points[h].size(), given.points[h].size()) << "hand " << h << " at t = " << sim.getTime();
      for (std::size_t i = 0; i < seen.points[h].size(); ++i) {
        EXPECT_EQ(seen.points[h][i].x(), given.points[h][i].x()) << "hand " << h << " landing " << i << " at t = " << sim.getTime();
        EXPECT_EQ(seen.points[h][i].y(), given.points[h][i].y()) << "hand " << h << " landing " << i;
      }
    }
    sim.restoreState(back);
    ++checked;
    k += std::lround(1.0 / sim.getStepSize());  // on to a later plan
    for (long j = 0; j < std::lround(1.0 / sim.getStepSize()); ++j) sim.step();
  }
  EXPECT_EQ(checked, 3);
}

TEST(StepPlannerForecast, NothingOfABranchReachesTheRunsRecord) {
  ControllerParams params = courseParams();
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  addSeededCourse(sim, 2);
  int forecasts = 0, events = 0;
  for (long k = 0, n = std::lround(15.0 / sim.getStepSize()); k < n; ++k) {
    const auto before = sim.controller().planner().getLastForecast().points;
    sim.step();
    forecasts += sim.controller().planner().getLastForecast().points != before;
    const double t = sim.getTime();
    for (const auto& e : sim.controller().decision().takeEvents()) {
      ++events;
      EXPECT_LE(e.t, t + 1e-12) << "event of mark " << e.mark << " from the future";
    }
    const auto& td = sim.metrics().touchdowns();
    if (!td.empty()) {
      EXPECT_LE(td.back().t, t + 1e-12) << "touchdown from the future";
    }
  }
  std::printf("[ measured ] %d forecasts, %d events in 15 s\n", forecasts, events);
  EXPECT_GT(forecasts, 20);
  EXPECT_GT(events, 10);
}

}  // namespace
}  // namespace crawlsim
