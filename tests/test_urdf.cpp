// The URDF reader and the multibody built from it, against the URDF itself: the test
// parses the XML on its own (tinyxml2, no crawlsim reader, no Simbody) and composes the
// links' transforms link by link with Eigen, fixed joints included, to get the mass, the
// centre of mass, the central inertia and every link frame at random joint angles.
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <Eigen/Geometry>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "model/UrdfReader.h"
#include "physics/UrdfMultibody.h"
#include "support/Process.h"

namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

const std::string kV1 = std::string(CRAWLSIM_MODEL_DIR) + "/icub/iCubLegacyV1/model.urdf";
const std::string kV25 = std::string(CRAWLSIM_MODEL_DIR) + "/icub/iCubGazeboV2_5/model.urdf";
std::string data(const std::string& name) { return std::string(CRAWLSIM_SOURCE_DIR) + "/tests/data/urdf/" + name; }

// ---- The oracle: the URDF read directly --------------------------------------------------

Vector3d attr3(const tinyxml2::XMLElement* e, const char* name) {
  Vector3d v = Vector3d::Zero();
  if (e && e->Attribute(name)) {
    std::istringstream in(e->Attribute(name));
    in >> v.x() >> v.y() >> v.z();
  }
  return v;
}

Isometry3d originOf(const tinyxml2::XMLElement* parent) {
  const tinyxml2::XMLElement* o = parent->FirstChildElement("origin");
  const Vector3d rpy = attr3(o, "rpy");
  Isometry3d T = Isometry3d::Identity();
  T.translate(attr3(o, "xyz"));
  T.rotate(Eigen::AngleAxisd(rpy.z(), Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3d::UnitY()) *
           Eigen::AngleAxisd(rpy.x(), Vector3d::UnitX()));
  return T;
}

struct OracleLink {
  double mass = 0;
  Isometry3d com = Isometry3d::Identity();  // COM frame in the link frame
  Matrix3d inertia = Matrix3d::Zero();
};
struct OracleJoint {
  std::string name, type, parent, child;
  Isometry3d origin;
  Vector3d axis;
  double lower = 0, upper = 0;
};
struct OracleUrdf {
  std::map<std::string, OracleLink> links;
  std::vector<OracleJoint> joints;
  std::string root;
};

OracleUrdf readOracle(const std::string& path) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile(path.c_str()), tinyxml2::XML_SUCCESS) << path;
  OracleUrdf u;
  const tinyxml2::XMLElement* robot = doc.RootElement();
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    OracleLink link;
    if (auto* in = l->FirstChildElement("inertial")) {
      link.mass = in->FirstChildElement("mass")->DoubleAttribute("value");
      link.com = originOf(in);
      auto* i = in->FirstChildElement("inertia");
      link.inertia << i->DoubleAttribute("ixx"), i->DoubleAttribute("ixy"), i->DoubleAttribute("ixz"),
          i->DoubleAttribute("ixy"), i->DoubleAttribute("iyy"), i->DoubleAttribute("iyz"),
          i->DoubleAttribute("ixz"), i->DoubleAttribute("iyz"), i->DoubleAttribute("izz");
    }
    u.links[l->Attribute("name")] = link;
  }
  std::map<std::string, bool> isChild;
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    OracleJoint oj;
    oj.name = j->Attribute("name");
    oj.type = j->Attribute("type");
    oj.parent = j->FirstChildElement("parent")->Attribute("link");
    oj.child = j->FirstChildElement("child")->Attribute("link");
    oj.origin = originOf(j);
    oj.axis = j->FirstChildElement("axis") ? attr3(j->FirstChildElement("axis"), "xyz") : Vector3d::UnitX();
    if (auto* lim = j->FirstChildElement("limit")) {
      oj.lower = lim->DoubleAttribute("lower");
      oj.upper = lim->DoubleAttribute("upper");
    }
    isChild[oj.child] = true;
    u.joints.push_back(oj);
  }
  for (auto& [name, link] : u.links)
    if (!isChild[name]) u.root = name;
  return u;
}

// Every link's frame in the world: T_child = T_parent * origin * Rot(axis, q).
std::map<std::string, Isometry3d> oracleFk(const OracleUrdf& u, const Isometry3d& root,
                                           const std::map<std::string, double>& q) {
  std::map<std::string, Isometry3d> T{{u.root, root}};
  for (size_t done = 1; done < u.links.size();) {
    const size_t before = done;
    for (const OracleJoint& j : u.joints) {
      if (T.count(j.child) || !T.count(j.parent)) continue;
      Isometry3d motion = Isometry3d::Identity();
      if (j.type == "revolute" || j.type == "continuous")
        motion.rotate(Eigen::AngleAxisd(q.at(j.name), j.axis.normalized()));
      T[j.child] = T[j.parent] * j.origin * motion;
      ++done;
    }
    if (done == before) ADD_FAILURE() << "oracle FK: links not reached from the root";
    if (done == before) break;
  }
  return T;
}

struct OracleMass {
  double mass = 0;
  Vector3d com = Vector3d::Zero();
  Matrix3d central = Matrix3d::Zero();  // about the COM, world axes
};

OracleMass oracleMass(const OracleUrdf& u, const std::map<std::string, Isometry3d>& T) {
  OracleMass r;
  for (const auto& [name, l] : u.links) {
    r.mass += l.mass;
    r.com += l.mass * (T.at(name) * l.com).translation();
  }
  r.com /= r.mass;
  for (const auto& [name, l] : u.links) {
    const Isometry3d C = T.at(name) * l.com;
    const Vector3d d = C.translation() - r.com;
    r.central += C.linear() * l.inertia * C.linear().transpose() +
                 l.mass * (d.squaredNorm() * Matrix3d::Identity() - d * d.transpose());
  }
  return r;
}

Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }
Matrix3d toEigen(const SimTK::Mat33& m) {
  Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  return r;
}

// ---- The multibody against the oracle ----------------------------------------------------

struct Expected {
  std::string file;
  double mass_kg;  // the figure of SOURCE.md / issue 15, to its 3 decimals
  int revolute, fixed, links;
};

void checkAgainstOracle(const Expected& e) {
  SCOPED_TRACE(e.file);
  const crawlsim::UrdfModel model = crawlsim::readUrdfFile(e.file);
  const OracleUrdf oracle = readOracle(e.file);
  const crawlsim::UrdfMultibody mb(model);
  const SimTK::SimbodyMatterSubsystem& matter = mb.getMatter();

  EXPECT_EQ(model.urdf_link_count, e.links);
  EXPECT_EQ(static_cast<int>(model.joints.size()), e.revolute);
  EXPECT_EQ(model.urdf_fixed_joint_count, e.fixed);
  EXPECT_EQ(static_cast<int>(model.bodies.size()), e.revolute + 1);
  SimTK::State s = mb.getDefaultState();
  EXPECT_EQ(matter.getNumMobilities(), 6 + e.revolute);
  EXPECT_EQ(model.getDof(), 6 + e.revolute);
  ASSERT_EQ(model.frames.size(), oracle.links.size());

  std::mt19937 rng(15);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    // A root pose away from the origin, so that every link's position is of order 1 m and
    // "relative" means relative.
    Isometry3d root = Isometry3d::Identity();
    root.translate(Vector3d(2 + 0.4 * unit(rng), 1 + 0.4 * unit(rng), 1 + 0.4 * unit(rng)));
    const Vector3d axis(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
    root.rotate(Eigen::AngleAxisd(2 * M_PI * unit(rng), axis.normalized()));
    std::map<std::string, double> q;
    for (const OracleJoint& j : oracle.joints) q[j.name] = j.lower + (j.upper - j.lower) * unit(rng);

    SimTK::Mat33 R;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) R(i, k) = root.linear()(i, k);
    mb.setRootTransform(s, SimTK::Transform(SimTK::Rotation(R), SimTK::Vec3(root.translation()[0],
                                                                              root.translation()[1],
                                                                              root.translation()[2])));
    for (size_t j = 0; j < model.joints.size(); ++j)
      mb.setJointPosition(s, static_cast<int>(j), q.at(model.joints[j].name));
    mb.getSystem().realize(s, SimTK::Stage::Position);

    const auto T = oracleFk(oracle, root, q);
    for (size_t f = 0; f < model.frames.size(); ++f) {
      const std::string& name = model.frames[f].name;
      const SimTK::Transform X = mb.calcFrameTransformInGround(s, static_cast<int>(f));
      const Vector3d p = T.at(name).translation();
      EXPECT_LE((toEigen(X.p()) - p).norm(), 1e-9 * p.norm()) << name << " trial " << trial;
      EXPECT_LE((toEigen(X.R().toMat33()) - T.at(name).linear()).norm(), 1e-9) << name << " trial " << trial;
    }
    const OracleMass om = oracleMass(oracle, T);
    EXPECT_NEAR(matter.calcSystemMass(s), om.mass, 1e-9 * om.mass);
    EXPECT_LE((toEigen(matter.calcSystemMassCenterLocationInGround(s)) - om.com).norm(), 1e-9 * om.com.norm());
    const Matrix3d I = toEigen(matter.calcSystemCentralInertiaInGround(s).toMat33());
    EXPECT_LE((I - om.central).norm(), 1e-9 * om.central.norm()) << "trial " << trial;
  }
  const double total = oracleMass(oracle, oracleFk(oracle, Isometry3d::Identity(), [&] {
                                    std::map<std::string, double> zero;
                                    for (const OracleJoint& j : oracle.joints) zero[j.name] = 0;
                                    return zero;
                                  }())).mass;
  EXPECT_NEAR(total, e.mass_kg, 0.0005);
  EXPECT_NEAR(model.calcTotalMass(), total, 1e-9 * total);
}

TEST(UrdfOracle, LegacyV1MassComInertiaAndEveryLinkFrame) {
  checkAgainstOracle({kV1, 26.487, 32, 21, 54});
}

TEST(UrdfOracle, GazeboV2_5LoadsWithMassAndDof) {
  checkAgainstOracle({kV25, 33.062, 32, 180, 213});
}

// The hand and knee frames the crawl will put sites on exist, and a frame welded to a
// hand (the gripper) rides on the hand's body.
TEST(UrdfOracle, LegacyV1HandAndKneeFramesResolve) {
  const crawlsim::UrdfModel m = crawlsim::readUrdfFile(kV1);
  for (const char* name : {"l_hand", "r_hand", "l_lower_leg", "r_lower_leg", "l_gripper", "r_gripper",
                           "l_hand_dh_frame", "l_sole"})
    EXPECT_GE(m.findFrame(name), 0) << name;
  const int gripper = m.findFrame("l_gripper");
  ASSERT_GE(gripper, 0);
  EXPECT_EQ(m.bodies[m.frames[gripper].body].name, "l_hand");
  EXPECT_NEAR(m.frames[gripper].placement.position.x(), 0.0625, 1e-15);  // l_gripper_joint origin
  // The knee joint moves the lower-leg body.
  const int knee = m.findJoint("l_knee");
  ASSERT_GE(knee, 0);
  EXPECT_EQ(m.bodies[m.joints[knee].child_body].name, "l_lower_leg");
  EXPECT_NEAR(m.joints[knee].lower, -2.18166, 1e-12);
  EXPECT_NEAR(m.joints[knee].effort, 30, 1e-12);
}

// ---- Merging fixed joints: a closed form --------------------------------------------------

TEST(UrdfReader, MergesWeldedLinksWithTheParallelAxisTheorem) {
  const crawlsim::UrdfModel m = crawlsim::readUrdfFile(data("two_links_welded.urdf"));
  ASSERT_EQ(m.bodies.size(), 2u);
  ASSERT_EQ(m.joints.size(), 1u);
  // a (2 kg at 0) + b (1 kg at x = 1, inertia turned 90 deg about z: diag(0.2, 0.1, 0.3)):
  // COM x = 1/3; about it a adds 2 (1/3)^2 and b 1 (2/3)^2 to Iyy and Izz.
  const crawlsim::UrdfBody& a = m.bodies[0];
  EXPECT_EQ(a.name, "a");
  EXPECT_NEAR(a.mass, 3.0, 1e-15);
  EXPECT_LE((a.com - Vector3d(1.0 / 3, 0, 0)).norm(), 1e-15);
  Matrix3d expected = Vector3d(1.0 + 0.2, 2.0 + 0.1 + 2.0 / 9 + 4.0 / 9, 3.0 + 0.3 + 2.0 / 9 + 4.0 / 9).asDiagonal();
  EXPECT_LE((a.inertia - expected).norm(), 1e-12) << a.inertia;
  // The hinge sits 0.5 m along b's y, i.e. at a's (1 - 0.5, 0, 0), turned as b is; axis normalized.
  const crawlsim::UrdfJoint& h = m.joints[0];
  EXPECT_LE((h.origin.position - Vector3d(0.5, 0, 0)).norm(), 1e-15);
  EXPECT_LE((h.origin.rotation * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LE((h.axis - Vector3d::UnitZ()).norm(), 1e-15);
  // Frames: b on a; c_tip (no <inertial>, welded only) on c.
  EXPECT_EQ(m.frames[m.findFrame("b")].body, 0);
  EXPECT_EQ(m.bodies[m.frames[m.findFrame("c_tip")].body].name, "c");
  EXPECT_LE((m.frames[m.findFrame("c_tip")].placement.position - Vector3d(0, 0.4, 0)).norm(), 1e-15);
  // Simbody's rigid body carries the same mass properties.
  const crawlsim::UrdfMultibody mb(m);
  const SimTK::MassProperties& mp = mb.getBody(0).getBodyMassProperties(mb.getDefaultState());
  EXPECT_NEAR(mp.getMass(), 3.0, 1e-15);
  EXPECT_LE((toEigen(mp.calcCentralInertia().toMat33()) - expected).norm(), 1e-12);
  EXPECT_EQ(m.getDof(), 7);
}

// ---- Malformed files: the message names the element and the line --------------------------

struct BadCase {
  const char* file;
  int line;
  std::vector<const char*> says;
};

TEST(UrdfReader, MalformedFilesNameTheElementAndLine) {
  const std::vector<BadCase> cases = {
      {"missing_inertial.urdf", 8, {"<link name='arm'>", "missing <inertial>"}},
      {"unknown_joint_type.urdf", 14, {"<joint name='shoulder'>", "unknown joint type 'hinge'"}},
      {"bad_number.urdf", 15, {"<origin> of <joint name='shoulder'>", "'0.1x' is not a finite number"}},
      {"bad_mass.urdf", 4, {"<mass> of <link name='base'>", "'heavy' is not a finite number"}},
      {"unknown_link.urdf", 16, {"<child> of <joint name='shoulder'>", "link 'forearm' is not a <link>"}},
      {"not_xml.urdf", 3, {"not well-formed XML", "inertial"}},  // tinyxml2 names the unclosed element
      {"two_parents.urdf", 12, {"<child> of <joint name='cb'>", "already has a parent joint ('ab')"}},
      {"missing_limit.urdf", 8, {"<joint name='elbow'>", "needs a <limit>"}},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string path = data(c.file);
    try {
      crawlsim::readUrdfFile(path);
      ADD_FAILURE() << "no error";
    } catch (const crawlsim::ModelError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(path + ":" + std::to_string(c.line) + ": ", 0), 0u) << msg;
      for (const char* s : c.says) EXPECT_NE(msg.find(s), std::string::npos) << msg;
    }
  }
  EXPECT_THROW(crawlsim::readUrdfFile(data("no_such_file.urdf")), crawlsim::ModelError);
}

TEST(UrdfReader, CliModelInfoReportsAndExitsTwoOnABadFile) {
  const auto ok = crawlsim::test::runCrawlsim("model-info " + kV1);
  EXPECT_EQ(ok.code, 0) << ok.output;
  EXPECT_NE(ok.output.find("mass_kg: 26.4874"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("dof: 38"), std::string::npos) << ok.output;
  const auto bad = crawlsim::test::runCrawlsim("model-info " + data("bad_number.urdf"));
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad_number.urdf:15: <origin> of <joint name='shoulder'>"), std::string::npos)
      << bad.output;
}

}  // namespace
