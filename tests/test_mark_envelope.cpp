// issue 12's widened sweep (scenarios/sweeps/mark_envelope.lua): the envelope oracle of
// tests/MarkEnvelope.h is checked against the arm's forward kinematics and its plain crawl
// against the sweep's base, and results.csv's `reason` column says why each miss missed.
// The bar itself (>= 90 % reached, or every miss outside the envelope) is not met on this
// revision: tests/pending/test_mark_envelope.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "MarkEnvelope.h"
#include "support/Process.h"

namespace fs = std::filesystem;

namespace crawlsim {
namespace {

using namespace envelope;

const std::array<Landing, 2>& landings() {
  static const std::array<Landing, 2> l = findLandings();
  return l;
}

double decisionSafetyMargin() { return ControllerParams{}.decision.safety_margin; }

bool inRanges(const ArmGeometry& a, const ArmAngles& q) {
  constexpr double kEps = 1e-9;
  return q.flex >= a.flex_min - kEps && q.flex <= a.flex_max + kEps && q.abd >= a.abd_min - kEps &&
         q.abd <= a.abd_max + kEps && q.elbow >= a.elbow_min - kEps && q.elbow <= a.elbow_max + kEps;
}

// Every point of the sweep's grid: the oracle's closest in-range posture is inside the
// joint ranges and its forward kinematics is as far from the mark as it says; where the
// closed-form IK has a solution in the ranges, its forward kinematics puts the hand on the
// mark within 1 mm and the oracle says 0; where it has none, no in-range posture found by
// the grid and least squares comes within 0.01 mm. A point the oracle calls reachable has
// the hand within the mark's radius of it.
TEST(MarkEnvelope, OracleAgreesWithForwardKinematics) {
  int reachable = 0, unreachable = 0, exact = 0;
  for (const auto& l : landings()) {
    const ArmGeometry arm = calcArmGeometry(model(), l.hand);
    for (double dx : sweepDx())
      for (double dy : sweepDy()) {
        SCOPED_TRACE(::testing::Message() << handName(l.hand) << " dx " << dx << " dy " << dy);
        const Verdict v = judge(l, dx, dy, decisionSafetyMargin());
        EXPECT_TRUE(inRanges(arm, v.closest));
        EXPECT_NEAR((calcArmForwardKinematics(arm, v.closest) - v.target).norm(), v.closest_m, 1e-9);
        if (v.exact) {
          ++exact;
          EXPECT_TRUE(inRanges(arm, v.ik.angles));
          EXPECT_LT((calcArmForwardKinematics(arm, v.ik.angles) - v.target).norm(), 1e-3);
          // The mark on the ground, seen in the world frame.
          const Eigen::Vector3d world =
              l.onset.torso_rotation * calcArmForwardKinematics(arm, v.ik.angles) + l.onset.torso_position;
          EXPECT_LT(std::hypot(world.x() - v.mark_x, world.y() - v.mark_y), 1e-3);
          EXPECT_EQ(v.closest_m, 0.0);
        } else {
          EXPECT_GT(closestInRanges(arm, v.target), 1e-5) << v.ik.reason;
        }
        if (v.kinematic) {
          ++reachable;
          const Eigen::Vector3d world =
              l.onset.torso_rotation * calcArmForwardKinematics(arm, v.closest) + l.onset.torso_position;
          EXPECT_LE((world - Eigen::Vector3d(v.mark_x, v.mark_y, model().contact.hand_radius)).norm(), 0.03 + 1e-9);
        } else {
          ++unreachable;
          EXPECT_GT(v.closest_m, 0.03);
        }
      }
  }
  // The grid crosses the envelope's border: both verdicts occur, and not only exact solutions inside.
  EXPECT_GT(exact, 0);
  EXPECT_GT(reachable, exact);
  EXPECT_GT(unreachable, 0);
}

// The oracle's plain crawl is the sweep's base (crawl_only.lua): the same natural landings.
TEST(MarkEnvelope, PlainCrawlIsTheSweepBase) {
  const fs::path out = fs::temp_directory_path() / "crawlsim_envelope_base";
  fs::remove_all(out);
  const auto r = test::runCrawlsim("run " + std::string(CRAWLSIM_SOURCE_DIR) +
                                   "/scenarios/crawl_only.lua --duration 12 --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = nlohmann::json::parse(test::slurp(out / "summary.json"));
  for (const auto& l : landings()) {
    const std::string limb = l.hand == Hand::Left ? "left_arm" : "right_arm";
    const double after = l.hand == Hand::Left ? 4.5 : 5.0;
    bool found = false;
    for (const auto& td : summary["touchdowns"]) {
      if (td["limb"] != limb || td["t"].get<double>() <= after) continue;
      EXPECT_NEAR(td["t"].get<double>(), l.td_t, 1e-9) << limb;
      EXPECT_NEAR(td["x"].get<double>(), l.td_x, 1e-9) << limb;
      EXPECT_NEAR(td["y"].get<double>(), l.td_y, 1e-9) << limb;
      found = true;
      break;
    }
    EXPECT_TRUE(found) << limb;
    // The stance onset judged is the landing's own (within a tenth of a stance).
    EXPECT_LT(std::abs(l.onset.t - l.td_t), 0.07) << limb;
  }
}

// results.csv's last column, `reason`: the mark's miss reason, empty exactly when reached.
TEST(MarkEnvelope, ReasonColumnExplainsEveryMissAndOnlyMisses) {
  const fs::path out = fs::temp_directory_path() / "crawlsim_envelope_reason";
  fs::remove_all(out);
  const auto r = test::runCrawlsim("sweep " + std::string(CRAWLSIM_SOURCE_DIR) +
                                   "/tests/data/reason_sweep.lua --jobs 1 --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string csv = test::slurp(out / "results.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  ASSERT_GE(header.size(), 7u);
  EXPECT_EQ(header.substr(header.size() - 7), ",reason") << header;
  EXPECT_NE(header.find(",distance_m,error,reason"), std::string::npos) << header;
  const auto rows = readCsv(csv);
  ASSERT_EQ(rows.size(), 3u);
  int reached = 0, missed = 0;
  for (const auto& row : rows) {
    SCOPED_TRACE(row.at("dx"));
    if (row.at("reached") == "1") {
      ++reached;
      EXPECT_EQ(row.at("reason"), "");
    } else {
      ++missed;
      EXPECT_FALSE(row.at("reason").empty());
    }
  }
  // The sweep has both kinds (a mark on the landing, one 12 cm ahead, one 15 cm behind).
  EXPECT_GE(reached, 1);
  EXPECT_GE(missed, 1);
}

}  // namespace
}  // namespace crawlsim
