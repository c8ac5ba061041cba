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
  params.planner.aim_gain = 0;       // the aim correction changes the run after each forecast (next test)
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

// The aim correction (planner.aim_gain): the copy runs each reach, and its touchdown error
// along the heading, fed back into the aim before the reach begins, is smaller in the run.
// Against the same courses without it: the mean forward error of the reaches' first
// touchdowns, and the share within 1 cm along the heading.
TEST(StepPlannerForecast, ItsAimCorrectionPutsReachesNearerTheirMarksAlongTheHeading) {
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX);
  auto measure = [&](double gain, double& meanErr, double& within) {
    ControllerParams params = courseParams();
    params.planner.aim_gain = gain;
    double sum = 0;
    int n = 0, near = 0;
    for (unsigned seed = 1; seed <= 4; ++seed) {
      const CourseRun r = run(layCourse(seed, startX, leftY, rightY), 25.0, params);
      EXPECT_FALSE(r.fell) << "seed " << seed << ", aim_gain " << gain;
      for (const auto& q : r.reaches)
        for (const auto& m : r.marks) {
          if (m.id != q.mark || !m.touchdown_s) continue;
          const Eigen::Vector2d fwd(std::cos(q.yaw), std::sin(q.yaw));
          const double e = std::abs(fwd.dot(Eigen::Vector2d(m.touchdown_x - m.x, m.touchdown_y - m.y)));
          sum += e, ++n, near += e <= 0.01;
        }
    }
    ASSERT_GT(n, 20);
    meanErr = sum / n, within = static_cast<double>(near) / n;
    std::printf("[ measured ] aim_gain %.2f: %d reaches, mean forward touchdown error %.4f m, %.0f %% within 1 cm\n", gain, n,
                meanErr, 100 * within);
  };
  double errOff = 0, nearOff = 0, errOn = 0, nearOn = 0;
  measure(0.0, errOff, nearOff);
  measure(ControllerParams{}.planner.aim_gain, errOn, nearOn);
  EXPECT_LT(errOn, errOff);
  EXPECT_GT(nearOn, nearOff);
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
