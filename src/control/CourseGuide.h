#pragma once
// Follows a course of marks (issue 12): the heading hold alone keeps the torso's yaw but not
// its path. On the ten seeded courses the torso crabbed sideways at a held heading of
// 0-8 deg and the left hand's landings drifted from y = 0.16 to 0.33 m over 15 s, so marks
// laid within 6 cm of the track ended 10-17 cm beside it. The guide gives the heading hold
// a target instead: the yaw toward a point on the line the torso must follow for each mark
// ahead to lie on its hand's natural track (pure pursuit), the mark shifted across by that
// hand's measured lateral offset from the torso's axis at touchdown.
// Header-only, a free-standing layer: it reads the marks and the sensors, writes nothing.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "control/DecisionLayer.h"
#include "control/Mark.h"
#include "control/Parameters.h"
#include "model/RobotSensors.h"

namespace crawlsim {

class CourseGuide {
 public:
  explicit CourseGuide(const HeadingParams* p) : p_(p) {}

  void reset() {
    lateral_ = {kNoOffset, kNoOffset};
    end_yaw_.reset();
    across_.reset();
  }

  // World yaw (rad) toward the look-ahead point of the marks still to take; once none lies
  // ahead, the direction the last marks in view ran in; none before a course was seen (or
  // with heading.follow_marks off). reaching[h]: hand h's arm carries a reach (its landing
  // is not the natural one and is not averaged into its offset). edges: this step's
  // contact starts (every one, scuffs too, sets the offset).
  std::optional<double> update(const RobotSensors& s, const DecisionLayer& d, std::array<bool, 2> reaching,
                               const HandContactEdges& edges) {
    const Eigen::Vector2d torso = s.torso_position.head<2>();
    const Eigen::Vector2d fwd = calcTorsoForward(s);
    const Eigen::Vector2d left(-fwd.y(), fwd.x());
    for (int hi = 0; hi < 2; ++hi) {
      if (edges.began[hi] && !reaching[hi]) {
        const double off = left.dot(s.contact[hi].point.head<2>() - torso);
        // An exponential mean over the landings (the first one sets it).
        lateral_[hi] = lateral_[hi] == kNoOffset ? off : lateral_[hi] + kOffsetWeight * (off - lateral_[hi]);
      }
    }
    across_.reset();
    if (!p_->follow_marks) return std::nullopt;
    // The torso-line point of each mark, the nearest first; the course is the polyline
    // through them. Marks already taken or passed stay on it while less than kBehind behind
    // the torso, so the line does not jump when the mark being reached drops out.
    points_.clear();
    bool pending = false;
    double next_ahead = INFINITY;
    // The marks near the torso only (the index's disc): beyond 3 look-ahead distances a mark
    // cannot be the one aimed at unless the course has a gap that long, where the last
    // leg carried on stands in for it.
    near_.clear();
    d.findMarksNear(torso.x(), torso.y(), std::max(kBehind, 3 * p_->lookahead), near_);
    for (const int i : near_) {
      const Mark& m = d.marks()[static_cast<std::size_t>(i)];
      const Eigen::Vector2d at(m.x, m.y);
      const double ahead = fwd.dot(at - torso);
      if (ahead < -kBehind) continue;
      if (!m.active && !m.reached && !m.passed) continue;  // removed: not on the course
      const bool open = m.active && !m.reached && !m.passed;
      pending = pending || (open && ahead > 0);
      const Hand h = m.used_hand     ? *m.used_hand
                     : m.hand        ? *m.hand
                     : m.planned_hand ? *m.planned_hand
                     : calcSideOf(s, m.x, m.y);
      const int hi = static_cast<int>(h);
      const double off = lateral_[hi] != kNoOffset ? lateral_[hi] : (hi == 0 ? 1.0 : -1.0) * kDefaultOffset;
      points_.push_back({ahead, at - off * left});
      // The next mark a hand comes to, and not yet touched: the crab step's target.
      if (open && !m.touchdown_s && ahead > 0 && ahead < next_ahead) {
        next_ahead = ahead;
        across_ = left.dot(at - torso) - off - (hi == 0 ? 1.0 : -1.0) * p_->crab_outward;
      }
    }
    // Past the course's end the heading holds the direction its last marks in view ran in (a
    // bent course ends turned; heading.target, relative to the start, would turn it back).
    if (!pending) return end_yaw_;
    std::sort(points_.begin(), points_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    // Pure pursuit: the point of the polyline the look-ahead distance ahead (interpolated, so
    // the target moves smoothly as marks come into range; a mark's own point would swing
    // the heading by its whole lateral offset as it came level). Before the first point
    // the first point itself; past the last, its last leg carried on.
    const double L = p_->lookahead;
    Eigen::Vector2d aim;
    auto it = std::find_if(points_.begin(), points_.end(), [&](const auto& p) { return p.first >= L; });
    if (it == points_.begin()) {
      aim = it->second;
    } else if (it != points_.end()) {
      const auto& [a0, p0] = *(it - 1);
      const auto& [a1, p1] = *it;
      aim = p0 + (p1 - p0) * ((L - a0) / std::max(a1 - a0, 1e-9));
    } else {
      const Eigen::Vector2d last = points_.back().second;
      const Eigen::Vector2d from = points_.size() > 1 ? points_[points_.size() - 2].second : torso;
      const Eigen::Vector2d leg = last - from;
      const Eigen::Vector2d dir = leg.norm() > 1e-6 ? Eigen::Vector2d(leg.normalized()) : fwd;
      aim = last + (L - points_.back().first) * dir;
    }
    const Eigen::Vector2d to = aim - torso;
    aim_ = aim;
    if (points_.size() > 1) {
      // From the first point in view: the marks' own zig-zag (up to 6 cm either side over
      // 0.3-0.55 m) would tilt a single leg by up to ~20 deg.
      const Eigen::Vector2d leg = points_.back().second - points_.front().second;
      end_yaw_ = std::atan2(leg.y(), leg.x());
    }
    // One mark in view lays out no direction: the last one stays (none: heading.target
    // holds past it). The torso's own yaw there, as it was, froze the trot's wobble (+-5 deg
    // on the firm palm) and the reach's turn into the heading held after a single mark.
    return std::atan2(to.y(), to.x());
  }

  // m the torso lies to the right of the line that puts the next untouched mark ahead
  // heading.crab_outward outward of its hand's track (> 0: it must move left); none without
  // such a mark (or with heading.follow_marks off). The crab step closes it (CrabStep.h).
  std::optional<double> getAcross() const { return across_; }
  // The point aimed at by the last update that returned a yaw.
  const Eigen::Vector2d& getAim() const { return aim_; }
  // The hand's mean lateral offset from the torso's axis at touchdown (m, > 0 left).
  double getLateralOffset(Hand h) const { return lateral_[static_cast<int>(h)]; }

 private:
  static constexpr double kNoOffset = 1e9;
  // m: a hand's offset before its first landing (the crawl's hands land ~0.15 m to each side).
  static constexpr double kDefaultOffset = 0.15;
  static constexpr double kOffsetWeight = 0.3;
  static constexpr double kBehind = 1.0;  // m behind the torso a taken mark still shapes the course

  const HeadingParams* p_;
  std::array<double, 2> lateral_{{kNoOffset, kNoOffset}};
  Eigen::Vector2d aim_ = Eigen::Vector2d::Zero();
  std::optional<double> across_;
  std::optional<double> end_yaw_;  // direction of the course's end, once one was seen
  std::vector<int> near_;  // marks near the torso, scratch
  std::vector<std::pair<double, Eigen::Vector2d>> points_;  // (distance ahead, torso-line point), scratch
};

}  // namespace crawlsim
