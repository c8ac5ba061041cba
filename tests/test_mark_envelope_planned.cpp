// issue 12's widened sweep on the course configuration (scenarios/sweeps/mark_envelope_planned.lua:
// the step planner and the course guide on, each mark known 2 s ahead). Marks ahead of the
// natural landing and outside the arm's kinematic envelope there (tests/MarkEnvelope.h: no
// in-range posture at that landing's stance onset comes within the mark's radius) are what
// the gait adaptation is for (item 3: "so the chosen hand's natural landing comes within reach
// of the mark"). Of those within 3 cm sideways of the landing, the issue's 90 % must be
// reached. And the whole sweep's bar: >= 90 % of all 154 points reached within 3 cm (with the
// crab step, 143). tests/pending/test_mark_envelope.cpp keeps the same bar on the default
// controller (marks known 1 s ahead, no planner, no guide), not met. The same sweep on the
// firm palm configuration (mark_envelope_planned_firm.lua), whose courses meet the held bar:
// the whole sweep's bar there too.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "MarkEnvelope.h"

namespace crawlsim {
namespace {

using namespace envelope;

TEST(MarkEnvelopePlanned, MarksAheadBeyondTheArmAreReachedByAdaptingTheGait) {
  const auto rows = runSweep("mark_envelope_planned.lua");
  ASSERT_EQ(rows.size(), 154u);
  const auto landings = findLandings();
  const double margin = ControllerParams{}.decision.safety_margin;
  int reached = 0, fell = 0, beyond = 0, beyondReached = 0, missedInside = 0;
  std::map<std::string, int> insideReasons;
  std::string beyondPoints;
  std::map<std::string, int> reasons;
  for (const auto& row : rows) {
    const Hand h = row.at("hand") == "left" ? Hand::Left : Hand::Right;
    const double dx = std::stod(row.at("dx")), dy = std::stod(row.at("dy"));
    const bool ok = reachedWithin3cm(row);
    reached += ok;
    fell += row.at("fell") == "1";
    if (!ok) ++reasons[missKind(row)];
    const Verdict v = judge(landings[static_cast<int>(h)], dx, dy, margin);
    if (!ok && v.inside()) ++missedInside, ++insideReasons[missKind(row)];
    if (dx > 0 && std::abs(dy) <= 0.03 + 1e-9 && !v.kinematic) {
      ++beyond;
      beyondReached += ok;
      beyondPoints += " " + row.at("hand") + " " + row.at("dx") + "/" + row.at("dy");
      if (!ok) ADD_FAILURE() << row.at("hand") << " dx " << dx << " dy " << dy << " (beyond the arm): " << row.at("reason");
    }
  }
  std::printf("[ measured ] planner and guide on, marks known 2 s ahead: %d of 154 reached within 3 cm, %d fell\n",
              reached, fell);
  std::printf("[ measured ] ahead of the landing, beyond the arm's reach, within 3 cm sideways: %d of %d reached\n",
              beyondReached, beyond);
  std::printf("[ measured ]   those points (hand dx/dy):%s\n", beyondPoints.c_str());
  for (const auto& [k, n] : reasons) std::printf("[ measured ]   %3d %s\n", n, k.c_str());
  // The whole sweep's bar, for the report: misses the envelope (the arm at the natural
  // landing, the safety check) says were possible.
  std::printf("[ measured ] %d of the %d misses inside the envelope:\n", missedInside, 154 - reached);
  for (const auto& [k, n] : insideReasons) std::printf("[ measured ]   %3d %s\n", n, k.c_str());
  EXPECT_EQ(fell, 0);
  ASSERT_GT(beyond, 0) << "no point beyond the arm's reach: the check checks nothing";
  EXPECT_GE(beyondReached, 0.9 * beyond);
  EXPECT_GE(reached, 0.9 * static_cast<double>(rows.size())) << "issue 12's bar for the widened sweep";
}

// The whole sweep's bar on the firm palm configuration (course::firmCourseParams, 1 ms; its
// natural landings from crawl_only_firm.lua): >= 90 % of the 154 points reached within 3 cm,
// and no fall.
TEST(MarkEnvelopePlanned, OnTheFirmPalmNineInTenPointsAreReached) {
  const auto rows = runSweep("mark_envelope_planned_firm.lua");
  ASSERT_EQ(rows.size(), 154u);
  int reached = 0, fell = 0;
  std::map<std::string, int> reasons;
  for (const auto& row : rows) {
    const bool ok = reachedWithin3cm(row);
    reached += ok;
    fell += row.at("fell") == "1";
    if (!ok) ++reasons[missKind(row)];
  }
  std::printf("[ measured ] firm palm, planner and guide on, marks known 2 s ahead: %d of 154 reached within 3 cm, %d fell\n",
              reached, fell);
  for (const auto& [k, n] : reasons) std::printf("[ measured ]   %3d %s\n", n, k.c_str());
  EXPECT_EQ(fell, 0);
  EXPECT_GE(reached, 0.9 * static_cast<double>(rows.size())) << "issue 12's bar for the widened sweep";
}

}  // namespace
}  // namespace crawlsim
