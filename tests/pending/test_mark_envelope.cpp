// NOT BUILT (tests/CMakeLists.txt globs tests/test_*.cpp only): issue 12's bar for the
// widened sweep, not reached on this revision: "≥ 90 % of its points reached within 3 cm,
// or every miss outside the envelope that kinematics and the safety check predict".
// Measured by copying this file to tests/ and running
//   build/tests/crawlsim_tests --gtest_filter='MarkEnvelopePending.*'
// (it runs `crawlsim sweep scenarios/sweeps/mark_envelope.lua --jobs 2 --quiet` and judges
// every point with the oracle of tests/MarkEnvelope.h). With the stance grip (decision.grip
// 0.4; main 8fa58b5):
//   points 154, reached 47, misses outside 64, misses inside 43 (17 out of reach by, 15 IK,
//   7 safety, 3 touched down off, 1 touched down then left the mark), fell 0; reached outside 1;
//   exact-IK envelope: 21 inside.
// Before it, on the 3 ms implicit-contact default (d2c5946):
//   points 154, reached 35, misses outside 64, misses inside 55 (17 out of reach by, 15 IK,
//   13 touched down then left the mark, 7 safety, 3 touched down off), fell 0; reached outside 1;
//   exact-IK envelope: 30 inside.
// On the old 2 ms explicit default, the revision of wt-envelope's first commit of this file
// (main be9a6f8 + the results.csv `reason` column; the same on c991e5c):
//   points 154, reached 36, misses outside the envelope 66 (kinematics 66, safety 0),
//   misses inside 52, fell 0; reached although outside the envelope 0. The inside misses'
//   reasons: 15 out of reach by (reach_distance 0.12 m), 15 out of the arm's reach (inverse
//   kinematics), 12 touched down off then left the mark, 6 refused by the safety check,
//   2 swing began before the touch time, 2 touched down more than 3 cm from the mark.
//   (With an exact-IK envelope, no 3 cm allowance: 26 inside, 9 reached outside it.)
// (bar: 139 of 154 reached, or no miss inside). Point by point: docs/sweep_mark_envelope/.
// Move this test to tests/ once the controller reaches the bar; never lower it.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "../MarkEnvelope.h"

namespace crawlsim {
namespace {

using namespace envelope;

TEST(MarkEnvelopePending, WidenedSweepReachesNinetyPercentOrMissesOnlyOutsideTheEnvelope) {
  const auto rows = runSweep("mark_envelope.lua");
  const auto landings = findLandings();
  const double margin = ControllerParams{}.decision.safety_margin;
  int reached = 0, reachedOutside = 0, exactMisses = 0, outsideKin = 0, outsideSafe = 0, inside = 0, fell = 0, laterUnsafe = 0;
  std::map<std::string, int> insideReasons;
  for (const auto& row : rows) {
    const Hand h = row.at("hand") == "left" ? Hand::Left : Hand::Right;
    const double dx = std::stod(row.at("dx")), dy = std::stod(row.at("dy"));
    const Verdict v = judge(landings[static_cast<int>(h)], dx, dy, margin);
    if (row.at("fell") == "1") ++fell;
    if (v.kinematic && v.margin_later < margin) ++laterUnsafe;
    if (row.at("reached") != "1" && v.exact && v.safe) ++exactMisses;
    const char* cls;
    if (row.at("reached") == "1") {
      ++reached;
      if (!v.inside()) ++reachedOutside;
      cls = v.inside() ? "reached" : "reached OUTSIDE";
    } else if (!v.kinematic) {
      ++outsideKin;
      cls = "miss outside (kinematics)";
    } else if (!v.safe) {
      ++outsideSafe;
      cls = "miss outside (safety)";
    } else {
      ++inside;
      cls = "MISS INSIDE";
      // The reason with its numbers as '#': the kind of miss.
      std::string kind;
      for (const char c : row.at("reason")) {
        const bool digit = (c >= '0' && c <= '9') || c == '.' || c == '-';
        if (!digit) kind += c;
        else if (kind.empty() || kind.back() != '#') kind += '#';
      }
      ++insideReasons[kind];
    }
    std::printf("%-5s dx %+.2f dy %+.2f  closest %.3f  ik %-3s margin %+.3f (later %+.3f)  %-26s %s\n", row.at("hand").c_str(), dx, dy,
                v.closest_m, v.kinematic ? "yes" : "no", v.margin, v.margin_later, cls, row.at("reason").c_str());
  }
  const int points = static_cast<int>(rows.size());
  std::printf("points %d, reached %d, misses outside the envelope %d (kinematics %d, safety %d), misses inside %d, fell %d\n",
              points, reached, outsideKin + outsideSafe, outsideKin, outsideSafe, inside, fell);
  for (const auto& [kind, n] : insideReasons) std::printf("  inside: %3d  %s\n", n, kind.c_str());
  std::printf("reached although outside the envelope %d; misses inside the narrower envelope of an exact IK "
              "solution %d; kinematically reachable points whose margin at the other "
              "arm's next stance onset is below decision.safety_margin %d (reported only)\n",
              reachedOutside, exactMisses, laterUnsafe);
  ASSERT_EQ(points, 154);
  EXPECT_TRUE(reached >= 0.9 * points || inside == 0)
      << reached << " of " << points << " reached (bar: 90 %), " << inside << " misses inside the envelope (bar: none)";
}

}  // namespace
}  // namespace crawlsim
