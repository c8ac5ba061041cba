// The robot model a run reports and selects (issue 15): summary.json `model`, and
// scenario{ model = ... } choosing between the hand-made crawler and the URDF iCub.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "ModelLoader.h"
#include "control/ArmKinematics.h"
#include "physics/CrawlerSystem.h"
#include "sim/Simulation.h"
#include "support/Process.h"

namespace fs = std::filesystem;

namespace {

using crawlsim::test::runCrawlsim;
using crawlsim::test::slurp;

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("crawlsim_icub_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A one-line scenario file in its own directory.
std::string writeScenario(const fs::path& dir, const std::string& body) {
  const fs::path file = dir / "scenario.lua";
  std::ofstream(file) << body << "\n";
  return file.string();
}

nlohmann::json runAndReadSummary(const std::string& scenario, const fs::path& out, const std::string& extra,
                                 int expected_code) {
  const auto r = runCrawlsim("run " + scenario + " --quiet --out " + out.string() + " " + extra);
  EXPECT_EQ(r.code, expected_code) << r.output;
  if (!fs::exists(out / "summary.json")) return nlohmann::json::object();
  return nlohmann::json::parse(slurp(out / "summary.json"));
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The hand-made model: its mass summed from models/icub_crawler.lua's own numbers
// (pelvis 5.0 + trunk 6.25 + head 1.5 + 2 x (upper arm 0.85 + forearm 1.00 + thigh 1.2 +
// shank 1.85)), and its dof counted from its topology (free torso 6 + 4 limbs x (universal
// 2 + pin 1)).
TEST(ModelSummary, HandMadeModelIsReported) {
  const fs::path dir = tempDir("summary_default");
  const auto j = runAndReadSummary(std::string(CRAWLSIM_SOURCE_DIR) + "/scenarios/crawl.lua", dir / "out",
                                   "--duration 0.1", 0);
  ASSERT_TRUE(j.contains("model")) << j.dump();
  const auto& m = j["model"];
  EXPECT_EQ(m["name"].get<std::string>(), "icub_crawler");
  EXPECT_TRUE(endsWith(m["source"].get<std::string>(), "models/icub_crawler.lua")) << m["source"];
  EXPECT_NEAR(m["mass_kg"].get<double>(), 5.0 + 6.25 + 1.5 + 2 * (0.85 + 1.00 + 1.2 + 1.85), 1e-12);
  EXPECT_EQ(m["dof"].get<int>(), 6 + 4 * 3);
}

// A copy of models/icub_v1.lua with one edit (from -> to) beside a scenario selecting it.
std::string scenarioWithOverlayEdit(const std::string& name, const std::string& from, const std::string& to) {
  const fs::path d = tempDir("overlay_" + name);
  std::string overlay = slurp(fs::path(CRAWLSIM_MODEL_DIR) / "icub_v1.lua");
  auto replace = [&](const std::string& a, const std::string& b) {
    const auto at = overlay.find(a);
    EXPECT_NE(at, std::string::npos) << "the overlay no longer holds '" << a << "'";
    if (at != std::string::npos) overlay.replace(at, a.size(), b);
  };
  replace("urdf = \"icub/", "urdf = \"" + std::string(CRAWLSIM_MODEL_DIR) + "/icub/");
  if (!from.empty()) replace(from, to);
  std::ofstream(d / "overlay.lua") << overlay;
  return writeScenario(d, "scenario{ name = \"" + name + "\", duration = 0.1, model = \"overlay.lua\" }");
}

// The URDF iCub by name: the legacy v1 URDF's mass (26.487 kg summed over its links,
// issue 15) and 6 + 12 dof (free root + the 12 driven joints; the 20 held ones welded).
TEST(ModelSelection, IcubV1ByName) {
  const fs::path dir = tempDir("select_v1");
  const std::string file = writeScenario(dir, "scenario{ name = \"v1\", duration = 0.5, model = \"icub_v1\" }");
  const auto j = runAndReadSummary(file, dir / "out", "", 0);
  ASSERT_TRUE(j.contains("model")) << j.dump();
  const auto& m = j["model"];
  EXPECT_EQ(m["name"].get<std::string>(), "icub_v1");
  EXPECT_TRUE(endsWith(m["source"].get<std::string>(), "models/icub_v1.lua")) << m["source"];
  EXPECT_NEAR(m["mass_kg"].get<double>(), 26.487, 0.0005);
  EXPECT_EQ(m["dof"].get<int>(), 6 + 12);
  EXPECT_FALSE(j["fell"].get<bool>());
}

// Same scenario and seed, byte-identical output, on the URDF robot too.
TEST(ModelSelection, IcubV1RunIsByteIdenticalTwice) {
  const fs::path dir = tempDir("select_twice");
  const std::string file = writeScenario(dir, "scenario{ name = \"v1\", duration = 3.0, model = \"icub_v1\" }");
  runAndReadSummary(file, dir / "a", "", 0);
  runAndReadSummary(file, dir / "b", "", 0);
  const std::string a = slurp(dir / "a" / "trajectory.csv"), b = slurp(dir / "b" / "trajectory.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "trajectory.csv differs between two runs of the same scenario";
}

TEST(ModelSelection, UnknownNameIsExit2WithNearestName) {
  const fs::path dir = tempDir("select_unknown");
  const std::string file = writeScenario(dir, "scenario{ name = \"x\", model = \"icub_v2\" }");
  const auto r = runCrawlsim("run " + file + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("scenario.lua:1:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("field 'model'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'icub_v2'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'icub_v1'?"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("icub_crawler"), std::string::npos) << r.output;  // the list of models
}

// Bad overlays: exit 2, the message names the overlay and the field.
struct OverlayCase {
  const char* name;
  const char* from;
  const char* to;
  const char* message;
};
class BadOverlay : public ::testing::TestWithParam<OverlayCase> {};

TEST_P(BadOverlay, IsExit2NamingTheField) {
  const OverlayCase& c = GetParam();
  const std::string file = scenarioWithOverlayEdit(c.name, c.from, c.to);
  const auto r = runCrawlsim("run " + file + " --quiet --out " + (fs::path(file).parent_path() / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("overlay.lua"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(c.message), std::string::npos) << r.output;
}

INSTANTIATE_TEST_SUITE_P(
    Icub, BadOverlay,
    ::testing::Values(
        OverlayCase{"unknown_drive_joint", "joint = \"l_elbow\"", "joint = \"l_elbw\"",
                    "field 'drive.left_arm.distal.joint' names no movable joint"},
        OverlayCase{"bad_sign", "joint = \"l_elbow\",          sign =  1", "joint = \"l_elbow\", sign = 2",
                    "field 'drive.left_arm.distal.sign' must be 1 or -1"},
        OverlayCase{"joint_twice", "joint = \"r_elbow\"", "joint = \"l_elbow\"", "drives two crawler joints"},
        OverlayCase{"held_missing", "neck_roll = 0, ", "", "field 'held_deg.neck_roll' is missing"},
        OverlayCase{"held_unknown", "neck_roll = 0,", "neck_roll = 0, neck_rol = 0,",
                    "unknown field 'held_deg.neck_rol' (did you mean 'held_deg.neck_roll'?)"},
        OverlayCase{"held_out_of_range", "l_wrist_pitch = 0", "l_wrist_pitch = 30",
                    "field 'held_deg.l_wrist_pitch' must lie in the URDF range"},
        OverlayCase{"torque_over_effort", "torque_limit = 20,", "torque_limit = 25,",
                    "field 'joints.elbow.torque_limit' exceeds the effort limit of 'l_elbow'"},
        OverlayCase{"posture_out_of_range", "posture_deg = 95", "posture_deg = 130",
                    "field 'joints.knee.posture_deg' must lie in the range of 'l_knee'"},
        OverlayCase{"unknown_link", "link = \"l_hand\"", "link = \"l_hnd\"",
                    "field 'sites.left_hand.link' names no link"},
        OverlayCase{"missing_site", "head            = { link = \"head\",        radius = 0.07, friction = 0.995 },",
                    "", "field 'sites.head' is missing"},
        OverlayCase{"fit_range_inverted", "flexion = { min = 35, max = 85 }", "flexion = { min = 95, max = 85 }",
                    "field 'arm_model_fit_deg.flexion.min' must be <= max"},
        OverlayCase{"missing_urdf", "urdf = \"", "urdf = \"nowhere/", "field 'urdf' names no file"}),
    [](const ::testing::TestParamInfo<OverlayCase>& info) { return std::string(info.param.name); });

}  // namespace

// ---- The crawl on the URDF iCub v1, in process ------------------------------------------

namespace crawlsim {
namespace {

const RobotModel& icubV1() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_v1.lua");
  return m;
}

const RobotModel& icubV25() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_v2_5.lua");
  return m;
}

struct IcubRun {
  std::vector<Mark> marks;
  bool fell = false;
  double distance = 0, heading_deg = 0, time = 0;
  std::vector<Touchdown> touchdowns;
};

IcubRun runIcub(const std::vector<Mark>& marks, double seconds, const RobotModel& model = icubV1()) {
  ControllerParams params;
  Simulation sim(model, &params, PhysicsOptions{});
  sim.initialize();
  for (const auto& m : marks) sim.controller().decision().addMark(m);
  const long n = std::lround(seconds / sim.getStepSize());
  for (long k = 0; k < n; ++k) sim.step();
  const GaitMetrics& g = sim.metrics();
  return {sim.controller().decision().marks(), g.fell(), g.distance(), g.headingChangeDeg(), sim.getTime(),
          g.touchdowns()};
}

const IcubRun& plainIcubCrawl() {
  static const IcubRun r = runIcub({}, 15.0);
  return r;
}

// URDF angle of each driven joint for a crawler angle (the overlay's sign and offset).
std::array<double, kNumJoints> toUrdfAngles(const UrdfCrawlerSpec& spec, const std::array<double, kNumJoints>& c) {
  std::array<double, kNumJoints> q{};
  for (int n = 0; n < kNumJoints; ++n) q[n] = spec.drive[n].offset + spec.drive[n].sign * c[n];
  return q;
}

// The crawler multibody built from the URDF puts every driven and held joint where the
// URDF's own forward kinematics (UrdfCrawlerSpec's Eigen chain, no Simbody) says: hands
// and knees at 20 random postures, with random held angles, within 1e-9 m.
TEST(IcubV1Multibody, SitesMatchUrdfForwardKinematics) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> jitter(-0.15, 0.15);
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    RobotModel m = icubV1();
    auto spec = std::make_shared<UrdfCrawlerSpec>(*m.urdf);
    for (UrdfHeldJoint& h : spec->held) {
      const UrdfJoint& J = spec->urdf.joints[h.joint];
      h.angle = std::clamp(h.angle + jitter(rng), J.lower, J.upper);
    }
    std::array<double, kNumJoints> posture{};
    for (int n = 0; n < kNumJoints; ++n) {
      JointSpec& j = m.joints[n];
      j.posture = std::clamp(j.posture + jitter(rng), j.min, j.max);
      posture[n] = j.posture;
    }
    m.urdf = spec;
    CrawlerSystem sys(m, PhysicsOptions{});
    sys.initialize();
    RobotSensors s;
    sys.readSensors(s);
    for (int n = 0; n < kNumJoints; ++n) EXPECT_NEAR(s.q[n], posture[n], 1e-12) << kJointNames[n];
    const std::vector<Placement> fk = calcUrdfFramePlacements(*spec, toUrdfAngles(*spec, posture));
    // Torso frame = root link frame turned by R_root_torso, same origin.
    const Eigen::Matrix3d R_GR = s.torso_rotation * spec->R_root_torso.transpose();
    auto siteInGround = [&](ContactSite c) -> Eigen::Vector3d {
      const UrdfSiteSpec& site = spec->sites[index(c)];
      const Eigen::Vector3d pRoot = fk[site.frame].rotation * site.offset + fk[site.frame].position;
      return s.torso_position + R_GR * pRoot;
    };
    for (Hand h : {Hand::Left, Hand::Right}) {
      const Eigen::Vector3d want = siteInGround(h == Hand::Left ? ContactSite::LeftHand : ContactSite::RightHand);
      const double err = (s.hand_position[static_cast<int>(h)] - want).norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-9) << handName(h) << " trial " << trial;
    }
    for (ContactSite c : {ContactSite::LeftKnee, ContactSite::RightKnee}) {
      const Eigen::Vector3d want = siteInGround(c);
      const Eigen::Vector3d got = s.contact[index(c)].point;
      const double err = std::hypot(got.x() - want.x(), got.y() - want.y());
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-9) << kContactSiteNames[index(c)] << " trial " << trial;
    }
  }
  std::printf("[ measured ] worst site mismatch multibody vs URDF forward kinematics: %.3g m\n", worst);
}

// Issue 15: a 30 s crawl with no fall, >= 0.05 m/s, heading within 20 deg.
TEST(IcubV1Crawl, ThirtySecondsForwardOnHeading) {
  const IcubRun r = runIcub({}, 30.0);
  std::printf("[ measured ] icub_v1 30 s: distance %.3f m (%.4f m/s), heading change %.2f deg, fell %d\n", r.distance,
              r.distance / r.time, r.heading_deg, r.fell ? 1 : 0);
  EXPECT_FALSE(r.fell);
  EXPECT_GE(r.distance / r.time, 0.05);
  EXPECT_LE(std::abs(r.heading_deg), 20.0);
}

// Issue 15: a mark 2 cm ahead of a natural landing (the plain crawl's first left-hand
// touchdown after 5 s) is reached, within 3 cm, without a fall.
TEST(IcubV1Crawl, MarkTwoCentimetresAheadOfNaturalLanding) {
  const IcubRun& plain = plainIcubCrawl();
  const Touchdown* land = nullptr;
  for (const auto& td : plain.touchdowns)
    if (td.limb == "left_arm" && td.t > 5.0) {
      land = &td;
      break;
    }
  ASSERT_NE(land, nullptr) << "no left-hand touchdown after 5 s in the plain crawl";
  Mark m;
  m.id = "ahead", m.x = land->x + 0.02, m.y = land->y, m.hand = Hand::Left;
  const IcubRun r = runIcub({m}, 12.0);
  ASSERT_EQ(r.marks.size(), 1u);
  const Mark& out = r.marks[0];
  std::printf("[ measured ] natural landing (%.3f, %.3f) at %.3f s; mark reached %d, error %s m, fell %d\n", land->x,
              land->y, land->t, out.reached ? 1 : 0, out.error_m ? std::to_string(*out.error_m).c_str() : "none",
              r.fell ? 1 : 0);
  EXPECT_TRUE(out.reached) << out.miss;
  ASSERT_TRUE(out.error_m.has_value());
  EXPECT_LE(*out.error_m, 0.03);
  EXPECT_FALSE(r.fell);
}

// The hand-placement issue's robustness test on icub_v1 (tests/test_hand_placement.cpp,
// same cases and bar): 18 marks, each in its own run, -3, 0, +3 cm forward and sideways
// of the plain crawl's fifth left and right landings; at least 10 reached within 3 cm
// without a fall.
TEST(IcubV1Crawl, RobustToMarkOffsets) {
  const IcubRun& plain = plainIcubCrawl();
  auto landing = [&](const char* limb, double t0) -> std::pair<double, double> {
    for (const auto& td : plain.touchdowns)
      if (td.limb == limb && td.t > t0) return {td.x, td.y};
    ADD_FAILURE() << "no touchdown of " << limb << " after " << t0;
    return {0, 0};
  };
  const auto left = landing("left_arm", 4.5), right = landing("right_arm", 5.0);
  int ok = 0, total = 0;
  for (Hand h : {Hand::Left, Hand::Right})
    for (double dx : {-0.03, 0.0, 0.03})
      for (double dy : {-0.03, 0.0, 0.03}) {
        const auto base = h == Hand::Left ? left : right;
        Mark m;
        m.id = "m", m.x = base.first + dx, m.y = base.second + dy, m.hand = h;
        const IcubRun r = runIcub({m}, 8.0);
        const Mark& out = r.marks[0];
        const bool good = out.reached && out.error_m && *out.error_m <= 0.03 && !r.fell;
        ok += good ? 1 : 0;
        ++total;
        std::printf("[ measured ] %-5s dx %+.2f dy %+.2f: reached %d error %s fell %d\n", std::string(handName(h)).c_str(),
                    dx, dy, out.reached ? 1 : 0, out.error_m ? std::to_string(*out.error_m).c_str() : "none", r.fell ? 1 : 0);
      }
  std::printf("[ measured ] icub_v1: %d of %d reached within 3 cm without a fall\n", ok, total);
  EXPECT_EQ(total, 18);
  EXPECT_GE(ok, 10);
}

// iCubGazeboV2_5 through the same path: its URDF's mass (33.062 kg summed over its links,
// issue 15), 6 + 12 dof, and the 30 s crawl of issue 15's bars with models/icub_v2_5.lua.
TEST(IcubV25, LoadsAndCrawlsThirtySeconds) {
  const RobotModel& m = icubV25();
  EXPECT_EQ(m.name, "icub_v2_5");
  EXPECT_NEAR(m.totalMass(), 33.062, 0.0005);
  CrawlerSystem sys(m, PhysicsOptions{});
  EXPECT_EQ(sys.getNumMobilities(), 6 + 12);
  const IcubRun r = runIcub({}, 30.0, m);
  std::printf("[ measured ] icub_v2_5 30 s: distance %.3f m (%.4f m/s), heading change %.2f deg, fell %d\n", r.distance,
              r.distance / r.time, r.heading_deg, r.fell ? 1 : 0);
  EXPECT_FALSE(r.fell);
  EXPECT_GE(r.distance / r.time, 0.05);
  EXPECT_LE(std::abs(r.heading_deg), 20.0);
}

}  // namespace
}  // namespace crawlsim
