// NOT BUILT (tests/CMakeLists.txt globs tests/test_*.cpp only): a diagnostic harness for
// issue 12's courses, asserting nothing. Copy it to tests/test_zz_diag.cpp and run
//   build/tests/crawlsim_tests --gtest_filter='Diag.Courses'
// Environment: DIAG_S0 / DIAG_S1 the seeds (1 / 40), DIAG_PARAMS "group.name=value,..." over
// course::courseParams() (DIAG_DEFAULT: over the defaults), DIAG_VERBOSE a line per miss,
// DIAG_REACHES a line per reach (its slide, shift, slip, skid, and "land": the slide within
// 50 ms of touchdown), DIAG_MODEL=palm the crawler with a palm or DIAG_MODEL=<file>.lua a
// model in models/, DIAG_STEP the physics' step in s (Diag.Courses, Diag.SkidTrace),
// DIAG_TRACKDEG (Diag.Courses) each mark moved left by its x from the first times the
// tangent of that many degrees (the course laid along a track at that angle from x).
//   Diag.Courses: marks reached within 3 cm, reaches slid <= 1 cm, falls, and the misses by
//     reason (seeds 1-40 take ~7 s; DIAG_VERBOSE: each miss with the time from its first reach
//     start to its first touchdown, "lead");
//   Diag.Crab: a plain crawl from 4 to 14 s with the heading held (DIAG_NOHOLD: not) and a
//     held crab of 0 / +0.1 / -0.1 rad (DIAG_HIPSWAY: heading.hip_sway, DIAG_FLEXSTRIDE:
//     heading.flex_stride): the torso's travel
//     along and across and its turn;
//   Diag.SingleReach: the single-reach bar's heading and speed on DIAG_MODEL / DIAG_STEP /
//     DIAG_PARAMS (DIAG_DEFAULT=1: the default parameters, as the suite's test);
//   Diag.TouchdownErrors: each reach touchdown's contact point - mark, forward and outward
//     in the heading frame, with the mark's offset outward of its hand's natural track and
//     from its closest natural landing (Mark::closest_ahead_m, closest_outward_m);
//   Diag.ReachBudget: each reach touchdown's error split into the aim, the torso against its
//     prediction, the rhythm's part, the primitive's lag and the servos (mean and sd, forward
//     and outward); DIAG_VERBOSE a line per touchdown with its lead (reach start to touchdown),
//     DIAG_LATE the judgements through the swing of each reach begun < 0.15 s before landing,
//     DIAG_NATURAL the same split for natural steps;
//   Diag.SkidTrace: one hand's contact, joint rates and torso speed step by step from
//     DIAG_T (s) on DIAG_SEED's course (DIAG_HAND 0 left, 1 right);
//   Diag.PlanTrace: DIAG_SEED's course: the planner's plan at each change, each landing;
//   Diag.SwingMu: a plain crawl with mu x DIAG_LO (0.75) from 6 s, during the DIAG_HAND arm's
//     swing only (DIAG_MODE 0) or always (1): both hands' strides (the settled stride per factor);
//   Diag.RandomMu: a plain crawl whose factor on mu is re-drawn in [0.75, 1] every
//     DIAG_EVERY (1) landings, rate-limited at DIAG_RATE (1) per s: "RS hand stride c0 c1 c2
//     c3" lines (the stride, the mean factor over the last four half cycles), to fit.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>

#include "CourseRun.h"  // from tests/, where it is copied to run
#include "params/ParamRegistry.h"

namespace crawlsim {
namespace {
using namespace course;

int envInt(const char* n, int d) {
  const char* v = std::getenv(n);
  return v ? std::atoi(v) : d;
}

// DIAG_MODEL=palm: the crawler with a palm (models/icub_crawler_palm.lua); <file>.lua: that
// file in models/.
const RobotModel& diagModel() {
  const char* m = std::getenv("DIAG_MODEL");
  if (m && std::string(m).size() > 4 && std::string(m).substr(std::string(m).size() - 4) == ".lua") {
    static const RobotModel mm = loadRobotModel(std::string(CRAWLSIM_MODEL_DIR "/") + m);
    return mm;
  }
  return m && std::string(m) == "palm" ? palmModel() : model();
}

// DIAG_STEP: the physics' fixed step (s) for Diag.Courses and Diag.SkidTrace.
PhysicsOptions diagPhysics() {
  PhysicsOptions o;
  if (const char* h = std::getenv("DIAG_STEP")) o.step = std::atof(h);
  return o;
}

ControllerParams diagParams() {
  ControllerParams p = std::getenv("DIAG_DEFAULT") ? ControllerParams{} : courseParams();
  const char* s = std::getenv("DIAG_PARAMS");
  if (!s) return p;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('='), dot = item.find('.');
    const std::string g = item.substr(0, dot), n = item.substr(dot + 1, eq - dot - 1), v = item.substr(eq + 1);
    const ParamSpec* spec = findParam(g, n);
    if (!spec) {
      ADD_FAILURE() << "no parameter " << item;
      continue;
    }
    const std::string err = spec->isBoolean() ? setParam(p, *spec, v == "true") : setParam(p, *spec, std::stod(v));
    if (!err.empty()) ADD_FAILURE() << err;
  }
  return p;
}

// The kind of a miss, from explainMiss's wording.
std::string reasonClass(const std::string& r) {
  if (r.empty()) return "reached, touched down > 3 cm off";
  for (const char* k : {"inverse kinematics", "safety", "out of reach by", "never near", "left the mark", "touched down",
                        "swing began", "never judged", "waited"})
    if (r.find(k) != std::string::npos) return k;
  return r.substr(0, 40);
}

TEST(Diag, Courses) {
  const int s0 = envInt("DIAG_S0", 1), s1 = envInt("DIAG_S1", 40);
  const ControllerParams p = diagParams();
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX, diagModel(), diagPhysics());
  int reached = 0, total = 0, reaches = 0, slid1 = 0, falls = 0, slidOver = 0, skidMost = 0, skidAlone = 0;
  std::map<std::string, int> why;
  for (int seed = s0; seed <= s1; ++seed) {
    if (std::getenv("DIAG_ALLMARKS")) std::printf("SEED %d\n", seed);
    auto marks = layCourse(seed, startX, leftY, rightY);
    if (const char* d = std::getenv("DIAG_TRACKDEG"))
      for (auto& mk : marks) mk.y += (mk.x - startX) * std::tan(std::atof(d) * M_PI / 180);
    const CourseRun r = run(marks, 25.0, p, diagModel(), diagPhysics());
    for (const auto& m : r.marks) {
      const bool ok = m.reached && m.error_m && *m.error_m <= 0.03;
      if (std::getenv("DIAG_ALLMARKS"))
        std::printf("MK seed %d %s ok %d ahead %+.4f out %+.4f err %.4f laid %+.4f why %s\n", seed, m.id.c_str(), int(ok), m.closest_ahead_m,
                    m.closest_outward_m, m.error_m.value_or(-1),
                    (m.hand && *m.hand == Hand::Left ? 1.0 : -1.0) * (m.y - (m.hand && *m.hand == Hand::Left ? leftY : rightY)),
                    ok ? "-" : reasonClass(explainMiss(m, p.decision.reach_distance)).c_str());
      reached += ok;
      ++total;
      if (ok) continue;
      ++why[reasonClass(explainMiss(m, p.decision.reach_distance))];
      if (std::getenv("DIAG_VERBOSE"))
        std::printf("seed %d %s: %s [lead %.3f s]\n", seed, m.id.c_str(), explainMiss(m, p.decision.reach_distance).c_str(),
                    m.reach_start_s && m.touchdown_s ? *m.touchdown_s - *m.reach_start_s : -1.0);
    }
    for (const auto& q : r.reaches) {
      if (std::getenv("DIAG_REACHES"))
        std::printf("RR seed %d %s t %.2f slide %.6f shift %.6f slip %.6f skid %.6f losses %d gap %.6f land %.6f patch %.6f\n", seed, q.mark.c_str(),
                    q.t, q.max_slide, q.max_shift, q.max_slip, q.skid_before_stance, q.contact_losses, q.max_gap_lost, q.landing_shift,
                    q.max_patch);
      slid1 += q.max_slip <= 0.01, ++reaches;
      if (q.max_slip > 0.01)
        ++slidOver, skidMost += q.skid_before_stance > 0.5 * q.max_slip, skidAlone += q.skid_before_stance > 0.01;
    }
    falls += r.fell;
  }
  std::printf("[ diag ] seeds %d-%d: %d of %d reached; %d of %d slid<=1cm; falls %d\n", s0, s1, reached, total, slid1,
              reaches, falls);
  std::printf("[ diag ] of %d slid > 1 cm: %d mostly before the arm's stance onset, %d over 1 cm before it\n", slidOver,
              skidMost, skidAlone);
  for (const auto& [k, v] : why) std::printf("[ diag ]   %3d %s\n", v, k.c_str());
}


// Touchdown error vectors (contact point - mark) in the torso's heading frame: forward, outward.
TEST(Diag, TouchdownErrors) {
  const int s0 = envInt("DIAG_S0", 1), s1 = envInt("DIAG_S1", 40);
  const ControllerParams p = diagParams();
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX);
  // forward, outward, distance, hand, the mark's offset outward of its track, the mark from its
  // closest natural landing (ahead, outward)
  std::vector<std::array<double, 7>> rows;
  for (int seed = s0; seed <= s1; ++seed) {
    const CourseRun r = run(layCourse(seed, startX, leftY, rightY), 25.0, p);
    for (const auto& q : r.reaches) {
      const Mark* m = nullptr;
      for (const auto& k : r.marks)
        if (k.id == q.mark) m = &k;
      if (!m) continue;
      const int h = static_cast<int>(q.hand);
      const double side = h == 0 ? 1 : -1;
      const Eigen::Vector2d d = q.contact - Eigen::Vector2d(m->x, m->y);
      const double f = std::cos(q.yaw) * d.x() + std::sin(q.yaw) * d.y();
      const double out = side * (-std::sin(q.yaw) * d.x() + std::cos(q.yaw) * d.y());
      rows.push_back({f, out, d.norm(), double(h), side * (m->y - (h == 0 ? leftY : rightY)), m->closest_ahead_m,
                      m->closest_outward_m});
    }
  }
  int n2 = 0; double sf = 0, so = 0, sf2 = 0, so2 = 0;
  for (auto& r : rows) {
    sf += r[0], so += r[1];
    if (r[2] > 0.02) ++n2, sf2 += r[0], so2 += r[1];
    if (std::getenv("DIAG_VERBOSE"))
      std::printf("td fwd %+.3f out %+.3f dist %.3f hand %d markout %+.3f corr_ahead %+.3f corr_out %+.3f\n", r[0], r[1], r[2],
                  int(r[3]), r[4], r[5], r[6]);
  }
  std::printf("[ diag ] %zu touchdowns: mean fwd %+.4f out %+.4f; %d beyond 2 cm: mean fwd %+.4f out %+.4f\n", rows.size(),
              sf / rows.size(), so / rows.size(), n2, sf2 / std::max(1, n2), so2 / std::max(1, n2));
}

TEST(Diag, SkidTrace) {
  const int seed = envInt("DIAG_SEED", 5);
  const double tw = std::atof(std::getenv("DIAG_T") ? std::getenv("DIAG_T") : "4.70");
  const int h = envInt("DIAG_HAND", 0);
  ControllerParams params = diagParams();
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX, diagModel(), diagPhysics());
  Simulation sim(diagModel(), &params, diagPhysics());
  sim.initialize();
  for (const auto& m : layCourse(seed, startX, leftY, rightY)) sim.controller().decision().addMark(m);
  const double t1 = std::getenv("DIAG_T1") ? std::atof(std::getenv("DIAG_T1")) : tw + 0.2;
  const long steps = std::lround(t1 / sim.getStepSize());
  const int fl = jointIndex(armOf(static_cast<Hand>(h)), LimbJoint::Flex), el = jointIndex(armOf(static_cast<Hand>(h)), LimbJoint::Distal),
            ab = jointIndex(armOf(static_cast<Hand>(h)), LimbJoint::Abd);
  for (long k = 0; k < steps; ++k) {
    sim.step();
    const auto& s = sim.getSensors();
    if (s.time < tw) continue;
    const auto& c = s.contact[h];
    const bool st = Cpg::inStance(sim.controller().getCpgState()[index(armOf(static_cast<Hand>(h)))]);
    std::printf("t %.3f touch %d st %d fn %6.1f slip %+.3f %+.3f hand %.3f %.3f %.3f qd fl %+.2f ab %+.2f el %+.2f torso_vx %+.3f q el %.3f tgt %.3f fl %.3f tgt %.3f\n", s.time,
                c.touching, st, c.normal_force, c.slip_velocity.x(), c.slip_velocity.y(), s.hand_position[h].x(), s.hand_position[h].y(),
                s.hand_position[h].z(), s.qdot[fl], s.qdot[ab], s.qdot[el], s.torso_velocity.x(), s.q[el], sim.controller().getCommand().target[el], s.q[fl], sim.controller().getCommand().target[fl]);
    if (std::getenv("DIAG_CMDFK")) {
      const auto& cmd = sim.controller().getCommand();
      const ArmGeometry g = calcArmGeometry(diagModel(), static_cast<Hand>(h));
      const Eigen::Vector3d pc = s.torso_position + s.torso_rotation * calcArmForwardKinematics(g, {cmd.target[fl], cmd.target[ab], cmd.target[el]});
      const Eigen::Vector3d pm = s.torso_position + s.torso_rotation * calcArmForwardKinematics(g, getMeasuredArmAngles(s, static_cast<Hand>(h)));
      std::printf("   cmdFK %.4f %.4f %.4f measFK %.4f %.4f %.4f ab %.3f tgt %.3f hover %d\n", pc.x(), pc.y(), pc.z(), pm.x(), pm.y(), pm.z(),
                  s.q[ab], cmd.target[ab], sim.controller().grip().isHovering(static_cast<Hand>(h)));
    }
  }
}

TEST(Diag, PlanTrace) {
  const int seed = envInt("DIAG_SEED", 4);
  ControllerParams params = diagParams();
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX);
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  const auto marks = layCourse(seed, startX, leftY, rightY);
  for (const auto& m : marks) sim.controller().decision().addMark(m), std::printf("mark %s hand %d x %.3f y %.3f off %+.3f\n", m.id.c_str(), int(*m.hand), m.x, m.y, m.y - (*m.hand == Hand::Left ? leftY : rightY));
  const long steps = std::lround(25.0 / sim.getStepSize());
  StepPlanner::Plan last;
  std::array<bool, 2> was{};
  for (long k = 0; k < steps; ++k) {
    sim.step();
    const auto& s = sim.getSensors();
    const auto& pl = sim.controller().planner().getPlan();
    if (pl.mark != last.mark || pl.steps != last.steps || std::abs(pl.target_scale - last.target_scale) > 1e-9)
      std::printf("t %.3f plan mark %d hand %d steps %d scale %.3f\n", s.time, pl.mark, int(pl.hand), pl.steps, pl.target_scale);
    last = pl;
    for (int h = 0; h < 2; ++h) {
      const bool t = s.contact[h].touching;
      if (t && !was[h]) {
        const double yaw = std::atan2(calcTorsoForward(s).y(), calcTorsoForward(s).x());
        std::printf("t %.3f land hand %d x %.3f y %.3f yaw %+.1f torso_y %.3f scale %.3f\n", s.time, h, s.contact[h].point.x(), s.contact[h].point.y(), yaw * 57.3, s.torso_position.y(), sim.controller().planner().getMuScale());
      }
      was[h] = t;
    }
  }
  for (const auto& m : sim.controller().decision().marks()) std::printf("%s: %s\n", m.id.c_str(), explainMiss(m, params.decision.reach_distance).c_str());
}

// Does a hand's stride follow mu during its own swing? mu scaled by DIAG_LO while the
// DIAG_HAND arm swings (from 6 s on), else the base; strides of both hands printed.
TEST(Diag, SwingMu) {
  ControllerParams params;
  const double base = params.cpg.mu, lo = std::atof(std::getenv("DIAG_LO") ? std::getenv("DIAG_LO") : "0.75");
  const int hand = envInt("DIAG_HAND", 0);
  const int mode = envInt("DIAG_MODE", 0);  // 0: during that arm's swing; 1: always
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  std::array<bool, 2> was{};
  std::array<double, 2> lastX{};
  std::array<std::vector<double>, 2> st;
  const long steps = std::lround(25.0 / sim.getStepSize());
  for (long k = 0; k < steps; ++k) {
    const auto& cs = sim.controller().getCpgState();
    const bool sw = !Cpg::inStance(cs[index(armOf(static_cast<Hand>(hand)))]);
    params.cpg.mu = sim.getSensors().time > 6.0 && (mode == 1 || sw) ? base * lo : base;
    sim.step();
    const auto& s = sim.getSensors();
    for (int h = 0; h < 2; ++h) {
      const bool t = s.contact[h].touching;
      if (t && !was[h]) {
        if (s.time > 4.0) st[h].push_back(s.contact[h].point.x() - lastX[h]);
        lastX[h] = s.contact[h].point.x();
      }
      was[h] = t;
    }
  }
  for (int h = 0; h < 2; ++h) {
    std::printf("hand %d strides:", h);
    for (double v : st[h]) std::printf(" %.3f", v);
    std::printf("\n");
  }
}

// Random factor on mu, re-drawn at each landing, rate-limited like the planner: strides
// against the factors of the half cycles before each landing.
TEST(Diag, RandomMu) {
  ControllerParams params;
  const double base = params.cpg.mu;
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  std::array<bool, 2> was{};
  std::array<double, 2> lastX{}, lastT{{-1, -1}};  // each hand's last landing: x and time
  std::uint64_t st = 12345;
  auto rnd = [&st]() { st = (1664525ull * st + 1013904223ull) % 4294967296ull; return double(st) / 4294967296.0; };
  double scale = 1.0, want = 1.0, sum = 0, time = 0;
  std::vector<double> halfMeans;
  const long steps = std::lround(300.0 / sim.getStepSize());
  const double dt = sim.getStepSize();
  int landings = 0;
  for (long k = 0; k < steps; ++k) {
    scale += std::clamp(want - scale, -dt * std::atof(std::getenv("DIAG_RATE") ? std::getenv("DIAG_RATE") : "1"), dt * std::atof(std::getenv("DIAG_RATE") ? std::getenv("DIAG_RATE") : "1"));
    params.cpg.mu = base * scale;
    sim.step();
    sum += scale * dt, time += dt;
    const auto& s = sim.getSensors();
    std::array<bool, 2> td{};
    for (int h = 0; h < 2; ++h) {
      const bool t = s.contact[h].touching;
      td[h] = t && !was[h] && s.time - lastT[h] > 0.6;
      if (td[h]) lastT[h] = s.time;
      was[h] = t;
    }
    for (int h = 0; h < 2; ++h) {
      if (!td[h]) continue;
      ++landings;
      halfMeans.push_back(time > 0 ? sum / time : 1.0);
      sum = time = 0;
      const double x = s.contact[h].point.x();
      const std::size_t n = halfMeans.size();
      if (s.time > 5 && n >= 4)
        std::printf("RS %d %.4f %.4f %.4f %.4f %.4f\n", h, x - lastX[h], halfMeans[n - 1], halfMeans[n - 2], halfMeans[n - 3], halfMeans[n - 4]);
      lastX[h] = x;
      if (s.time > 4 && landings % envInt("DIAG_EVERY", 1) == 0) want = 0.75 + 0.05 * std::floor(rnd() * 6);
    }
  }
}


// Where a reach's touchdown error comes from: at each reach touchdown the error (contact -
// mark, heading frame) is split into the aim (predicted hand at the IK angles from the torso
// predicted at stance onset, minus the mark), the torso's pose against its prediction, the
// rhythm's part at touchdown against its value at the predicted onset (early / late landing),
// the discrete primitive's lag behind its goal, the servos' error, and contact point minus
// hand centre. Printed: mean and sd of each, forward and outward.
TEST(Diag, ReachBudget) {
  const int s0 = envInt("DIAG_S0", 1), s1 = envInt("DIAG_S1", 40);
  ControllerParams params = diagParams();
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX);
  constexpr int K = 7;
  const char* names[K] = {"aim", "torso", "rhythm", "lag", "servo", "contact", "total"};
  std::vector<std::array<Eigen::Vector2d, K>> rows;
  std::vector<std::array<double, 5>> extra;  // dt to onset, mark ahead of landing, ok, hand, lead
  for (int seed = s0; seed <= s1; ++seed) {
    Simulation sim(model(), &params, PhysicsOptions{});
    sim.initialize();
    for (const auto& m : layCourse(seed, startX, leftY, rightY)) sim.controller().decision().addMark(m);
    struct Rec { bool valid = false; ArmAngles ik; Eigen::Vector3d P; Eigen::Matrix3d R; double onset = 0, onset_t = 0; int mark = -1; Eigen::Vector2d land; };
    std::array<Rec, 2> rec{};
    std::array<DecisionLayer::TaskPhase, 2> was{};
    std::array<std::map<int, std::vector<std::array<double, 5>>>, 2> hist;
    auto m_lead = [&](int hi) {
      const auto& task = sim.controller().decision().getTask(static_cast<Hand>(hi));
      const Mark& m = sim.controller().decision().marks()[task.mark];
      return m.reach_start_s ? sim.getSensors().time - *m.reach_start_s : -1.0;
    };
    const long n = std::lround(25.0 / sim.getStepSize());
    for (long k = 0; k < n; ++k) {
      sim.step();
      const auto& s = sim.getSensors();
      auto& c = sim.controller();
      auto& d = c.decision();
      DecisionLayer::Context ctx{s.time, &s, &c.getCpgState(), &c.getCpg(), {}};
      ctx.step = sim.getStepSize();
      // The error of hand hi's touchdown against `ref` (the mark, or for a natural step its
      // calibrated landing), split along the chain from the aim to the contact, in the
      // heading frame (forward, outward). The goal now is the recorded IK angles moved by
      // what the rhythm adds now beyond its value at the predicted onset.
      auto split = [&](int hi, const Eigen::Vector2d& ref) {
        const Hand h = static_cast<Hand>(hi);
        const Limb limb = armOf(h);
        const Eigen::Vector2d fwd = calcTorsoForward(s);
        const double side = hi == 0 ? 1 : -1;
        auto frame = [&](const Eigen::Vector2d& v) { return Eigen::Vector2d(fwd.dot(v), side * (fwd.x() * v.y() - fwd.y() * v.x())); };
        const ArmGeometry& a = d.arm(h);
        auto world = [&](const ArmAngles& q) {
          return Eigen::Vector2d((s.torso_position + s.torso_rotation * calcArmForwardKinematics(a, q)).head<2>());
        };
        const int jf = jointIndex(limb, LimbJoint::Flex), ja = jointIndex(limb, LimbJoint::Abd), je = jointIndex(limb, LimbJoint::Distal);
        const ArmAngles qa{s.q[jf], s.q[ja], s.q[je]};
        const ArmAngles qc{c.calcRhythmicTarget(jf) + c.getDiscrete(jf), c.calcRhythmicTarget(ja) + c.getDiscrete(ja),
                           c.calcRhythmicTarget(je) + c.getDiscrete(je)};
        const ArmAngles ik = rec[hi].ik;
        const ArmAngles qgoal{ik.flex + (c.calcRhythmicTarget(jf) - rec[hi].onset),
                              ik.abd + (c.calcRhythmicTarget(ja) - model().joint(limb, LimbJoint::Abd).posture),
                              ik.elbow + (c.calcRhythmicTarget(je) - model().joint(limb, LimbJoint::Distal).posture)};
        const Eigen::Vector2d Hpred = (rec[hi].P + rec[hi].R * calcArmForwardKinematics(a, ik)).head<2>();
        const Eigen::Vector2d Hik = world(ik), Hgoal = world(qgoal), Hcmd = world(qc), Hact = world(qa);
        const Eigen::Vector2d cp = s.contact[hi].point.head<2>();
        return std::array<Eigen::Vector2d, K>{frame(Hpred - ref), frame(Hik - Hpred), frame(Hgoal - Hik), frame(Hcmd - Hgoal),
                                              frame(Hact - Hcmd), frame(cp - Hact), frame(cp - ref)};
      };
      for (int hi = 0; hi < 2; ++hi) {
        const Hand h = static_cast<Hand>(hi);
        const auto& task = d.getTask(h);
        const Limb limb = armOf(h);
        if (task.phase == DecisionLayer::TaskPhase::Contact && was[hi] == DecisionLayer::TaskPhase::Swing && rec[hi].valid &&
            rec[hi].mark == task.mark) {
          const Mark& m = d.marks()[task.mark];
          const Eigen::Vector2d mk(m.x, m.y), cp = s.contact[hi].point.head<2>();
          const auto row = split(hi, mk);
          rows.push_back(row);
          extra.push_back({s.time - rec[hi].onset_t, calcTorsoForward(s).dot(mk - rec[hi].land), (cp - mk).norm() <= 0.03 ? 1.0 : 0.0, double(hi), m.reach_start_s ? s.time - *m.reach_start_s : -1.0});
        }
        if (task.phase == DecisionLayer::TaskPhase::Idle) {
          const double prog = d.calcSwingProgress(ctx, h);
          if (prog < 0) hist[hi].clear();
          if (prog >= params.decision.reach_window_start && prog <= params.decision.reach_window_end) {
            const Eigen::Vector2d land = d.calcCalibratedLanding(ctx, h);
            for (int mi = 0; mi < static_cast<int>(d.marks().size()); ++mi) {
              const Mark& m = d.marks()[mi];
              if (!m.active || m.reached || m.passed || !m.hand || *m.hand != h) continue;
              const double dist = std::hypot(land.x() - m.x, land.y() - m.y);
              if (dist > 0.3) continue;
              const bool ik = d.solveReachIk(h, d.calcMarkInTorso(ctx, m, h)).reachable;
              const bool wait = d.isPlannedForLaterLanding(ctx, m, h);
              const Eigen::Vector2d fwd = calcTorsoForward(s);
              const double ahead = fwd.dot(Eigen::Vector2d(m.x, m.y) - land);
              hist[hi][mi].push_back({prog, dist, double(ik), double(wait), ahead});
            }
          }
        }
        if (task.phase == DecisionLayer::TaskPhase::Contact && was[hi] == DecisionLayer::TaskPhase::Swing && m_lead(hi) < 0.15 && std::getenv("DIAG_LATE")) {
          const auto& hv = hist[hi][task.mark];
          std::printf("LATE seed %d %s lead %.3f:", seed, d.marks()[task.mark].id.c_str(), m_lead(hi));
          for (std::size_t j = 0; j < hv.size(); j += std::max<std::size_t>(1, hv.size() / 8))
            std::printf(" [p %.2f d %.3f ik %d w %d a %+.3f]", hv[j][0], hv[j][1], int(hv[j][2]), int(hv[j][3]), hv[j][4]);
          if (!hv.empty()) std::printf(" last [p %.2f d %.3f ik %d w %d a %+.3f]", hv.back()[0], hv.back()[1], int(hv.back()[2]), int(hv.back()[3]), hv.back()[4]);
          std::printf("\n");
        }
        was[hi] = task.phase;
        if (task.phase == DecisionLayer::TaskPhase::Swing) {
          const Mark& m = d.marks()[task.mark];
          const ArmIkResult ik = d.solveReachIk(h, d.calcMarkInTorso(ctx, m, h));
          if (!ik.reachable) continue;
          rec[hi].valid = true, rec[hi].ik = ik.angles, rec[hi].P = d.predictTorsoPosition(ctx, h), rec[hi].R = s.torso_rotation;
          rec[hi].onset = d.predictRhythmicFlexAtStanceOnset(ctx, h);
          rec[hi].onset_t = s.time + d.stanceOnset(ctx, h).time;
          rec[hi].mark = task.mark;
          rec[hi].land = d.calcCalibratedLanding(ctx, h);
        } else if (task.phase == DecisionLayer::TaskPhase::Idle && std::getenv("DIAG_NATURAL")) {
          // Natural steps: the same split with the rhythm's angles at the predicted onset as
          // the "IK", and the calibrated landing as the "mark".
          const double prog = d.calcSwingProgress(ctx, h);
          if (prog < 0) {
            if (rec[hi].valid && rec[hi].mark == -2 && s.contact[hi].touching) {
              const auto row = split(hi, rec[hi].land);
              rows.push_back(row);
              extra.push_back({s.time - rec[hi].onset_t, 0.0, 1.0, double(hi), -1.0});
              rec[hi].valid = false;
            } else if (!s.contact[hi].touching) {
              rec[hi].valid = false;
            }
            continue;
          }
          if (prog > 0.6) {
            rec[hi].valid = true, rec[hi].mark = -2, rec[hi].P = d.predictTorsoPosition(ctx, h), rec[hi].R = s.torso_rotation;
            rec[hi].onset = d.predictRhythmicFlexAtStanceOnset(ctx, h);
            rec[hi].ik = ArmAngles{rec[hi].onset, model().joint(limb, LimbJoint::Abd).posture,
                                   model().joint(limb, LimbJoint::Distal).posture};
            rec[hi].onset_t = s.time + d.stanceOnset(ctx, h).time;
            rec[hi].land = d.calcCalibratedLanding(ctx, h);
          }
        } else if (task.phase == DecisionLayer::TaskPhase::Idle) {
          rec[hi].valid = false;
        }
      }
    }
  }
  const std::size_t N = rows.size();
  std::printf("[ diag ] %zu reach touchdowns\n", N);
  for (int i = 0; i < K; ++i) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero(), sq = Eigen::Vector2d::Zero();
    for (const auto& r : rows) mean += r[i];
    mean /= double(N);
    for (const auto& r : rows) sq += (r[i] - mean).cwiseProduct(r[i] - mean);
    sq = (sq / double(N)).cwiseSqrt();
    std::printf("[ diag ] %-8s fwd %+.4f sd %.4f   out %+.4f sd %.4f\n", names[i], mean.x(), sq.x(), mean.y(), sq.y());
  }
  if (std::getenv("DIAG_VERBOSE"))
    for (std::size_t j = 0; j < N; ++j) {
      std::printf("RB dt %+.3f ahead %+.3f ok %d hand %d lead %.3f", extra[j][0], extra[j][1], int(extra[j][2]), int(extra[j][3]), extra[j][4]);
      for (int i = 0; i < K; ++i) std::printf(" %s %+.4f %+.4f", names[i], rows[j][i].x(), rows[j][i].y());
      std::printf("\n");
    }
}

TEST(Diag, Crab) {
  for (double crab : {0.0, 0.1, -0.1}) {
    ControllerParams p;
    p.heading.hold = !std::getenv("DIAG_NOHOLD"), p.heading.crab = crab;
    if (const char* hs = std::getenv("DIAG_HIPSWAY")) p.heading.hip_sway = std::atof(hs);
    if (const char* fs = std::getenv("DIAG_FLEXSTRIDE")) p.heading.flex_stride = std::atof(fs);
    const CourseRun r = run({}, 14.0, p, diagModel(), diagPhysics());
    auto at = [&](double t) {
      std::size_t i = 0;
      while (i + 1 < r.t.size() && r.t[i] < t) ++i;
      return i;
    };
    const std::size_t a = at(4.0), b = at(14.0);
    std::printf("crab %+.2f dx %.3f dy %+.3f yaw %+.1f fell %d\n", crab, r.x[b] - r.x[a], r.y[b] - r.y[a], (r.yaw[b] - r.yaw[a]) * 180 / M_PI, r.fell);
  }
}

// The single-reach bar (Course.SingleReachHeadingAndSpeedRecover's measure) on the diag's
// model, step and parameters (DIAG_DEFAULT=1 for the defaults, as that test runs): a mark
// 3 cm outward of / on / 3 cm inward of the left hand's natural landing; the heading 1-4
// cycles (1.024 s) after the reach against a plain crawl's, and the speed ratio over 5 s.
TEST(Diag, SingleReach) {
  for (double dy : {0.03, 0.0, -0.03}) {
    const SingleReachRecovery r = measureSingleReach(diagParams(), diagModel(), diagPhysics(), dy);
    if (!r.reached) {
      std::printf("mark %+.2f m outward: not reached\n", dy);
      continue;
    }
    for (int cycles = 1; cycles <= 4; ++cycles)
      std::printf("mark %+.2f m outward: %d cycles after the reach the heading is %+.2f deg off the plain crawl's\n", dy, cycles,
                  r.heading_deg[cycles]);
    std::printf("mark %+.2f m outward: speed ratio %.3f\n", dy, r.speed_ratio);
  }
}

}  // namespace
}  // namespace crawlsim
