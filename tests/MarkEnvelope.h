#pragma once
// Issue 12's kinematic and safety envelope of a mark near a natural hand landing, computed
// independently of the decision layer (an oracle for scenarios/sweeps/mark_envelope.lua):
// from a plain crawl (no mark), at the stance onset of the hand's natural landing (the
// first landing of that hand after 4.5 s (left) / 5.0 s (right), as
// scenarios/lib/helpers.lua's mark_near_landing picks it):
//  - kinematics: some posture inside the joint ranges puts the hand's contact centre
//    within the mark's radius (3 cm, what "reached" asks) of the mark at the ground (hand
//    centre one hand radius above it), in the torso frame measured at that instant: the
//    closed-form IK (src/control/ArmKinematics.h) when it has a solution in the ranges,
//    else the closest in-range posture (a grid over the ranges refined by least squares);
//  - safety: the centre of mass measured at that stance onset lies at least
//    decision.safety_margin inside the hull of the mark and both knees measured then
//    (SupportPolygon.h), the rule of DecisionLayer::calcReachSupport with measured
//    positions. The same margin at the other arm's next stance onset (the moment the
//    decision layer predicts to) is kept as margin_later, reported only: measured there it
//    is below -0.04 m for every point, including reaches that were taken without a fall.
// A point is inside the envelope when both hold. Nothing here reads the decision layer.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <unistd.h>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ModelLoader.h"
#include "control/ArmKinematics.h"
#include "control/SupportPolygon.h"
#include "sim/Simulation.h"
#include "support/Process.h"

namespace crawlsim::envelope {

inline const RobotModel& model() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  return m;
}

// What the plain crawl shows at one instant.
struct Instant {
  double t = 0;
  Eigen::Vector3d torso_position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d torso_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector2d com = Eigen::Vector2d::Zero(), left_knee = Eigen::Vector2d::Zero(),
                  right_knee = Eigen::Vector2d::Zero();
  double flex_rhythmic = 0;  // rad: the reaching arm's rhythmic flexion, posture - arm_scale * x
};

struct Landing {
  Hand hand = Hand::Left;
  double td_t = 0, td_x = 0, td_y = 0;  // the natural touchdown (GaitMetrics), as the sweep's setup sees it
  Instant onset;                         // the reaching arm's stance onset nearest the touchdown
  Instant other_onset;                   // the other arm's next stance onset after it
};

// Plain crawl with the default parameters (crawl_only.lua sets none), `seconds` long.
inline std::array<Landing, 2> findLandings(double seconds = 12.0, const ControllerParams& params = {}) {
  ControllerParams p = params;
  Simulation sim(model(), &p, PhysicsOptions{});
  sim.initialize();
  struct Onset {
    int arm;
    Instant at;
  };
  std::vector<Onset> onsets;
  std::array<bool, 2> wasStance{};
  const long n = std::lround(seconds / sim.getStepSize());
  for (long k = 0; k < n; ++k) {
    sim.step();
    const auto& s = sim.getSensors();
    const auto& cpg = sim.controller().getCpgState();
    for (int h = 0; h < 2; ++h) {
      const Limb limb = armOf(static_cast<Hand>(h));
      const bool stance = Cpg::inStance(cpg[index(limb)]);
      if (stance && !wasStance[h] && k > 0) {
        Instant i;
        i.t = s.time;
        i.torso_position = s.torso_position;
        i.torso_rotation = s.torso_rotation;
        i.com = s.com_position.head<2>();
        i.left_knee = s.contact[index(ContactSite::LeftKnee)].point.head<2>();
        i.right_knee = s.contact[index(ContactSite::RightKnee)].point.head<2>();
        i.flex_rhythmic = model().joint(limb, LimbJoint::Flex).posture - p.gait.arm_scale * cpg[index(limb)].x;
        onsets.push_back({h, i});
      }
      wasStance[h] = stance;
    }
  }
  std::array<Landing, 2> out;
  for (int h = 0; h < 2; ++h) {
    const std::string limb = h == 0 ? "left_arm" : "right_arm";
    const double after = h == 0 ? 4.5 : 5.0;
    const Touchdown* td = nullptr;
    for (const auto& d : sim.metrics().touchdowns())
      if (d.limb == limb && d.t > after) {
        td = &d;
        break;
      }
    if (td == nullptr) throw std::runtime_error("no natural landing of " + limb + " after the given time");
    Landing& l = out[h];
    l.hand = static_cast<Hand>(h);
    l.td_t = td->t, l.td_x = td->x, l.td_y = td->y;
    const Onset* best = nullptr;
    for (const auto& o : onsets)
      if (o.arm == h && (best == nullptr || std::abs(o.at.t - td->t) < std::abs(best->at.t - td->t))) best = &o;
    const Onset* next = nullptr;
    for (const auto& o : onsets)
      if (o.arm != h && best != nullptr && o.at.t > best->at.t) {
        next = &o;
        break;
      }
    if (best == nullptr || next == nullptr) throw std::runtime_error("no stance onsets around the landing of " + limb);
    l.onset = best->at;
    l.other_onset = next->at;
  }
  return out;
}

// The posture inside the joint ranges whose hand comes closest to target (torso frame),
// found without the closed-form IK: a grid over the three ranges, then the projected least
// squares of ArmKinematics.h from the best grid posture. Returns the distance.
inline double closestInRanges(const ArmGeometry& arm, const Eigen::Vector3d& target, ArmAngles* angles = nullptr) {
  constexpr int kN = 24;
  ArmAngles best;
  double bestD = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kN; ++i)
    for (int j = 0; j <= kN; ++j)
      for (int k = 0; k <= kN; ++k) {
        const ArmAngles q{arm.flex_min + (arm.flex_max - arm.flex_min) * i / kN,
                          arm.abd_min + (arm.abd_max - arm.abd_min) * j / kN,
                          arm.elbow_min + (arm.elbow_max - arm.elbow_min) * k / kN};
        const double d = (calcArmForwardKinematics(arm, q) - target).norm();
        if (d < bestD) bestD = d, best = q;
      }
  const ArmAngles q = solveArmIkNearest(arm, target, best, 200);
  const double d = (calcArmForwardKinematics(arm, q) - target).norm();
  if (angles != nullptr) *angles = d < bestD ? q : best;
  return std::min(bestD, d);
}

struct Verdict {
  double mark_x = 0, mark_y = 0;
  ArmIkResult ik;              // exact closed-form IK at the stance onset, torso frame
  ArmAngles closest;           // the in-range posture whose hand comes closest to the mark then
  double closest_m = 0;        // m: how close (0 when the exact IK has a solution)
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // the IK target (torso frame)
  double flex_correction = 0;  // rad: IK flexion minus the rhythmic flexion then (what the discrete primitive adds)
  double margin = 0;           // m: support margin at the stance onset (the verdict's)
  double margin_later = 0;     // m: the same at the other arm's next stance onset (reported only)
  bool exact = false;          // the exact IK has a solution inside the joint ranges
  bool kinematic = false;      // the hand can come within the mark's radius of it: closest_m <= radius
  bool safe = false;
  bool inside() const { return kinematic && safe; }
};

// The point (hand, dx forward, dy outward of the natural touchdown), as mark_near_landing lays it.
inline Verdict judge(const Landing& l, double dx, double dy, double safety_margin, double radius = 0.03) {
  Verdict v;
  const double out = l.hand == Hand::Left ? 1 : -1;
  v.mark_x = l.td_x + dx;
  v.mark_y = l.td_y + out * dy;
  const ArmGeometry arm = calcArmGeometry(model(), l.hand);
  const Eigen::Vector3d world(v.mark_x, v.mark_y, model().contact.hand_radius);
  v.target = l.onset.torso_rotation.transpose() * (world - l.onset.torso_position);
  v.ik = solveArmIk(arm, v.target);
  v.exact = v.ik.reachable;
  v.closest_m = v.exact ? 0.0 : closestInRanges(arm, v.target, &v.closest);
  if (v.exact) v.closest = v.ik.angles;
  v.kinematic = v.closest_m <= radius;
  v.flex_correction = v.ik.angles.flex - l.onset.flex_rhythmic;
  auto margin = [&](const Instant& i) {
    return calcSupportMargin(calcConvexHull({Point2(v.mark_x, v.mark_y), i.left_knee, i.right_knee}), i.com);
  };
  v.margin = margin(l.onset);
  v.margin_later = margin(l.other_onset);
  v.safe = v.margin >= safety_margin;
  return v;
}

// scenarios/sweeps/mark_envelope.lua's grid (range(-0.15, 0.15, 0.03) x range(-0.09, 0.09, 0.03)).
inline std::vector<double> sweepDx() {
  std::vector<double> v;
  for (int i = 0; i <= 10; ++i) v.push_back(std::round((-0.15 + 0.03 * i) * 1e9) / 1e9);
  return v;
}
inline std::vector<double> sweepDy() {
  std::vector<double> v;
  for (int i = 0; i <= 6; ++i) v.push_back(std::round((-0.09 + 0.03 * i) * 1e9) / 1e9);
  return v;
}

// A results.csv as rows of column -> cell; quoted cells (commas, quotes) are unquoted.
inline std::vector<std::map<std::string, std::string>> readCsv(const std::string& text) {
  auto split = [](const std::string& line) {
    std::vector<std::string> cells(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cells.back() += '"', ++i;
        else if (c == '"') quoted = false;
        else cells.back() += c;
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        cells.emplace_back();
      } else {
        cells.back() += c;
      }
    }
    return cells;
  };
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  const auto names = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (cells.size() != names.size())
      throw std::runtime_error("results.csv: a row has " + std::to_string(cells.size()) + " cells, the header " +
                               std::to_string(names.size()));
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < names.size(); ++i) row[names[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

// A results.csv row's point reached within the mark's 3 cm radius (the measure), and
// the kind of its miss: its `reason` up to the first figure.
inline bool reachedWithin3cm(const std::map<std::string, std::string>& row) {
  return row.at("reached") == "1" && !row.at("error_m").empty() && std::stod(row.at("error_m")) <= 0.03;
}
inline std::string missKind(const std::map<std::string, std::string>& row) {
  return row.at("reason").substr(0, row.at("reason").find_first_of("0123456789"));
}

// Runs `crawlsim sweep scenarios/sweeps/<file> --jobs 2 --quiet` into a fresh temporary folder
// and returns its results.csv; none (and a test failure) when the command fails. The folder
// is this process's own: two checkouts' suites run at once on one machine shared it, and one
// read the other's half-written results.csv (21 of 154 rows).
inline std::vector<std::map<std::string, std::string>> runSweep(const std::string& file) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("crawlsim_" + file.substr(0, file.find('.')) + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const auto r = test::runCrawlsim("sweep " + std::string(CRAWLSIM_SOURCE_DIR) + "/scenarios/sweeps/" + file +
                                   " --jobs 2 --quiet --out " + out.string());
  if (r.code != 0) {
    ADD_FAILURE() << file << ": exit " << r.code << "\n" << r.output;
    return {};
  }
  auto rows = readCsv(test::slurp(out / "results.csv"));
  std::filesystem::remove_all(out);  // kept only when the command failed
  return rows;
}

}  // namespace crawlsim::envelope
