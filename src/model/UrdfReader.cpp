#include "model/UrdfReader.h"

#include <tinyxml2.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>

namespace crawlsim {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using tinyxml2::XMLElement;

double UrdfModel::calcTotalMass() const {
  double m = 0;
  for (const UrdfBody& b : bodies) m += b.mass;
  return m;
}

namespace {

template <class T>
int findByName(const std::vector<T>& items, const std::string& name) {
  for (size_t i = 0; i < items.size(); ++i)
    if (items[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

int UrdfModel::findJoint(const std::string& name) const { return findByName(joints, name); }
int UrdfModel::findFrame(const std::string& name) const { return findByName(frames, name); }
int UrdfModel::findBody(const std::string& name) const { return findByName(bodies, name); }

Matrix3d calcUrdfRotation(const Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vector3d::UnitX()))
      .toRotationMatrix();
}

namespace {

std::string fmtNumber(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}

Placement compose(const Placement& a, const Placement& b) {
  return {a.rotation * b.rotation, a.rotation * b.position + a.position};
}

struct RawInertial {
  double mass = 0;
  Placement origin;        // the centre-of-mass frame in the link frame
  Matrix3d inertia = Matrix3d::Zero();  // about the COM, COM-frame axes
};

struct RawLink {
  std::string name;
  int line = 0;
  bool has_inertial = false;
  RawInertial inertial;
  int parent_joint = -1;   // index into raw joints
  std::vector<int> child_joints;
};

struct RawJoint {
  std::string name;
  int line = 0;
  bool fixed = false;
  UrdfJointType type = UrdfJointType::Revolute;
  int parent = -1, child = -1;  // raw link indices
  Placement origin;
  Vector3d axis = Vector3d::UnitX();
  bool has_limits = false;
  double lower = 0, upper = 0, effort = 0, velocity = 0, damping = 0;
};

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  UrdfModel read() {
    tinyxml2::XMLDocument doc;
    tinyxml2::XMLError err = doc.LoadFile(path_.c_str());
    if (err == tinyxml2::XML_ERROR_FILE_NOT_FOUND || err == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED)
      throw ModelError(path_ + ": cannot open the URDF file");
    if (err != tinyxml2::XML_SUCCESS)
      throw ModelError(path_ + ":" + std::to_string(doc.ErrorLineNum()) + ": not well-formed XML: " +
                       (doc.ErrorStr() ? doc.ErrorStr() : "parse error"));
    const XMLElement* robot = doc.RootElement();
    if (!robot || std::string(robot->Name()) != "robot")
      throw ModelError(path_ + ":" + std::to_string(robot ? robot->GetLineNum() : 1) +
                       ": the root element must be <robot>");
    robot_name_ = robot->Attribute("name") ? robot->Attribute("name") : "";
    for (const XMLElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link"))
      readLink(e);
    for (const XMLElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint"))
      readJoint(e);
    if (links_.empty()) fail(robot, "has no <link>");
    checkInertials();
    return merge(findRoot(robot));
  }

 private:
  std::string describe(const XMLElement* e) const {
    std::string d = "<" + std::string(e->Name());
    if (const char* n = e->Attribute("name")) d += " name='" + std::string(n) + "'";
    return d + ">";
  }

  // "FILE:LINE: <inertia> of <link name='x'>: what"
  [[noreturn]] void fail(const XMLElement* e, const std::string& what) const {
    std::string where = describe(e);
    // An unnamed element (<origin>, <mass>, ...) is told by its nearest named ancestor.
    if (!e->Attribute("name"))
      for (const tinyxml2::XMLNode* p = e->Parent(); p && p->ToElement(); p = p->Parent())
        if (p->ToElement()->Attribute("name") && std::string(p->ToElement()->Name()) != "robot") {
          where += " of " + describe(p->ToElement());
          break;
        }
    throw ModelError(path_ + ":" + std::to_string(e->GetLineNum()) + ": " + where + ": " + what);
  }

  std::string requireText(const XMLElement* e, const char* attr) const {
    const char* v = e->Attribute(attr);
    if (!v) fail(e, std::string("missing attribute '") + attr + "'");
    if (!*v) fail(e, std::string("attribute '") + attr + "' is empty");
    return v;
  }

  const XMLElement* requireChild(const XMLElement* e, const char* tag) const {
    const XMLElement* c = e->FirstChildElement(tag);
    if (!c) fail(e, std::string("missing <") + tag + ">");
    return c;
  }

  // `count` finite numbers separated by spaces; `fallback` when the attribute is absent
  // (nullptr: required).
  std::vector<double> numbers(const XMLElement* e, const char* attr, size_t count,
                              const std::vector<double>* fallback) const {
    const char* v = e->Attribute(attr);
    if (!v) {
      if (!fallback) fail(e, std::string("missing attribute '") + attr + "'");
      return *fallback;
    }
    std::vector<double> out;
    std::istringstream words(v);
    std::string w;
    while (words >> w) {
      double x = 0;
      auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), x);
      if (ec != std::errc() || end != w.data() + w.size() || !std::isfinite(x))
        fail(e, std::string("attribute ") + attr + "=\"" + v + "\": '" + w + "' is not a finite number");
      out.push_back(x);
    }
    if (out.size() != count)
      fail(e, std::string("attribute ") + attr + "=\"" + v + "\" must hold " + std::to_string(count) +
                  (count == 1 ? " number" : " numbers") + ", not " + std::to_string(out.size()));
    return out;
  }

  double number(const XMLElement* e, const char* attr, const double* fallback = nullptr) const {
    std::vector<double> fb;
    if (fallback) fb = {*fallback};
    return numbers(e, attr, 1, fallback ? &fb : nullptr)[0];
  }

  Vector3d vec3(const XMLElement* e, const char* attr, const Vector3d& fallback) const {
    std::vector<double> fb{fallback.x(), fallback.y(), fallback.z()};
    std::vector<double> v = numbers(e, attr, 3, &fb);
    return {v[0], v[1], v[2]};
  }

  Placement origin(const XMLElement* parent) const {
    Placement p;
    if (const XMLElement* o = parent->FirstChildElement("origin")) {
      p.position = vec3(o, "xyz", Vector3d::Zero());
      p.rotation = calcUrdfRotation(vec3(o, "rpy", Vector3d::Zero()));
    }
    return p;
  }

  void readLink(const XMLElement* e) {
    RawLink link;
    link.name = requireText(e, "name");
    link.line = e->GetLineNum();
    if (linkIndex_.count(link.name))
      fail(e, "a second link of that name (the first is on line " +
                  std::to_string(links_[linkIndex_[link.name]].line) + ")");
    if (const XMLElement* in = e->FirstChildElement("inertial")) {
      link.has_inertial = true;
      link.inertial.origin = origin(in);
      const XMLElement* m = requireChild(in, "mass");
      link.inertial.mass = number(m, "value");
      if (link.inertial.mass < 0) fail(m, "the mass must be >= 0");
      const XMLElement* i = requireChild(in, "inertia");
      const double ixx = number(i, "ixx"), ixy = number(i, "ixy"), ixz = number(i, "ixz");
      const double iyy = number(i, "iyy"), iyz = number(i, "iyz"), izz = number(i, "izz");
      Matrix3d I;
      I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
      // A physical inertia has non-negative principal moments. Tolerance 1e-4 of the trace:
      // iCubLegacyV1's neck_1 writes izz = 2e-21 beside a product ixz = 4.5e-7, a moment of
      // -1.4e-5 of its trace (a flat-body idealisation, not a typing error); r_hip_2 has
      // products of 1e-20 and no moments (1e-12 kg m^2: far below any real link).
      const double smallest = Eigen::SelfAdjointEigenSolver<Matrix3d>(I).eigenvalues().minCoeff();
      if (smallest < -1e-4 * I.trace() - 1e-12)
        fail(i, "not an inertia matrix: a principal moment is negative (" + fmtNumber(smallest) + " kg m^2)");
      link.inertial.inertia = I;
    }
    linkIndex_[link.name] = static_cast<int>(links_.size());
    links_.push_back(std::move(link));
  }

  int linkNamed(const XMLElement* e) const {
    std::string name = requireText(e, "link");
    auto it = linkIndex_.find(name);
    if (it == linkIndex_.end()) fail(e, "link '" + name + "' is not a <link> of this robot");
    return it->second;
  }

  void readJoint(const XMLElement* e) {
    RawJoint j;
    j.name = requireText(e, "name");
    j.line = e->GetLineNum();
    if (jointIndex_.count(j.name))
      fail(e, "a second joint of that name (the first is on line " +
                  std::to_string(joints_[jointIndex_[j.name]].line) + ")");
    const std::string type = requireText(e, "type");
    if (type == "fixed") j.fixed = true;
    else if (type == "revolute") j.type = UrdfJointType::Revolute;
    else if (type == "continuous") j.type = UrdfJointType::Continuous;
    else if (type == "prismatic") j.type = UrdfJointType::Prismatic;
    else if (type == "floating" || type == "planar")
      fail(e, "joint type '" + type + "' is not supported (revolute, continuous, prismatic, fixed)");
    else
      fail(e, "unknown joint type '" + type + "' (URDF: revolute, continuous, prismatic, fixed, floating, planar)");
    j.parent = linkNamed(requireChild(e, "parent"));
    const XMLElement* childElt = requireChild(e, "child");
    j.child = linkNamed(childElt);
    if (j.parent == j.child) fail(e, "parent and child are the same link");
    if (links_[j.child].parent_joint >= 0)
      fail(childElt, "link '" + links_[j.child].name + "' already has a parent joint ('" +
                         joints_[links_[j.child].parent_joint].name + "'): a URDF is a tree");
    j.origin = origin(e);
    if (!j.fixed) {
      if (const XMLElement* a = e->FirstChildElement("axis")) {
        Vector3d axis = vec3(a, "xyz", Vector3d::UnitX());
        if (axis.norm() < 1e-12) fail(a, "the axis of a movable joint must not be zero");
        j.axis = axis.normalized();
      }
      const XMLElement* lim = e->FirstChildElement("limit");
      if (j.type != UrdfJointType::Continuous) {
        if (!lim) fail(e, "a " + type + " joint needs a <limit> (URDF)");
        const double zero = 0;
        j.has_limits = true;
        j.lower = number(lim, "lower", &zero);
        j.upper = number(lim, "upper", &zero);
        if (j.lower > j.upper) fail(lim, "lower > upper");
      }
      if (lim) {
        j.effort = number(lim, "effort");
        j.velocity = number(lim, "velocity");
        if (j.effort < 0 || j.velocity < 0) fail(lim, "effort and velocity must be >= 0");
      }
      if (const XMLElement* d = e->FirstChildElement("dynamics")) {
        const double zero = 0;
        j.damping = number(d, "damping", &zero);
      }
    }
    const int index = static_cast<int>(joints_.size());
    links_[j.child].parent_joint = index;
    links_[j.parent].child_joints.push_back(index);
    jointIndex_[j.name] = index;
    joints_.push_back(std::move(j));
  }

  // A link may go without <inertial> (URDF: massless) only as a frame welded by fixed
  // joints: a body that a movable joint moves must say its mass.
  void checkInertials() const {
    for (const RawLink& l : links_) {
      if (l.has_inertial) continue;
      bool weldedOnly = true;
      if (l.parent_joint >= 0 && !joints_[l.parent_joint].fixed) weldedOnly = false;
      for (int c : l.child_joints)
        if (!joints_[c].fixed) weldedOnly = false;
      if (!weldedOnly)
        throw ModelError(path_ + ":" + std::to_string(l.line) + ": <link name='" + l.name +
                         "'>: missing <inertial> (only a frame joined by fixed joints alone may omit it)");
    }
  }

  int findRoot(const XMLElement* robot) const {
    int root = -1;
    for (size_t i = 0; i < links_.size(); ++i) {
      if (links_[i].parent_joint >= 0) continue;
      if (root >= 0)
        throw ModelError(path_ + ":" + std::to_string(links_[i].line) + ": <link name='" + links_[i].name +
                         "'>: a second root link (no joint has it as child; the first is '" +
                         links_[root].name + "'): the links must form one tree");
      root = static_cast<int>(i);
    }
    if (root < 0) fail(robot, "no root link: the joints form a cycle");
    return root;
  }

  // Depth-first from the root: a new body at every movable joint, welded links placed in
  // their body; then the mass properties of each body summed over its links.
  UrdfModel merge(int root) const {
    UrdfModel m;
    m.robot_name = robot_name_;
    m.source = path_;
    m.urdf_link_count = static_cast<int>(links_.size());
    for (const RawJoint& j : joints_) m.urdf_fixed_joint_count += j.fixed ? 1 : 0;

    struct Pending {
      int link;
      int body;
      Placement inBody;
    };
    std::vector<Pending> stack;
    auto newBody = [&](int link, int parentJoint) {
      UrdfBody b;
      b.name = links_[link].name;
      b.parent_joint = parentJoint;
      m.bodies.push_back(b);
      return static_cast<int>(m.bodies.size()) - 1;
    };
    stack.push_back({root, newBody(root, -1), Placement{}});
    std::vector<bool> seen(links_.size(), false);
    // Per body: sum of m_i c_i, and the links' COM placements, for the second pass.
    struct LinkMass {
      int body;
      double mass;
      Vector3d com;
      Matrix3d inertia;  // about its COM, body axes
    };
    std::vector<LinkMass> masses;
    while (!stack.empty()) {
      Pending p = stack.back();
      stack.pop_back();
      const RawLink& link = links_[p.link];
      seen[p.link] = true;
      m.bodies[p.body].links.push_back(link.name);
      m.frames.push_back({link.name, p.body, p.inBody});
      if (link.has_inertial) {
        const Placement com = compose(p.inBody, link.inertial.origin);
        masses.push_back({p.body, link.inertial.mass, com.position,
                          com.rotation * link.inertial.inertia * com.rotation.transpose()});
      }
      // Reverse so that the first child in the file is visited first.
      for (auto it = link.child_joints.rbegin(); it != link.child_joints.rend(); ++it) {
        const RawJoint& j = joints_[*it];
        if (j.fixed) {
          stack.push_back({j.child, p.body, compose(p.inBody, j.origin)});
          continue;
        }
        UrdfJoint uj;
        uj.name = j.name;
        uj.type = j.type;
        uj.parent_body = p.body;
        uj.origin = compose(p.inBody, j.origin);
        uj.axis = j.axis;
        uj.has_limits = j.has_limits;
        uj.lower = j.lower;
        uj.upper = j.upper;
        uj.effort = j.effort;
        uj.velocity = j.velocity;
        uj.damping = j.damping;
        uj.line = j.line;
        m.joints.push_back(uj);
        const int jointIndex = static_cast<int>(m.joints.size()) - 1;
        const int child = newBody(j.child, jointIndex);
        m.joints[jointIndex].child_body = child;
        stack.push_back({j.child, child, Placement{}});
      }
    }
    for (size_t i = 0; i < links_.size(); ++i)
      if (!seen[i])
        throw ModelError(path_ + ":" + std::to_string(links_[i].line) + ": <link name='" + links_[i].name +
                         "'>: not connected to the root link '" + links_[root].name + "' (a cycle of joints?)");

    // Mass and COM, then the inertia about that COM by the parallel-axis theorem:
    // I = sum_i [ I_i + m_i (|d_i|^2 E - d_i d_i^T) ], d_i = c_i - c.
    for (const LinkMass& lm : masses) {
      m.bodies[lm.body].mass += lm.mass;
      m.bodies[lm.body].com += lm.mass * lm.com;
    }
    for (UrdfBody& b : m.bodies) b.com = b.mass > 0 ? Vector3d(b.com / b.mass) : Vector3d::Zero();
    for (const LinkMass& lm : masses) {
      UrdfBody& b = m.bodies[lm.body];
      const Vector3d d = lm.com - b.com;
      b.inertia += lm.inertia + lm.mass * (d.squaredNorm() * Matrix3d::Identity() - d * d.transpose());
    }
    return m;
  }

  std::string path_;
  std::string robot_name_;
  std::vector<RawLink> links_;
  std::vector<RawJoint> joints_;
  std::map<std::string, int> linkIndex_, jointIndex_;
};

}  // namespace

UrdfModel readUrdfFile(const std::string& path) { return Reader(path).read(); }

}  // namespace crawlsim
