#include "ModelLoader.h"

#include <lua.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include <Eigen/Geometry>

#include "LuaSandbox.h"
#include "TableReader.h"
#include "control/ArmKinematics.h"
#include "model/UrdfReader.h"

namespace crawlsim {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kMaxGravity = 30;  // m/s^2: above Jupiter's surface gravity (24.8) a model is mistyped

Vec3d toVec3d(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Vec3d readVec(TableReader t) {
  Vec3d v{t.number("x"), t.number("y"), t.number("z")};
  t.rejectUnknown();
  return v;
}

SegmentSpec readSegment(TableReader t) {
  SegmentSpec s;
  s.mass = t.number("mass");
  s.length = t.number("length");
  s.radius = t.number("radius");
  s.com_fraction = t.number("com_fraction", 0.5);
  t.rejectUnknown();
  return s;
}

JointSpec readJoint(TableReader t) {
  JointSpec j;
  j.min = t.number("min_deg") * kDeg;
  j.max = t.number("max_deg") * kDeg;
  j.torque_limit = t.number("torque_limit");
  j.kp = t.number("kp");
  j.kd = t.number("kd");
  j.posture = t.number("posture_deg") * kDeg;
  t.rejectUnknown();
  return j;
}

void require(bool ok, const std::string& where, const std::string& field, const std::string& what) {
  if (!ok) throw ModelError(where + ": field '" + field + "' " + what);
}


// ---- A URDF robot: models/icub_v1.lua names the URDF and says what it does not. ----

constexpr const char* kJointKinds[6] = {"shoulder_flex", "shoulder_abd", "elbow", "hip_flex", "hip_abd", "knee"};
constexpr const char* kDriveRoles[kJointsPerLimb] = {"flexion", "abduction", "distal"};

Eigen::Vector3d readVector(TableReader t) {
  Eigen::Vector3d v(t.number("x"), t.number("y"), t.number("z"));
  t.rejectUnknown();
  return v;
}

int frameOf(const UrdfModel& u, TableReader& t, const char* key) {
  const std::string link = t.string(key, "");
  const int f = u.findFrame(link);
  if (f < 0) t.fail(key, "names no link of " + u.source + ": '" + link + "'");
  return f;
}

// The sum of the masses of `body` and every body below it.
double calcSubtreeMass(const UrdfModel& u, int body) {
  double m = u.bodies.at(body).mass;
  for (const UrdfJoint& j : u.joints)
    if (j.parent_body == body) m += calcSubtreeMass(u, j.child_body);
  return m;
}

// The arm angles (crawler angles, rad) over which the controller's arm model is fitted.
struct ArmFitRange {
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // flexion, abduction, elbow
};

// The controller's arm IK is planar (ArmKinematics: shoulder in the torso's x-y plane,
// flexion about the torso's y), which the iCub's arm is not (its shoulder pitch axis is
// turned 15 deg). Fits the model's four numbers (shoulder height and lateral offset, upper
// arm, forearm to hand) to the URDF's left hand over `range`, least squares (Gauss-Newton,
// numerical derivatives), from the zero-pose measurements already in `m`.
void fitArmModel(RobotModel& m, const UrdfCrawlerSpec& spec, const ArmFitRange& range) {
  constexpr int kSteps = 5;
  std::vector<ArmAngles> samples;
  std::vector<Eigen::Vector3d> targets;
  const UrdfSiteSpec& site = spec.sites[index(ContactSite::LeftHand)];
  for (int i = 0; i < kSteps; ++i)
    for (int j = 0; j < kSteps; ++j)
      for (int k = 0; k < kSteps; ++k) {
        auto at = [&](int axis, int step) { return range.lo[axis] + (range.hi[axis] - range.lo[axis]) * step / (kSteps - 1); };
        const ArmAngles a{at(0, i), at(1, j), at(2, k)};
        std::array<double, kNumJoints> q{};
        for (int n = 0; n < kNumJoints; ++n) q[n] = spec.drive[n].offset + spec.drive[n].sign * m.joints[n].posture;
        const double c[3] = {a.flex, a.abd, a.elbow};
        for (int r = 0; r < kJointsPerLimb; ++r) {
          const UrdfDrive& d = spec.drive[jointIndex(Limb::LeftArm, static_cast<LimbJoint>(r))];
          q[jointIndex(Limb::LeftArm, static_cast<LimbJoint>(r))] = d.offset + d.sign * c[r];
        }
        const std::vector<Placement> X = calcUrdfFramePlacements(spec, q);
        samples.push_back(a);
        targets.push_back(spec.R_root_torso.transpose() * (X[site.frame].rotation * site.offset + X[site.frame].position));
      }
  auto residual = [&](const Eigen::Vector4d& p) {
    RobotModel trial = m;
    trial.torso.shoulder_height = p[0], trial.torso.shoulder_lateral = p[1];
    trial.upper_arm.length = p[2], trial.contact.hand_offset = p[3];
    const ArmGeometry arm = calcArmGeometry(trial, Hand::Left);
    Eigen::VectorXd r(3 * samples.size());
    for (size_t n = 0; n < samples.size(); ++n) r.segment<3>(3 * n) = calcArmForwardKinematics(arm, samples[n]) - targets[n];
    return r;
  };
  Eigen::Vector4d p(m.torso.shoulder_height, m.torso.shoulder_lateral, m.upper_arm.length, m.contact.hand_offset);
  for (int it = 0; it < 20; ++it) {
    const Eigen::VectorXd r = residual(p);
    Eigen::MatrixXd J(r.size(), 4);
    for (int c = 0; c < 4; ++c) {
      Eigen::Vector4d dp = p;
      dp[c] += 1e-7;
      J.col(c) = (residual(dp) - r) / 1e-7;
    }
    p -= J.colPivHouseholderQr().solve(r);
  }
  m.torso.shoulder_height = p[0], m.torso.shoulder_lateral = p[1];
  m.upper_arm.length = p[2], m.contact.hand_offset = p[3];
  m.forearm.length = p[3];
}

// The world's gravity (m/s^2): a model file states it (a URDF does not).
double readGravity(TableReader& root) {
  const double g = root.number("gravity");
  if (!(g > 0 && g <= kMaxGravity)) root.fail("gravity", "must be in (0, " + std::to_string(kMaxGravity) + "] m/s^2, got " + std::to_string(g));
  return g;
}

RobotModel readUrdfOverlay(TableReader& root, const std::string& path) {
  namespace fs = std::filesystem;
  RobotModel m;
  m.source_file = path;
  m.name = root.string("name", "unnamed");
  m.gravity = readGravity(root);
  auto spec = std::make_shared<UrdfCrawlerSpec>();
  const std::string urdfField = root.string("urdf", "");
  const fs::path urdfPath = fs::path(path).parent_path() / urdfField;
  if (!fs::exists(urdfPath)) root.fail("urdf", "names no file: " + urdfPath.string());
  spec->urdf = readUrdfFile(urdfPath.lexically_normal().string());
  m.input_files.push_back(urdfPath.lexically_normal().string());
  const UrdfModel& u = spec->urdf;

  // Drive: crawler angle c -> URDF angle offset + sign c; the joint ranges are the URDF's.
  {
    TableReader drive = root.sub("drive");
    for (int l = 0; l < kNumLimbs; ++l) {
      TableReader limb = drive.sub(std::string(kLimbNames[l]).c_str());
      for (int r = 0; r < kJointsPerLimb; ++r) {
        TableReader d = limb.sub(kDriveRoles[r]);
        UrdfDrive& out = spec->drive[l * kJointsPerLimb + r];
        const std::string name = d.string("joint", "");
        out.joint = u.findJoint(name);
        if (out.joint < 0) d.fail("joint", "names no movable joint of " + u.source + ": '" + name + "'");
        out.sign = d.number("sign");
        out.offset = d.number("offset_deg", 0.0) * kDeg;
        d.rejectUnknown();
        if (out.sign != 1 && out.sign != -1) d.fail("sign", "must be 1 or -1");
        for (int k = 0; k < l * kJointsPerLimb + r; ++k)
          if (spec->drive[k].joint == out.joint) d.fail("joint", "'" + name + "' drives two crawler joints");
      }
      limb.rejectUnknown();
    }
    drive.rejectUnknown();
  }
  // Servo gains, torque limits (at most the URDF's effort) and the crawl posture.
  {
    TableReader t = root.sub("joints");
    for (int k = 0; k < 6; ++k) {
      TableReader j = t.sub(kJointKinds[k]);
      JointSpec js;
      js.torque_limit = j.number("torque_limit");
      js.kp = j.number("kp");
      js.kd = j.number("kd");
      js.posture = j.number("posture_deg") * kDeg;
      j.rejectUnknown();
      for (int l = 0; l < kNumLimbs; ++l) {
        if (isArm(limbAt(l)) != (k < 3)) continue;
        const int n = l * kJointsPerLimb + k % 3;
        const UrdfDrive& d = spec->drive[n];
        const UrdfJoint& J = u.joints[d.joint];
        JointSpec& out = m.joints[n];
        out = js;
        if (!J.has_limits) j.fail("posture_deg", "drives '" + J.name + "', a joint without limits");
        const double a = d.sign * (J.lower - d.offset), b = d.sign * (J.upper - d.offset);
        out.min = std::min(a, b), out.max = std::max(a, b);
        if (js.torque_limit > J.effort)
          j.fail("torque_limit", "exceeds the effort limit of '" + J.name + "' (" + std::to_string(J.effort) + " N m)");
        if (js.torque_limit <= 0) j.fail("torque_limit", "must be > 0");
        if (js.kp < 0 || js.kd < 0) j.fail("kp", "and kd must be >= 0");
        if (js.posture < out.min || js.posture > out.max)
          j.fail("posture_deg", "must lie in the range of '" + J.name + "' [" + std::to_string(out.min / kDeg) + ", " +
                                    std::to_string(out.max / kDeg) + "] deg (crawler angles)");
      }
    }
    t.rejectUnknown();
  }
  // Every other URDF joint is held: its angle is required, an unknown name is an error.
  {
    TableReader t = root.sub("held_deg");
    for (size_t j = 0; j < u.joints.size(); ++j) {
      bool driven = false;
      for (const UrdfDrive& d : spec->drive) driven = driven || d.joint == static_cast<int>(j);
      if (driven) continue;
      const UrdfJoint& J = u.joints[j];
      const double angle = t.number(J.name.c_str()) * kDeg;
      if (!std::isnan(angle) && J.has_limits && (angle < J.lower || angle > J.upper))
        t.fail(J.name.c_str(), "must lie in the URDF range [" + std::to_string(J.lower / kDeg) + ", " +
                                   std::to_string(J.upper / kDeg) + "] deg");
      spec->held.push_back({static_cast<int>(j), angle});
    }
    t.rejectUnknown();
  }
  {
    TableReader t = root.sub("contact");
    auto& c = m.contact;
    c.stiffness = t.number("stiffness");
    c.dissipation = t.number("dissipation");
    c.transition_velocity = t.number("transition_velocity");
    c.tangential_stiffness = t.number("tangential_stiffness", 0.0);
    c.tangential_dissipation = t.number("tangential_dissipation", 0.0);
    t.rejectUnknown();
    if (!(c.stiffness > 0)) t.fail("stiffness", "must be > 0");
    if (c.dissipation < 0) t.fail("dissipation", "must be >= 0");
    if (!(c.transition_velocity > 0)) t.fail("transition_velocity", "must be > 0");
    if (c.tangential_stiffness < 0) t.fail("tangential_stiffness", "must be >= 0");
    if (c.tangential_dissipation < 0) t.fail("tangential_dissipation", "must be >= 0");
  }
  {
    TableReader t = root.sub("sites");
    for (int i = 0; i < kNumContactSites; ++i) {
      TableReader st = t.sub(std::string(kContactSiteNames[i]).c_str());
      UrdfSiteSpec& out = spec->sites[i];
      out.frame = frameOf(u, st, "link");
      out.offset = st.has("offset") ? readVector(st.sub("offset")) : Eigen::Vector3d::Zero();
      out.radius = st.number("radius");
      out.friction = st.number("friction");
      st.rejectUnknown();
      if (!(out.radius > 0)) st.fail("radius", "must be > 0");
      if (out.friction < 0 || out.friction > 5) st.fail("friction", "must be in [0, 5]");
    }
    t.rejectUnknown();
  }
  // Optional: the arm angles over which the controller's planar arm model is fitted.
  std::optional<ArmFitRange> armFit;
  if (root.has("arm_model_fit_deg")) {
    TableReader t = root.sub("arm_model_fit_deg");
    ArmFitRange r;
    const char* keys[3] = {"flexion", "abduction", "elbow"};
    for (int a = 0; a < 3; ++a) {
      TableReader pair = t.sub(keys[a]);
      r.lo[a] = pair.number("min") * kDeg;
      r.hi[a] = pair.number("max") * kDeg;
      pair.rejectUnknown();
      if (!(r.lo[a] <= r.hi[a])) pair.fail("min", "must be <= max");
    }
    t.rejectUnknown();
    armFit = r;
  }
  root.rejectUnknown();

  // The torso frame: x from the hips' midpoint toward the shoulders', y from the right hip
  // toward the left, at the URDF's zero pose in the root link's frame.
  std::array<double, kNumJoints> zero{};
  for (int n = 0; n < kNumJoints; ++n) zero[n] = spec->drive[n].offset;
  const std::vector<Placement> X0 = calcUrdfFramePlacements(*spec, zero);
  auto jointPoint = [&](Limb l, LimbJoint j) {
    const UrdfJoint& J = u.joints[spec->drive[jointIndex(l, j)].joint];
    return X0[u.findFrame(u.bodies[J.child_body].name)].position;
  };
  const Eigen::Vector3d lHip = jointPoint(Limb::LeftLeg, LimbJoint::Flex), rHip = jointPoint(Limb::RightLeg, LimbJoint::Flex);
  const Eigen::Vector3d lSh = jointPoint(Limb::LeftArm, LimbJoint::Flex), rSh = jointPoint(Limb::RightArm, LimbJoint::Flex);
  const Eigen::Vector3d up = (0.5 * (lSh + rSh) - 0.5 * (lHip + rHip)).normalized();
  const Eigen::Vector3d left = (lHip - rHip - (lHip - rHip).dot(up) * up).normalized();
  spec->R_root_torso.col(0) = up;
  spec->R_root_torso.col(1) = left;
  spec->R_root_torso.col(2) = up.cross(left);
  const Eigen::Matrix3d R_TR = spec->R_root_torso.transpose();
  auto inTorso = [&](const Eigen::Vector3d& pRoot) -> Eigen::Vector3d { return R_TR * pRoot; };
  auto sitePoint = [&](ContactSite c) {
    const UrdfSiteSpec& st = spec->sites[index(c)];
    return Eigen::Vector3d(X0[st.frame].rotation * st.offset + X0[st.frame].position);
  };

  // The geometry the controller takes at load (its arm IK is the hand-made model's:
  // shoulder in the torso's x-y plane, two segments): measured on the zero pose.
  TorsoSpec& t = m.torso;
  const Eigen::Vector3d shoulder = inTorso(lSh), hip = inTorso(lHip);
  t.shoulder_height = shoulder.x(), t.shoulder_lateral = std::abs(shoulder.y());
  t.hip_depth = -hip.x(), t.hip_lateral = std::abs(hip.y());
  const Eigen::Vector3d elbow = inTorso(jointPoint(Limb::LeftArm, LimbJoint::Distal));
  const Eigen::Vector3d knee = inTorso(jointPoint(Limb::LeftLeg, LimbJoint::Distal));
  const Eigen::Vector3d hand = inTorso(sitePoint(ContactSite::LeftHand));
  const Eigen::Vector3d foot = inTorso(sitePoint(ContactSite::LeftFoot));
  const Eigen::Vector3d kneeSite = inTorso(sitePoint(ContactSite::LeftKnee));
  auto segment = [&](double length, double mass, double radius) {
    SegmentSpec s;
    s.mass = mass, s.length = length, s.radius = radius;
    return s;
  };
  auto childMass = [&](Limb l, LimbJoint j) { return calcSubtreeMass(u, u.joints[spec->drive[jointIndex(l, j)].joint].child_body); };
  const double armMass = childMass(Limb::LeftArm, LimbJoint::Flex), forearmMass = childMass(Limb::LeftArm, LimbJoint::Distal);
  const double legMass = childMass(Limb::LeftLeg, LimbJoint::Flex), shankMass = childMass(Limb::LeftLeg, LimbJoint::Distal);
  auto& c = m.contact;
  c.hand_radius = spec->sites[index(ContactSite::LeftHand)].radius;
  c.knee_radius = spec->sites[index(ContactSite::LeftKnee)].radius;
  c.foot_radius = spec->sites[index(ContactSite::LeftFoot)].radius;
  c.friction = spec->sites[index(ContactSite::LeftHand)].friction;
  c.knee_friction = spec->sites[index(ContactSite::LeftKnee)].friction;
  c.hand_offset = (hand - elbow).norm();
  c.foot_offset = (foot - knee).norm();
  m.upper_arm = segment((elbow - shoulder).norm(), armMass - forearmMass, spec->sites[index(ContactSite::LeftUpperArm)].radius);
  m.forearm = segment(c.hand_offset, forearmMass, c.hand_radius);
  m.thigh = segment((kneeSite - hip).norm(), legMass - shankMass, c.knee_radius);
  m.shank = segment(c.foot_offset, shankMass, c.foot_radius);
  // The fall spheres, as the torso spec draws them; the masses only for the viewer.
  t.pelvis_com = toVec3d(inTorso(sitePoint(ContactSite::Pelvis)));
  t.trunk_com = toVec3d(inTorso(sitePoint(ContactSite::Trunk)));
  t.head_com = toVec3d(inTorso(sitePoint(ContactSite::Head)));
  t.pelvis_radius = spec->sites[index(ContactSite::Pelvis)].radius;
  t.trunk_radius = spec->sites[index(ContactSite::Trunk)].radius;
  t.head_radius = spec->sites[index(ContactSite::Head)].radius;
  const double trunkMass = u.calcTotalMass() - 2 * armMass - 2 * legMass;
  t.pelvis_mass = t.trunk_mass = t.head_mass = trunkMass / 3;
  if (armFit) fitArmModel(m, *spec, *armFit);
  m.urdf = std::move(spec);
  return m;
}

// A model that changes another: its `base` names a model file beside it, whose table its
// own fields replace (tables field by field). One level only. With the model's table on top
// of the stack, leaves the merged table there and returns the base's path (none without a
// base).
std::optional<std::string> mergeBase(LuaSandbox& lua, const std::string& path) {
  lua_State* L = lua.get();
  lua_getfield(L, -1, "base");
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return std::nullopt;
  }
  if (lua_type(L, -1) != LUA_TSTRING) throw ModelError(path + ": field 'base' must be a model name (a string)");
  const std::string baseName = lua_tostring(L, -1);
  const std::string basePath = (std::filesystem::path(path).parent_path() / (baseName + ".lua")).string();
  lua_pop(L, 1);
  if (!std::filesystem::exists(basePath)) throw ModelError(path + ": field 'base': no model file " + basePath);
  if (lua.runFile(basePath, 1) != 1 || !lua_istable(L, -1)) throw ModelError(basePath + ": a model file must return a table");
  lua_getfield(L, -1, "base");
  if (!lua_isnil(L, -1)) throw ModelError(path + ": field 'base': " + basePath + " has a base of its own (one level only)");
  lua_pop(L, 1);
  lua.runString("return function(dst, src) local function merge(d, s) for k, v in pairs(s) do "
                "if type(v) == 'table' and type(d[k]) == 'table' then merge(d[k], v) else d[k] = v end end end "
                "merge(dst, src); dst.base = nil; return dst end",
                "model base merge", 1);
  lua_insert(L, -3);  // merge, derived, base -> the function below its two arguments
  lua_insert(L, -2);  // merge, base, derived
  lua.protectedCall(2, 1, path);
  return basePath;
}

}  // namespace

std::vector<std::string> listModelNames(const std::string& scenario_file) {
  namespace fs = std::filesystem;
  const fs::path scenarioDir = fs::path(scenario_file).has_parent_path() ? fs::path(scenario_file).parent_path() : ".";
  std::vector<std::string> names;
  std::error_code ec;
  for (const fs::path& dir : {scenarioDir / ".." / "models", fs::path("models"), fs::path(CRAWLSIM_MODEL_DIR)}) {
    if (!fs::is_directory(dir, ec)) continue;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (entry.is_regular_file(ec) && entry.path().extension() == ".lua") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::string checkModelName(const std::string& model, const std::string& scenario_file) {
  const bool isPath = model.find('/') != std::string::npos || (model.size() > 4 && model.substr(model.size() - 4) == ".lua");
  if (isPath) return "";
  const std::vector<std::string> names = listModelNames(scenario_file);
  if (std::find(names.begin(), names.end(), model) != names.end()) return "";
  std::string why = "names no model: '" + model + "'";
  const std::string near = nearestName(model, names);
  if (!near.empty()) why += " (did you mean '" + near + "'?)";
  why += "; the models are";
  for (const auto& n : names) why += (&n == names.data() ? " " : ", ") + n;
  return why;
}

RobotModel loadRobotModel(const std::string& path) {
  RobotModel m;
  m.source_file = path;
  std::vector<std::string> inputs{path};
  try {
    LuaSandbox lua({16u << 20, 10'000'000});
    lua_State* L = lua.get();
    int n = lua.runFile(path, 1);
    if (n != 1 || !lua_istable(L, -1))
      throw ModelError(path + ": a model file must return a table");
    if (const std::optional<std::string> basePath = mergeBase(lua, path)) inputs.push_back(*basePath);
    TableReader root(L, -1, path);
    if (root.has("urdf")) {
      RobotModel u = readUrdfOverlay(root, path);
      u.input_files.insert(u.input_files.begin(), inputs.begin(), inputs.end());
      return u;
    }
    m.input_files = inputs;
    m.name = root.string("name", "unnamed");
    m.gravity = readGravity(root);
    {
      TableReader t = root.sub("torso");
      auto& s = m.torso;
      s.pelvis_mass = t.number("pelvis_mass");
      s.trunk_mass = t.number("trunk_mass");
      s.head_mass = t.number("head_mass");
      s.pelvis_com = readVec(t.sub("pelvis_com"));
      s.trunk_com = readVec(t.sub("trunk_com"));
      s.head_com = readVec(t.sub("head_com"));
      s.pelvis_radius = t.number("pelvis_radius");
      s.trunk_radius = t.number("trunk_radius");
      s.head_radius = t.number("head_radius");
      s.shoulder_height = t.number("shoulder_height");
      s.shoulder_lateral = t.number("shoulder_lateral");
      s.hip_depth = t.number("hip_depth");
      s.hip_lateral = t.number("hip_lateral");
      t.rejectUnknown();
    }
    m.upper_arm = readSegment(root.sub("upper_arm"));
    m.forearm = readSegment(root.sub("forearm"));
    m.thigh = readSegment(root.sub("thigh"));
    m.shank = readSegment(root.sub("shank"));
    {
      TableReader t = root.sub("contact");
      auto& c = m.contact;
      c.stiffness = t.number("stiffness");
      c.dissipation = t.number("dissipation");
      c.friction = t.number("friction");
      c.knee_friction = t.number("knee_friction", c.friction);
      c.transition_velocity = t.number("transition_velocity");
      c.tangential_stiffness = t.number("tangential_stiffness", 0.0);
      c.tangential_dissipation = t.number("tangential_dissipation", 0.0);
      c.hand_radius = t.number("hand_radius");
      c.knee_radius = t.number("knee_radius");
      c.foot_radius = t.number("foot_radius");
      c.hand_offset = t.number("hand_offset");
      c.foot_offset = t.number("foot_offset");
      c.palm_length = t.number("palm_length", 0.0);
      c.hand_mass = t.number("hand_mass", 0.0);
      t.rejectUnknown();
    }
    {
      TableReader t = root.sub("joints");
      const char* kinds[6] = {"shoulder_flex", "shoulder_abd", "elbow", "hip_flex", "hip_abd", "knee"};
      JointSpec spec[6];
      for (int k = 0; k < 6; ++k) spec[k] = readJoint(t.sub(kinds[k]));
      t.rejectUnknown();
      for (int limb = 0; limb < kNumLimbs; ++limb)
        for (int j = 0; j < kJointsPerLimb; ++j)
          m.joints[limb * kJointsPerLimb + j] = spec[(isArm(limbAt(limb)) ? 0 : 3) + j];
    }
    root.rejectUnknown();
  } catch (const LuaError& e) {
    throw ModelError(e.what());
  }
  validateRobotModel(m);
  return m;
}

void validateRobotModel(const RobotModel& m) {
  const std::string& w = m.source_file.empty() ? std::string("model") : m.source_file;
  auto positive = [&](double v, const std::string& field) {
    require(v > 0, w, field, "must be > 0, got " + std::to_string(v));
  };
  positive(m.torso.pelvis_mass, "torso.pelvis_mass");
  positive(m.torso.trunk_mass, "torso.trunk_mass");
  positive(m.torso.head_mass, "torso.head_mass");
  positive(m.torso.pelvis_radius, "torso.pelvis_radius");
  positive(m.torso.trunk_radius, "torso.trunk_radius");
  positive(m.torso.head_radius, "torso.head_radius");
  positive(m.torso.shoulder_lateral, "torso.shoulder_lateral");
  positive(m.torso.hip_lateral, "torso.hip_lateral");
  const std::pair<const SegmentSpec*, const char*> segs[] = {
      {&m.upper_arm, "upper_arm"}, {&m.forearm, "forearm"}, {&m.thigh, "thigh"}, {&m.shank, "shank"}};
  for (auto [s, name] : segs) {
    positive(s->mass, std::string(name) + ".mass");
    positive(s->length, std::string(name) + ".length");
    positive(s->radius, std::string(name) + ".radius");
    require(s->com_fraction > 0 && s->com_fraction < 1, w, std::string(name) + ".com_fraction",
            "must be in (0, 1), got " + std::to_string(s->com_fraction));
  }
  const auto& c = m.contact;
  positive(c.stiffness, "contact.stiffness");
  require(c.dissipation >= 0, w, "contact.dissipation", "must be >= 0");
  require(c.friction >= 0 && c.friction <= 5, w, "contact.friction", "must be in [0, 5]");
  require(c.knee_friction >= 0 && c.knee_friction <= 5, w, "contact.knee_friction", "must be in [0, 5]");
  positive(c.transition_velocity, "contact.transition_velocity");
  require(c.tangential_stiffness >= 0, w, "contact.tangential_stiffness", "must be >= 0");
  require(c.tangential_dissipation >= 0, w, "contact.tangential_dissipation", "must be >= 0");
  positive(c.hand_radius, "contact.hand_radius");
  positive(c.knee_radius, "contact.knee_radius");
  positive(c.foot_radius, "contact.foot_radius");
  positive(c.hand_offset, "contact.hand_offset");
  positive(c.foot_offset, "contact.foot_offset");
  require(c.palm_length >= 0, w, "contact.palm_length", "must be >= 0 (0: a ball hand fixed on the forearm)");
  if (c.hasPalm()) {
    require(c.hand_mass > 0 && c.hand_mass < m.forearm.mass, w, "contact.hand_mass",
            "must be in (0, forearm.mass = " + std::to_string(m.forearm.mass) + ") with a palm, got " +
                std::to_string(c.hand_mass));
    require(c.tangential_stiffness > 0, w, "contact.palm_length",
            "needs contact.tangential_stiffness > 0 (the palm's spring is the pad's tangential spring at the ball's rim)");
    require(m.forearm.com_fraction * m.forearm.mass > c.hand_mass, w, "contact.hand_mass",
            "leaves the forearm without its centre of mass: forearm.com_fraction x forearm.mass must exceed it");
  }
  const char* kinds[6] = {"shoulder_flex", "shoulder_abd", "elbow", "hip_flex", "hip_abd", "knee"};
  for (int k = 0; k < 6; ++k) {
    const JointSpec& j = m.joints[(k < 3 ? 0 : 6) + k % 3];
    std::string f = std::string("joints.") + kinds[k];
    require(j.min <= j.max, w, f, "has min_deg > max_deg (" + std::to_string(j.min * 180 / M_PI) +
                                      " > " + std::to_string(j.max * 180 / M_PI) + ")");
    positive(j.torque_limit, f + ".torque_limit");
    require(j.kp >= 0, w, f + ".kp", "must be >= 0");
    require(j.kd >= 0, w, f + ".kd", "must be >= 0");
    require(j.posture >= j.min && j.posture <= j.max, w, f + ".posture_deg",
            "must lie in the joint range [" + std::to_string(j.min * 180 / M_PI) + ", " +
                std::to_string(j.max * 180 / M_PI) + "] deg");
  }
}

}  // namespace crawlsim
