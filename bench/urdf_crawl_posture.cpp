// urdf_crawl_posture: what it would take to crawl a URDF iCub (issue 15). Reads an overlay
// (models/icub_v1.lua), puts the URDF multibody in the overlay's crawl posture, pitches
// and lowers the root until hands and knees touch the ground, shares the weight over the
// four contacts (vertical forces, statics), and prints the joint torques that hold the
// posture against the URDF's effort limits. A measurement, not a test.
//   build/bench/urdf_crawl_posture [OVERLAY.lua] [--urdf FILE.urdf]
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "ModelLoader.h"
#include "model/UrdfReader.h"
#include "physics/UrdfMultibody.h"

namespace {

struct Drive {
  std::string joint;
  double sign = 1, offset = 0;
};
struct ContactSite {
  std::string site, link, role;
  double radius = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};
// The overlay as this measurement reads it, from the model loader's topology data.
struct Overlay {
  std::string urdf;
  std::map<std::string, std::map<std::string, Drive>> drive;  // limb -> role -> joint
  std::map<std::string, double> posture;                       // URDF joint -> URDF angle
  std::map<std::string, double> held;
  std::vector<ContactSite> contacts;
};

Overlay readOverlay(const std::string& path) {
  const crawlsim::RobotModel m = crawlsim::loadRobotModel(path);
  if (!m.urdf) throw crawlsim::ModelError(path + ": not a URDF overlay (no field 'urdf')");
  const crawlsim::UrdfCrawlerSpec& spec = *m.urdf;
  const crawlsim::UrdfModel& u = spec.urdf;
  Overlay o;
  o.urdf = u.source;
  const char* roles[3] = {"flexion", "abduction", "distal"};
  for (int n = 0; n < crawlsim::kNumJoints; ++n) {
    const crawlsim::UrdfDrive& d = spec.drive[n];
    const std::string& name = u.joints[d.joint].name;
    o.drive[std::string(crawlsim::kLimbNames[n / 3])][roles[n % 3]] = {name, d.sign, d.offset};
    o.posture[name] = d.offset + d.sign * m.joints[n].posture;
  }
  for (const crawlsim::UrdfHeldJoint& h : spec.held) o.held[u.joints[h.joint].name] = h.angle;
  for (int i = 0; i < crawlsim::kNumContactSites; ++i) {
    const std::string site(crawlsim::kContactSiteNames[i]);
    const std::string role = site.find("hand") != std::string::npos   ? "hand"
                             : site.find("knee") != std::string::npos ? "knee"
                             : site.find("foot") != std::string::npos ? "foot"
                                                                      : "fall";
    o.contacts.push_back({site, u.frames[spec.sites[i].frame].name, role, spec.sites[i].radius, spec.sites[i].offset});
  }
  return o;
}

SimTK::Vec3 v3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

int main(int argc, char** argv) {
  using namespace SimTK;  // here, not globally: SimTK's operators would capture Eigen's
  std::string overlayPath = std::string(CRAWLSIM_MODEL_DIR) + "/icub_v1.lua", urdfPath;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--urdf" && i + 1 < argc) urdfPath = argv[++i];
    else overlayPath = a;
  }
  try {
    const Overlay ov = readOverlay(overlayPath);
    if (urdfPath.empty()) urdfPath = ov.urdf;
    const crawlsim::UrdfModel model = crawlsim::readUrdfFile(urdfPath);
    const crawlsim::UrdfMultibody mb(model);
    const SimbodyMatterSubsystem& matter = mb.getMatter();
    State s = mb.getDefaultState();
    std::printf("model %s: %.4f kg, %d dof\n", urdfPath.c_str(), model.calcTotalMass(), model.getDof());

    auto jointOf = [&](const std::string& name) {
      const int j = model.findJoint(name);
      if (j < 0) throw crawlsim::ModelError(overlayPath + ": joint '" + name + "' is not in " + urdfPath);
      return j;
    };
    // Standing frame of the root (all joints 0): up = towards the head, left = r->l hip.
    s = mb.getDefaultState();
    mb.getSystem().realize(s, Stage::Position);
    auto framePos = [&](const std::string& f) {
      const int i = model.findFrame(f);
      if (i < 0) throw crawlsim::ModelError(overlayPath + ": link '" + f + "' is not in " + urdfPath);
      return mb.calcFrameTransformInGround(s, i).p();
    };
    const UnitVec3 up(framePos("head") - framePos("root_link"));
    const UnitVec3 left(framePos("l_upper_leg") - framePos("r_upper_leg"));
    const UnitVec3 fwd(cross(left, up));
    const Rotation R_RS(Mat33(Vec3(fwd), Vec3(UnitVec3(cross(up, fwd))), Vec3(up)), true);  // standing axes in root
    std::cout << "standing axes in the root frame: forward " << fwd << ", left " << UnitVec3(cross(up, fwd))
              << ", up " << up << "\n";

    // Posture.
    std::vector<double> q(model.joints.size(), 0.0);
    for (const auto& [name, value] : ov.held) q[jointOf(name)] = value;
    const double deg = M_PI / 180;
    for (const auto& [name, value] : ov.posture) q[jointOf(name)] = value;
    std::printf("\nposture (URDF angles; limits):\n");
    for (size_t j = 0; j < q.size(); ++j) {
      const auto& J = model.joints[j];
      const bool inside = !J.has_limits || (q[j] >= J.lower && q[j] <= J.upper);
      if (q[j] != 0 || !inside)
        std::printf("  %-18s %8.2f deg  [%7.1f, %7.1f]%s\n", J.name.c_str(), q[j] / deg, J.lower / deg,
                    J.upper / deg, inside ? "" : "  OUTSIDE THE LIMITS");
      mb.setJointPosition(s, static_cast<int>(j), q[j]);
    }

    // Root pitched forward by theta about world y, then lowered so the knees touch; theta
    // found by bisection so the hands touch too.
    std::vector<int> siteFrame;
    for (const ContactSite& c : ov.contacts) {
      siteFrame.push_back(model.findFrame(c.link));
      if (siteFrame.back() < 0) throw crawlsim::ModelError(overlayPath + ": link '" + c.link + "' is not in " + urdfPath);
    }
    auto lowest = [&](const std::string& role) {
      double z = 1e9;
      for (size_t i = 0; i < ov.contacts.size(); ++i)
        if (ov.contacts[i].role == role)
          z = std::min(z, mb.calcFrameTransformInGround(s, siteFrame[i]).p()[2] - ov.contacts[i].radius);
      return z;
    };
    auto place = [&](double theta) {
      const Rotation R_GR = Rotation(theta, YAxis) * ~R_RS;  // standing axes -> world, then pitch
      mb.setRootTransform(s, Transform(R_GR, Vec3(0)));
      mb.getSystem().realize(s, Stage::Position);
      const double h = -lowest("knee");
      mb.setRootTransform(s, Transform(R_GR, Vec3(0, 0, h)));
      mb.getSystem().realize(s, Stage::Position);
      return lowest("hand");
    };
    double lo = 20 * deg, hi = 160 * deg;
    if (place(lo) * place(hi) > 0) {
      std::printf("no pitch in [20, 160] deg puts hands and knees on the ground together\n");
      return 1;
    }
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (place(mid) * place(lo) <= 0 ? hi : lo) = mid;
    }
    const double theta = 0.5 * (lo + hi);
    place(theta);
    const Vec3 rootP = mb.getBody(0).getBodyOriginLocation(s);
    const Vec3 com = matter.calcSystemMassCenterLocationInGround(s);
    std::printf("\ntrunk pitched %.1f deg forward of upright; root_link at height %.3f m; COM at x %.3f y %.3f z %.3f m\n",
                theta / deg, rootP[2], com[0], com[1], com[2]);
    for (size_t i = 0; i < ov.contacts.size(); ++i) {
      const Vec3 p = mb.calcFrameTransformInGround(s, siteFrame[i]).p();
      std::printf("  %-11s (%-11s) centre x %6.3f y %6.3f z %6.3f  lowest point z %6.3f\n",
                  ov.contacts[i].site.c_str(), ov.contacts[i].link.c_str(), p[0], p[1], p[2],
                  p[2] - ov.contacts[i].radius);
    }
    double zmin = 1e9;
    std::string zminName;
    for (size_t f = 0; f < model.frames.size(); ++f) {
      const double z = mb.calcFrameTransformInGround(s, static_cast<int>(f)).p()[2];
      bool site = false;
      for (int sf : siteFrame) site = site || sf == static_cast<int>(f);
      if (!site && z < zmin) zmin = z, zminName = model.frames[f].name;
    }
    std::printf("  lowest other link frame: %s at z %.3f m\n", zminName.c_str(), zmin);

    // Statics: vertical forces at hands and knees, least norm, balancing weight and the
    // two tipping moments about the COM.
    std::vector<int> carry;
    for (size_t i = 0; i < ov.contacts.size(); ++i)
      if (ov.contacts[i].role == "hand" || ov.contacts[i].role == "knee") carry.push_back(static_cast<int>(i));
    const double weight = matter.calcSystemMass(s) * 9.81;
    Eigen::MatrixXd A(3, carry.size());
    for (size_t k = 0; k < carry.size(); ++k) {
      const Vec3 p = mb.calcFrameTransformInGround(s, siteFrame[carry[k]]).p();
      A(0, k) = 1;
      A(1, k) = p[0] - com[0];
      A(2, k) = p[1] - com[1];
    }
    const Eigen::VectorXd F = A.completeOrthogonalDecomposition().solve(Eigen::Vector3d(weight, 0, 0));
    std::printf("\nweight %.1f N shared (vertical, least-norm statics):\n", weight);
    mb.getSystem().realize(s, Stage::Dynamics);
    Vector_<SpatialVec> bodyForces = mb.getSystem().getRigidBodyForces(s, Stage::Dynamics);  // gravity
    for (size_t k = 0; k < carry.size(); ++k) {
      const auto& c = ov.contacts[carry[k]];
      const crawlsim::UrdfFrame& fr = model.frames[siteFrame[carry[k]]];
      const Vec3 stationInBody = v3(fr.placement.position);  // the frame's origin in its body
      const MobilizedBody& body = mb.getBody(fr.body);
      // The force acts at the sphere's lowest point.
      const Vec3 pG = body.findStationLocationInGround(s, stationInBody) - Vec3(0, 0, c.radius);
      matter.addInStationForce(s, body, body.findStationAtGroundPoint(s, pG), Vec3(0, 0, F[k]), bodyForces);
      std::printf("  %-11s %6.1f N (%4.1f %% of the weight)%s\n", c.site.c_str(), F[k], 100 * F[k] / weight,
                  F[k] < 0 ? "  PULLS: the posture tips" : "");
    }
    Vector residual;
    matter.calcResidualForceIgnoringConstraints(s, Vector(s.getNU(), 0.0), bodyForces, Vector(s.getNU(), 0.0),
                                                residual);
    double rootResidual = 0;
    for (int i = 0; i < 6; ++i) rootResidual = std::max(rootResidual, std::abs(residual[i]));
    std::printf("  residual on the free root (should be ~0: statics check): %.2e\n", rootResidual);

    std::printf("\nholding torques (N m) against the URDF effort limits:\n");
    std::printf("  %-18s %9s %8s %7s\n", "joint", "torque", "effort", "ratio");
    int over = 0;
    for (size_t j = 0; j < model.joints.size(); ++j) {
      const double tau = mb.getJointMobilizer(static_cast<int>(j)).getOneFromUPartition(s, 0, residual);
      const auto& J = model.joints[j];
      const double ratio = J.effort > 0 ? std::abs(tau) / J.effort : INFINITY;
      over += ratio > 1;
      std::printf("  %-18s %9.3f %8.2f %7.2f%s\n", J.name.c_str(), tau, J.effort, ratio, ratio > 1 ? "  OVER" : "");
    }
    std::printf("%d of %zu joints need more than their effort limit\n", over, model.joints.size());

    // Drive signs: the motion of each limb's contacts for +0.01 rad of crawler angle.
    std::printf("\ndrive check: displacement (mm) for +0.01 rad of crawler angle (x forward, y left, z up):\n");
    for (const auto& [limb, roles] : ov.drive) {
      const bool arm = limb.find("arm") != std::string::npos;
      const std::string side = limb.rfind("left", 0) == 0 ? "left_" : "right_";
      std::vector<std::string> sites = arm ? std::vector<std::string>{side + "hand"}
                                           : std::vector<std::string>{side + "knee", side + "foot"};
      for (const auto& [role, d] : roles) {
        const int j = jointOf(d.joint);
        std::printf("  %-9s %-9s (%-16s)", limb.c_str(), role.c_str(), d.joint.c_str());
        for (const std::string& site : sites) {
          int frame = -1;
          for (size_t i = 0; i < ov.contacts.size(); ++i)
            if (ov.contacts[i].site == site) frame = siteFrame[i];
          if (frame < 0) continue;
          const Vec3 p0 = mb.calcFrameTransformInGround(s, frame).p();
          mb.setJointPosition(s, j, q[j] + d.sign * 0.01);
          mb.getSystem().realize(s, Stage::Position);
          const Vec3 dp = 1000 * (mb.calcFrameTransformInGround(s, frame).p() - p0);
          mb.setJointPosition(s, j, q[j]);
          mb.getSystem().realize(s, Stage::Position);
          std::printf("  %s: %6.2f %6.2f %6.2f", site.c_str(), dp[0], dp[1], dp[2]);
        }
        std::printf("\n");
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "urdf_crawl_posture: " << e.what() << "\n";
    return 2;
  }
}
