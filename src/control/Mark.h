#pragma once
// A mark on the ground to put a hand on, and what became of it.
#include <optional>
#include <string>

#include "model/Limb.h"

namespace crawlsim {

struct Mark {
  std::string id;
  double x = 0, y = 0;          // ground frame, m
  double radius = 0.03;         // m: contact within it counts as on the mark
  std::optional<Hand> hand;     // forced hand, or the closest one

  // Outcome.
  bool active = true;           // false once reached (never reached twice) or removed
  bool reached = false;
  std::optional<Hand> used_hand;
  std::optional<double> reach_start_s, touchdown_s, error_m, reached_s;
  int attempts = 0;
  int unsafe_skips = 0;         // swings in which the safety check refused the reach
};

struct ReachEvent {
  enum class Kind { ReachStart, Touchdown, Reached, Released, SkippedUnsafe, Aborted };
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
    default: return "aborted";
  }
}

}  // namespace crawlsim
