#pragma once
// A mark on the ground to put a hand on, and what became of it.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "model/Limb.h"

namespace crawlsim {

struct Mark {
  std::string id;
  double x = 0, y = 0;          // ground frame, m
  double radius = 0.03;         // m: contact within it counts as on the mark
  std::optional<Hand> hand;     // forced hand, or the closest one
  std::optional<Hand> planned_hand;  // the step planner's choice when the mark names none
  // Which landing of its hand the step planner's last plan takes it with (1: the next, the
  // one the swing under way ends in); 0: none in that plan lands within the reach of it.
  int planned_landing = 0;

  // Outcome.
  bool active = true;           // false once reached (never reached twice) or removed
  bool reached = false;
  std::optional<Hand> used_hand;
  std::optional<double> reach_start_s, touchdown_s, error_m, reached_s;
  double touchdown_x = 0, touchdown_y = 0;  // ground point of the first touchdown (with touchdown_s)
  // m, ground frame: what the step planner's forecast adds to the reach's aim (its copy of
  // the run touched down that far from the mark; StepPlanner::correctReachAims).
  double aim_dx = 0, aim_dy = 0;
  int attempts = 0;
  int unsafe_skips = 0;         // swings in which the safety check refused the reach
  // Why it is not reached (summary.json `reason`): set by the decision layer when a reach
  // ends without it or the robot passes it; explainMiss() words the rest.
  std::string miss;
  double closest_landing_m = -1;  // closest the chosen hand's predicted natural landing came (< 0: never judged)
  // The mark from that closest landing, along the torso's heading (> 0 ahead) and across it
  // (> 0 outward, away from the body's axis on the hand's side): which way the arm fell short.
  double closest_ahead_m = 0, closest_outward_m = 0;
  bool ik_reachable_at_closest = false;
  double last_margin_m = 0;       // support margin of the last safety refusal
  bool passed = false;            // left behind both hands unreached ("missed" event)
  // A swing passed it by: the step planner gave it a later landing (DecisionLayer::
  // isPlannedForLaterLanding).
  bool waited_for_plan = false;
};

// One line saying why mark m was not reached ("" when it was): what the decision layer
// recorded when a reach ended or the mark was passed, else what it saw of the mark.
// Where a mark lay from its closest natural landing: "0.044 m ahead, 0.067 m inward".
inline std::string wordClosestOffset(const Mark& m) {
  char text[80];
  std::snprintf(text, sizeof text, "%.3f m %s, %.3f m %s", std::abs(m.closest_ahead_m),
                m.closest_ahead_m >= 0 ? "ahead" : "behind", std::abs(m.closest_outward_m),
                m.closest_outward_m >= 0 ? "outward" : "inward");
  return text;
}

inline std::string explainMiss(const Mark& m, double reach_distance) {
  if (m.reached) return {};
  if (!m.miss.empty()) return m.miss;
  char text[240];
  if (m.reach_start_s) return "reach in progress when the run ended";
  if (m.unsafe_skips > 0) {
    std::snprintf(text, sizeof text, "refused by the safety check in %d swing(s) (support margin %.3f m)",
                  m.unsafe_skips, m.last_margin_m);
    return text;
  }
  if (m.closest_landing_m < 0) return "never judged: no reach window of its hand while it was ahead";
  if (m.closest_landing_m > reach_distance) {
    std::snprintf(text, sizeof text,
                  "%sout of reach by %.3f m: the natural landing came no closer than %.3f m (%s; "
                  "reach_distance %.3f m)",
                  m.closest_landing_m > 2.5 * reach_distance ? "never near the path: " : "",
                  m.closest_landing_m - reach_distance, m.closest_landing_m, wordClosestOffset(m).c_str(), reach_distance);
    return text;
  }
  if (!m.ik_reachable_at_closest) {
    std::snprintf(text, sizeof text,
                  "out of the arm's reach (inverse kinematics) at %.3f m from the natural landing (%s)",
                  m.closest_landing_m, wordClosestOffset(m).c_str());
    return text;
  }
  if (m.waited_for_plan) {
    std::snprintf(text, sizeof text,
                  "waited for a later landing the step planner gave it; the landing it waited at came closest, "
                  "%.3f m off (%s)",
                  m.closest_landing_m, wordClosestOffset(m).c_str());
    return text;
  }
  return "not taken (a rule declined it)";
}

struct ReachEvent {
  enum class Kind { ReachStart, Touchdown, Reached, Released, SkippedUnsafe, Missed };
  Kind kind;
  double t = 0;
  std::string mark;
  Hand hand = Hand::Left;
  double error_m = 0;           // touchdown: distance contact point - mark
  std::string detail;
};

inline const char* toString(ReachEvent::Kind k) {
  switch (k) {
    case ReachEvent::Kind::ReachStart: return "reach_start";
    case ReachEvent::Kind::Touchdown: return "touchdown";
    case ReachEvent::Kind::Reached: return "reached";
    case ReachEvent::Kind::Released: return "released";
    case ReachEvent::Kind::SkippedUnsafe: return "skipped_unsafe";
    case ReachEvent::Kind::Missed: return "missed";
  }
  return "?";  // unreachable: every kind is named above (-Wswitch checks it)
}

}  // namespace crawlsim
