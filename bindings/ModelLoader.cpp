#include "ModelLoader.h"

#include <lua.h>

#include <cmath>

#include "LuaSandbox.h"
#include "TableReader.h"

namespace crawlsim {
namespace {

constexpr double kDeg = M_PI / 180.0;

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

}  // namespace

RobotModel loadRobotModel(const std::string& path) {
  RobotModel m;
  m.source_file = path;
  try {
    LuaSandbox lua({16u << 20, 10'000'000});
    lua_State* L = lua.get();
    int n = lua.runFile(path, 1);
    if (n != 1 || !lua_istable(L, -1))
      throw ModelError(path + ": a model file must return a table");
    TableReader root(L, -1, path);
    m.name = root.string("name", "unnamed");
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
